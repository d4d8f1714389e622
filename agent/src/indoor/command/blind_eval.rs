//! Scores a reader end to end on labelled commands (CSV with the header
//! `command,world,kind,expected`): a row is right when the grounded steps equal `expected`
//! (steps joined by ` ; `), when it asks about the thing an `ask room` / `ask box` row names,
//! or when a `refuse` row is refused. Every row counts: one that cannot be read (bad CSV, an
//! unknown world, an `expected` that is no step) is a failure, listed with its line.

use super::question::Asked;
use super::step::{steps_text, Step};
use crate::indoor::world::World;
use std::collections::BTreeMap;

pub const HEADER: [&str; 4] = ["command", "world", "kind", "expected"];

/// Whether a CSV text starts with this format's header.
pub fn has_blind_header(text: &str) -> bool {
    let first = text
        .strip_prefix('\u{feff}')
        .unwrap_or(text)
        .lines()
        .next()
        .unwrap_or("");
    let cells: Vec<&str> = first.split(',').map(str::trim).collect();
    cells == HEADER
}

#[derive(Debug, Clone, PartialEq)]
pub enum Expected {
    Steps(Vec<Step>),
    Ask(Asked),
    Refuse,
}

impl Expected {
    fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        match t {
            "refuse" => return Ok(Self::Refuse),
            "ask room" => return Ok(Self::Ask(Asked::Room)),
            "ask box" => return Ok(Self::Ask(Asked::Box)),
            _ => {}
        }
        t.split(';')
            .map(|s| s.trim().parse::<Step>().map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()
            .map(Self::Steps)
    }
}

/// What a reader made of one command.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    Steps(Vec<Step>),
    Ask(Asked, String),
    Refused(String),
}

impl Answer {
    fn text(&self) -> String {
        match self {
            Self::Steps(s) => steps_text(s),
            Self::Ask(_, q) => format!("ask: {q}"),
            Self::Refused(why) => format!("refused: {why}"),
        }
    }

    fn is_right(&self, expected: &Expected) -> bool {
        match (self, expected) {
            (Self::Steps(got), Expected::Steps(want)) => got == want,
            (Self::Ask(got, _), Expected::Ask(want)) => got == want,
            (Self::Refused(_), Expected::Refuse) => true,
            _ => false,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct RowResult {
    /// Line of the row in the file (the header is line 1).
    pub line: u64,
    pub command: String,
    pub kind: String,
    pub expected: String,
    /// What the reader answered, or why the row could not be read.
    pub got: String,
    pub correct: bool,
    pub unreadable: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct BlindReport {
    pub rows: Vec<RowResult>,
}

#[derive(Debug, thiserror::Error)]
pub enum BlindEvalError {
    #[error("{origin}: the header must be `{}`, found {found:?}", HEADER.join(","))]
    BadHeader { origin: String, found: String },
}

/// Reads every row and asks `answer` about each readable one; worlds are the built-in names
/// or world files.
pub fn evaluate(
    text: &str,
    origin: &str,
    answer: &mut dyn FnMut(&str, &World) -> Answer,
) -> Result<BlindReport, BlindEvalError> {
    evaluate_with(
        text,
        origin,
        &mut |name| World::load(name).map_err(|e| e.to_string()),
        answer,
    )
}

/// As [`evaluate`], with the worlds a row names found by `load_world`.
pub fn evaluate_with(
    text: &str,
    origin: &str,
    load_world: &mut dyn FnMut(&str) -> Result<World, String>,
    answer: &mut dyn FnMut(&str, &World) -> Answer,
) -> Result<BlindReport, BlindEvalError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if !has_blind_header(text) {
        return Err(BlindEvalError::BadHeader {
            origin: origin.to_string(),
            found: text.lines().next().unwrap_or("").to_string(),
        });
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut worlds: BTreeMap<String, Result<World, String>> = BTreeMap::new();
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        // Row i is on line i + 2 unless a quoted field spans lines; the reader knows.
        let fallback_line = i as u64 + 2;
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let line = e.position().map_or(fallback_line, |p| p.line());
                rows.push(unreadable(line, "", "", "", format!("bad CSV: {e}")));
                continue;
            }
        };
        let line = record.position().map_or(fallback_line, |p| p.line());
        let field = |k: usize| record.get(k).unwrap_or("").trim().to_string();
        let (command, world_name, kind, expected_text) = (field(0), field(1), field(2), field(3));
        if record.len() != 4 {
            rows.push(unreadable(
                line,
                &command,
                &kind,
                &expected_text,
                format!("{} fields where 4 were expected", record.len()),
            ));
            continue;
        }
        let kind = if kind.is_empty() {
            "(no kind)".into()
        } else {
            kind
        };
        let expected = match Expected::parse(&expected_text) {
            Ok(e) => e,
            Err(why) => {
                rows.push(unreadable(line, &command, &kind, &expected_text, why));
                continue;
            }
        };
        let world = worlds
            .entry(world_name.clone())
            .or_insert_with(|| load_world(&world_name));
        let world = match world {
            Ok(w) => w,
            Err(why) => {
                let why = format!("world {world_name:?}: {why}");
                rows.push(unreadable(line, &command, &kind, &expected_text, why));
                continue;
            }
        };
        let got = answer(&command, world);
        rows.push(RowResult {
            line,
            correct: got.is_right(&expected),
            got: got.text(),
            command,
            kind,
            expected: expected_text,
            unreadable: false,
        });
    }
    Ok(BlindReport { rows })
}

fn unreadable(line: u64, command: &str, kind: &str, expected: &str, why: String) -> RowResult {
    RowResult {
        line,
        command: command.to_string(),
        kind: if kind.is_empty() {
            "(unreadable)".into()
        } else {
            kind.to_string()
        },
        expected: expected.to_string(),
        got: why,
        correct: false,
        unreadable: true,
    }
}

impl BlindReport {
    pub fn correct(&self) -> usize {
        self.rows.iter().filter(|r| r.correct).count()
    }

