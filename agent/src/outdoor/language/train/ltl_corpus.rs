//! The training corpora read as *lifted sentences*: tokens in which each mention of a place is
//! one placeholder token, plus the formula over those placeholders. The CleanUp corpus's rooms
//! ("the blue room") and the lifted corpus's letters (`a`, `b`) both become placeholders, so
//! augmentation (`augment`) can put any landmark expression in their place.

use crate::ltl::{parse_prefix, Formula};
use crate::text::tokenize;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum LtlCorpusError {
    #[error("cannot read corpus {path}: {detail}")]
    Read { path: PathBuf, detail: String },
    #[error("{path} lacks the column {column:?}")]
    MissingColumn { path: PathBuf, column: &'static str },
}

/// A token of a lifted sentence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    Word(String),
    /// A mention of the formula atom of this name; `original` keeps the corpus's own words
    /// ("blue room") so augmentation may leave some of them in.
    Place {
        atom: String,
        original: Vec<String>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct LiftedSentence {
    pub pieces: Vec<Piece>,
    pub formula: Formula,
    /// Where the sentence came from (`cleanup`, or the lifted corpus's pattern type).
    pub source: String,
}

const COLOURS: [&str; 4] = ["red", "blue", "green", "yellow"];
/// Nouns that may follow a colour inside a CleanUp room mention.
const ROOM_NOUNS: [&str; 9] = [
    "room", "region", "area", "one", "zone", "square", "space", "section", "box",
];

fn read_rows(path: &Path, columns: &[&'static str]) -> Result<Vec<Vec<String>>, LtlCorpusError> {
    let read = |detail: String| LtlCorpusError::Read {
        path: path.to_path_buf(),
        detail,
    };
    let mut reader = csv::Reader::from_path(path).map_err(|e| read(e.to_string()))?;
    let headers = reader.headers().map_err(|e| read(e.to_string()))?.clone();
    let mut index = Vec::new();
    for &column in columns {
        let i = headers
            .iter()
            .position(|h| h.trim() == column)
            .ok_or_else(|| LtlCorpusError::MissingColumn {
                path: path.to_path_buf(),
                column,
            })?;
        index.push(i);
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| read(e.to_string()))?;
        rows.push(
            index
                .iter()
                .map(|&i| record.get(i).unwrap_or("").to_string())
                .collect(),
        );
    }
    Ok(rows)
}

/// The landmark-resolution study writes "go to a but avoid b" as `F ( a & ~ b )`, CleanUp as `F a & G ~ b`;
/// commands are judged against its convention, so CleanUp's form is rewritten.
fn study_convention(formula: Formula) -> Formula {
    if let Formula::And(left, right) = &formula {
        if let (Formula::Finally(goal), Formula::Globally(avoid)) = (&**left, &**right) {
            if let Formula::Not(avoided) = &**avoid {
                return Formula::Finally(Box::new(Formula::And(
                    goal.clone(),
                    Box::new(Formula::Not(avoided.clone())),
                )));
            }
        }
    }
    formula
}

/// CleanUp commands whose every room mention can be found. Rows with disjunctions ("the red
/// or the yellow room"), where one phrase names two rooms, are left out.
pub fn read_cleanup(path: &Path) -> Result<Vec<LiftedSentence>, LtlCorpusError> {
    let mut out = Vec::new();
    for row in read_rows(path, &["Language Command", "LTL Formula"])? {
        let Ok(formula) = parse_prefix(&row[1]) else {
            continue;
        };
        if row[1].contains('|') {
            continue;
        }
        let tokens = tokenize(&row[0]);
        let mut pieces = Vec::new();
        let mut i = 0;
        while i < tokens.len() {
            if COLOURS.contains(&tokens[i].as_str()) {
                // "green rectangular room": a room noun within two words closes the mention.
                let end = tokens
                    .iter()
                    .enumerate()
                    .take(i + 3)
                    .skip(i + 1)
                    .find(|(_, t)| ROOM_NOUNS.contains(&t.as_str()))
                    .map_or(i + 1, |(j, _)| j + 1);
                pieces.push(Piece::Place {
                    atom: format!("{}_room", tokens[i]),
                    original: tokens[i..end].to_vec(),
                });
                i = end;
            } else {
                pieces.push(Piece::Word(tokens[i].clone()));
                i += 1;
            }
        }
        let mentioned: std::collections::BTreeSet<String> = pieces
            .iter()
            .filter_map(|p| match p {
                Piece::Place { atom, .. } => Some(atom.clone()),
                _ => None,
            })
            .collect();
        // A sentence that mentions a room its formula lacks (or the reverse) would teach the
        // tagger wrong spans.
        if mentioned != formula.atoms() {
            continue;
        }
        out.push(LiftedSentence {
            pieces,
            formula: study_convention(formula),
            source: "cleanup".into(),
        });
    }
    Ok(out)
}

/// The lifted corpus: every token equal to one of the row's proposition letters is a mention.
pub fn read_lifted(path: &Path) -> Result<Vec<LiftedSentence>, LtlCorpusError> {
    let mut out = Vec::new();
    for row in read_rows(path, &["pattern_type", "props", "utterance", "ltl_formula"])? {
        let Ok(formula) = parse_prefix(&row[3]) else {
            continue;
        };
        let atoms = formula.atoms();
        let pieces: Vec<Piece> = tokenize(&row[2])
            .into_iter()
            .map(|t| {
                if atoms.contains(&t) {
                    Piece::Place {
                        atom: t.clone(),
                        original: vec![t],
                    }
                } else {
                    Piece::Word(t)
                }
            })
            .collect();
        let mentioned = pieces
            .iter()
            .filter(|p| matches!(p, Piece::Place { .. }))
            .count();
        if mentioned == 0 {
            continue;
        }
        out.push(LiftedSentence {
            pieces,
            formula,
            source: row[0].trim().to_string(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cleanup_avoidance_follows_the_study() {
        let f = parse_prefix("& F blue_room G ! red_room").unwrap();
        assert_eq!(
            study_convention(f).to_string(),
            "F (blue_room & ~ red_room)"
        );
        let seq = parse_prefix("F & blue_room F green_room").unwrap();
        assert_eq!(study_convention(seq.clone()), seq);
    }
}
