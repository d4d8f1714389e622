//! The scenario suite: a scenario file names a world, a start cell, a command, a seed and the
//! outcome expected; `run` flies it in the twin (offscreen) and `check` compares what the
//! twin's ground truth and rendered photos say with what was expected. The file format is
//! `aerie_sim::scenario`'s, which the desktop app reads too.

pub mod outdoor;

use aerie_agent::indoor::world::World;
use aerie_sim::render::photo;
use aerie_sim::render::RenderConfig;
use aerie_sim::verbs::fly::{fly, Flight, FlyRequest, GroundFn, Localisation};
use aerie_sim::verbs::localisation::LocaliserChoice;
use std::path::{Path, PathBuf};

pub use aerie_sim::scenario::{Expect, Outcome, Scenario, ScenarioError};

/// The estimate counts as recovered within this distance of the truth.
pub const RECOVERED_WITHIN_M: f64 = 0.05;

/// Seconds from `since_s` until the estimate is first within [`RECOVERED_WITHIN_M`] of the
/// ground truth again, or `None` if it never is.
pub fn recovery_time_s(flight: &Flight, since_s: f64) -> Option<f64> {
    let truth = &flight.trajectory;
    flight
        .estimates
        .iter()
        .filter(|e| e.t > since_s)
        .find(|e| {
            let after = truth.partition_point(|r| r.t <= e.t + 1e-9);
            after
                .checked_sub(1)
                .and_then(|i| truth.get(i))
                .is_some_and(|r| (e.x - r.x).hypot(e.y - r.y) < RECOVERED_WITHIN_M)
        })
        .map(|e| e.t - since_s)
}

/// The repository's `scenarios/` directory.
pub fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

/// Every `.ron` file in a directory, sorted by name.
pub fn scenario_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    files.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    files.sort();
    Ok(files)
}

/// Flies a scenario with the onboard camera on, localised as the scenario says.
pub fn run(scenario: &Scenario, world: World, ground: GroundFn<'_>) -> Flight {
    run_localised(scenario, world, ground, scenario.localisation.localiser)
}

/// Flies a scenario with the onboard camera on, on the localiser given (the suite flies every
/// scenario both ways).
pub fn run_localised(
    scenario: &Scenario,
    world: World,
    ground: GroundFn<'_>,
    localiser: LocaliserChoice,
) -> Flight {
    let req = FlyRequest {
        world,
        start: scenario.start,
        command: scenario.command.clone(),
        seed: scenario.seed,
        camera: Some(RenderConfig::default()),
        localisation: Localisation {
            localiser,
            ..scenario.localisation.clone()
        },
    };
    fly(&req, ground)
}

/// Every way the flight differs from the expectation (empty when it matches).
pub fn check(scenario: &Scenario, world: &World, flight: &Flight) -> Vec<String> {
    let e = &scenario.expect;
    let s = &flight.summary;
    let mut problems = Vec::new();
    match (&e.outcome, &s.result) {
        (Outcome::Success, Err(why)) => problems.push(format!("expected success, got: {why}")),
        (Outcome::Failure(text), Ok(())) => problems.push(format!(
            "expected a failure mentioning {text:?}, got success"
        )),
        (Outcome::Failure(text), Err(why)) if !why.contains(text.as_str()) => problems.push(
            format!("expected a failure mentioning {text:?}, got: {why}"),
        ),
        _ => {}
    }
    // Where the drone ended is read from the twin's trajectory, not from the plan.
    if let Some(room) = &e.final_room {
        if s.final_room.as_ref() != Some(room) {
            problems.push(format!("ended in room {:?}, not {room}", s.final_room));
        }
    }
    if let Some(cell) = e.final_cell {
        let at = world.cell_at_m(s.final_position_m);
        if at != Some(cell) {
            problems.push(format!(
                "ended in cell {at:?} at {:.2?}, not {cell}",
                s.final_position_m
            ));
        }
    }
    if let Some(colour) = &e.photographed {
        let shares: Vec<f64> = flight
            .photos
            .iter()
            .map(|p| photo::colour_share(p, colour))
            .collect();
        let shown = flight.photos.iter().zip(&shares).any(|(p, share)| {
            *share >= aerie_sim::verbs::fly::PHOTO_MIN_SHARE
                && photo::dominant_box(world, p, aerie_sim::verbs::fly::PHOTO_MIN_SHARE)
                    .is_some_and(|(i, _)| world.boxes[i].colour == *colour)
        });
        if !shown {
            problems.push(format!(
                "no photo shows the {colour} box ({} photos; {colour} pixel shares {shares:.3?})",
                flight.photos.len()
            ));
        }
    }
    if let Some(limit) = e.max_localisation_rmse_m {
        match &s.localisation {
            Some(l) if l.localisation_rmse_m <= limit => {}
            Some(l) => problems.push(format!(
                "localisation rmse {:.3} m, over the {limit} m limit",
                l.localisation_rmse_m
            )),
            None => problems.push("expected a localiser's estimate, flew on ground truth".into()),
        }
    }
    if let Some(limit) = e.recovers_within_s {
        match scenario.localisation.kidnap {
            Some(k) => match recovery_time_s(flight, k.at_s + 1e-6) {
                Some(t) if t <= limit => {}
                Some(t) => problems.push(format!(
                    "recovered from the kidnap in {t:.2} s, over {limit} s"
                )),
                None => problems.push("never recovered from the kidnap".into()),
            },
            None => problems.push("recovers_within_s needs a kidnap".into()),
        }
    }
    if s.flight_time_s > e.max_flight_time_s {
        problems.push(format!(
            "flight took {:.2} s, over the {} s limit",
            s.flight_time_s, e.max_flight_time_s
        ));
    }
    problems
}