    /// (correct, rows) per kind, in name order.
    pub fn per_kind(&self) -> BTreeMap<&str, (usize, usize)> {
        let mut m: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
        for r in &self.rows {
            let e = m.entry(r.kind.as_str()).or_default();
            e.0 += usize::from(r.correct);
            e.1 += 1;
        }
        m
    }

    /// The report as printed: per kind, the unreadable rows, the wrong ones when asked, and
    /// last `accuracy: c/n = x (n=N)` over every row.
    pub fn render(&self, show_errors: bool) -> String {
        let mut out = String::from("per kind:\n");
        for (kind, (c, n)) in self.per_kind() {
            out += &format!("  {kind:<12} {:.4} ({c}/{n})\n", ratio(c, n));
        }
        let unreadable: Vec<&RowResult> = self.rows.iter().filter(|r| r.unreadable).collect();
        if !unreadable.is_empty() {
            out += &format!(
                "unreadable rows ({}, counted as failures):\n",
                unreadable.len()
            );
            for r in unreadable {
                out += &format!("  line {}: {}\n", r.line, r.got);
            }
        }
        if show_errors {
            for r in self.rows.iter().filter(|r| !r.correct && !r.unreadable) {
                out += &format!(
                    "wrong: line {} [{}] {:?}: expected `{}`, got `{}`\n",
                    r.line, r.kind, r.command, r.expected, r.got
                );
            }
        }
        let (c, n) = (self.correct(), self.rows.len());
        out += &format!("accuracy: {c}/{n} = {:.4} (n={n})\n", ratio(c, n));
        out
    }
}

fn ratio(c: usize, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        c as f64 / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_counts_and_unreadable_rows_are_listed() {
        let text = "command,world,kind,expected\n\
                    go to the red room,indoor,single,room red\n\
                    fly up,indoor,number,move up 1\n\
                    go to the room,indoor,ask,ask room\n\
                    go to the purple room,indoor,refuse,refuse\n\
                    land,nowhere,verb,land\n\
                    take off,indoor,verb,take off\n\
                    \"unterminated,indoor,verb\n";
        let report = evaluate(text, "<fixture>", &mut |command, _world| match command {
            "go to the red room" => Answer::Steps(vec![Step::Room("red".into())]),
            "go to the room" => Answer::Ask(Asked::Room, "which room?".into()),
            "go to the purple room" => Answer::Refused("no purple room".into()),
            _ => Answer::Steps(vec![Step::Land]),
        })
        .unwrap();
        assert_eq!(report.rows.len(), 7);
        let printed = report.render(false);
        assert!(
            printed.ends_with("accuracy: 3/7 = 0.4286 (n=7)\n"),
            "{printed}"
        );
        let unreadable: Vec<u64> = report
            .rows
            .iter()
            .filter(|r| r.unreadable)
            .map(|r| r.line)
            .collect();
        assert_eq!(unreadable, [6, 7, 8], "{printed}");
        assert!(printed.contains("  single       1.0000 (1/1)"), "{printed}");
    }

    #[test]
    fn a_file_without_the_header_is_refused_by_name() {
        let err = evaluate("go up,indoor,verb,move up 1\n", "f.csv", &mut |_, _| {
            Answer::Refused(String::new())
        })
        .unwrap_err();
        assert!(
            err.to_string().starts_with("f.csv: the header must be"),
            "{err}"
        );
    }
}
