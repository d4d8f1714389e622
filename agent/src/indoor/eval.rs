//! The indoor evaluation protocol behind `eval drone`: the grounding model alone on a corpus
//! (accuracy per callable unit), a reader end to end on a labelled set of commands (the
//! blind-set format of `command::blind_eval`), and the corpus's rows scored end to end as
//! that format, their labels written as steps.
//!
//! It lives beside `command` and `sequence` rather than inside `command` because an answer
//! is planned (`sequence`), and `sequence` already reads `command`'s steps.

use crate::indoor::command::blind_eval::{
    evaluate, evaluate_with, Answer, BlindEvalError, BlindReport,
};
use crate::indoor::command::single::read_single;
use crate::indoor::command::{CommandReader, Outcome, Step};
use crate::indoor::language::drone_corpus::DroneExample;
use crate::indoor::language::predictor::{Prediction, Predictor};
use crate::indoor::sequence::plan_sequence;
use crate::indoor::world::World;
use crate::indoor::CallableUnit;
use crate::text::tokenize;
use std::collections::BTreeMap;
use std::path::Path;

/// Which reader grounds a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReaderKind {
    /// Clauses, flight verbs, numbers and spelling around the I-DRAGGN grounder.
    Clauses,
    /// The I-DRAGGN grounder alone: one callable unit and argument per command.
    Single,
}

impl ReaderKind {
    /// The reader as a blind-set report names it.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Clauses => "clauses (front end around the I-DRAGGN grounder)",
            Self::Single => "single (the I-DRAGGN grounder alone)",
        }
    }
}

/// What a reader makes of one command, end to end: its steps, planned (a chain that cannot
/// be planned is refused like one that cannot be read), a question, or a refusal.
pub fn answer(reader: &CommandReader, kind: ReaderKind, command: &str, world: &World) -> Answer {
    let reading = match kind {
        ReaderKind::Clauses => reader.read(command, world).map_err(|e| e.to_string()),
        ReaderKind::Single => {
            read_single(reader.grounder(), command, world).map_err(|e| e.to_string())
        }
    };
    match reading {
        Err(why) => Answer::Refused(why),
        Ok(r) => match r.outcome {
            Outcome::Ask(q) => Answer::Ask(q.about, q.to_string()),
            Outcome::Steps(read) => {
                let steps: Vec<Step> = read.into_iter().map(|r| r.step).collect();
                match plan_sequence(world, &steps, world.start) {
                    Ok(_) => Answer::Steps(steps),
                    Err(e) => Answer::Refused(e.to_string()),
                }
            }
        },
    }
}

/// A labelled set of commands (header `command,world,kind,expected`) scored end to end with
/// one reader; worlds are the built-in names or world files.
pub fn evaluate_blind(
    text: &str,
    origin: &str,
    reader: &CommandReader,
    kind: ReaderKind,
) -> Result<BlindReport, BlindEvalError> {
    evaluate(text, origin, &mut |command, world| {
        answer(reader, kind, command, world)
    })
}

/// A corpus row the model got wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct WrongPrediction {
    pub command: String,
    pub expected_unit: CallableUnit,
    pub expected_argument: String,
    pub unit: CallableUnit,
    pub argument: String,
    pub confidence: f32,
}

/// The grounding model alone on a corpus: a row is right when both its callable unit and its
/// argument are.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UnitAccuracy {
    /// (right, rows) per expected callable unit, by unit name.
    pub per_unit: BTreeMap<&'static str, (usize, usize)>,
    pub correct: usize,
    pub n: usize,
    /// The wrong rows, in corpus order.
    pub wrong: Vec<WrongPrediction>,
}

impl UnitAccuracy {
    /// Right rows over all rows (NaN on no rows, as the report has always printed it).
    pub fn accuracy(&self) -> f64 {
        self.correct as f64 / self.n as f64
    }

