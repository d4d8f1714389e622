//! A deterministic automaton for an LTL formula, built by formula progression.
//!
//! Semantics: a plan is a finite sequence of cells after which the drone hovers in the last
//! cell for ever, so the trace is `σ0 σ1 … σn σn σn …`. Progression is exact for LTL
//! (`prog(φ, σ)` holds on `w` iff `φ` holds on `σw`), and a formula on a constant trace
//! `σ^ω` is decided by one bottom-up pass ([`Automaton::accepts_hovering`]), so the product
//! search is exact for every formula we accept.
//!
//! States are formulas in negation normal form with `&`/`|` flattened, sorted and
//! deduplicated, so equal obligations are one state. States and transitions are made lazily,
//! only for the letters the map actually shows.
//!
//! What is refused: recurrence, an eventuality (`F`, `U`, `M`) under `G`, `R` or `W`, such as
//! `G F a` (patrolling) or `G (a -> F b)`. Hovering would make `G F a` mean "end in a",
//! which is not what a person asking to patrol wants; those need a lasso plan.

use super::Formula;
use std::collections::HashMap;

/// Index of an automaton state; `0` is the initial one.
pub type StateId = usize;

/// A set of true atoms, bit `i` for atom `i` of [`Automaton::atoms`].
pub type Letter = u64;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AutomatonError {
    #[error("the formula has {count} distinct atoms; at most 64 are supported")]
    TooManyAtoms { count: usize },
    #[error(
        "`{part}` is a recurrence (an eventuality under G/R/W, e.g. patrolling): \
         it needs a lasso plan, which this planner does not make"
    )]
    Recurrence { part: String },
    #[error("the automaton passed {limit} states; the formula is too large")]
    TooManyStates { limit: usize },
}

/// Negation normal form: negation only on atoms; `And`/`Or` hold two or more sorted,
/// distinct operands.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Nnf {
    False,
    True,
    Lit { atom: u32, positive: bool },
    And(Vec<Nnf>),
    Or(Vec<Nnf>),
    Next(Box<Nnf>),
    Finally(Box<Nnf>),
    Globally(Box<Nnf>),
    Until(Box<Nnf>, Box<Nnf>),
    WeakUntil(Box<Nnf>, Box<Nnf>),
    Release(Box<Nnf>, Box<Nnf>),
    StrongRelease(Box<Nnf>, Box<Nnf>),
}

fn junction(is_and: bool, items: Vec<Nnf>) -> Nnf {
    let (unit, zero) = if is_and {
        (Nnf::True, Nnf::False)
    } else {
        (Nnf::False, Nnf::True)
    };
    let mut flat = Vec::with_capacity(items.len());
    for it in items {
        match it {
            Nnf::And(xs) if is_and => flat.extend(xs),
            Nnf::Or(xs) if !is_and => flat.extend(xs),
            x if x == unit => {}
            x if x == zero => return zero,
            x => flat.push(x),
        }
    }
    flat.sort();
    flat.dedup();
    // p and !p side by side (sorted by atom, then polarity).
    let clash = flat.windows(2).any(|w| {
        matches!((&w[0], &w[1]),
            (Nnf::Lit { atom: a, .. }, Nnf::Lit { atom: b, .. }) if a == b)
    });
    if clash {
        return zero;
    }
    match flat.len() {
        0 => unit,
        1 => flat.pop().expect("one element"),
        _ if is_and => Nnf::And(flat),
        _ => Nnf::Or(flat),
    }
}

pub fn and(items: Vec<Nnf>) -> Nnf {
    junction(true, items)
}

pub fn or(items: Vec<Nnf>) -> Nnf {
    junction(false, items)
}

fn b(n: Nnf) -> Box<Nnf> {
    Box::new(n)
}

