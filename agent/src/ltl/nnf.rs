//! Negation normal form and formula progression, the two tools the automaton is built
//! from. `progress` is exact for LTL: `prog(φ, σ)` holds on `w` iff `φ` holds on `σw`;
//! `holds_forever` decides a formula on a constant trace `σσσ…` (a drone hovering).

use super::Formula;

/// A set of true atoms, bit `i` for atom `i` of the automaton's atoms.
pub type Letter = u64;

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
pub(crate) fn to_nnf(f: &Formula, negate: bool, atoms: &[String]) -> Nnf {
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
pub(crate) fn find_recurrence(n: &Nnf) -> Option<&Nnf> {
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
