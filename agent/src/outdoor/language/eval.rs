//! The evaluation contract: a CSV with header `nl_command,ltl,map_name`, maps in
//! `DIR/<map key>.json`, a row correct when the grounded formula equals the reference after
//! both are parsed, atoms normalised (case, whitespace, apostrophes) and `&`/`|` operands
//! sorted. Failures are split as in the landmark-resolution study's error analysis: wrong structure (the formula's
//! skeleton differs) vs wrong landmark (same skeleton, another place), plus refused (the
//! model or resolver gave no formula) and unreadable.
//!
//! Every row counts: a row that cannot be read (bad CSV, a reference formula that does not
//! parse, a map that is missing or unreadable) is a failure, listed with its line and
//! reason, and is in `n`. The final figure is [`Report::accuracy_line`]:
//! `accuracy: 660/1540 = 0.4286 (n=1540)`.
//!
//! Beside the contract: `breakdown`, the report `eval landmarks` prints for each model and
//! resolver (failures per shape, refusals by kind); `calibration`, the joint grounder's
//! constants on a tuning set; `validation`, a translation model on held-out training
//! sentences.

pub mod breakdown;
pub mod calibration;
pub mod validation;

pub use calibration::{calibrate, CalibrationTally};

use crate::ltl::{parse, Formula};
use crate::outdoor::language::encoder::embed::SentenceEncoder;
use crate::outdoor::language::ground::{ground, OutdoorGroundingError};
use crate::outdoor::language::names::landmark_map::{map_key, LandmarkMap, LandmarkMapError};
use crate::outdoor::language::resolve::index::{IndexError, LandmarkIndex};
use crate::outdoor::language::resolve::{ResolveError, ResolverKind};
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::translate::Translator;
use crate::text::atom_name;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error("cannot read {path}: {detail}")]
    Read { path: PathBuf, detail: String },
    #[error("{path}: the header must be nl_command,ltl,map_name (found {found})")]
    Header { path: PathBuf, found: String },
}

/// One row of an evaluation file.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalRow {
    pub line: usize,
    pub command: String,
    pub reference: Formula,
    pub map_key: String,
}

/// Rows read, and those that could not be (line, reason).
#[derive(Debug, Clone, Default)]
pub struct EvalData {
    pub rows: Vec<EvalRow>,
    pub unreadable: Vec<(usize, String)>,
}

pub fn read_eval_csv(path: &Path) -> Result<EvalData, EvalError> {
    let read = |detail: String| EvalError::Read {
        path: path.to_path_buf(),
        detail,
    };
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| read(e.to_string()))?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| read(e.to_string()))?
        .iter()
        .map(|h| h.trim().trim_start_matches('\u{feff}').to_string())
        .collect();
    if headers != ["nl_command", "ltl", "map_name"] {
        return Err(EvalError::Header {
            path: path.to_path_buf(),
            found: headers.join(","),
        });
    }
    let mut data = EvalData::default();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                data.unreadable.push((line, e.to_string()));
                continue;
            }
        };
        if record.len() != 3 {
            data.unreadable
                .push((line, format!("{} fields, expected 3", record.len())));
            continue;
        }
        let reference = match parse(record[1].trim()) {
            Ok(f) => f,
            Err(e) => {
                data.unreadable
                    .push((line, format!("reference formula: {e}")));
                continue;
            }
        };
        if record[0].trim().is_empty() || record[2].trim().is_empty() {
            data.unreadable
                .push((line, "empty command or map name".into()));
            continue;
        }
        data.rows.push(EvalRow {
            line,
            command: record[0].to_string(),
            reference,
            map_key: map_key(&record[2]),
        });
    }
    Ok(data)
}

