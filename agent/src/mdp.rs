//! Finite Markov decision processes and a value-iteration solver for them.
//!
//! The solver knows nothing about drones: any model with numbered states and actions and a
//! sparse transition list can be solved, which keeps it testable on textbook examples.

/// A finite MDP with states `0..num_states()` and actions `0..num_actions()`.
pub trait FiniteMdp {
    fn num_states(&self) -> usize;
    fn num_actions(&self) -> usize;
    /// Absorbing states end an episode; their value is zero.
    fn is_terminal(&self, state: usize) -> bool;
    /// Calls `visit(probability, next_state, reward)` for each outcome of `action` in `state`.
    /// An action with no outcomes is unavailable in that state.
    fn outcomes(&self, state: usize, action: usize, visit: &mut dyn FnMut(f64, usize, f64));
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverConfig {
    pub discount: f64,
    /// Stop when the largest change of any state's value in one sweep falls below this.
    pub max_residual: f64,
    pub max_sweeps: usize,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            discount: 0.99,
            max_residual: 1e-6,
            max_sweeps: 10_000,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub values: Vec<f64>,
    /// Greedy action per state; `None` for terminal states or states with no available action.
    pub policy: Vec<Option<usize>>,
    pub sweeps: usize,
    pub residual: f64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SolveError {
    #[error("value iteration did not converge in {sweeps} sweeps (residual {residual:.3e})")]
    NotConverged { sweeps: usize, residual: f64 },
    #[error("discount {0} must be in [0, 1)")]
    BadDiscount(f64),
}

/// Gauss-Seidel value iteration: sweeps states in order, updating values in place, until the
/// Bellman residual is below `max_residual`.
pub fn value_iteration(mdp: &dyn FiniteMdp, config: SolverConfig) -> Result<Solution, SolveError> {
    if !(0.0..1.0).contains(&config.discount) {
        return Err(SolveError::BadDiscount(config.discount));
    }
    let n = mdp.num_states();
    let mut values = vec![0.0; n];
    let mut residual = f64::INFINITY;
    let mut sweeps = 0;
    while sweeps < config.max_sweeps {
        sweeps += 1;
        residual = 0.0;
        for s in 0..n {
            if mdp.is_terminal(s) {
                continue;
            }
            if let Some((best, _)) = best_action(mdp, &values, s, config.discount) {
                residual = f64::max(residual, (best - values[s]).abs());
                values[s] = best;
            }
        }
        if residual < config.max_residual {
            break;
        }
    }
    if residual >= config.max_residual {
        return Err(SolveError::NotConverged { sweeps, residual });
    }
    let policy = (0..n)
        .map(|s| {
            if mdp.is_terminal(s) {
                None
            } else {
                best_action(mdp, &values, s, config.discount).map(|(_, a)| a)
            }
        })
        .collect();
    Ok(Solution {
        values,
        policy,
        sweeps,
        residual,
    })
}

/// Which states can occur from `start` (each outcome with a positive probability is an edge;
/// terminal states are reached but not left): a breadth-first search over the transitions,
/// so reachability never depends on how far discounting has shrunk a goal's value.
pub fn reachable_states(mdp: &dyn FiniteMdp, start: usize) -> Vec<bool> {
    let mut seen = vec![false; mdp.num_states()];
    let mut queue = std::collections::VecDeque::from([start]);
    seen[start] = true;
    while let Some(s) = queue.pop_front() {
        if mdp.is_terminal(s) {
            continue;
        }
        for a in 0..mdp.num_actions() {
            mdp.outcomes(s, a, &mut |p, next, _| {
                if p > 0.0 && !seen[next] {
                    seen[next] = true;
                    queue.push_back(next);
                }
            });
        }
    }
    seen
}

/// The best Q-value of a state and the lowest-numbered action achieving it (ties go to the
/// lower number so policies are deterministic).
fn best_action(
    mdp: &dyn FiniteMdp,
    values: &[f64],
    s: usize,
    discount: f64,
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for a in 0..mdp.num_actions() {
        let mut q = 0.0;
        let mut any = false;
        mdp.outcomes(s, a, &mut |p, next, r| {
            any = true;
            q += p * (r + discount * values[next]);
        });
        if any && best.is_none_or(|(b, _)| q > b + 1e-12) {
            best = Some((q, a));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A corridor 0..n with the goal at the right end; actions left/right; reward -1 per step
    /// and +10 on reaching the goal.
    struct Corridor {
        n: usize,
        slip: f64,
    }

    impl FiniteMdp for Corridor {
        fn num_states(&self) -> usize {
            self.n
        }
        fn num_actions(&self) -> usize {
            2
        }
        fn is_terminal(&self, s: usize) -> bool {
            s == self.n - 1
        }
        fn outcomes(&self, s: usize, a: usize, visit: &mut dyn FnMut(f64, usize, f64)) {
            let intended = if a == 0 { s.saturating_sub(1) } else { s + 1 };
            let reward = |t: usize| if t == self.n - 1 { 10.0 } else { -1.0 };
            visit(1.0 - self.slip, intended, reward(intended));
            if self.slip > 0.0 {
                visit(self.slip, s, reward(s));
            }
        }
    }

    #[test]
    fn deterministic_corridor_has_closed_form_values() {
        let mdp = Corridor { n: 5, slip: 0.0 };
        let sol = value_iteration(
            &mdp,
            SolverConfig {
                discount: 0.9,
                ..Default::default()
            },
        )
        .unwrap();
        // From the state next to the goal: one step worth +10.
        assert!((sol.values[3] - 10.0).abs() < 1e-9);
        // Two steps: -1 + 0.9 * 10.
        assert!((sol.values[2] - 8.0).abs() < 1e-9);
        assert!(sol.policy[..4].iter().all(|a| *a == Some(1)));
        assert_eq!(sol.policy[4], None);
    }

    #[test]
    fn stochastic_values_satisfy_bellman_equation() {
        let mdp = Corridor { n: 6, slip: 0.3 };
        let cfg = SolverConfig {
            discount: 0.95,
            max_residual: 1e-10,
            ..Default::default()
        };
        let sol = value_iteration(&mdp, cfg).unwrap();
        for s in 0..5 {
            let (q, _) = best_action(&mdp, &sol.values, s, 0.95).unwrap();
            assert!((q - sol.values[s]).abs() < 1e-8);
        }
    }

    #[test]
    fn reachability_follows_transitions_and_stops_at_terminals() {
        let mdp = Corridor { n: 4, slip: 0.0 };
        assert_eq!(reachable_states(&mdp, 0), vec![true; 4]);
        // From the terminal goal nothing else can occur.
        assert_eq!(reachable_states(&mdp, 3), vec![false, false, false, true]);
    }

    #[test]
    fn bad_discount_is_rejected() {
        let mdp = Corridor { n: 3, slip: 0.0 };
        let cfg = SolverConfig {
            discount: 1.0,
            ..Default::default()
        };
        assert_eq!(
            value_iteration(&mdp, cfg).unwrap_err(),
            SolveError::BadDiscount(1.0)
        );
    }
}
