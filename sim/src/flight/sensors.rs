//! The twin's sensors, each with the noise a small indoor quad's parts have: an IMU (gyro and
//! accelerometer with white noise and a bias that random-walks), a downward range finder
//! (Gaussian noise that grows with range, occasional outliers, a maximum range), and what the
//! downward camera adds to a clean render (exposure that wanders frame to frame, a slight
//! blur, pixel noise) so that features are never perfect. Every draw comes from one seeded
//! stream per sensor, so a seed fixes the readings to the bit.

use crate::flight::controller::{BodyState, GRAVITY_M_S2};
use crate::model::layout::Solid;
use aerie_agent::flying::vehicle::{Image, ImuSample, RangeSample};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier3d::glamx::DVec3;
use serde::{Deserialize, Serialize};

/// How noisy each sensor is. The defaults are of the parts a PiDrone-class quad carries (an
/// MPU-6050-class IMU, a Sharp-class IR range finder, a Pi camera), rounded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorNoise {
    /// White noise of one gyro sample, per axis (rad/s).
    pub gyro_sigma_rad_s: f64,
    /// Standard deviation of the gyro bias at power-on, per axis (rad/s).
    pub gyro_bias_rad_s: f64,
    /// Bias random walk (rad/s per square root of a second).
    pub gyro_bias_walk: f64,
    /// White noise of one accelerometer sample, per axis (m/s^2).
    pub accel_sigma_m_s2: f64,
    pub accel_bias_m_s2: f64,
    /// Bias random walk (m/s^2 per square root of a second).
    pub accel_bias_walk: f64,
    /// Range noise: `range_sigma_m + range_sigma_per_m * range`.
    pub range_sigma_m: f64,
    pub range_sigma_per_m: f64,
    /// Share of range readings that are outliers (uniform over the range).
    pub range_outlier_rate: f64,
    /// Nothing farther reads as anything: the reading is `None`.
    pub range_max_m: f64,
    /// Frames per second of the downward camera stream (photos are apart from it).
    pub camera_hz: f64,
    /// Exposure gain wanders this much (1 sigma) from frame to frame around 1.
    pub exposure_sigma: f64,
    /// Share of each pixel taken from its 4 neighbours (0: sharp).
    pub blur: f64,
    /// Pixel noise (8-bit levels, 1 sigma).
    pub pixel_sigma: f64,
    /// Range finder readings per second.
    pub range_hz: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            gyro_sigma_rad_s: 0.003,
            gyro_bias_rad_s: 0.005,
            gyro_bias_walk: 3e-4,
            accel_sigma_m_s2: 0.03,
            accel_bias_m_s2: 0.03,
            accel_bias_walk: 2e-3,
            range_sigma_m: 0.003,
            range_sigma_per_m: 0.01,
            range_outlier_rate: 0.01,
            range_max_m: 3.0,
            camera_hz: 20.0,
            exposure_sigma: 0.04,
            blur: 0.3,
            pixel_sigma: 2.0,
            range_hz: 50.0,
        }
    }
}

/// Independent seeded streams for the sensors of one drone.
fn stream(seed: u64, sensor: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5e45_0a5e);
    rng.set_stream(sensor);
    rng
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

fn normal3(rng: &mut ChaCha8Rng) -> DVec3 {
    DVec3::new(normal(rng), normal(rng), normal(rng))
}

/// A near-normal draw (zero mean, unit sigma) from one `u32`: the sum of its four bytes
/// (Irwin-Hall), about ten times cheaper than a ziggurat draw, for the ~230k pixel noise draws
/// of every frame.
fn fast_normal(rng: &mut ChaCha8Rng) -> f64 {
    let b = rng.random::<u32>().to_le_bytes();
    let sum: u32 = b.iter().map(|&v| u32::from(v)).sum();
    // Four uniform bytes: mean 510, variance 4 (256^2 - 1) / 12.
    (f64::from(sum) - 510.0) / 147.8
}

/// The IMU: reads the body's angular rate and specific force, in the body frame.
#[derive(Debug, Clone)]
pub struct Imu {
    noise: SensorNoise,
    rng: ChaCha8Rng,
    gyro_bias: DVec3,
    accel_bias: DVec3,
    /// The velocity at the previous sample: acceleration is its change.
    previous_velocity: Option<DVec3>,
}