/// Atoms normalised, `&` and `|` chains flattened and sorted, so equal formulas compare equal.
pub fn canonical(formula: &Formula) -> Formula {
    use Formula::*;
    fn chain(f: &Formula, is_and: bool, out: &mut Vec<Formula>) {
        match (f, is_and) {
            (And(a, b), true) | (Or(a, b), false) => {
                chain(a, is_and, out);
                chain(b, is_and, out);
            }
            _ => out.push(canonical(f)),
        }
    }
    let b = |f: &Formula| Box::new(canonical(f));
    match formula {
        True | False => formula.clone(),
        Atom(a) => Atom(atom_name(a)),
        And(..) | Or(..) => {
            let is_and = matches!(formula, And(..));
            let mut operands = Vec::new();
            chain(formula, is_and, &mut operands);
            operands.sort();
            operands.dedup();
            let mut it = operands.into_iter();
            let first = it.next().expect("a chain has operands");
            it.fold(first, |acc, x| {
                if is_and {
                    And(Box::new(acc), Box::new(x))
                } else {
                    Or(Box::new(acc), Box::new(x))
                }
            })
        }
        Not(a) => Not(b(a)),
        Next(a) => Next(b(a)),
        Finally(a) => Finally(b(a)),
        Globally(a) => Globally(b(a)),
        Implies(x, y) => Implies(b(x), b(y)),
        Iff(x, y) => Iff(b(x), b(y)),
        Until(x, y) => Until(b(x), b(y)),
        WeakUntil(x, y) => WeakUntil(b(x), b(y)),
        Release(x, y) => Release(b(x), b(y)),
        StrongRelease(x, y) => StrongRelease(b(x), b(y)),
    }
}

/// The formula with atoms renamed `a`, `b`, ... by first appearance: its shape.
pub fn shape(formula: &Formula) -> String {
    let mut names: Vec<String> = Vec::new();
    formula
        .map_atoms(&mut |a| {
            let i = names.iter().position(|n| n == a).unwrap_or_else(|| {
                names.push(a.to_string());
                names.len() - 1
            });
            crate::outdoor::language::lifted::SLOTS
                .get(i)
                .map_or("z".into(), |s| s.to_string())
        })
        .to_string()
}

/// Every atom made the same, so only operators and nesting are compared.
fn skeleton(formula: &Formula) -> Formula {
    canonical(&formula.map_atoms(&mut |_| "x".into()))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    Correct,
    WrongStructure,
    WrongLandmark,
    NoExpression,
    NoGoodMatch,
    MissingMap,
    OtherError,
    /// The row itself: bad CSV, or a reference formula that does not parse.
    Unreadable,
}

/// The failure breakdown the outcomes fall into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Category {
    Correct,
    WrongStructure,
    WrongLandmark,
    /// The model or the resolver gave no formula.
    Refused,
    /// The row, its reference or its map could not be read.
    Unreadable,
}

impl Category {
    pub fn label(self) -> &'static str {
        match self {
            Category::Correct => "correct",
            Category::WrongStructure => "wrong structure",
            Category::WrongLandmark => "wrong landmark",
            Category::Refused => "refused",
            Category::Unreadable => "unreadable",
        }
    }
}

impl Outcome {
    pub fn category(self) -> Category {
        match self {
            Outcome::Correct => Category::Correct,
            Outcome::WrongStructure => Category::WrongStructure,
            Outcome::WrongLandmark => Category::WrongLandmark,
            Outcome::NoExpression | Outcome::NoGoodMatch | Outcome::OtherError => Category::Refused,
            Outcome::MissingMap | Outcome::Unreadable => Category::Unreadable,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Outcome::Correct => "correct",
            Outcome::WrongStructure => "wrong structure",
            Outcome::WrongLandmark => "wrong landmark (structure right)",
            Outcome::NoExpression => "no referring expression found",
            Outcome::NoGoodMatch => "expression matched nothing well",
            Outcome::MissingMap => "map file missing or unreadable",
            Outcome::OtherError => "other error",
            Outcome::Unreadable => "row unreadable (CSV or reference formula)",
        }
    }
}

