use super::super::read_eval_csv;
use super::*;
use crate::outdoor::language::translate::TranslatorKind;
use std::path::Path;

#[test]
fn the_grid_spans_weights_baselines_and_thresholds() {
    let grid = calibration_grid();
    assert_eq!(grid.len(), 3 * 5 * 3);
    assert_eq!(
        (
            grid[0].joint_weight,
            grid[0].span_baseline,
            grid[0].threshold
        ),
        (2.0, 0.0, Some(0.3))
    );
    assert!(grid.iter().all(|s| s.tie_margin == JOINT.tie_margin));
}

#[test]
fn rows_that_cannot_be_grounded_fail_under_every_setting() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let translator = Translator::load(
        TranslatorKind::Tagger,
        &TranslatorKind::Tagger.default_dir(&root),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("tuning.csv");
    std::fs::write(
        &csv,
        "nl_command,ltl,map_name\n\
         broken,F ( a &,monaco\n\
         go to the park,F ( park ),atlantis\n\
         go to the casino,F ( casino ),monaco\n",
    )
    .unwrap();
    let data = read_eval_csv(&csv).unwrap();
    let mut maps = MapCache::new(&root.join("maps/landmarks"), None, None);
    let report = calibration_report(
        &data,
        &translator,
        "tagger",
        ResolverKind::Lexical,
        &mut maps,
    );
    assert_eq!(report.rows.len(), calibration_grid().len());
    for (_, t) in &report.rows {
        assert_eq!(t.n, 3);
        // Only the casino row can be right or refused.
        assert!(t.correct + t.refused <= 1, "{t:?}");
    }
    assert!(report
        .render()
        .starts_with("== calibration: model tagger / resolver lexical ==\n  weight 2.0 baseline 0.00 threshold 0.30: correct "));
}

#[test]
fn a_setting_without_a_threshold_prints_the_resolvers_own() {
    let report = CalibrationReport {
        model: "minilm",
        resolver: ResolverKind::Hybrid,
        rows: vec![(
            JOINT,
            CalibrationTally {
                correct: 3,
                refused: 1,
                n: 4,
            },
        )],
    };
    assert_eq!(
        report.render(),
        "== calibration: model minilm / resolver hybrid ==\n  \
         weight 4.0 baseline 0.50 threshold 0.35: correct 3/4 = 0.7500, refused 1\n"
    );
}
