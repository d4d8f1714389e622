//! Flies every scenario in `scenarios/indoor/` offscreen and checks its outcome from the
//! twin's ground truth and the rendered photos.

use aerie_headless_tests::{
    check, run_localised, scenario_files, scenarios_dir, Outcome, Scenario,
};
use aerie_sim::verbs::localisation::LocaliserChoice;

#[test]
fn every_indoor_scenario_flies_as_expected_on_ground_truth() {
    every_scenario_flies_as_expected("indoor", Some(LocaliserChoice::Truth), 12);
}

#[test]
fn every_indoor_scenario_flies_as_expected_on_the_mcl_localiser() {
    every_scenario_flies_as_expected("indoor", Some(LocaliserChoice::Mcl), 12);
}

/// The localisation scenarios (kidnapping, a featureless patch, an unknown start) fly on the
/// localiser their files name.
#[test]
fn every_localisation_scenario_flies_as_expected() {
    every_scenario_flies_as_expected("localisation", None, 3);
}

/// Flies every scenario in `scenarios/<dir>/` on `localiser` (or the one each file names)
/// and fails listing each that did not do what it expects.
fn every_scenario_flies_as_expected(
    dir: &str,
    localiser: Option<LocaliserChoice>,
    at_least: usize,
) {
    let ground = aerie_sim::verbs::grounding::neural().expect("the shipped grounder loads");
    let files = scenario_files(&scenarios_dir().join(dir)).unwrap();
    assert!(files.len() >= at_least, "only {} scenarios", files.len());
    let mut failed = Vec::new();
    for path in &files {
        let scenario = Scenario::from_file(path).unwrap();
        let world = scenario.load_world(path).unwrap();
        let on = localiser.unwrap_or(scenario.localisation.localiser);
        let flight = run_localised(&scenario, world.clone(), &ground, on);
        let mut problems = check(&scenario, &world, &flight);
        let flew = flight.summary.plan.is_some();
        if on == LocaliserChoice::Mcl && flew && flight.summary.localisation.is_none() {
            problems.push("flew on mcl but made no estimate".into());
        }
        let name = path.file_name().unwrap().to_string_lossy();
        let localisation = flight
            .summary
            .localisation
            .map_or(String::new(), |l| format!(", {l}"));
        eprintln!(
            "{name} ({on:?}): {} in {:.1} s{localisation}{}",
            flight.summary.result_line(),
            flight.summary.flight_time_s,
            if problems.is_empty() {
                String::new()
            } else {
                format!(" — {problems:?}")
            }
        );
        if !problems.is_empty() {
            failed.push(format!("{name}: {}", problems.join("; ")));
        }
    }
    assert!(
        failed.is_empty(),
        "{} scenarios failed:\n{}",
        failed.len(),
        failed.join("\n")
    );
}

#[test]
fn the_suite_covers_photos_rooms_photo_then_room_actions_and_failures() {
    let mut photo = 0;
    let mut room = 0;
    let mut both = 0;
    let mut failures = 0;
    for path in scenario_files(&scenarios_dir().join("indoor")).unwrap() {
        let e = Scenario::from_file(&path).unwrap().expect;
        match (&e.photographed, &e.final_room) {
            (Some(_), Some(_)) => both += 1,
            (Some(_), None) => photo += 1,
            (None, Some(_)) => room += 1,
            _ => {}
        }
        failures += usize::from(matches!(e.outcome, Outcome::Failure(_)));
    }
    assert!(
        photo >= 2 && room >= 2 && both >= 2 && failures >= 1,
        "{photo} {room} {both} {failures}"
    );
}