/// Judges one grounding result against its reference.
pub fn judge(result: &Result<Formula, OutdoorGroundingError>, reference: &Formula) -> Outcome {
    match result {
        Ok(f) if canonical(f) == canonical(reference) => Outcome::Correct,
        Ok(f) if skeleton(f) == skeleton(reference) => Outcome::WrongLandmark,
        Ok(_) => Outcome::WrongStructure,
        Err(OutdoorGroundingError::Translation(LtlModelError::NoExpression)) => {
            Outcome::NoExpression
        }
        Err(OutdoorGroundingError::Resolution(ResolveError::NoGoodMatch { .. })) => {
            Outcome::NoGoodMatch
        }
        Err(_) => Outcome::OtherError,
    }
}

/// Shape under which rows without a readable reference are counted.
pub const UNREADABLE_SHAPE: &str = "(unreadable)";

/// Counts of outcomes, overall and per reference shape. `n` is every data row of the file.
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub outcomes: BTreeMap<Outcome, usize>,
    pub per_shape: BTreeMap<String, (usize, usize)>,
    pub n: usize,
    pub map_errors: BTreeMap<String, String>,
    /// Rows that could not be judged (line, reason), in line order: unreadable rows and
    /// rows whose map is missing.
    pub unreadable: Vec<(usize, String)>,
    /// Per map key: how many landmark names were merged as one place, and how many renamed
    /// apart, because they were one formula atom (`names::landmark_map::Reconciled`).
    pub reconciled: BTreeMap<String, (usize, usize)>,
}

impl Report {
    pub fn correct(&self) -> usize {
        self.outcomes.get(&Outcome::Correct).copied().unwrap_or(0)
    }

    /// Correct over every row, unreadable ones included.
    pub fn accuracy(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.correct() as f64 / self.n as f64
        }
    }

    /// The one line the evaluation ends with: `accuracy: 660/1540 = 0.4286 (n=1540)`.
    pub fn accuracy_line(&self) -> String {
        format!(
            "accuracy: {}/{} = {:.4} (n={})",
            self.correct(),
            self.n,
            self.accuracy(),
            self.n
        )
    }

    /// Rows per failure category (correct included).
    pub fn categories(&self) -> BTreeMap<Category, usize> {
        let mut out = BTreeMap::new();
        for (outcome, count) in &self.outcomes {
            *out.entry(outcome.category()).or_default() += count;
        }
        out
    }

    fn add(&mut self, outcome: Outcome, shape: String) {
        *self.outcomes.entry(outcome).or_default() += 1;
        let entry = self.per_shape.entry(shape).or_default();
        entry.1 += 1;
        if outcome == Outcome::Correct {
            entry.0 += 1;
        }
        self.n += 1;
    }
}

/// Indexed maps of a directory, loaded on first use; a map that fails is remembered as failed.
pub struct MapCache<'a> {
    dir: PathBuf,
    encoder: Option<&'a SentenceEncoder>,
    cache_dir: Option<PathBuf>,
    maps: BTreeMap<String, Result<LandmarkIndex, String>>,
}

impl<'a> MapCache<'a> {
    pub fn new(
        dir: &Path,
        encoder: Option<&'a SentenceEncoder>,
        cache_dir: Option<PathBuf>,
    ) -> Self {
        Self {
            dir: dir.to_path_buf(),
            encoder,
            cache_dir,
            maps: BTreeMap::new(),
        }
    }

    /// Per loaded map: names merged as one place and names renamed apart.
    pub fn reconciled(&self) -> BTreeMap<String, (usize, usize)> {
        self.maps
            .iter()
            .filter_map(|(key, index)| {
                let r = &index.as_ref().ok()?.map.reconciled;
                (!r.merged.is_empty() || !r.renamed.is_empty())
                    .then(|| (key.clone(), (r.merged.len(), r.renamed.len())))
            })
            .collect()
    }