impl Imu {
    pub fn new(noise: SensorNoise, seed: u64) -> Self {
        let mut rng = stream(seed, 1);
        let gyro_bias = normal3(&mut rng) * noise.gyro_bias_rad_s;
        let accel_bias = normal3(&mut rng) * noise.accel_bias_m_s2;
        Self {
            noise,
            rng,
            gyro_bias,
            accel_bias,
            previous_velocity: None,
        }
    }

    /// One sample at `time_s` of a body in `truth`, `dt_s` after the previous one. The
    /// acceleration is the change of velocity over the step, so a drone moved without a
    /// velocity (the kidnapping scenarios' teleport) is felt by nothing.
    pub fn sample(&mut self, truth: &BodyState, time_s: f64, dt_s: f64) -> ImuSample {
        let n = self.noise;
        let walk = dt_s.sqrt();
        self.gyro_bias += normal3(&mut self.rng) * n.gyro_bias_walk * walk;
        self.accel_bias += normal3(&mut self.rng) * n.accel_bias_walk * walk;
        let acceleration = match self.previous_velocity {
            Some(v) if dt_s > 0.0 => (truth.velocity_m_s - v) / dt_s,
            _ => DVec3::ZERO,
        };
        self.previous_velocity = Some(truth.velocity_m_s);
        let to_body = truth.attitude.inverse();
        let specific_force = to_body * (acceleration + DVec3::new(0.0, 0.0, GRAVITY_M_S2));
        let rate = to_body * truth.angular_velocity_rad_s;
        let gyro = rate + self.gyro_bias + normal3(&mut self.rng) * n.gyro_sigma_rad_s;
        let accel = specific_force + self.accel_bias + normal3(&mut self.rng) * n.accel_sigma_m_s2;
        ImuSample {
            time_s,
            gyro_rad_s: gyro.to_array(),
            accel_m_s2: accel.to_array(),
        }
    }
}

/// The downward range finder at the body centre, pointing along the body's -z axis.
#[derive(Debug, Clone)]
pub struct RangeFinder {
    noise: SensorNoise,
    rng: ChaCha8Rng,
}

impl RangeFinder {
    pub fn new(noise: SensorNoise, seed: u64) -> Self {
        Self {
            noise,
            rng: stream(seed, 2),
        }
    }

    /// A reading at `time_s` over `solids`.
    pub fn read(&mut self, truth: &BodyState, solids: &[Solid], time_s: f64) -> RangeSample {
        let n = self.noise;
        let down = truth.attitude * DVec3::new(0.0, 0.0, -1.0);
        let true_range =
            nearest_hit(truth.position_m, down, solids).filter(|r| *r <= n.range_max_m);
        let range_m = true_range.map(|r| {
            if self.rng.random::<f64>() < n.range_outlier_rate {
                self.rng.random::<f64>() * n.range_max_m
            } else {
                let sigma = n.range_sigma_m + n.range_sigma_per_m * r;
                (r + normal(&mut self.rng) * sigma).max(0.0)
            }
        });
        RangeSample { time_s, range_m }
    }
}

/// Distance along the ray `from + t * dir` (t > 0) to the nearest solid, by the slab test:
/// the solids are axis-aligned boxes, so no physics query is needed.
pub fn nearest_hit(from: DVec3, dir: DVec3, solids: &[Solid]) -> Option<f64> {
    let o = from.to_array();
    let d = dir.to_array();
    solids
        .iter()
        .filter_map(|s| {
            let (mut near, mut far) = (0.0f64, f64::INFINITY);
            for axis in 0..3 {
                let lo = s.centre_m[axis] - s.half_extents_m[axis];
                let hi = s.centre_m[axis] + s.half_extents_m[axis];
                if d[axis].abs() < 1e-12 {
                    if o[axis] < lo || o[axis] > hi {
                        return None;
                    }
                    continue;
                }
                let (a, b) = ((lo - o[axis]) / d[axis], (hi - o[axis]) / d[axis]);
                near = near.max(a.min(b));
                far = far.min(a.max(b));
            }
            // A ray starting inside a solid (the drone resting in its contact margin) sees it
            // at distance zero.
            (near <= far).then_some(near)
        })
        .min_by(f64::total_cmp)
}

/// What the camera's optics and sensor do to a clean render.
#[derive(Debug, Clone)]
pub struct CameraEffects {
    noise: SensorNoise,
    rng: ChaCha8Rng,
}

