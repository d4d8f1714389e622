//! A seeded gust on each drone: an Ornstein-Uhlenbeck force (zero mean, slowly wandering), so
//! hover is tested against a disturbance and the scenario's seed matters to the trajectory.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier3d::glamx::DVec3;

/// Standard deviation of the gust force (N): about 1 % of a small quad's weight.
pub const GUST_SIGMA_N: f64 = 0.03;
/// How long a gust lasts (correlation time).
pub const GUST_TIME_S: f64 = 1.0;

/// The gust changes every this many calls to `step`: it varies over a second, so 100 Hz
/// updates resolve it, and the RNG stays out of the 500 Hz hot loop.
pub const GUST_UPDATE_EVERY: u32 = 5;

#[derive(Debug, Clone)]
pub struct Gust {
    rng: ChaCha8Rng,
    force_n: DVec3,
    calls: u32,
}

impl Gust {
    /// Gusts for drone `index` of a world seeded with `seed`.
    pub fn new(seed: u64, index: u64) -> Self {
        Self {
            rng: drone_stream(seed, index),
            force_n: DVec3::ZERO,
            calls: 0,
        }
    }

    /// Advances the gust by `dt_s` and returns the force now.
    pub fn step(&mut self, dt_s: f64) -> DVec3 {
        self.calls += 1;
        if self.calls < GUST_UPDATE_EVERY {
            return self.force_n;
        }
        self.calls = 0;
        let a = (-dt_s * GUST_UPDATE_EVERY as f64 / GUST_TIME_S).exp();
        let kick = GUST_SIGMA_N * (1.0 - a * a).sqrt();
        let n = DVec3::new(self.normal(), self.normal(), self.normal());
        self.force_n = self.force_n * a + n * kick;
        self.force_n
    }

    fn normal(&mut self) -> f64 {
        self.rng.sample(StandardNormal)
    }
}

/// Distinct streams per drone from one world seed: ChaCha's stream number is the drone's
/// index, so drones never share a sequence. It runs at 100 Hz (see [`GUST_UPDATE_EVERY`]),
/// where ChaCha8's cost is negligible beside the physics.
fn drone_stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gusts_are_fixed_by_seed_and_index_and_stay_near_their_size() {
        let run = |seed, index| {
            let mut g = Gust::new(seed, index);
            (0..50_000).map(|_| g.step(0.002)).collect::<Vec<_>>()
        };
        assert_eq!(run(1, 0), run(1, 0));
        assert_ne!(run(1, 0), run(1, 1));
        assert_ne!(run(1, 0), run(2, 0));
        let forces = run(3, 0);
        let rms = (forces.iter().map(|f| f.x * f.x).sum::<f64>() / forces.len() as f64).sqrt();
        assert!(
            (0.3 * GUST_SIGMA_N..3.0 * GUST_SIGMA_N).contains(&rms),
            "{rms}"
        );
    }
}