/// Translates to NNF, numbering atoms in `atoms` order.
fn to_nnf(f: &Formula, negate: bool, atoms: &[String]) -> Nnf {
    use Formula as F;
    let go = |g: &Formula, n: bool| to_nnf(g, n, atoms);
    match (f, negate) {
        (F::True, false) | (F::False, true) => Nnf::True,
        (F::True, true) | (F::False, false) => Nnf::False,
        (F::Atom(a), n) => Nnf::Lit {
            atom: atoms.binary_search(a).expect("atoms are collected from f") as u32,
            positive: !n,
        },
        (F::Not(a), n) => go(a, !n),
        (F::And(x, y), false) | (F::Or(x, y), true) => and(vec![go(x, negate), go(y, negate)]),
        (F::Or(x, y), false) | (F::And(x, y), true) => or(vec![go(x, negate), go(y, negate)]),
        (F::Implies(x, y), false) => or(vec![go(x, true), go(y, false)]),
        (F::Implies(x, y), true) => and(vec![go(x, false), go(y, true)]),
        (F::Iff(x, y), n) => or(vec![
            and(vec![go(x, false), go(y, n)]),
            and(vec![go(x, true), go(y, !n)]),
        ]),
        (F::Next(a), n) => Nnf::Next(b(go(a, n))),
        (F::Finally(a), false) | (F::Globally(a), true) => Nnf::Finally(b(go(a, negate))),
        (F::Globally(a), false) | (F::Finally(a), true) => Nnf::Globally(b(go(a, negate))),
        (F::Until(x, y), false) => Nnf::Until(b(go(x, false)), b(go(y, false))),
        (F::Until(x, y), true) => Nnf::Release(b(go(x, true)), b(go(y, true))),
        (F::Release(x, y), false) => Nnf::Release(b(go(x, false)), b(go(y, false))),
        (F::Release(x, y), true) => Nnf::Until(b(go(x, true)), b(go(y, true))),
        (F::WeakUntil(x, y), false) => Nnf::WeakUntil(b(go(x, false)), b(go(y, false))),
        (F::WeakUntil(x, y), true) => Nnf::StrongRelease(b(go(x, true)), b(go(y, true))),
        (F::StrongRelease(x, y), false) => Nnf::StrongRelease(b(go(x, false)), b(go(y, false))),
        (F::StrongRelease(x, y), true) => Nnf::WeakUntil(b(go(x, true)), b(go(y, true))),
    }
}

fn has_eventuality(n: &Nnf) -> bool {
    match n {
        Nnf::False | Nnf::True | Nnf::Lit { .. } => false,
        Nnf::Finally(_) | Nnf::Until(..) | Nnf::StrongRelease(..) => true,
        Nnf::And(xs) | Nnf::Or(xs) => xs.iter().any(has_eventuality),
        Nnf::Next(a) | Nnf::Globally(a) => has_eventuality(a),
        Nnf::WeakUntil(x, y) | Nnf::Release(x, y) => has_eventuality(x) || has_eventuality(y),
    }
}

/// The first subformula that is a recurrence, if any.
fn find_recurrence(n: &Nnf) -> Option<&Nnf> {
    match n {
        Nnf::Globally(a) if has_eventuality(a) => Some(n),
        Nnf::WeakUntil(x, _) | Nnf::Release(_, x) if has_eventuality(x) => Some(n),
        Nnf::False | Nnf::True | Nnf::Lit { .. } => None,
        Nnf::And(xs) | Nnf::Or(xs) => xs.iter().find_map(find_recurrence),
        Nnf::Next(a) | Nnf::Finally(a) | Nnf::Globally(a) => find_recurrence(a),
        Nnf::Until(x, y) | Nnf::WeakUntil(x, y) | Nnf::Release(x, y) | Nnf::StrongRelease(x, y) => {
            find_recurrence(x).or_else(|| find_recurrence(y))
        }
    }
}

impl Nnf {
    /// Back to a [`Formula`] over the given atom names (for messages and debugging).
    pub fn to_formula(&self, atoms: &[String]) -> Formula {
        let f = |n: &Nnf| Box::new(n.to_formula(atoms));
        let fold = |xs: &[Nnf], mk: fn(Box<Formula>, Box<Formula>) -> Formula| {
            let mut it = xs.iter().map(|x| x.to_formula(atoms));
            let first = it.next().expect("junctions have operands");
            it.fold(first, |acc, x| mk(Box::new(acc), Box::new(x)))
        };
        match self {
            Nnf::False => Formula::False,
            Nnf::True => Formula::True,
            Nnf::Lit { atom, positive } => {
                let a = Formula::Atom(atoms[*atom as usize].clone());
                if *positive {
                    a
                } else {
                    Formula::Not(Box::new(a))
                }
            }
            Nnf::And(xs) => fold(xs, Formula::And),
            Nnf::Or(xs) => fold(xs, Formula::Or),
            Nnf::Next(a) => Formula::Next(f(a)),
            Nnf::Finally(a) => Formula::Finally(f(a)),
            Nnf::Globally(a) => Formula::Globally(f(a)),
            Nnf::Until(x, y) => Formula::Until(f(x), f(y)),
            Nnf::WeakUntil(x, y) => Formula::WeakUntil(f(x), f(y)),
            Nnf::Release(x, y) => Formula::Release(f(x), f(y)),
            Nnf::StrongRelease(x, y) => Formula::StrongRelease(f(x), f(y)),
        }
    }

