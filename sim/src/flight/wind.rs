//! A seeded gust on each drone: an Ornstein-Uhlenbeck force (zero mean, slowly wandering), so
//! hover is tested against a disturbance and the scenario's seed matters to the trajectory.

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
    rng: SplitMix64,
    force_n: DVec3,
    calls: u32,
}

impl Gust {
    /// Gusts for drone `index` of a world seeded with `seed`.
    pub fn new(seed: u64, index: u64) -> Self {
        Self {
            // Distinct, well-mixed streams per drone from one world seed.
            rng: SplitMix64(
                SplitMix64(seed).next_u64() ^ index.wrapping_mul(0xA076_1D64_78BD_642F),
            ),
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

    /// A standard normal sample (Box-Muller; one of the pair is dropped for simplicity).
    fn normal(&mut self) -> f64 {
        let u1 = self.rng.next_f64().max(f64::MIN_POSITIVE);
        let u2 = self.rng.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, fast, seedable generator. The gust runs in
/// the physics hot loop, where a cryptographic-quality generator costs more than the rest of
/// the drone's step; noise for a disturbance needs only good mixing and a fixed sequence.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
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
