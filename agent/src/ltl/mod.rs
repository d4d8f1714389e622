//! Linear temporal logic over landmark names: the AST both the language side (which compares
//! translated formulas) and the outdoor planner (which turns them into automata) share.
//!
//! - [`parse_infix`] reads `F ( a & F ( b ) )`, `~ a`, `a U b`, `G ( a -> X b )`;
//! - [`parse_prefix`] reads the lifted corpus's Polish notation (`F & a F b`, `& G F a G F b`,
//!   `G i a X b`);
//! - [`parse`] tries prefix, then infix;
//! - `Display` writes infix that [`parse_infix`] reads back to the same [`Formula`];
//!   [`Formula::to_prefix`] writes prefix.
//!
//! Atoms are landmark names: letters, digits and `_ ' - . & @` (so `Barnes_&_Noble` is one
//! atom; a lone `&` is the operator). The planning-side pieces are [`automaton`] (formula
//! progression to a deterministic automaton) and [`trace`] (an independent checker).

pub mod automaton;
mod display;
mod lex;
pub mod nnf;
mod parse;
pub mod trace;

pub use parse::{parse, parse_infix, parse_prefix, ParseError};

/// An LTL formula whose atoms are landmark names (or lifted placeholders `a`, `b`, ...).
///
/// Binary operators stay binary (no flattening) so a parsed formula prints back as written;
/// the automaton works on its own normalised form.
#[derive(Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum Formula {
    True,
    False,
    Atom(String),
    Not(Box<Formula>),
    And(Box<Formula>, Box<Formula>),
    Or(Box<Formula>, Box<Formula>),
    Implies(Box<Formula>, Box<Formula>),
    Iff(Box<Formula>, Box<Formula>),
    /// `X a`: a holds at the next step.
    Next(Box<Formula>),
    /// `F a`: eventually a.
    Finally(Box<Formula>),
    /// `G a`: always a.
    Globally(Box<Formula>),
    /// `a U b`: a holds until b, and b does happen.
    Until(Box<Formula>, Box<Formula>),
    /// `a W b`: weak until (b need not happen).
    WeakUntil(Box<Formula>, Box<Formula>),
    /// `a R b`: b holds up to and including the step where a first holds (or forever).
    Release(Box<Formula>, Box<Formula>),
    /// `a M b`: strong release (a must happen).
    StrongRelease(Box<Formula>, Box<Formula>),
}

impl Formula {
    pub fn atom(name: impl Into<String>) -> Self {
        Formula::Atom(name.into())
    }

    /// The distinct atom names, sorted.
    pub fn atoms(&self) -> std::collections::BTreeSet<String> {
        let mut out = std::collections::BTreeSet::new();
        self.collect_atoms(&mut out);
        out
    }

    fn collect_atoms(&self, out: &mut std::collections::BTreeSet<String>) {
        match self {
            Formula::True | Formula::False => {}
            Formula::Atom(a) => {
                out.insert(a.clone());
            }
            Formula::Not(a) | Formula::Next(a) | Formula::Finally(a) | Formula::Globally(a) => {
                a.collect_atoms(out)
            }
            Formula::And(a, b)
            | Formula::Or(a, b)
            | Formula::Implies(a, b)
            | Formula::Iff(a, b)
            | Formula::Until(a, b)
            | Formula::WeakUntil(a, b)
            | Formula::Release(a, b)
            | Formula::StrongRelease(a, b) => {
                a.collect_atoms(out);
                b.collect_atoms(out);
            }
        }
    }

    /// The same formula with every atom renamed by `f` (e.g. placeholder -> landmark).
    pub fn map_atoms(&self, f: &mut dyn FnMut(&str) -> String) -> Formula {
        use Formula::*;
        fn un(a: &Formula, f: &mut dyn FnMut(&str) -> String) -> Box<Formula> {
            Box::new(a.map_atoms(f))
        }
        match self {
            True => True,
            False => False,
            Atom(a) => Atom(f(a)),
            Not(a) => Not(un(a, f)),
            Next(a) => Next(un(a, f)),
            Finally(a) => Finally(un(a, f)),
            Globally(a) => Globally(un(a, f)),
            And(a, b) => And(un(a, f), un(b, f)),
            Or(a, b) => Or(un(a, f), un(b, f)),
            Implies(a, b) => Implies(un(a, f), un(b, f)),
            Iff(a, b) => Iff(un(a, f), un(b, f)),
            Until(a, b) => Until(un(a, f), un(b, f)),
            WeakUntil(a, b) => WeakUntil(un(a, f), un(b, f)),
            Release(a, b) => Release(un(a, f), un(b, f)),
            StrongRelease(a, b) => StrongRelease(un(a, f), un(b, f)),
        }
    }
}
