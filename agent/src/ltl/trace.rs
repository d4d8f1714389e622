//! An independent checker: does a finite trace, hovering in its last step for ever, satisfy
//! a formula? It evaluates the textbook semantics position by position on the [`Formula`]
//! itself (no normal form, no progression), so tests can hold the planner to it. Both
//! checkers fold the formula bottom-up with a heap stack: any depth is checked.

use super::Formula;
use std::collections::BTreeSet;

/// The atoms true at one step.
pub type Step = BTreeSet<String>;

/// Truth of `f` at every position of `trace`; the last position stands for the constant
/// suffix `last last last …`, so every future operator looks no further than it. Folded
/// bottom-up without recursion, so a formula of any depth is checked.
fn eval(f: &Formula, trace: &[Step]) -> Vec<bool> {
    let n = trace.len();
    let last = n - 1;
    f.fold(|node, kids: Vec<Vec<bool>>| {
        let mut kids = kids.into_iter();
        let mut next = || kids.next().expect("the node's own children");
        match node {
            Formula::True => vec![true; n],
            Formula::False => vec![false; n],
            Formula::Atom(a) => trace.iter().map(|s| s.contains(a)).collect(),
            Formula::Not(_) => next().into_iter().map(|v| !v).collect(),
            Formula::And(..) => zip(next(), next(), |x, y| x && y),
            Formula::Or(..) => zip(next(), next(), |x, y| x || y),
            Formula::Implies(..) => zip(next(), next(), |x, y| !x || y),
            Formula::Iff(..) => zip(next(), next(), |x, y| x == y),
            Formula::Next(_) => {
                let v = next();
                (0..n).map(|i| v[(i + 1).min(last)]).collect()
            }
            Formula::Finally(_) => {
                let v = next();
                (0..n).map(|i| v[i..].iter().any(|&x| x)).collect()
            }
            Formula::Globally(_) => {
                let v = next();
                (0..n).map(|i| v[i..].iter().all(|&x| x)).collect()
            }
            Formula::Until(..) => until(&next(), &next()),
            Formula::WeakUntil(..) => {
                let (va, vb) = (next(), next());
                let u = until(&va, &vb);
                (0..n).map(|i| u[i] || va[i..].iter().all(|&x| x)).collect()
            }
            // a R b  ==  !(!a U !b)
            Formula::Release(..) => {
                let na: Vec<bool> = next().into_iter().map(|v| !v).collect();
                let nb: Vec<bool> = next().into_iter().map(|v| !v).collect();
                until(&na, &nb).into_iter().map(|v| !v).collect()
            }
            // a M b  ==  b U (a & b)
            Formula::StrongRelease(..) => {
                let (va, vb) = (next(), next());
                let both = zip(va, vb.clone(), |x, y| x && y);
                until(&vb, &both)
            }
        }
    })
}

fn zip(a: Vec<bool>, b: Vec<bool>, op: impl Fn(bool, bool) -> bool) -> Vec<bool> {
    a.into_iter().zip(b).map(|(x, y)| op(x, y)).collect()
}

/// `a U b` at each position: some `j >= i` has `b`, and `a` holds on `i..j`.
fn until(a: &[bool], b: &[bool]) -> Vec<bool> {
    (0..a.len())
        .map(|i| (i..a.len()).find(|&j| b[j] || !a[j]).is_some_and(|j| b[j]))
        .collect()
}

/// Whether `trace` (non-empty), followed by its last step for ever, satisfies `f`.
pub fn satisfies(f: &Formula, trace: &[Step]) -> bool {
    assert!(!trace.is_empty(), "a trace has at least the start");
    eval(f, trace)[0]
}

