//! Robust 2D rigid fits (rotation + translation, no scale): RANSAC over two-point samples,
//! then a least-squares refit (2D Kabsch) on the inliers. The fitted transform takes `from`
//! points to `to` points: `to = t + R(yaw) from`.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RansacConfig {
    /// Two-point samples tried at most (fewer when a good consensus is found early).
    pub iterations: u32,
    /// A pair is an inlier when the transform puts `from` within this of `to`.
    pub inlier_threshold_m: f64,
    /// Fewer inliers than this is no fit.
    pub min_inliers: usize,
}

impl Default for RansacConfig {
    fn default() -> Self {
        Self {
            iterations: 200,
            inlier_threshold_m: 0.012,
            min_inliers: 10,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct RigidFit {
    pub translation_m: [f64; 2],
    pub yaw_rad: f64,
    /// Indices of the pairs the fit explains.
    pub inliers: Vec<usize>,
    /// Root mean square distance of the inliers from their fitted place.
    pub rms_m: f64,
}

impl RigidFit {
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        transform(self.translation_m, self.yaw_rad, p)
    }
}

fn transform(t: [f64; 2], yaw: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = yaw.sin_cos();
    [t[0] + c * p[0] - s * p[1], t[1] + s * p[0] + c * p[1]]
}

/// Least-squares rotation and translation taking `from` to `to` (at least two points).
pub fn fit_least_squares(from: &[[f64; 2]], to: &[[f64; 2]]) -> Option<([f64; 2], f64)> {
    let n = from.len().min(to.len());
    if n < 2 {
        return None;
    }
    let mean = |ps: &[[f64; 2]]| {
        let s = ps[..n]
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / n as f64, s[1] / n as f64]
    };
    let (mf, mt) = (mean(from), mean(to));
    let (mut dot, mut cross) = (0.0, 0.0);
    for (a, b) in from[..n].iter().zip(&to[..n]) {
        let (ax, ay) = (a[0] - mf[0], a[1] - mf[1]);
        let (bx, by) = (b[0] - mt[0], b[1] - mt[1]);
        dot += ax * bx + ay * by;
        cross += ax * by - ay * bx;
    }
    if dot == 0.0 && cross == 0.0 {
        return None;
    }
    let yaw = cross.atan2(dot);
    let r = transform([0.0, 0.0], yaw, mf);
    Some(([mt[0] - r[0], mt[1] - r[1]], yaw))
}

fn inliers_of(pairs: &[([f64; 2], [f64; 2])], t: [f64; 2], yaw: f64, threshold: f64) -> Vec<usize> {
    let t2 = threshold * threshold;
    let (s, c) = yaw.sin_cos();
    pairs
        .iter()
        .enumerate()
        .filter(|(_, (a, b))| {
            let dx = t[0] + c * a[0] - s * a[1] - b[0];
            let dy = t[1] + s * a[0] + c * a[1] - b[1];
            dx * dx + dy * dy <= t2
        })
        .map(|(i, _)| i)
        .collect()
}

/// RANSAC fit of `to = t + R(yaw) from` over `(from, to)` pairs, seeded by `rng`.
pub fn fit_ransac(
    pairs: &[([f64; 2], [f64; 2])],
    config: &RansacConfig,
    rng: &mut ChaCha8Rng,
) -> Option<RigidFit> {
    let n = pairs.len();
    if n < config.min_inliers.max(2) {
        return None;
    }
    let thr = config.inlier_threshold_m;
    let mut best: Option<(usize, [f64; 2], f64)> = None;
    let mut needed = config.iterations;
    let mut i = 0;
    while i < needed {
        i += 1;
        let a = rng.random_range(0..n);
        let b = rng.random_range(0..n - 1);
        let b = if b >= a { b + 1 } else { b };
        let (fa, ta) = pairs[a];
        let (fb, tb) = pairs[b];
        let lf = (fb[0] - fa[0]).hypot(fb[1] - fa[1]);
        let lt = (tb[0] - ta[0]).hypot(tb[1] - ta[1]);
        // A rigid motion keeps lengths; a short base gives a poor angle.
        if lf < 4.0 * thr || (lf - lt).abs() > 2.0 * thr {
            continue;
        }
        let yaw = (tb[1] - ta[1]).atan2(tb[0] - ta[0]) - (fb[1] - fa[1]).atan2(fb[0] - fa[0]);
        let r = transform([0.0, 0.0], yaw, fa);
        let t = [ta[0] - r[0], ta[1] - r[1]];
        let count = inliers_of(pairs, t, yaw, thr).len();
        if best.is_none_or(|(c, _, _)| count > c) {
            best = Some((count, t, yaw));
            // Samples enough for 99% odds of one all-inlier pair at this inlier share.
            let share = count as f64 / n as f64;
            let odds = 1.0 - share * share;
            if odds <= 1e-9 {
                needed = i;
            } else {
                let k = (0.01f64.ln() / odds.ln()).ceil();
                needed = needed.min((k as u32).max(20));
            }
        }
    }
    let (_, t, yaw) = best?;
    let mut inliers = inliers_of(pairs, t, yaw, thr);
    let (mut t, mut yaw) = (t, yaw);
    // Refit on the inliers, once more with the refit's own inliers.
    for _ in 0..2 {
        if inliers.len() < config.min_inliers.max(2) {
            return None;
        }
        let from: Vec<[f64; 2]> = inliers.iter().map(|&i| pairs[i].0).collect();
        let to: Vec<[f64; 2]> = inliers.iter().map(|&i| pairs[i].1).collect();
        (t, yaw) = fit_least_squares(&from, &to)?;
        inliers = inliers_of(pairs, t, yaw, thr);
    }
    if inliers.len() < config.min_inliers.max(2) {
        return None;
    }
    let sq: f64 = inliers
        .iter()
        .map(|&i| {
            let p = transform(t, yaw, pairs[i].0);
            let q = pairs[i].1;
            (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
        })
        .sum();
    Some(RigidFit {
        translation_m: t,
        yaw_rad: wrap_angle(yaw),
        rms_m: (sq / inliers.len() as f64).sqrt(),
        inliers,
    })
}

/// An angle in (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn ransac_recovers_a_known_transform_through_40_percent_outliers() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (t, yaw) = ([1.3, -0.4], 0.7);
        let mut pairs = Vec::new();
        for i in 0..100 {
            let p = [rng.random_range(-0.4..0.4), rng.random_range(-0.3..0.3)];
            let q = if i % 5 < 2 {
                [rng.random_range(0.0..2.0), rng.random_range(-1.0..1.0)]
            } else {
                let q = transform(t, yaw, p);
                [
                    q[0] + rng.random_range(-0.002..0.002),
                    q[1] + rng.random_range(-0.002..0.002),
                ]
            };
            pairs.push((p, q));
        }
        let fit = fit_ransac(&pairs, &RansacConfig::default(), &mut rng).unwrap();
        assert!((fit.translation_m[0] - t[0]).abs() < 0.002);
        assert!((fit.translation_m[1] - t[1]).abs() < 0.002);
        assert!((fit.yaw_rad - yaw).abs() < 0.005);
        assert!(
            (58..=62).contains(&fit.inliers.len()),
            "{}",
            fit.inliers.len()
        );
        assert!(fit.rms_m < 0.003);
    }

    #[test]
    fn least_squares_is_exact_on_exact_points_and_refuses_one_point() {
        let from = [[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]];
        let to: Vec<[f64; 2]> = from
            .iter()
            .map(|&p| transform([0.5, 0.25], -2.0, p))
            .collect();
        let (t, yaw) = fit_least_squares(&from, &to).unwrap();
        assert!((t[0] - 0.5).abs() < 1e-12 && (t[1] - 0.25).abs() < 1e-12);
        assert!((yaw - -2.0).abs() < 1e-12);
        assert!(fit_least_squares(&from[..1], &to[..1]).is_none());
    }

    #[test]
    fn random_pairs_are_no_fit() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let pairs: Vec<_> = (0..60)
            .map(|_| {
                (
                    [rng.random_range(-0.4..0.4), rng.random_range(-0.4..0.4)],
                    [rng.random_range(0.0..2.0), rng.random_range(0.0..2.0)],
                )
            })
            .collect();
        assert!(fit_ransac(&pairs, &RansacConfig::default(), &mut rng).is_none());
    }
}