    pub fn get(&mut self, key: &str) -> &Result<LandmarkIndex, String> {
        if !self.maps.contains_key(key) {
            let path = self.dir.join(format!("{key}.json"));
            let built = LandmarkMap::load(&path)
                .map_err(|e: LandmarkMapError| e.to_string())
                .and_then(|m| {
                    LandmarkIndex::build(m, self.encoder, self.cache_dir.as_deref())
                        .map_err(|e: IndexError| e.to_string())
                });
            self.maps.insert(key.to_string(), built);
        }
        &self.maps[key]
    }
}

/// What became of one readable row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RowJudged {
    Judged(Outcome),
    /// Its map could not be loaded.
    NoMap {
        key: String,
        reason: String,
    },
}

/// Tallies every row of `data`: the unreadable ones as failures, the others as `judge_row`
/// says. `n` is all of them.
pub fn tally(data: &EvalData, mut judge_row: impl FnMut(&EvalRow) -> RowJudged) -> Report {
    let mut report = Report::default();
    for (line, why) in &data.unreadable {
        report.add(Outcome::Unreadable, UNREADABLE_SHAPE.to_string());
        report.unreadable.push((*line, why.clone()));
    }
    for row in &data.rows {
        let shape = shape(&row.reference);
        match judge_row(row) {
            RowJudged::Judged(outcome) => report.add(outcome, shape),
            RowJudged::NoMap { key, reason } => {
                report
                    .unreadable
                    .push((row.line, format!("map {key}: {reason}")));
                report.map_errors.insert(key, reason);
                report.add(Outcome::MissingMap, shape);
            }
        }
    }
    report.unreadable.sort();
    report
}

/// Grounds every row with one model and resolver and tallies the outcomes. `each` sees
/// every judged row's outcome (for listing failures).
pub fn evaluate(
    data: &EvalData,
    translator: &Translator,
    resolver: ResolverKind,
    maps: &mut MapCache,
    mut each: impl FnMut(&EvalRow, Outcome, &Result<Formula, OutdoorGroundingError>),
) -> Report {
    let mut report = tally(data, |row| {
        let encoder = maps.encoder;
        let index = match maps.get(&row.map_key) {
            Ok(index) => index,
            Err(e) => {
                return RowJudged::NoMap {
                    key: row.map_key.clone(),
                    reason: e.clone(),
                }
            }
        };
        // A landmark renamed apart is judged by the atom its name had: the reference was
        // written against the map as it came.
        let reconciled = &index.map.reconciled;
        let result = ground(translator, resolver, index, encoder, &row.command)
            .map(|g| g.grounded.map_atoms(&mut |a| reconciled.original_atom(a)));
        let outcome = judge(&result, &row.reference);
        each(row, outcome, &result);
        RowJudged::Judged(outcome)
    });
    report.reconciled = maps.reconciled();
    report
}