/// Truth of `f` at every position of the lasso `prefix cycle cycle …`; position `k`'s
/// successor is `k + 1`, and the last one's is the cycle's first. `U` is a least and `R` a
/// greatest fixpoint over that successor relation. Folded without recursion, like [`eval`].
fn eval_lasso(f: &Formula, steps: &[Step], loop_start: usize) -> Vec<bool> {
    let n = steps.len();
    let succ = |i: usize| if i + 1 < n { i + 1 } else { loop_start };
    let until = |a: &[bool], b: &[bool]| {
        let mut s = b.to_vec();
        for _ in 0..n {
            let next: Vec<bool> = (0..n).map(|i| b[i] || (a[i] && s[succ(i)])).collect();
            if next == s {
                break;
            }
            s = next;
        }
        s
    };
    let release = |a: &[bool], b: &[bool]| {
        let mut s = vec![true; n];
        for _ in 0..=n {
            let next: Vec<bool> = (0..n).map(|i| b[i] && (a[i] || s[succ(i)])).collect();
            if next == s {
                break;
            }
            s = next;
        }
        s
    };
    f.fold(|node, kids: Vec<Vec<bool>>| {
        let mut kids = kids.into_iter();
        let mut next = || kids.next().expect("the node's own children");
        match node {
            Formula::True => vec![true; n],
            Formula::False => vec![false; n],
            Formula::Atom(a) => steps.iter().map(|s| s.contains(a)).collect(),
            Formula::Not(_) => next().into_iter().map(|v| !v).collect(),
            Formula::And(..) => zip(next(), next(), |x, y| x && y),
            Formula::Or(..) => zip(next(), next(), |x, y| x || y),
            Formula::Implies(..) => zip(next(), next(), |x, y| !x || y),
            Formula::Iff(..) => zip(next(), next(), |x, y| x == y),
            Formula::Next(_) => {
                let v = next();
                (0..n).map(|i| v[succ(i)]).collect()
            }
            Formula::Finally(_) => until(&vec![true; n], &next()),
            Formula::Globally(_) => release(&vec![false; n], &next()),
            Formula::Until(..) => until(&next(), &next()),
            Formula::Release(..) => release(&next(), &next()),
            Formula::WeakUntil(..) => {
                let (va, vb) = (next(), next());
                let g = release(&vec![false; n], &va);
                zip(until(&va, &vb), g, |x, y| x || y)
            }
            Formula::StrongRelease(..) => {
                let (va, vb) = (next(), next());
                let both = zip(va, vb.clone(), |x, y| x && y);
                until(&vb, &both)
            }
        }
    })
}

/// Whether the infinite trace `prefix cycle cycle cycle …` satisfies `f` (a patrol).
pub fn satisfies_lasso(f: &Formula, prefix: &[Step], cycle: &[Step]) -> bool {
    assert!(!cycle.is_empty(), "a lasso has a non-empty cycle");
    let steps: Vec<Step> = prefix.iter().chain(cycle).cloned().collect();
    eval_lasso(f, &steps, prefix.len())[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    /// Hovering is the lasso whose cycle is the last step: both checkers must agree on it.
    #[test]
    fn hovering_is_a_one_step_cycle() {
        for f in [
            "F & a F b",
            "U ! b a",
            "G i a X b",
            "R a b",
            "W a b",
            "M a b",
            "G F a",
            "X X a",
        ] {
            let f = parse(f).unwrap();
            for t in [
                tr(&[&[], &["a"], &["b"]]),
                tr(&[&["a"], &["a", "b"]]),
                tr(&[&["b"], &[], &["a"]]),
                tr(&[&[]]),
            ] {
                let (last, prefix) = t.split_last().unwrap();
                assert_eq!(
                    satisfies(&f, &t),
                    satisfies_lasso(&f, prefix, std::slice::from_ref(last)),
                    "{f} on {t:?}"
                );
            }
        }
    }

    fn tr(steps: &[&[&str]]) -> Vec<Step> {
        steps
            .iter()
            .map(|s| s.iter().map(|a| a.to_string()).collect())
            .collect()
    }

    #[test]
    fn textbook_cases() {
        let f = parse("F & a F b").unwrap();
        assert!(satisfies(&f, &tr(&[&[], &["a"], &["b"]])));
        assert!(!satisfies(&f, &tr(&[&["b"], &["a"]])));
        let g = parse("U ! b a").unwrap();
        assert!(satisfies(&g, &tr(&[&[], &["a"], &["b"]])));
        assert!(!satisfies(&g, &tr(&[&["b"], &["a"]])));
        // Hovering: G F a holds exactly when the trace ends in a.
        let h = parse("G F a").unwrap();
        assert!(satisfies(&h, &tr(&[&[], &["a"]])));
        assert!(!satisfies(&h, &tr(&[&["a"], &[]])));
        let r = parse("R a b").unwrap();
        // A patrol: a and b again and again, which hovering cannot give.
        let p = parse("& G F a G F b").unwrap();
        assert!(satisfies_lasso(
            &p,
            &tr(&[&[]]),
            &tr(&[&["a"], &[], &["b"]])
        ));
        assert!(!satisfies_lasso(&p, &tr(&[&["b"]]), &tr(&[&["a"], &[]])));
        assert!(satisfies(&r, &tr(&[&["b"], &["a", "b"], &[]])));
        assert!(!satisfies(&r, &tr(&[&["b"], &["a"], &[]])));
    }
}