    /// What must hold from the next step on, given that `letter` holds now.
    pub fn progress(&self, letter: Letter) -> Nnf {
        match self {
            Nnf::False | Nnf::True => self.clone(),
            Nnf::Lit { atom, positive } => {
                if (letter >> atom & 1 == 1) == *positive {
                    Nnf::True
                } else {
                    Nnf::False
                }
            }
            Nnf::And(xs) => and(xs.iter().map(|x| x.progress(letter)).collect()),
            Nnf::Or(xs) => or(xs.iter().map(|x| x.progress(letter)).collect()),
            Nnf::Next(a) => (**a).clone(),
            Nnf::Finally(a) => or(vec![a.progress(letter), self.clone()]),
            Nnf::Globally(a) => and(vec![a.progress(letter), self.clone()]),
            Nnf::Until(x, y) | Nnf::WeakUntil(x, y) => or(vec![
                y.progress(letter),
                and(vec![x.progress(letter), self.clone()]),
            ]),
            Nnf::Release(x, y) | Nnf::StrongRelease(x, y) => and(vec![
                y.progress(letter),
                or(vec![x.progress(letter), self.clone()]),
            ]),
        }
    }

    /// Whether the formula holds on the constant trace `letter letter letter …`.
    pub fn holds_forever(&self, letter: Letter) -> bool {
        match self {
            Nnf::False => false,
            Nnf::True => true,
            Nnf::Lit { atom, positive } => (letter >> atom & 1 == 1) == *positive,
            Nnf::And(xs) => xs.iter().all(|x| x.holds_forever(letter)),
            Nnf::Or(xs) => xs.iter().any(|x| x.holds_forever(letter)),
            // On a constant trace every position sees the same future.
            Nnf::Next(a) | Nnf::Finally(a) | Nnf::Globally(a) => a.holds_forever(letter),
            Nnf::Until(_, y) | Nnf::Release(_, y) => y.holds_forever(letter),
            Nnf::WeakUntil(x, y) => x.holds_forever(letter) || y.holds_forever(letter),
            Nnf::StrongRelease(x, y) => x.holds_forever(letter) && y.holds_forever(letter),
        }
    }
}

/// The deterministic automaton, grown on demand.
#[derive(Debug, Clone)]
pub struct Automaton {
    atoms: Vec<String>,
    states: Vec<Nnf>,
    index: HashMap<Nnf, StateId>,
    transitions: HashMap<(StateId, Letter), StateId>,
    state_limit: usize,
}

impl Automaton {
    /// Most states a formula may need before it is refused.
    pub const DEFAULT_STATE_LIMIT: usize = 100_000;

    pub fn new(formula: &Formula) -> Result<Self, AutomatonError> {
        let atoms: Vec<String> = formula.atoms().into_iter().collect();
        if atoms.len() > 64 {
            return Err(AutomatonError::TooManyAtoms { count: atoms.len() });
        }
        let initial = to_nnf(formula, false, &atoms);
        if let Some(part) = find_recurrence(&initial) {
            return Err(AutomatonError::Recurrence {
                part: part.to_formula(&atoms).to_string(),
            });
        }
        let mut index = HashMap::new();
        index.insert(initial.clone(), 0);
        Ok(Automaton {
            atoms,
            states: vec![initial],
            index,
            transitions: HashMap::new(),
            state_limit: Self::DEFAULT_STATE_LIMIT,
        })
    }

    /// The formula's atoms, sorted; bit `i` of a [`Letter`] is `atoms()[i]`.
    pub fn atoms(&self) -> &[String] {
        &self.atoms
    }

    pub fn initial(&self) -> StateId {
        0
    }

    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// The obligation a state stands for.
    pub fn state(&self, q: StateId) -> &Nnf {
        &self.states[q]
    }

    /// A state from which nothing can be accepted any more.
    pub fn is_dead(&self, q: StateId) -> bool {
        self.states[q] == Nnf::False
    }

    /// The state after reading `letter` in state `q`.
    pub fn step(&mut self, q: StateId, letter: Letter) -> Result<StateId, AutomatonError> {
        if let Some(&next) = self.transitions.get(&(q, letter)) {
            return Ok(next);
        }
        let f = self.states[q].progress(letter);
        let next = match self.index.get(&f) {
            Some(&id) => id,
            None => {
                if self.states.len() >= self.state_limit {
                    return Err(AutomatonError::TooManyStates {
                        limit: self.state_limit,
                    });
                }
                self.states.push(f.clone());
                self.index.insert(f, self.states.len() - 1);
                self.states.len() - 1
            }
        };
        self.transitions.insert((q, letter), next);
        Ok(next)
    }

