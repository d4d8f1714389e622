//! Flies every scenario in `scenarios/outdoor/` over its city twin (Monaco, Baltimore, a
//! hand-made walled courtyard), photographing each landmark it visits, and checks each from
//! ground truth and the photos' pixels; refusals are checked by their messages, with nothing
//! flown.

use aerie_headless_tests::outdoor::{check_outdoor, run_outdoor, OutdoorOutcome, OutdoorScenario};
use aerie_headless_tests::{scenario_files, scenarios_dir};
use aerie_sim::scene::city::CachePolicy;

#[test]
fn every_outdoor_scenario_flies_or_is_refused_as_expected() {
    let ground = aerie_sim::verbs::grounding::outdoor().expect("the shipped outdoor models load");
    let files = scenario_files(&scenarios_dir().join("outdoor")).unwrap();
    assert!(files.len() >= 10, "only {} scenarios", files.len());
    let cache = tempfile_dir();
    let mut failed = Vec::new();
    let mut shapes = std::collections::BTreeSet::new();
    for path in &files {
        let scenario = OutdoorScenario::from_file(path).unwrap();
        let outcome = run_outdoor(
            &scenario,
            path,
            &ground,
            Some(&aerie_sim::verbs::fly_city::forward_camera),
            CachePolicy::Use(cache.clone()),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if let Ok(f) = &outcome {
            // Which of the thesis's three shapes this flight was.
            let g = &f.summary.formula;
            shapes.insert(if g.contains('~') {
                "avoid"
            } else if g.matches('F').count() > 1 {
                "sequence"
            } else {
                "one place"
            });
        }
        let problems = check_outdoor(&scenario, &outcome);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        match &outcome {
            Ok(f) => eprintln!("{name}: {}", f.summary.result_line()),
            Err(e) => eprintln!("{name}: refused: {e}"),
        }
        if !problems.is_empty() {
            failed.push(format!("{name}: {}", problems.join("; ")));
        }
    }
    assert!(
        failed.is_empty(),
        "{} failed:\n{}",
        failed.len(),
        failed.join("\n")
    );
    assert_eq!(
        shapes.len(),
        3,
        "the suite flies all three shapes: {shapes:?}"
    );
    let refused = files
        .iter()
        .filter(|p| {
            matches!(
                OutdoorScenario::from_file(p).unwrap().expect.outcome,
                OutdoorOutcome::Refused(_)
            )
        })
        .count();
    assert!(
        refused >= 3,
        "refusals and an unreachable landmark are in the suite"
    );
}

#[test]
fn an_outdoor_scenario_with_an_unknown_field_is_refused_by_name() {
    let dir = tempfile_dir();
    let path = dir.join("bad.ron");
    std::fs::write(
        &path,
        r#"(osm: "x.osm.pbf", from: (0.0, 0.0), ltl: Some("F a"), altitude: 3.0, expect: (outcome: Success))"#,
    )
    .unwrap();
    let err = OutdoorScenario::from_file(&path).unwrap_err().to_string();
    assert!(err.contains("altitude"), "{err}");
}

/// A fresh folder for the city cache (the suite builds each scene once).
fn tempfile_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("aerie-outdoor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
