//! Flies every scenario in `scenarios/indoor/` offscreen and checks its outcome from the
//! twin's ground truth and the rendered photos.

use aerie_headless_tests::{check, run, scenario_files, scenarios_dir, Outcome, Scenario};

#[test]
fn every_indoor_scenario_flies_as_expected() {
    let ground = aerie_sim::verbs::grounding::neural().expect("the shipped grounder loads");
    let files = scenario_files(&scenarios_dir().join("indoor")).unwrap();
    assert!(files.len() >= 12, "only {} scenarios", files.len());
    let mut failed = Vec::new();
    for path in &files {
        let scenario = Scenario::from_file(path).unwrap();
        let world = scenario.load_world(path).unwrap();
        let flight = run(&scenario, world.clone(), &ground);
        let problems = check(&scenario, &world, &flight);
        let name = path.file_name().unwrap().to_string_lossy();
        eprintln!(
            "{name}: {} in {:.1} s{}",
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
