//! Choosing the joint grounder's constants on a tuning set (`eval landmarks --calibrate`):
//! every row grounded under a grid of settings, each setting's correct and refused rows
//! counted. Never run on a blind set.

use super::{judge, EvalData, MapCache, Outcome};
use crate::outdoor::language::ground::{prepare, JointSettings, OutdoorGroundingError, JOINT};
use crate::outdoor::language::resolve::ResolverKind;
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::translate::Translator;

/// The settings `eval landmarks --calibrate` tries: joint weights, span baselines and
/// thresholds around the shipped [`JOINT`].
pub fn calibration_grid() -> Vec<JointSettings> {
    let mut grid = Vec::new();
    for joint_weight in [2.0, 4.0, 8.0] {
        for span_baseline in [0.0, 0.3, 0.4, 0.5, 0.6] {
            for threshold in [0.3, 0.35, 0.4] {
                grid.push(JointSettings {
                    joint_weight,
                    span_baseline,
                    threshold: Some(threshold),
                    ..JOINT
                });
            }
        }
    }
    grid
}

/// One model and resolver under every setting of a grid.
#[derive(Debug, Clone)]
pub struct CalibrationReport {
    /// The translation model's label.
    pub model: &'static str,
    pub resolver: ResolverKind,
    /// Each setting with how it did, in grid order.
    pub rows: Vec<(JointSettings, CalibrationTally)>,
}

/// Grounds every row under each setting of [`calibration_grid`].
pub fn calibration_report(
    data: &EvalData,
    translator: &Translator,
    model: &'static str,
    resolver: ResolverKind,
    maps: &mut MapCache,
) -> CalibrationReport {
    let grid = calibration_grid();
    let tallies = calibrate(data, translator, resolver, maps, &grid);
    CalibrationReport {
        model,
        resolver,
        rows: grid.into_iter().zip(tallies).collect(),
    }
}

impl CalibrationReport {
    /// The report as printed: a title line, then one line per setting.
    pub fn render(&self) -> String {
        let mut out = format!(
            "== calibration: model {} / resolver {} ==\n",
            self.model,
            self.resolver.label()
        );
        for (s, t) in &self.rows {
            out += &format!(
                "  weight {:.1} baseline {:.2} threshold {:.2}: correct {}/{} = {:.4}, refused {}\n",
                s.joint_weight,
                s.span_baseline,
                s.threshold.unwrap_or(self.resolver.threshold()),
                t.correct,
                t.n,
                t.correct as f64 / t.n.max(1) as f64,
                t.refused
            );
        }
        out
    }
}

/// How one setting of the joint grounder did on a set: correct and refused rows of `n`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CalibrationTally {
    pub correct: usize,
    pub refused: usize,
    pub n: usize,
}

/// Grounds every row under each of `grid`'s settings (translation and resolution done once
/// per row) and tallies each: for choosing the joint grounder's constants on a tuning set.
/// Unreadable rows and rows whose map is missing count as failures under every setting.
pub fn calibrate(
    data: &EvalData,
    translator: &Translator,
    resolver: ResolverKind,
    maps: &mut MapCache,
    grid: &[JointSettings],
) -> Vec<CalibrationTally> {
    let mut tallies = vec![
        CalibrationTally {
            n: data.unreadable.len(),
            ..Default::default()
        };
        grid.len()
    ];
    for row in &data.rows {
        let encoder = maps.encoder;
        let index = match maps.get(&row.map_key) {
            Ok(index) => index,
            Err(_) => {
                tallies.iter_mut().for_each(|t| t.n += 1);
                continue;
            }
        };
        let prepared = prepare(translator, resolver, index, encoder, &row.command, grid);
        for (s, tally) in grid.iter().zip(&mut tallies) {
            let result = match &prepared {
                Ok(p) => p.choose(index, s).map(|g| g.grounded),
                Err(e) => Err(clone_error(e)),
            };
            tally.n += 1;
            tally.correct += usize::from(judge(&result, &row.reference) == Outcome::Correct);
            tally.refused += usize::from(result.is_err());
        }
    }
    tallies
}

/// A preparation's error, again for each setting (the error types hold no clonable sources).
fn clone_error(e: &OutdoorGroundingError) -> OutdoorGroundingError {
    match e {
        OutdoorGroundingError::EmptyCommand => OutdoorGroundingError::EmptyCommand,
        other => OutdoorGroundingError::Translation(LtlModelError::Meta(other.to_string())),
    }
}

#[cfg(test)]
mod tests;
