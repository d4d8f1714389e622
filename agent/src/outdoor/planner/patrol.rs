//! Patrols: formulas `G F a1 & … & G F ak & rest`, planned as a lasso, a path to a loop that
//! the drone then flies for ever.
//!
//! The construction is a heuristic, not an optimum: the cheapest path that meets `rest` and
//! reaches some cell `x` of `a1` (hovering semantics, so `rest`'s obligations are met by
//! then), then the cheapest loop from `x` through `a2 … ak` back to `x` that keeps `rest`'s
//! invariants (`G` of a state property, such as `G ! b`). The lasso is then checked against
//! the whole formula with the independent lasso checker; if it fails (a `rest` that the
//! loop breaks), the plan is refused rather than returned.

use super::{product, Found, OutdoorPlan, PlanError, Planner};
use crate::geom::P2;
use crate::ltl::automaton::Automaton;
use crate::ltl::trace;
use crate::ltl::Formula;

/// The atom that is true only at the loop's anchor cell; not a landmark name (no landmark
/// name starts with a control character).
const ANCHOR: &str = "\u{1}anchor";

fn conjuncts(f: &Formula) -> Vec<&Formula> {
    match f {
        Formula::And(a, b) => {
            let mut v = conjuncts(a);
            v.extend(conjuncts(b));
            v
        }
        other => vec![other],
    }
}

fn and_all(fs: impl IntoIterator<Item = Formula>) -> Formula {
    fs.into_iter()
        .reduce(|a, b| Formula::And(Box::new(a), Box::new(b)))
        .unwrap_or(Formula::True)
}

fn is_propositional(f: &Formula) -> bool {
    match f {
        Formula::True | Formula::False | Formula::Atom(_) => true,
        Formula::Not(a) => is_propositional(a),
        Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) | Formula::Iff(a, b) => {
            is_propositional(a) && is_propositional(b)
        }
        _ => false,
    }
}

/// `(recurrent atoms, other conjuncts)` when `f` is a patrol, i.e. has `G F atom` conjuncts.
pub fn split(f: &Formula) -> Option<(Vec<String>, Vec<Formula>)> {
    let mut recurrent = Vec::new();
    let mut rest = Vec::new();
    for c in conjuncts(f) {
        match c {
            Formula::Globally(inner) => match inner.as_ref() {
                Formula::Finally(a) => match a.as_ref() {
                    Formula::Atom(name) => recurrent.push(name.clone()),
                    _ => rest.push(c.clone()),
                },
                _ => rest.push(c.clone()),
            },
            _ => rest.push(c.clone()),
        }
    }
    // The rest must plan with hovering semantics, or there is no prefix to build.
    let rest_ok = Automaton::new(&and_all(rest.clone())).is_ok();
    (!recurrent.is_empty() && rest_ok).then_some((recurrent, rest))
}

/// `F (a1 & F (a2 & … F (ak & last)))`.
fn nested_visits(atoms: &[String], last: Formula) -> Formula {
    atoms.iter().rev().fold(last, |acc, a| {
        Formula::Finally(Box::new(Formula::And(
            Box::new(Formula::atom(a.clone())),
            Box::new(acc),
        )))
    })
}

pub(super) fn plan(planner: &Planner, f: &Formula, start_en: P2) -> Result<OutdoorPlan, PlanError> {
    let (recurrent, rest) = split(f).expect("plan is only called on patrols");
    let refuse = |why: &str| PlanError::NoPatrol {
        formula: f.to_string(),
        why: why.to_string(),
    };
    // Prefix: meet the rest and reach the first patrolled landmark.
    let first = Formula::Finally(Box::new(Formula::atom(recurrent[0].clone())));
    let prefix_f = and_all(rest.iter().cloned().chain([first]));
    let prefix = planner.plan(&prefix_f, start_en).map_err(|e| match e {
        PlanError::Unsatisfiable { .. } => refuse("no path meets the rest and reaches the first"),
        e => e,
    })?;
    let anchor = *prefix.cells.last().expect("a path has a cell");
    // Loop: from the anchor through the others and back, keeping the invariants.
    let invariants = rest.iter().filter(|c| match c {
        Formula::Globally(p) => is_propositional(p),
        _ => false,
    });
    let loop_f = and_all(invariants.cloned().chain([nested_visits(
        &recurrent[1..],
        Formula::Finally(Box::new(Formula::atom(ANCHOR))),
    )]));
    let mut aut = Automaton::new(&loop_f)?;
    let atoms = aut.atoms().to_vec();
    let atom_landmarks: Vec<Vec<usize>> = atoms
        .iter()
        .map(|a| match a.as_str() {
            ANCHOR => Ok(Vec::new()),
            name => planner.ground(&[name.to_string()]).map(|mut v| v.remove(0)),
        })
        .collect::<Result<_, _>>()?;
    let mut letters = product::cell_letters(&planner.graph, &atom_landmarks);
    let k = atoms
        .iter()
        .position(|a| a == ANCHOR)
        .expect("the loop names its anchor");
    letters[anchor as usize] |= 1 << k;
    let looped = product::search(&planner.graph, &letters, &mut aut, anchor as usize)?
        .ok_or_else(|| refuse("no loop from the first landmark visits the others and returns"))?;
    let mut cycle = looped.cells;
    if cycle.len() > 1 {
        cycle.pop(); // the return to the anchor is the loop's closing hop
    }
    let loop_start = prefix.cells.len() - 1;
    let mut cells = prefix.cells[..loop_start].to_vec();
    cells.extend(&cycle);

    // Check the lasso against the whole formula before anyone flies it.
    let all_atoms: Vec<String> = f.atoms().into_iter().collect();
    let all_landmarks = planner.ground(&all_atoms)?;
    let all_letters = product::cell_letters(&planner.graph, &all_landmarks);
    let steps: Vec<trace::Step> = cells
        .iter()
        .map(|&c| {
            (0..all_atoms.len())
                .filter(|&i| all_letters[c as usize] >> i & 1 == 1)
                .map(|i| all_atoms[i].clone())
                .collect()
        })
        .collect();
    if !trace::satisfies_lasso(f, &steps[..loop_start], &steps[loop_start..]) {
        return Err(refuse("the loop found breaks another part of the formula"));
    }
    let found = Found {
        atoms: &all_atoms,
        atom_landmarks: &all_landmarks,
        letters: &all_letters,
        automaton_states: prefix.automaton_states + aut.state_count(),
        settled: prefix.settled + looped.settled,
    };
    Ok(planner.assemble(f, start_en, cells, Some(loop_start), &found))
}