/// One `nl_command,ltl,map_name` row, every field quoted (RFC 4180): a command holds commas,
/// and so may an atom (`neves_&_filha,_lda`).
pub fn csv_row(command: &str, formula: &str, map_name: &str) -> String {
    let quoted = |f: &str| format!("\"{}\"", f.replace('"', "\"\""));
    format!(
        "{},{},{}\n",
        quoted(command),
        quoted(formula),
        quoted(map_name)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse_infix;

    #[test]
    fn written_rows_read_back_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rows.csv");
        let command = "drop by \"the\" neves filha, then the jazz";
        let formula = "F (neves_&_filha,_lda & F jazz_story)";
        let text = format!(
            "nl_command,ltl,map_name\n{}",
            csv_row(command, formula, "porto-centre")
        );
        std::fs::write(&path, text).unwrap();
        let data = read_eval_csv(&path).unwrap();
        assert!(data.unreadable.is_empty(), "{:?}", data.unreadable);
        assert_eq!(data.rows[0].command, command);
        assert_eq!(data.rows[0].reference.to_string(), formula);
    }

    #[test]
    fn conjunctions_commute_and_atoms_fold() {
        let a = parse_infix("F ( cvs & ~ red_bridge )").unwrap();
        let b = parse_infix("F ( ~ Red_Bridge & CVS )").unwrap();
        assert_eq!(canonical(&a), canonical(&b));
        let c = parse_infix("F ( cvs & F ( red_bridge ) )").unwrap();
        assert_ne!(canonical(&a), canonical(&c));
    }

    #[test]
    fn shapes_rename_atoms_by_appearance() {
        let f = parse_infix("F ( cvs & F ( red_bridge ) )").unwrap();
        assert_eq!(shape(&f), "F (a & F b)");
    }

    #[test]
    fn a_wrong_place_is_told_from_a_wrong_structure() {
        let reference = parse_infix("F ( cvs & ~ red_bridge )").unwrap();
        let swapped = Ok(parse_infix("F ( cvs & ~ city_hall )").unwrap());
        let sequenced = Ok(parse_infix("F ( cvs & F red_bridge )").unwrap());
        assert_eq!(judge(&swapped, &reference), Outcome::WrongLandmark);
        assert_eq!(judge(&sequenced, &reference), Outcome::WrongStructure);
        assert_eq!(judge(&Ok(reference.clone()), &reference), Outcome::Correct);
    }

    #[test]
    fn every_row_counts_and_the_accuracy_line_is_pinned() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("eval.csv");
        std::fs::write(
            &csv,
            "nl_command,ltl,map_name\n\
             go to the library,F ( central_library_(main) ),Boston\n\
             go to sushi,F ( sushi&ramen & ~ b.b._king's ),Boston\n\
             broken,F ( a &,Boston\n\
             half an atom,F ( central_library_(main ),Boston\n\
             too,many,fields,here\n\
             no map,F cvs,Atlantis\n\
             wrong,F cvs,Boston\n",
        )
        .unwrap();
        let data = read_eval_csv(&csv).unwrap();
        assert_eq!(data.rows.len(), 4);
        let lines: Vec<usize> = data.unreadable.iter().map(|(l, _)| *l).collect();
        assert_eq!(lines, [4, 5, 6]);
        assert!(
            data.unreadable[1].1.contains("unbalanced"),
            "{:?}",
            data.unreadable
        );
        // The corpus's atoms read as whole atoms.
        assert_eq!(
            data.rows[1]
                .reference
                .atoms()
                .into_iter()
                .collect::<Vec<_>>(),
            ["b.b._king's", "sushi&ramen"]
        );
        let report = tally(&data, |row| match row.map_key.as_str() {
            "atlantis" => RowJudged::NoMap {
                key: row.map_key.clone(),
                reason: "no such file".into(),
            },
            _ if row.command == "wrong" => RowJudged::Judged(Outcome::WrongLandmark),
            _ => RowJudged::Judged(Outcome::Correct),
        });
        assert_eq!(report.n, 7, "every data row counts");
        assert_eq!(report.accuracy_line(), "accuracy: 2/7 = 0.2857 (n=7)");
        let lines: Vec<usize> = report.unreadable.iter().map(|(l, _)| *l).collect();
        assert_eq!(lines, [4, 5, 6, 7]);
        assert!(report.unreadable[3]
            .1
            .contains("map atlantis: no such file"));
        let cats = report.categories();
        assert_eq!(cats[&Category::Correct], 2);
        assert_eq!(cats[&Category::WrongLandmark], 1);
        assert_eq!(cats[&Category::Unreadable], 4);
        assert_eq!(report.per_shape[UNREADABLE_SHAPE], (0, 3));
        assert_eq!(report.per_shape["F a"], (1, 3));
    }

    #[test]
    fn an_empty_file_reads_as_no_accuracy_not_a_division_by_zero() {
        assert_eq!(
            Report::default().accuracy_line(),
            "accuracy: 0/0 = 0.0000 (n=0)"
        );
    }
}