impl CameraEffects {
    pub fn new(noise: SensorNoise, seed: u64) -> Self {
        Self {
            noise,
            rng: stream(seed, 3),
        }
    }

    /// Exposure (a gain for this frame), a slight blur and pixel noise, on RGB; alpha is kept.
    pub fn apply(&mut self, image: &Image) -> Image {
        let n = self.noise;
        let gain = 1.0 + normal(&mut self.rng) * n.exposure_sigma;
        let (w, h) = (image.width as usize, image.height as usize);
        let src = &image.rgba;
        let mut out = src.clone();
        let at = |x: usize, y: usize, c: usize| f64::from(src[(y * w + x) * 4 + c]);
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    let centre = at(x, y, c);
                    let around = (at(x.saturating_sub(1), y, c)
                        + at((x + 1).min(w - 1), y, c)
                        + at(x, y.saturating_sub(1), c)
                        + at(x, (y + 1).min(h - 1), c))
                        / 4.0;
                    let v = ((1.0 - n.blur) * centre + n.blur * around) * gain
                        + fast_normal(&mut self.rng) * n.pixel_sigma;
                    out[(y * w + x) * 4 + c] = v.round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        Image {
            width: image.width,
            height: image.height,
            rgba: out,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::layout::Part;
    use rapier3d::glamx::DQuat;

    fn hovering(z: f64) -> BodyState {
        BodyState {
            position_m: DVec3::new(1.0, 1.0, z),
            velocity_m_s: DVec3::ZERO,
            attitude: DQuat::IDENTITY,
            angular_velocity_rad_s: DVec3::ZERO,
        }
    }

    fn floor() -> Vec<Solid> {
        vec![Solid {
            centre_m: [1.0, 1.0, -0.025],
            half_extents_m: [5.0, 5.0, 0.025],
            part: Part::Floor,
        }]
    }

    #[test]
    fn a_hovering_imu_reads_gravity_up_and_no_rate_within_its_noise() {
        let mut imu = Imu::new(SensorNoise::default(), 3);
        let n = 2000;
        let mut mean = DVec3::ZERO;
        for i in 0..n {
            let s = imu.sample(&hovering(0.5), i as f64 * 0.002, 0.002);
            mean += DVec3::from_array(s.accel_m_s2) / n as f64;
        }
        assert!((mean.z - GRAVITY_M_S2).abs() < 0.15, "{mean}");
        assert!(mean.x.abs() < 0.15 && mean.y.abs() < 0.15, "{mean}");
    }

    #[test]
    fn the_range_finder_reads_the_height_with_centimetre_noise_and_nothing_past_its_range() {
        let noise = SensorNoise {
            range_outlier_rate: 0.0,
            ..SensorNoise::default()
        };
        let mut rf = RangeFinder::new(noise, 1);
        let readings: Vec<f64> = (0..200)
            .map(|i| rf.read(&hovering(0.5), &floor(), i as f64).range_m.unwrap())
            .collect();
        let mean = readings.iter().sum::<f64>() / readings.len() as f64;
        assert!((mean - 0.5).abs() < 0.003, "{mean}");
        assert!(readings.iter().all(|r| (r - 0.5).abs() < 0.05));
        assert_eq!(rf.read(&hovering(3.5), &floor(), 0.0).range_m, None);
    }

    #[test]
    fn a_tilted_range_finder_reads_the_slant_distance() {
        let mut body = hovering(0.5);
        body.attitude = DQuat::from_rotation_x(0.3);
        let hit = nearest_hit(body.position_m, body.attitude * DVec3::NEG_Z, &floor()).unwrap();
        assert!((hit - 0.5 / 0.3f64.cos()).abs() < 1e-9, "{hit}");
    }

    #[test]
    fn camera_effects_change_pixels_slightly_and_are_seeded() {
        let image = Image {
            width: 8,
            height: 8,
            rgba: (0..256)
                .map(|i| if i % 4 == 3 { 255 } else { (i * 7 % 251) as u8 })
                .collect(),
        };
        let a = CameraEffects::new(SensorNoise::default(), 5).apply(&image);
        let b = CameraEffects::new(SensorNoise::default(), 5).apply(&image);
        assert_eq!(a, b);
        assert_ne!(a.rgba, image.rgba);
        assert!(a.rgba.iter().skip(3).step_by(4).all(|&v| v == 255));
    }
}
