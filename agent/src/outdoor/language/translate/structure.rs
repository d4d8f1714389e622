//! The task structure as a *role* per referring expression, and back. The outdoor tasks are
//! visits in an order plus places to keep away from, so a command's formula follows from
//! which expression is visited first, which next, and which avoided:
//! `F ( a )`, `F ( a & F ( b ) )`, `F ( a & ~ b )` and their longer kin. Building the formula
//! from roles means it can only ever hold a pattern of this family, every atom once.

use crate::ltl::Formula;

/// What one referring expression does in the task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    /// Visited first (or the only visit).
    First,
    /// Visited second.
    Second,
    /// Visited third.
    Third,
    /// Kept away from for the whole flight.
    Avoid,
}

impl Role {
    pub const ALL: [Role; 4] = [Role::First, Role::Second, Role::Third, Role::Avoid];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn from_index(i: usize) -> Option<Role> {
        Role::ALL.get(i).copied()
    }

    /// The visit rank (0 first), `None` for an avoidance.
    pub fn rank(self) -> Option<usize> {
        match self {
            Role::Avoid => None,
            r => Some(r.index()),
        }
    }

    pub fn of_rank(rank: usize) -> Role {
        match rank {
            0 => Role::First,
            1 => Role::Second,
            _ => Role::Third,
        }
    }
}

/// The formula over `atoms` given each one's role: visits nested in rank order (ties keep the
/// order given), every avoidance conjoined with the first visit. `None` when no atom is
/// visited, since a task of avoidances alone has nowhere to go.
pub fn formula_of(atoms: &[(String, Role)]) -> Option<Formula> {
    let mut visits: Vec<(usize, &str)> = atoms
        .iter()
        .filter_map(|(a, r)| r.rank().map(|k| (k, a.as_str())))
        .collect();
    visits.sort_by_key(|v| v.0);
    let avoids: Vec<&str> = atoms
        .iter()
        .filter(|(_, r)| *r == Role::Avoid)
        .map(|(a, _)| a.as_str())
        .collect();
    let atom = |a: &str| Formula::Atom(a.to_string());
    let mut inner: Option<Formula> = None;
    for (i, (_, v)) in visits.iter().enumerate().rev() {
        let mut here = atom(v);
        if i == 0 {
            for x in &avoids {
                here = Formula::And(Box::new(here), Box::new(Formula::Not(Box::new(atom(x)))));
            }
        }
        if let Some(next) = inner.take() {
            here = Formula::And(Box::new(here), Box::new(next));
        }
        inner = Some(Formula::Finally(Box::new(here)));
    }
    inner
}

/// Each atom's role when `formula` is of this family (`F ( a & ~ b & F ( c ) )` ...), else
/// `None` (patrols, untils, global avoidance: the corpora's other patterns).
pub fn roles_of(formula: &Formula) -> Option<Vec<(String, Role)>> {
    let mut out = Vec::new();
    let mut current = formula;
    let mut rank = 0;
    loop {
        let Formula::Finally(body) = current else {
            return None;
        };
        if rank > 2 {
            return None;
        }
        let mut conjuncts = Vec::new();
        flatten_and(body, &mut conjuncts);
        let mut next = None;
        let mut visited = 0;
        for c in conjuncts {
            match c {
                Formula::Atom(a) => {
                    out.push((a.clone(), Role::of_rank(rank)));
                    visited += 1;
                }
                Formula::Not(x) if rank == 0 => match &**x {
                    Formula::Atom(a) => out.push((a.clone(), Role::Avoid)),
                    _ => return None,
                },
                f @ Formula::Finally(_) if next.is_none() => next = Some(f),
                _ => return None,
            }
        }
        if visited != 1 {
            return None;
        }
        match next {
            Some(f) => {
                current = f;
                rank += 1;
            }
            None => break,
        }
    }
    let mut names: Vec<&String> = out.iter().map(|(a, _)| a).collect();
    names.sort();
    names.dedup();
    (names.len() == out.len()).then_some(out)
}

fn flatten_and<'a>(f: &'a Formula, out: &mut Vec<&'a Formula>) {
    match f {
        Formula::And(a, b) => {
            flatten_and(a, out);
            flatten_and(b, out);
        }
        other => out.push(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse_infix;

    fn roles(pairs: &[(&str, Role)]) -> Vec<(String, Role)> {
        pairs.iter().map(|(a, r)| (a.to_string(), *r)).collect()
    }

    #[test]
    fn the_three_shapes_come_from_roles() {
        let cases = [
            (roles(&[("a", Role::First)]), "F a"),
            (
                roles(&[("b", Role::Second), ("a", Role::First)]),
                "F (a & F b)",
            ),
            (
                roles(&[("b", Role::Avoid), ("a", Role::First)]),
                "F (a & ~ b)",
            ),
        ];
        for (r, want) in cases {
            assert_eq!(formula_of(&r).unwrap(), parse_infix(want).unwrap());
        }
        assert!(formula_of(&roles(&[("a", Role::Avoid)])).is_none());
    }

    #[test]
    fn roles_are_read_back_from_the_family_only() {
        let f = parse_infix("F (a & ~ c & F (b))").unwrap();
        let r = roles_of(&f).unwrap();
        assert_eq!(formula_of(&r).unwrap(), f);
        assert!(roles_of(&parse_infix("G F a").unwrap()).is_none());
        assert!(roles_of(&parse_infix("a U b").unwrap()).is_none());
        assert!(roles_of(&parse_infix("F (a & F a)").unwrap()).is_none());
        assert!(roles_of(&parse_infix("F a & F b").unwrap()).is_none());
    }
}
