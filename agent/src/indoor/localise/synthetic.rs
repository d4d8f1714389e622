//! A CPU view of the floor as the downward camera sees it from a pose: the tests' and the
//! bench's stand-in for the twin's renderer. It draws the floor texture and the tops of the
//! boxes in their flat colours (no walls or box sides; beyond the floor is dark), the floor
//! sampled nearest like the twin or bilinear, with an
//! optional brightness gain and offset (the twin's matte lighting), a slight blur and noise,
//! so the localiser is tested against frames that are not the map's own pixels.

use super::camera::{CameraModel, ViewPose};
use crate::flying::vehicle::Image;
use crate::indoor::floor::{floor_texture, FloorTexture};
use crate::indoor::world::{colour_rgb, World};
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

/// What the synthetic camera can see: the floor texture and the box tops.
pub struct SyntheticScene {
    pub texture: FloorTexture,
    /// Room-frame rectangle (x0, y0, x1, y1), height and colour (0-255) of each box top.
    box_tops: Vec<([f64; 4], f64, [f32; 3])>,
}

impl SyntheticScene {
    pub fn new(world: &World) -> Self {
        let box_tops = world
            .boxes
            .iter()
            .map(|b| {
                let colour = colour_rgb(&b.colour).unwrap_or([0.5; 3]).map(|c| c * 255.0);
                (world.box_top_m(b), world.geometry.box_height_m, colour)
            })
            .collect();
        Self {
            texture: floor_texture(world, 8192),
            box_tops,
        }
    }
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

/// The camera's RGBA frame of the scene from `pose`. Pixels whose ray misses the floor (the
/// horizon under extreme tilt) are dark.
pub fn render_view(
    scene: &SyntheticScene,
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
    let (sy, cy) = pose.yaw_rad.sin_cos();
    let to_room = |p: [f64; 3]| {
        [
            pose.position_m[0] + cy * p[0] - sy * p[1],
            pose.position_m[1] + sy * p[0] + cy * p[1],
        ]
    };
    let mut rgb = vec![[0f32; 3]; w * h];
    for v in 0..h {
        for u in 0..w {
            let (c, d) = camera.ray([u as f64, v as f64], &view);
            // The nearest surface the ray meets going down: a box top, else the floor.
            let hit_at = |z: f64| {
                let s = (z - c[2]) / d[2];
                (d[2] < -1e-12 && s > 0.0).then(|| to_room([c[0] + s * d[0], c[1] + s * d[1], z]))
            };
            let box_top = scene.box_tops.iter().find_map(|&(r, top, colour)| {
                let p = hit_at(top)?;
                (p[0] >= r[0] && p[0] < r[2] && p[1] >= r[1] && p[1] < r[3]).then_some(colour)
            });
            rgb[v * w + u] = match (box_top, hit_at(0.0)) {
                (Some(colour), _) => colour,
                (None, Some(room)) => sample(&scene.texture, room, options.sampling),
                (None, None) => OUTSIDE,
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

    #[test]
    fn the_view_from_above_a_texel_shows_that_texel_at_the_image_centre() {
        let scene = SyntheticScene::new(&World::demo_room());
        let texture = &scene.texture;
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
        let frame = render_view(&scene, &camera, &pose, &options);
        let want = &texture.rgba[(200 * 512 + 100) * 4..(200 * 512 + 100) * 4 + 3];
        // Pixel centres straddle the optical axis; the four nearest all see that texel.
        for (u, v) in [(159, 119), (160, 120)] {
            assert_eq!(&frame.pixel(u, v)[..3], want);
        }
    }

    #[test]
    fn a_box_below_is_seen_as_its_flat_colour() {
        let world = World::demo_room();
        let scene = SyntheticScene::new(&world);
        let camera = CameraModel::twin_downward();
        // Above the middle of the blue box at cell (3, 3).
        let pose = BodyPose {
            position_m: [1.75, 1.75, 0.5],
            roll_rad: 0.05,
            pitch_rad: 0.0,
            yaw_rad: 1.0,
        };
        let options = SyntheticOptions {
            gain: 1.0,
            offset: 0.0,
            ..SyntheticOptions::default()
        };
        let frame = render_view(&scene, &camera, &pose, &options);
        let blue = colour_rgb("blue")
            .unwrap()
            .map(|c| (c * 255.0).round() as u8);
        assert_eq!(frame.pixel(160, 120)[..3], blue);
        // The corners of the view see the floor around the box.
        assert_ne!(frame.pixel(0, 0)[..3], blue);
    }
}
