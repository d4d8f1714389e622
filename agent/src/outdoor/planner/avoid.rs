//! "Go to X but avoid Y" as people mean it.
//!
//! The language side writes that command as the corpus does, `F ( x & ~ y )`, which in LTL
//! only says that Y does not hold at the moment X is reached: a plan may fly through Y on
//! the way. A person asking to avoid Y means "never enter Y on the way to X", so before the
//! automaton is built the planner rewrites
//!
//! `F ( p1 & … & ~ y1 & … & ~ yn & rest )`  into  `( ~ y1 & … & ~ yn ) U ( p1 & … & ~ y1 & … & ~ yn & rest )`
//!
//! for every `F` whose operand, read as a chain of `&`, has at least one positive atom `p`
//! and at least one negated atom `~ y` (`rest` is any other conjuncts, e.g. a later `F`).
//! That covers the corpus's shape, several avoided places, several targets, and the shape
//! anywhere inside a larger formula (`F ( a & F ( b & ~ c ) )` avoids `c` on the way to `b`).
//! The rewritten formula implies the original (`φ U ψ` implies `F ψ`), so every plan still
//! satisfies what was asked; the evaluation keeps comparing against the corpus's form.

use crate::ltl::Formula;

/// The formula the planner plans for: the avoidance shape rewritten, everything else kept.
/// Bottom-up without recursion, so any depth is rewritten.
pub fn rewrite(formula: &Formula) -> Formula {
    formula.fold(|node, kids: Vec<Formula>| {
        let mut kids = kids.into_iter().map(Box::new);
        let mut next = || kids.next().expect("the node's own children");
        match node {
            Formula::True => Formula::True,
            Formula::False => Formula::False,
            Formula::Atom(a) => Formula::Atom(a.clone()),
            Formula::Not(_) => Formula::Not(next()),
            Formula::Next(_) => Formula::Next(next()),
            Formula::Globally(_) => Formula::Globally(next()),
            Formula::Finally(_) => avoiding(*next()),
            Formula::And(..) => Formula::And(next(), next()),
            Formula::Or(..) => Formula::Or(next(), next()),
            Formula::Implies(..) => Formula::Implies(next(), next()),
            Formula::Iff(..) => Formula::Iff(next(), next()),
            Formula::Until(..) => Formula::Until(next(), next()),
            Formula::WeakUntil(..) => Formula::WeakUntil(next(), next()),
            Formula::Release(..) => Formula::Release(next(), next()),
            Formula::StrongRelease(..) => Formula::StrongRelease(next(), next()),
        }
    })
}

/// `F goal`, or `(~ y1 & …) U goal` when `goal` has the avoidance shape.
fn avoiding(goal: Formula) -> Formula {
    let mut conjuncts = Vec::new();
    let mut stack = vec![&goal];
    while let Some(f) = stack.pop() {
        match f {
            Formula::And(a, b) => {
                stack.push(b);
                stack.push(a);
            }
            other => conjuncts.push(other),
        }
    }
    let avoided: Vec<&Formula> = conjuncts
        .iter()
        .copied()
        .filter(|c| matches!(c, Formula::Not(a) if matches!(**a, Formula::Atom(_))))
        .collect();
    let has_target = conjuncts.iter().any(|c| matches!(c, Formula::Atom(_)));
    if avoided.is_empty() || !has_target {
        return Formula::Finally(Box::new(goal));
    }
    let mut guard = avoided[0].clone();
    for a in &avoided[1..] {
        guard = Formula::And(Box::new(guard), Box::new((*a).clone()));
    }
    Formula::Until(Box::new(guard), Box::new(goal))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    fn rw(s: &str) -> String {
        rewrite(&parse(s).unwrap()).to_string()
    }

    #[test]
    fn the_corpus_avoidance_shape_becomes_until() {
        assert_eq!(rw("F ( x & ~ y )"), "~ y U (x & ~ y)");
        assert_eq!(rw("F ( ~ y & x )"), "~ y U (~ y & x)");
        assert_eq!(rw("F ( x & ~ y & ~ z )"), "(~ y & ~ z) U ((x & ~ y) & ~ z)");
    }

    #[test]
    fn the_shape_is_found_inside_sequences() {
        assert_eq!(rw("F ( a & F ( b & ~ c ) )"), "F (a & (~ c U (b & ~ c)))");
        assert_eq!(rw("F ( a & ~ b & F c )"), "~ b U ((a & ~ b) & F c)");
    }

    #[test]
    fn other_shapes_are_left_alone() {
        for s in [
            "F ( a & F b )",
            "F a & G ~ b",
            "F ~ a",
            "F ( ~ a & ~ b )",
            "F ( a & b )",
            "~ b U a",
        ] {
            assert_eq!(rewrite(&parse(s).unwrap()), parse(s).unwrap(), "{s}");
        }
    }
}
