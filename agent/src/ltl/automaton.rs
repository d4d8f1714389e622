//! A deterministic automaton for an LTL formula, built by formula progression.
//!
//! Semantics: a plan is a finite sequence of cells after which the drone hovers in the last
//! cell for ever, so the trace is `σ0 σ1 … σn σn σn …`. Progression is exact for LTL and a
//! formula on a constant trace is decided directly (see [`super::nnf`]), so a path is
//! accepted exactly when its hovering trace satisfies the formula.
//!
//! Canonical states: an obligation is kept in disjunctive normal form over *elements*
//! (literals and temporal subformulas such as `F b` or `a U b`), clauses as sorted sets, with
//! absorbed clauses (supersets of another) and contradictory ones (`p` and `!p`) removed.
//! Progression only ever yields subformulas of the original formula as elements, so the
//! number of states is finite; without this normal form, formulas like the corpus's
//! "exactly n visits" pattern grow without bound. States and transitions are made lazily,
//! only for the letters the map shows.
//!
//! What is refused: recurrence, an eventuality (`F`, `U`, `M`) under `G`, `R` or `W`, such as
//! `G F a` (patrolling) or `G (a -> F b)`. Hovering would make `G F a` mean "end in a",
//! which is not what a person asking to patrol wants; those need a lasso plan (the outdoor
//! planner makes one for conjunctions of `G F atom`, see `outdoor::patrol`).

pub use super::nnf::Letter;
use super::nnf::{and, find_recurrence, or, to_nnf, Nnf};
use super::Formula;
use std::collections::{BTreeSet, HashMap};

/// Index of an automaton state; `0` is the initial one.
pub type StateId = usize;

/// Index of an element (a literal or temporal subformula).
type Elem = u32;
/// A conjunction of elements.
type Clause = BTreeSet<Elem>;
/// A disjunction of clauses: no clauses is `false`, one empty clause is `true`.
type Dnf = BTreeSet<Clause>;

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
    #[error("the formula nests {depth} levels deep; at most {limit} are supported")]
    TooDeep { depth: usize, limit: usize },
    #[error(
        "an automaton state passed {limit} alternatives (clauses of its normal form); \
         the formula is too large"
    )]
    TooManyClauses { limit: usize },
}

/// The deterministic automaton, grown on demand.
#[derive(Debug, Clone)]
pub struct Automaton {
    atoms: Vec<String>,
    elems: Vec<Nnf>,
    elem_ids: HashMap<Nnf, Elem>,
    /// `prog(elem, letter)` in DNF, cached.
    elem_steps: HashMap<(Elem, Letter), Dnf>,
    states: Vec<Dnf>,
    index: HashMap<Dnf, StateId>,
    transitions: HashMap<(StateId, Letter), StateId>,
    state_limit: usize,
}

/// Drops clauses that another clause absorbs (a subset of them) and duplicates.
fn minimise(dnf: Dnf) -> Dnf {
    if dnf.len() < 2 {
        return dnf;
    }
    let mut by_size: Vec<Clause> = dnf.into_iter().collect();
    by_size.sort_by_key(|c| c.len());
    let mut kept: Vec<Clause> = Vec::new();
    for c in by_size {
        if !kept.iter().any(|k| k.is_subset(&c)) {
            kept.push(c);
        }
    }
    kept.into_iter().collect()
}

/// A normal form within [`Automaton::CLAUSE_LIMIT`], or the error that says it is not.
fn bounded(dnf: Dnf) -> Result<Dnf, AutomatonError> {
    if dnf.len() > Automaton::CLAUSE_LIMIT {
        return Err(AutomatonError::TooManyClauses {
            limit: Automaton::CLAUSE_LIMIT,
        });
    }
    Ok(dnf)
}

impl Automaton {
    /// Most states a formula may need before it is refused.
    pub const DEFAULT_STATE_LIMIT: usize = 100_000;

    /// Most clauses one state's normal form may hold: a conjunction of many disjunctions
    /// (`(a | b) & (c | d) & …`) multiplies out, and would otherwise eat all memory.
    pub const CLAUSE_LIMIT: usize = 1_024;

    /// Refuses, before any recursive walk, formulas deeper than [`crate::ltl::MAX_DEPTH`]
    /// (the parsers build none; this covers formulas built in code) and with more than 64
    /// atoms.
    pub fn new(formula: &Formula) -> Result<Self, AutomatonError> {
        let depth = formula.depth();
        if depth > super::MAX_DEPTH {
            return Err(AutomatonError::TooDeep {
                depth,
                limit: super::MAX_DEPTH,
            });
        }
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
        let mut aut = Automaton {
            atoms,
            elems: Vec::new(),
            elem_ids: HashMap::new(),
            elem_steps: HashMap::new(),
            states: Vec::new(),
            index: HashMap::new(),
            transitions: HashMap::new(),
            state_limit: Self::DEFAULT_STATE_LIMIT,
        };
        let q0 = aut.dnf(&initial)?;
        aut.index.insert(q0.clone(), 0);
        aut.states.push(q0);
        Ok(aut)
    }

