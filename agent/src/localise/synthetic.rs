//! A CPU view of the floor as the downward camera sees it from a pose: the tests' and the
//! bench's stand-in for the twin's renderer. It draws the floor texture only (no boxes or
//! walls; beyond the floor is dark), sampled nearest like the twin or bilinear, with an
//! optional brightness gain and offset (the twin's matte lighting), a slight blur and noise,
//! so the localiser is tested against frames that are not the map's own pixels.

use super::camera::{CameraModel, ViewPose};
use crate::indoor::floor::FloorTexture;
use crate::vehicle::Image;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The body's pose in the room frame: position of its centre (z above the floor) and Z-Y-X
/// attitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    pub position_m: [f64; 3],
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    Nearest,
    Bilinear,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticOptions {
    pub sampling: Sampling,
    /// Multiplies every channel (lighting brightness).
    pub gain: f32,
    /// Added to every channel after the gain, in 0-255 units.
    pub offset: f32,
    /// A 3x3 [1 2 1] blur after sampling (a lens or a resolve filter).
    pub blur: bool,
    /// Standard deviation of per-pixel Gaussian noise, in 0-255 units.
    pub noise_sigma: f32,
    pub seed: u64,
}

impl Default for SyntheticOptions {
    /// The twin's look: nearest sampling, a little darker than the texture, no blur, no noise.
    fn default() -> Self {
        Self {
            sampling: Sampling::Nearest,
            gain: 0.85,
            offset: 6.0,
            blur: false,
            noise_sigma: 0.0,
            seed: 0,
        }
    }
}

/// Beyond the floor's edge (walls seen edge-on, or nothing).
const OUTSIDE: [f32; 3] = [30.0, 30.0, 30.0];

fn invert(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |r: usize, k: usize| m[r][k];
    let cof = [
        [
            c(1, 1) * c(2, 2) - c(1, 2) * c(2, 1),
            c(0, 2) * c(2, 1) - c(0, 1) * c(2, 2),
            c(0, 1) * c(1, 2) - c(0, 2) * c(1, 1),
        ],
        [
            c(1, 2) * c(2, 0) - c(1, 0) * c(2, 2),
            c(0, 0) * c(2, 2) - c(0, 2) * c(2, 0),
            c(0, 2) * c(1, 0) - c(0, 0) * c(1, 2),
        ],
        [
            c(1, 0) * c(2, 1) - c(1, 1) * c(2, 0),
            c(0, 1) * c(2, 0) - c(0, 0) * c(2, 1),
            c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0),
        ],
    ];
    let det = c(0, 0) * cof[0][0] + c(0, 1) * cof[1][0] + c(0, 2) * cof[2][0];
    if det.abs() < 1e-15 {
        return None;
    }
    Some(cof.map(|row| row.map(|v| v / det)))
}

fn texel(texture: &FloorTexture, x: i64, y: i64) -> [f32; 3] {
    if x < 0 || y < 0 || x >= i64::from(texture.width) || y >= i64::from(texture.height) {
        return OUTSIDE;
    }
    let i = (y as usize * texture.width as usize + x as usize) * 4;
    let p = &texture.rgba[i..i + 3];
    [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])]
}

fn sample(texture: &FloorTexture, room: [f64; 2], sampling: Sampling) -> [f32; 3] {
    let tx = room[0] / texture.metres_per_texel_x - 0.5;
    let ty = texture.height as f64 - room[1] / texture.metres_per_texel_y - 0.5;
    match sampling {
        Sampling::Nearest => texel(texture, tx.round() as i64, ty.round() as i64),
        Sampling::Bilinear => {
            let (x0, y0) = (tx.floor(), ty.floor());
            let (fx, fy) = ((tx - x0) as f32, (ty - y0) as f32);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let (a, b) = (texel(texture, x0, y0), texel(texture, x0 + 1, y0));
            let (c, d) = (texel(texture, x0, y0 + 1), texel(texture, x0 + 1, y0 + 1));
            std::array::from_fn(|k| {
                let top = a[k] + (b[k] - a[k]) * fx;
                let bottom = c[k] + (d[k] - c[k]) * fx;
                top + (bottom - top) * fy
            })
        }
    }
}