    /// The report as printed: the wrong rows when asked, accuracy per callable unit, and last
    /// `accuracy: x (n=N)`.
    pub fn render(&self, show_errors: bool) -> String {
        let mut out = String::new();
        if show_errors {
            for w in &self.wrong {
                out += &format!(
                    "wrong: {:?}: expected `{} {}`, got `{} {}` ({:.2})\n",
                    w.command,
                    w.expected_unit,
                    w.expected_argument,
                    w.unit,
                    w.argument,
                    w.confidence
                );
            }
        }
        out += "per callable unit:\n";
        for (unit, (c, n)) in &self.per_unit {
            out += &format!("  {unit:<30} {:.4} ({c}/{n})\n", *c as f64 / *n as f64);
        }
        out += &format!("accuracy: {:.4} (n={})\n", self.accuracy(), self.n);
        out
    }
}

/// Scores the model's predictions against the corpus rows they were made for.
pub fn score_predictions(rows: &[DroneExample], predictions: &[Prediction]) -> UnitAccuracy {
    let mut report = UnitAccuracy {
        n: rows.len(),
        ..UnitAccuracy::default()
    };
    for (p, e) in predictions.iter().zip(rows) {
        let ok = p.unit == e.unit && p.argument == e.argument;
        report.correct += usize::from(ok);
        if !ok {
            report.wrong.push(WrongPrediction {
                command: e.command.clone(),
                expected_unit: e.unit,
                expected_argument: e.argument.clone(),
                unit: p.unit,
                argument: p.argument.clone(),
                confidence: p.confidence,
            });
        }
        let entry = report.per_unit.entry(e.unit.name()).or_default();
        entry.0 += usize::from(ok);
        entry.1 += 1;
    }
    report
}

/// The model predicts every corpus row at once, and is scored on them.
pub fn unit_accuracy(
    predictor: &Predictor,
    rows: &[DroneExample],
) -> Result<UnitAccuracy, candle_core::Error> {
    let tokens: Vec<Vec<String>> = rows.iter().map(|e| tokenize(&e.command)).collect();
    let predictions = predictor.predict_batch(&tokens)?;
    Ok(score_predictions(rows, &predictions))
}

/// A corpus label as steps: `photo_in_drone_agent_in_room red_blue` is `photo red ; room blue`.
pub fn corpus_steps(e: &DroneExample) -> String {
    use CallableUnit as U;
    match e.unit {
        U::AgentInRoom => format!("room {}", e.argument),
        U::PhotoInDrone => format!("photo {}", e.argument),
        U::PhotoInDroneAgentInRoom => {
            let (b, r) = e.argument.split_once('_').unwrap_or((&e.argument, ""));
            format!("photo {b} ; room {r}")
        }
        U::TakePhoto => "take_photo".into(),
        u => format!("move {} {}", u.name(), e.argument),
    }
}

/// The `kind` a corpus file's rows are scored under: the file's name without its extension.
pub fn corpus_kind(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The corpus's world when its rows are scored as steps: the 7x7 room made 7 layers high, so
/// every count of the corpus fits.
pub fn corpus_world() -> World {
    let mut tall = World::large_room();
    tall.size.z = 7;
    tall
}

/// The corpus rows as a labelled set of commands (`command,world,kind,expected`), every row
/// in the `corpus` world under `kind`.
pub fn corpus_as_blind_csv(rows: &[DroneExample], kind: &str) -> String {
    let mut text = String::from("command,world,kind,expected\n");
    let mut writer = csv::Writer::from_writer(Vec::new());
    for e in rows {
        let expected = corpus_steps(e);
        // Writing into memory cannot fail, and every field is UTF-8.
        writer
            .write_record([e.command.as_str(), "corpus", kind, expected.as_str()])
            .expect("a CSV row in memory");
    }
    let bytes = writer.into_inner().expect("a CSV in memory");
    text += &String::from_utf8(bytes).expect("UTF-8 fields");
    text
}

/// The corpus rows scored like a labelled set, each in [`corpus_world`], with `answer`
/// reading every command.
pub fn evaluate_corpus_as_steps(
    rows: &[DroneExample],
    kind: &str,
    origin: &str,
    answer: &mut dyn FnMut(&str, &World) -> Answer,
) -> Result<BlindReport, BlindEvalError> {
    let text = corpus_as_blind_csv(rows, kind);
    let tall = corpus_world();
    evaluate_with(&text, origin, &mut |_| Ok(tall.clone()), answer)
}

#[cfg(test)]
mod tests;
