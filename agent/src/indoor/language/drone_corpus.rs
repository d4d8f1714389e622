//! The drone corpus format: CSV without a header, columns `unit argument` and `command`.

use crate::indoor::CallableUnit;
use std::path::Path;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DroneExample {
    pub unit: CallableUnit,
    pub argument: String,
    pub command: String,
}

#[derive(Debug, thiserror::Error)]
pub enum DroneCorpusError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} line {line}: {problem}")]
    BadRow {
        path: String,
        line: u64,
        problem: String,
    },
    #[error("{path} has no rows")]
    Empty { path: String },
}

/// Reads every row of a corpus file; the first malformed row is an error naming its line.
pub fn read_corpus(path: &Path) -> Result<Vec<DroneExample>, DroneCorpusError> {
    let text = std::fs::read_to_string(path).map_err(|source| DroneCorpusError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_corpus(&text, &path.display().to_string())
}

pub fn parse_corpus(text: &str, origin: &str) -> Result<Vec<DroneExample>, DroneCorpusError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut examples = Vec::new();
    for record in reader.records() {
        let bad = |line: u64, problem: String| DroneCorpusError::BadRow {
            path: origin.to_string(),
            line,
            problem,
        };
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            bad(line, e.to_string())
        })?;
        let line = record.position().map_or(0, |p| p.line());
        if record.len() != 2 {
            return Err(bad(
                line,
                format!(
                    "expected 2 columns (`unit argument`, `command`), found {}",
                    record.len()
                ),
            ));
        }
        let label: Vec<&str> = record[0].split_whitespace().collect();
        let [unit, argument] = label[..] else {
            return Err(bad(
                line,
                format!("first column {:?} must be `unit argument`", &record[0]),
            ));
        };
        let unit = CallableUnit::from_name(unit).ok_or_else(|| {
            let known: Vec<&str> = CallableUnit::ALL.iter().map(|u| u.name()).collect();
            bad(
                line,
                format!(
                    "unknown callable unit {unit:?} (known: {})",
                    known.join(", ")
                ),
            )
        })?;
        if !unit.accepts(argument) {
            return Err(bad(
                line,
                format!("argument {argument:?} does not fit callable unit {unit}"),
            ));
        }
        let command = record[1].trim();
        if command.is_empty() {
            return Err(bad(line, "the command column is empty".to_string()));
        }
        examples.push(DroneExample {
            unit,
            argument: argument.to_string(),
            command: command.to_string(),
        });
    }
    if examples.is_empty() {
        return Err(DroneCorpusError::Empty {
            path: origin.to_string(),
        });
    }
    Ok(examples)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_quoted_commands() {
        let rows = parse_corpus(
            "agent_in_room red,\"go to the red room , now\"\nup 2,fly up 2\n",
            "t.csv",
        )
        .unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].unit, CallableUnit::AgentInRoom);
        assert_eq!(rows[0].command, "go to the red room , now");
        assert_eq!(rows[1].argument, "2");
    }

    #[test]
    fn wrong_shape_rows_name_their_line() {
        let err = parse_corpus("up 2,fly up\nup 3,fly,up\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            "t.csv line 2: expected 2 columns (`unit argument`, `command`), found 3"
        );
        let err = parse_corpus("fly 2,go\n", "t.csv").unwrap_err().to_string();
        assert!(err.contains("unknown callable unit \"fly\""), "{err}");
        let err = parse_corpus("up,go\n", "t.csv").unwrap_err().to_string();
        assert!(err.contains("must be `unit argument`"), "{err}");
        let err = parse_corpus("up red,go\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(err.contains("does not fit"), "{err}");
    }
}
