use super::super::{judge, read_eval_csv, tally, RowJudged};
use super::*;
use crate::ltl::parse;
use crate::outdoor::language::names::landmark_map::map_key;
use crate::outdoor::language::resolve::ResolveError;
use crate::outdoor::language::translate::TranslatorKind;
use std::path::Path;

fn write_rows(rows: &str) -> (tempfile::TempDir, EvalData) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("eval.csv");
    std::fs::write(&path, format!("nl_command,ltl,map_name\n{rows}")).unwrap();
    let data = read_eval_csv(&path).unwrap();
    (dir, data)
}

#[test]
fn refusals_are_counted_by_kind_and_judged_against_the_map() {
    let (_dir, data) = write_rows(
        "go to the library,F ( library ),Boston\n\
         go to cvs,F ( cvs ),Boston\n\
         go to the bank,F ( bank ),Boston\n\
         broken,F ( a &,Boston\n\
         the park then the library,F ( park & F library ),Atlantis\n\
         go to the bar,F ( bar ),Boston\n",
    );
    let mut recorder = Recorder::new(2);
    let report = tally(&data, |row| {
        if row.map_key == "atlantis" {
            return RowJudged::NoMap {
                key: row.map_key.clone(),
                reason: "no such file".into(),
            };
        }
        let result = match row.command.as_str() {
            "go to the library" => Ok(row.reference.clone()),
            "go to cvs" => Err(OutdoorGroundingError::EmptyCommand),
            "go to the bank" => Err(OutdoorGroundingError::Resolution(
                ResolveError::NoGoodMatch {
                    expression: "bank".into(),
                    best: 0.1,
                    threshold: 0.35,
                    closest: "pub".into(),
                },
            )),
            _ => Ok(parse("F pub").unwrap()),
        };
        let outcome = judge(&result, &row.reference);
        recorder.record(row, outcome, &result);
        RowJudged::Judged(outcome)
    });
    let on_boston = ["library", "bank", "pub"];
    let breakdown = recorder.finish(report, |key, atom| {
        key == map_key("Boston") && on_boston.contains(&atom)
    });
    assert_eq!(breakdown.report.n, 6);
    assert_eq!(breakdown.report.correct(), 1);
    assert_eq!(breakdown.refused, 2);
    assert_eq!(breakdown.refusal_kinds["empty"], 1);
    assert_eq!(breakdown.refusal_kinds["no good match"], 1);
    // cvs is not on the map, so refusing it was right; the bank is.
    assert_eq!(breakdown.right_to_refuse, 1);
    let lines: Vec<usize> = breakdown.failures.iter().map(|f| f.line).collect();
    assert_eq!(lines, [3, 4], "the first two failures only");
    assert_eq!(breakdown.failures[0].got, "error: the command is empty");
    let f_a = &breakdown.shape_outcomes["F a"];
    assert_eq!(f_a.values().sum::<usize>(), 4);
    assert_eq!(f_a[&Outcome::WrongLandmark], 1);
    assert_eq!(f_a[&Outcome::NoGoodMatch], 1);
    assert_eq!(f_a[&Outcome::OtherError], 1);
    let printed = breakdown.render("model m / resolver r");
    assert!(printed.starts_with("  FAIL line 3 [other error] \"go to cvs\"\n       want F cvs\n       got  error: the command is empty\n"), "{printed}");
    assert!(
        printed.contains("== model m / resolver r ==\n"),
        "{printed}"
    );
    let shape_line = format!(
        "  shape {:<28} 0.2500 (1/4)  wrong landmark (structure right): 1, \
         expression matched nothing well: 1, other error: 1\n",
        "F a"
    );
    assert!(printed.contains(&shape_line), "{printed}");
    assert!(printed.contains(
        "  refused 2 of 6 (empty 1, no good match 1); right to refuse (a reference place not on the map): 1\n"
    ), "{printed}");
    assert!(
        printed.contains("  map atlantis: no such file\n"),
        "{printed}"
    );
    assert!(
        printed.ends_with("  accuracy: 1/6 = 0.1667 (n=6)\n"),
        "{printed}"
    );
}

#[test]
fn the_shipped_tagger_is_scored_on_every_row() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let translator = Translator::load(
        TranslatorKind::Tagger,
        &TranslatorKind::Tagger.default_dir(&root),
    )
    .unwrap();
    let mut maps = MapCache::new(&root.join("maps/landmarks"), None, None);
    let (_dir, data) = write_rows(
        "go to the casino,F ( casino ),monaco\n\
         broken,F ( a &,monaco\n\
         go to the park,F ( park ),atlantis\n",
    );
    let breakdown = evaluate_breakdown(&data, &translator, ResolverKind::Lexical, &mut maps, 5);
    assert_eq!(breakdown.report.n, 3);
    let lines: Vec<usize> = breakdown
        .report
        .unreadable
        .iter()
        .map(|(l, _)| *l)
        .collect();
    assert_eq!(lines, [3, 4]);
    assert!(breakdown.report.map_errors.contains_key("atlantis"));
    // Only the row with a readable map was grounded and judged.
    let judged: usize = breakdown
        .shape_outcomes
        .values()
        .flat_map(|o| o.values())
        .sum();
    assert_eq!(judged, 1);
    assert!(breakdown.refused <= 1);
    assert!(breakdown.failures.len() <= 1);
}