    /// Whether stopping in a cell showing `letter`, with obligation `q` before it, satisfies
    /// the formula (the drone hovers there for ever).
    pub fn accepts_hovering(&self, q: StateId, letter: Letter) -> bool {
        self.states[q].holds_forever(letter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    /// Runs a word (atoms a, b, c as bits 0, 1, 2) and asks whether hovering at its end accepts.
    fn accepts(formula: &str, word: &[Letter]) -> bool {
        let mut aut = Automaton::new(&parse(formula).unwrap()).unwrap();
        let (last, prefix) = word.split_last().unwrap();
        let mut q = aut.initial();
        for &l in prefix {
            q = aut.step(q, l).unwrap();
        }
        aut.accepts_hovering(q, *last)
    }

    const A: Letter = 1;
    const B: Letter = 2;

    #[test]
    fn sequenced_visit_needs_the_order() {
        assert!(accepts("F & a F b", &[0, A, 0, B]));
        assert!(!accepts("F & a F b", &[0, B, 0, A]));
        assert!(accepts("F & a F b", &[A | B]));
    }

    #[test]
    fn avoidance_holds_along_the_whole_path() {
        assert!(accepts("& F a G ! b", &[0, A]));
        assert!(!accepts("& F a G ! b", &[0, B, A]));
        assert!(!accepts("F (a & ~ b)", &[0, A | B]));
    }

    #[test]
    fn until_and_next() {
        assert!(accepts("U ! b a", &[0, A, B]));
        assert!(!accepts("U ! b a", &[0, B, A]));
        assert!(accepts("X a", &[0, A]));
        assert!(!accepts("X a", &[0, 0, A]));
    }

    #[test]
    fn equal_obligations_share_a_state() {
        let mut aut = Automaton::new(&parse("F & a F b").unwrap()).unwrap();
        let q0 = aut.initial();
        // Nothing seen: the obligation is unchanged, so the automaton stays put.
        assert_eq!(aut.step(q0, 0).unwrap(), q0);
        let q1 = aut.step(q0, A).unwrap();
        assert_ne!(q1, q0);
        assert_eq!(aut.step(q1, A).unwrap(), aut.step(q1, 0).unwrap());
    }

    #[test]
    fn recurrence_is_refused_naming_the_part() {
        let err = Automaton::new(&parse("& F c G F a").unwrap()).unwrap_err();
        assert_eq!(
            err,
            AutomatonError::Recurrence {
                part: "G F a".into()
            }
        );
        assert!(Automaton::new(&parse("G i a X G ! b").unwrap()).is_ok());
    }

    fn random_formula(rng: &mut rand_chacha::ChaCha8Rng, depth: u32) -> Formula {
        use rand::Rng;
        use Formula as F;
        let atom =
            |rng: &mut rand_chacha::ChaCha8Rng| F::atom(["a", "b", "c"][rng.random_range(0..3)]);
        if depth == 0 {
            return atom(rng);
        }
        let sub = |rng: &mut _| Box::new(random_formula(rng, depth - 1));
        match rng.random_range(0..11) {
            0 => atom(rng),
            1 => F::Not(sub(rng)),
            2 => F::And(sub(rng), sub(rng)),
            3 => F::Or(sub(rng), sub(rng)),
            4 => F::Next(sub(rng)),
            5 => F::Finally(sub(rng)),
            6 => F::Globally(sub(rng)),
            7 => F::Until(sub(rng), sub(rng)),
            8 => F::Release(sub(rng), sub(rng)),
            9 => F::Implies(sub(rng), sub(rng)),
            _ => F::StrongRelease(sub(rng), sub(rng)),
        }
    }

    /// Progression plus hovering must agree with the textbook checker on every trace.
    #[test]
    fn agrees_with_the_trace_checker_on_random_formulas() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut checked = 0;
        for _ in 0..400 {
            let f = random_formula(&mut rng, 3);
            let Ok(mut aut) = Automaton::new(&f) else {
                continue;
            };
            for _ in 0..20 {
                let len = rng.random_range(1..7);
                let word: Vec<crate::ltl::trace::Step> = (0..len)
                    .map(|_| {
                        ["a", "b", "c"]
                            .into_iter()
                            .filter(|_| rng.random_bool(0.4))
                            .map(String::from)
                            .collect()
                    })
                    .collect();
                let letter = |s: &crate::ltl::trace::Step| -> Letter {
                    (aut_atoms(&f).iter().enumerate())
                        .filter(|(_, a)| s.contains(*a))
                        .map(|(i, _)| 1 << i)
                        .sum()
                };
                let mut q = aut.initial();
                for s in &word[..len - 1] {
                    q = aut.step(q, letter(s)).unwrap();
                }
                let got = aut.accepts_hovering(q, letter(&word[len - 1]));
                assert_eq!(
                    got,
                    crate::ltl::trace::satisfies(&f, &word),
                    "{f} on {word:?}"
                );
                checked += 1;
            }
        }
        assert!(checked > 2000, "only {checked} cases were checkable");
    }

    fn aut_atoms(f: &Formula) -> Vec<String> {
        f.atoms().into_iter().collect()
    }
}