/// The camera's RGBA frame of the floor from `pose`. Pixels whose ray misses the floor (the
/// horizon under extreme tilt) are dark.
pub fn render_floor_view(
    texture: &FloorTexture,
    camera: &CameraModel,
    pose: &BodyPose,
    options: &SyntheticOptions,
) -> Image {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let view = ViewPose {
        body_height_m: pose.position_m[2],
        roll_rad: pose.roll_rad,
        pitch_rad: pose.pitch_rad,
    };
    let to_floor = invert(&camera.floor_homography(&view));
    let (sy, cy) = pose.yaw_rad.sin_cos();
    let mut rgb = vec![[0f32; 3]; w * h];
    for v in 0..h {
        for u in 0..w {
            let value = to_floor.and_then(|m| {
                let p = [u as f64, v as f64, 1.0];
                let q: [f64; 3] =
                    std::array::from_fn(|r| m[r][0] * p[0] + m[r][1] * p[1] + m[r][2]);
                // A floor point in front of the camera has a positive scale.
                (q[2] > 1e-12).then(|| [q[0] / q[2], q[1] / q[2]])
            });
            rgb[v * w + u] = match value {
                Some(f) => {
                    let room = [
                        pose.position_m[0] + cy * f[0] - sy * f[1],
                        pose.position_m[1] + sy * f[0] + cy * f[1],
                    ];
                    sample(texture, room, options.sampling)
                }
                None => OUTSIDE,
            };
        }
    }
    if options.blur {
        let src = rgb.clone();
        for v in 0..h {
            for u in 0..w {
                let mut acc = [0f32; 3];
                let mut weight = 0.0;
                for dv in -1i64..=1 {
                    for du in -1i64..=1 {
                        let (x, y) = (u as i64 + du, v as i64 + dv);
                        if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                            continue;
                        }
                        let k = (2 - du.abs()) as f32 * (2 - dv.abs()) as f32;
                        let s = src[y as usize * w + x as usize];
                        for c in 0..3 {
                            acc[c] += k * s[c];
                        }
                        weight += k;
                    }
                }
                rgb[v * w + u] = acc.map(|a| a / weight);
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut data = Vec::with_capacity(w * h * 4);
    for p in rgb {
        let noise = if options.noise_sigma > 0.0 {
            let (u1, u2): (f32, f32) = (rng.random::<f32>().max(1e-12), rng.random::<f32>());
            options.noise_sigma * (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
        } else {
            0.0
        };
        for c in p {
            data.push(
                (c * options.gain + options.offset + noise)
                    .round()
                    .clamp(0.0, 255.0) as u8,
            );
        }
        data.push(255);
    }
    Image {
        width: camera.width,
        height: camera.height,
        rgba: data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::floor::floor_texture;
    use crate::indoor::world::World;

    #[test]
    fn the_view_from_above_a_texel_shows_that_texel_at_the_image_centre() {
        let texture = floor_texture(&World::demo_room(), 8192);
        let camera = CameraModel::twin_downward();
        // Straight above texel (100, 200), level, 0.5 m up.
        let [x, y] = texture.texel_centre_m(100, 200);
        let pose = BodyPose {
            position_m: [x, y, 0.5],
            roll_rad: 0.0,
            pitch_rad: 0.0,
            yaw_rad: 0.3,
        };
        let options = SyntheticOptions {
            gain: 1.0,
            offset: 0.0,
            ..SyntheticOptions::default()
        };
        let frame = render_floor_view(&texture, &camera, &pose, &options);
        let want = &texture.rgba[(200 * 512 + 100) * 4..(200 * 512 + 100) * 4 + 3];
        // Pixel centres straddle the optical axis; the four nearest all see that texel.
        for (u, v) in [(159, 119), (160, 120)] {
            assert_eq!(&frame.pixel(u, v)[..3], want);
        }
    }
}
