//! The `eval landmarks` report as printed for one model and resolver: the [`Report`] with
//! each shape's failures by outcome, the first failed rows, and the refusals: how many, of
//! which kind, and how many were right to refuse (the reference names a place the map lacks).

use super::{evaluate, EvalData, EvalRow, MapCache, Outcome, Report};
use crate::ltl::Formula;
use crate::outdoor::language::ground::OutdoorGroundingError;
use crate::outdoor::language::resolve::ResolverKind;
use crate::outdoor::language::translate::Translator;
use crate::text::atom_name;
use std::collections::BTreeMap;

/// A row the grounder got wrong or refused, as listed.
#[derive(Debug, Clone, PartialEq)]
pub struct FailedRow {
    pub line: usize,
    pub outcome: Outcome,
    pub command: String,
    pub reference: Formula,
    /// The grounded formula, or `error: <why>`.
    pub got: String,
}

/// One model and resolver on an evaluation set, with what the printed report adds to the
/// [`Report`]'s counts.
#[derive(Debug, Clone, Default)]
pub struct Breakdown {
    pub report: Report,
    /// The first failed rows (as many as were asked for), in file order.
    pub failures: Vec<FailedRow>,
    /// Judged rows per reference shape and outcome.
    pub shape_outcomes: BTreeMap<String, BTreeMap<Outcome, usize>>,
    /// Refusals per kind ([`OutdoorGroundingError::refusal_kind`]).
    pub refusal_kinds: BTreeMap<&'static str, usize>,
    pub refused: usize,
    /// Refusals whose reference names a place the row's map lacks.
    pub right_to_refuse: usize,
}

/// What a run sees of each judged row, until the maps can be asked about the refusals.
struct Recorder {
    show_failures: usize,
    failures: Vec<FailedRow>,
    shape_outcomes: BTreeMap<String, BTreeMap<Outcome, usize>>,
    /// (map key, reference, kind) of each refusal.
    refusals: Vec<(String, Formula, &'static str)>,
}

impl Recorder {
    fn new(show_failures: usize) -> Self {
        Self {
            show_failures,
            failures: Vec::new(),
            shape_outcomes: BTreeMap::new(),
            refusals: Vec::new(),
        }
    }

    fn record(
        &mut self,
        row: &EvalRow,
        outcome: Outcome,
        result: &Result<Formula, OutdoorGroundingError>,
    ) {
        *self
            .shape_outcomes
            .entry(super::shape(&row.reference))
            .or_default()
            .entry(outcome)
            .or_default() += 1;
        if let Err(e) = result {
            self.refusals
                .push((row.map_key.clone(), row.reference.clone(), e.refusal_kind()));
        }
        if outcome != Outcome::Correct && self.failures.len() < self.show_failures {
            self.failures.push(FailedRow {
                line: row.line,
                outcome,
                command: row.command.clone(),
                reference: row.reference.clone(),
                got: match result {
                    Ok(f) => f.to_string(),
                    Err(e) => format!("error: {e}"),
                },
            });
        }
    }

    /// The breakdown, `on_map(key, atom)` saying whether map `key` has a landmark `atom`.
    fn finish(self, report: Report, mut on_map: impl FnMut(&str, &str) -> bool) -> Breakdown {
        let mut refusal_kinds: BTreeMap<&'static str, usize> = BTreeMap::new();
        let mut right_to_refuse = 0;
        for (key, reference, kind) in &self.refusals {
            *refusal_kinds.entry(kind).or_default() += 1;
            if !reference.atoms().iter().all(|a| on_map(key, a)) {
                right_to_refuse += 1;
            }
        }
        Breakdown {
            report,
            failures: self.failures,
            shape_outcomes: self.shape_outcomes,
            refusal_kinds,
            refused: self.refusals.len(),
            right_to_refuse,
        }
    }
}

/// Grounds every row with one model and resolver ([`evaluate`]) and breaks the result down;
/// up to `show_failures` failed rows are kept.
pub fn evaluate_breakdown(
    data: &EvalData,
    translator: &Translator,
    resolver: ResolverKind,
    maps: &mut MapCache,
    show_failures: usize,
) -> Breakdown {
    let mut recorder = Recorder::new(show_failures);
    let report = evaluate(data, translator, resolver, maps, |row, outcome, result| {
        recorder.record(row, outcome, result)
    });
    recorder.finish(report, |key, atom| {
        maps.get(key).as_ref().is_ok_and(|index| {
            index
                .map
                .landmarks
                .iter()
                .any(|l| atom_name(&l.name) == atom_name(atom))
        })
    })
}

impl Breakdown {
    /// The report as printed under `title`: the failed rows, then per shape its accuracy and
    /// failures, the outcomes, the maps that failed, the refusals, the categories and the
    /// accuracy line.
    pub fn render(&self, title: &str) -> String {
        let report = &self.report;
        let mut out = String::new();
        for f in &self.failures {
            out += &format!(
                "  FAIL line {} [{}] {:?}\n       want {}\n       got  {}\n",
                f.line,
                f.outcome.label(),
                f.command,
                f.reference,
                f.got
            );
        }
        out += &format!("== {title} ==\n");
        for (shape, (correct, n)) in &report.per_shape {
            let failures: Vec<String> = self
                .shape_outcomes
                .get(shape)
                .into_iter()
                .flatten()
                .filter(|(o, _)| **o != Outcome::Correct)
                .map(|(o, c)| format!("{}: {c}", o.label()))
                .collect();
            out += &format!(
                "  shape {shape:<28} {:.4} ({correct}/{n})  {}\n",
                *correct as f64 / *n as f64,
                failures.join(", ")
            );
        }
        for (outcome, count) in &report.outcomes {
            out += &format!("  {:<36} {count}\n", outcome.label());
        }
        for (key, e) in &report.map_errors {
            out += &format!("  map {key}: {e}\n");
        }
        let kinds: Vec<String> = self
            .refusal_kinds
            .iter()
            .map(|(k, c)| format!("{k} {c}"))
            .collect();
        out += &format!(
            "  refused {} of {} ({}); right to refuse (a reference place not on the map): {}\n",
            self.refused,
            report.n,
            kinds.join(", "),
            self.right_to_refuse
        );
        for (category, count) in report.categories() {
            out += &format!("  = {:<34} {count}\n", category.label());
        }
        out += &format!("  {}\n", report.accuracy_line());
        out
    }
}

#[cfg(test)]
mod tests;
