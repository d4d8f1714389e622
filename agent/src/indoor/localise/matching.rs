//! Brute-force Hamming matching with Lowe's ratio test: a few hundred frame features against
//! a few thousand map features is a few million 256-bit XOR-popcounts, about a millisecond,
//! so no index is needed; the map's cells narrow the candidates to a radius when there is a
//! prior.

use super::orb::{hamming, Descriptor};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Match {
    /// Index into the query descriptors.
    pub query: usize,
    /// Index into the candidate descriptors.
    pub candidate: usize,
    pub distance: u32,
}

/// For each query descriptor, its nearest candidate, kept when it is at most `max_distance`
/// bits away and nearer than `ratio` times the second nearest.
pub fn match_ratio(
    query: &[Descriptor],
    candidates: &[Descriptor],
    ratio: f64,
    max_distance: u32,
) -> Vec<Match> {
    let mut out = Vec::new();
    if candidates.is_empty() {
        return out;
    }
    for (qi, q) in query.iter().enumerate() {
        let (mut best, mut second, mut best_i) = (u32::MAX, u32::MAX, 0);
        for (ci, c) in candidates.iter().enumerate() {
            let d = hamming(q, c);
            if d < best {
                second = best;
                best = d;
                best_i = ci;
            } else if d < second {
                second = d;
            }
        }
        let passes_ratio = second == u32::MAX || f64::from(best) < ratio * f64::from(second);
        if best <= max_distance && passes_ratio {
            out.push(Match {
                query: qi,
                candidate: best_i,
                distance: best,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ratio_test_drops_ambiguous_matches_and_keeps_clear_ones() {
        let a = [0u64; 4];
        let b = [u64::MAX; 4];
        let near_a = [0b111, 0, 0, 0];
        let candidates = [a, b, [0b1, 0, 0, 0]];
        // near_a is 2 bits from candidate 2 and 3 from candidate 0: ambiguous at 0.6.
        let m = match_ratio(&[near_a, b], &candidates, 0.6, 64);
        assert_eq!(
            m,
            vec![Match {
                query: 1,
                candidate: 1,
                distance: 0
            }]
        );
        // Too far from anything.
        let far = [u64::MAX, 0, u64::MAX, 0];
        assert!(match_ratio(&[far], &candidates, 0.99, 64).is_empty());
    }
}