    fn intern(&mut self, n: &Nnf) -> Elem {
        if let Some(&id) = self.elem_ids.get(n) {
            return id;
        }
        self.elems.push(n.clone());
        self.elem_ids
            .insert(n.clone(), self.elems.len() as Elem - 1);
        self.elems.len() as Elem - 1
    }

    /// A clause is contradictory when it holds an atom and its negation.
    fn consistent(&self, c: &Clause) -> bool {
        let mut seen: HashMap<u32, bool> = HashMap::new();
        c.iter().all(|&e| match self.elems[e as usize] {
            Nnf::Lit { atom, positive } => *seen.entry(atom).or_insert(positive) == positive,
            _ => true,
        })
    }

    fn conjoin(&self, a: &Dnf, b: &Dnf) -> Result<Dnf, AutomatonError> {
        let mut out = Dnf::new();
        for x in a {
            for y in b {
                let c: Clause = x.union(y).copied().collect();
                if self.consistent(&c) {
                    out.insert(c);
                    // Checked before minimising too: the product itself can be huge.
                    if out.len() > Self::CLAUSE_LIMIT * 4 {
                        return Err(AutomatonError::TooManyClauses {
                            limit: Self::CLAUSE_LIMIT,
                        });
                    }
                }
            }
        }
        bounded(minimise(out))
    }

    fn dnf(&mut self, n: &Nnf) -> Result<Dnf, AutomatonError> {
        Ok(match n {
            Nnf::True => Dnf::from([Clause::new()]),
            Nnf::False => Dnf::new(),
            Nnf::And(xs) => {
                let mut acc = Dnf::from([Clause::new()]);
                for x in xs {
                    let d = self.dnf(x)?;
                    acc = self.conjoin(&acc, &d)?;
                }
                acc
            }
            Nnf::Or(xs) => {
                let mut acc = Dnf::new();
                for x in xs {
                    acc.extend(self.dnf(x)?);
                }
                bounded(minimise(acc))?
            }
            other => Dnf::from([Clause::from([self.intern(other)])]),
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

    /// The obligation a state stands for, as a formula.
    pub fn state(&self, q: StateId) -> Nnf {
        or(self.states[q]
            .iter()
            .map(|c| and(c.iter().map(|&e| self.elems[e as usize].clone()).collect()))
            .collect())
    }

    /// A state from which nothing can be accepted any more.
    pub fn is_dead(&self, q: StateId) -> bool {
        self.states[q].is_empty()
    }

    fn step_elem(&mut self, e: Elem, letter: Letter) -> Result<Dnf, AutomatonError> {
        if let Some(d) = self.elem_steps.get(&(e, letter)) {
            return Ok(d.clone());
        }
        let p = self.elems[e as usize].progress(letter);
        let d = self.dnf(&p)?;
        self.elem_steps.insert((e, letter), d.clone());
        Ok(d)
    }

    /// The state after reading `letter` in state `q`.
    pub fn step(&mut self, q: StateId, letter: Letter) -> Result<StateId, AutomatonError> {
        if let Some(&next) = self.transitions.get(&(q, letter)) {
            return Ok(next);
        }
        let mut next = Dnf::new();
        for clause in self.states[q].clone() {
            let mut acc = Dnf::from([Clause::new()]);
            for e in clause {
                let d = self.step_elem(e, letter)?;
                acc = self.conjoin(&acc, &d)?;
                if acc.is_empty() {
                    break;
                }
            }
            next.extend(acc);
            if next.len() > Self::CLAUSE_LIMIT * 4 {
                return Err(AutomatonError::TooManyClauses {
                    limit: Self::CLAUSE_LIMIT,
                });
            }
        }
        let next = bounded(minimise(next))?;
        let id = match self.index.get(&next) {
            Some(&id) => id,
            None => {
                if self.states.len() >= self.state_limit {
                    return Err(AutomatonError::TooManyStates {
                        limit: self.state_limit,
                    });
                }
                self.states.push(next.clone());
                self.index.insert(next, self.states.len() - 1);
                self.states.len() - 1
            }
        };
        self.transitions.insert((q, letter), id);
        Ok(id)
    }

    /// Whether stopping in a cell showing `letter`, with obligation `q` before it, satisfies
    /// the formula (the drone hovers there for ever).
    pub fn accepts_hovering(&self, q: StateId, letter: Letter) -> bool {
        self.states[q].iter().any(|c| {
            c.iter()
                .all(|&e| self.elems[e as usize].holds_forever(letter))
        })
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
