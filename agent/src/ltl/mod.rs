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
//! Atoms are landmark names: letters, digits and `_ ' - . & @ ( )`. Tokens are separated by
//! whitespace, and any token that is not an operator or a lone parenthesis is an atom
//! (`central_library_(main)`, `Barnes_&_Noble`; a lone `&` is the operator); compact forms
//! such as `F(a)` still read, by the rules in `lex`. The planning-side pieces are
//! [`automaton`] (formula progression to a deterministic automaton) and [`trace`] (an
//! independent checker).
//!
//! Depth: the parsers build nothing deeper than [`MAX_DEPTH`]. Dropping, printing
//! (`Display`, [`Formula::to_prefix`]), [`Formula::atoms`] and [`Formula::depth`] walk the
//! tree with a heap stack, so they take a formula of any depth, built in code or not; the
//! automaton and the trace checker refuse one deeper than [`MAX_DEPTH`] before they recurse.

pub mod automaton;
mod display;
mod lex;
pub mod nnf;
mod parse;
pub mod trace;

use std::collections::BTreeSet;

pub use parse::{parse, parse_infix, parse_prefix, ParseError, MAX_DEPTH, MAX_TOKENS};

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

/// Dropping walks the tree with a heap stack: the default recursive drop of a deep `Box`
/// chain (a formula built in code, say) would overflow the thread's stack.
impl Drop for Formula {
    fn drop(&mut self) {
        let mut stack = Vec::new();
        self.take_children(&mut stack);
        while let Some(mut f) = stack.pop() {
            f.take_children(&mut stack);
        }
    }
}

impl Formula {
    pub fn atom(name: impl Into<String>) -> Self {
        Formula::Atom(name.into())
    }

    /// The direct subformulas: none, one or two.
    pub fn children(&self) -> impl Iterator<Item = &Formula> {
        let (a, b): (Option<&Formula>, Option<&Formula>) = match self {
            Formula::True | Formula::False | Formula::Atom(_) => (None, None),
            Formula::Not(a) | Formula::Next(a) | Formula::Finally(a) | Formula::Globally(a) => {
                (Some(a), None)
            }
            Formula::And(a, b)
            | Formula::Or(a, b)
            | Formula::Implies(a, b)
            | Formula::Iff(a, b)
            | Formula::Until(a, b)
            | Formula::WeakUntil(a, b)
            | Formula::Release(a, b)
            | Formula::StrongRelease(a, b) => (Some(a), Some(b)),
        };
        a.into_iter().chain(b)
    }

    /// The distinct atom names, sorted.
    pub fn atoms(&self) -> std::collections::BTreeSet<String> {
        let mut out = std::collections::BTreeSet::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            if let Formula::Atom(a) = f {
                out.insert(a.clone());
            }
            stack.extend(f.children());
        }
        out
    }

    /// Height of the tree: 1 for an atom or constant. Iterative, so any depth is measured.
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack = vec![(self, 1)];
        while let Some((f, d)) = stack.pop() {
            deepest = deepest.max(d);
            stack.extend(f.children().map(|c| (c, d + 1)));
        }
        deepest
    }

    /// Number of nodes (atoms, constants and operators).
    pub fn size(&self) -> usize {
        let mut n = 0;
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            n += 1;
            stack.extend(f.children());
        }
        n
    }

    /// Moves the direct subformulas out (leaving `True` behind), for the iterative `Drop`.
    fn take_children(&mut self, out: &mut Vec<Formula>) {
        let mut take = |b: &mut Box<Formula>| {
            if b.children().next().is_some() {
                out.push(std::mem::replace(&mut **b, Formula::True));
            }
        };
        match self {
            Formula::True | Formula::False | Formula::Atom(_) => {}
            Formula::Not(a) | Formula::Next(a) | Formula::Finally(a) | Formula::Globally(a) => {
                take(a)
            }
            Formula::And(a, b)
            | Formula::Or(a, b)
            | Formula::Implies(a, b)
            | Formula::Iff(a, b)
            | Formula::Until(a, b)
            | Formula::WeakUntil(a, b)
            | Formula::Release(a, b)
            | Formula::StrongRelease(a, b) => {
                take(a);
                take(b);
            }
        }
    }

    /// Folds the tree bottom-up without recursion: `combine` gets each node and its
    /// children's results, in order. What the walks that must take any depth are built on.
    pub fn fold<T>(&self, mut combine: impl FnMut(&Formula, Vec<T>) -> T) -> T {
        // (node, children already pushed): a node's results follow its children's.
        let mut work = vec![(self, false)];
        let mut results: Vec<T> = Vec::new();
        while let Some((node, expanded)) = work.pop() {
            if expanded {
                let n = node.children().count();
                let kids = results.split_off(results.len() - n);
                results.push(combine(node, kids));
            } else {
                work.push((node, true));
                let kids: Vec<&Formula> = node.children().collect();
                work.extend(kids.into_iter().rev().map(|c| (c, false)));
            }
        }
        results.pop().expect("the root leaves one result")
    }

    /// The same formula with every atom renamed by `f` (e.g. placeholder -> landmark).
    pub fn map_atoms(&self, f: &mut dyn FnMut(&str) -> String) -> Formula {
        use Formula::*;
        self.fold(|node, kids| {
            let mut kids = kids.into_iter().map(Box::new);
            let mut next = || kids.next().expect("the node's own children");
            match node {
                True => True,
                False => False,
                Atom(a) => Atom(f(a)),
                Not(_) => Not(next()),
                Next(_) => Next(next()),
                Finally(_) => Finally(next()),
                Globally(_) => Globally(next()),
                And(..) => And(next(), next()),
                Or(..) => Or(next(), next()),
                Implies(..) => Implies(next(), next()),
                Iff(..) => Iff(next(), next()),
                Until(..) => Until(next(), next()),
                WeakUntil(..) => WeakUntil(next(), next()),
                Release(..) => Release(next(), next()),
                StrongRelease(..) => StrongRelease(next(), next()),
            }
        })
    }
}

/// The atoms a formula says to stay away from: those under an odd number of `~` (an
/// implication's premise is a condition, not something to avoid, so it does not count).
pub fn avoided_atoms(f: &Formula) -> BTreeSet<String> {
    fn walk(f: &Formula, negative: bool, out: &mut BTreeSet<String>) {
        use Formula::*;
        match f {
            True | False => {}
            Atom(a) => {
                if negative {
                    out.insert(a.clone());
                }
            }
            Not(a) => walk(a, !negative, out),
            Next(a) | Finally(a) | Globally(a) => walk(a, negative, out),
            And(a, b)
            | Implies(a, b)
            | Iff(a, b)
            | Or(a, b)
            | Until(a, b)
            | WeakUntil(a, b)
            | Release(a, b)
            | StrongRelease(a, b) => {
                walk(a, negative, out);
                walk(b, negative, out);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(f, false, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn avoided_atoms_are_the_negated_ones() {
        let f = parse("F ( casino & ~ cafe ) & G ( ~ bank ) & ( park -> F museum )").unwrap();
        let avoided: Vec<String> = avoided_atoms(&f).into_iter().collect();
        assert_eq!(avoided, ["bank", "cafe"]);
    }
}
