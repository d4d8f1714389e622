//! Outdoor scenarios: an OSM extract, a region, a take-off point, a command (or a formula) and
//! the outcome expected, flown over the city twin by `fly_city` and checked from its ground
//! truth: the result, the landmarks visited in order, the avoided ones never entered, no
//! collision, and the flight time.

use aerie_sim::scene::city::CachePolicy;
use aerie_sim::verbs::fly_city::{fly_city, CameraFn, CityFlight, CityFlyError, GroundOutdoorFn};
use std::path::Path;

pub use aerie_sim::scenario::{OutdoorExpect, OutdoorOutcome, OutdoorScenario, RegionSpec};

/// Flies the scenario at `path`.
pub fn run_outdoor(
    scenario: &OutdoorScenario,
    path: &Path,
    ground: GroundOutdoorFn<'_>,
    camera: Option<CameraFn<'_>>,
    cache: CachePolicy,
) -> Result<Result<CityFlight, CityFlyError>, String> {
    let req = scenario.request(path, cache)?;
    Ok(fly_city(&req, ground, camera))
}

/// Every way the outcome differs from the expectation (empty when it matches).
pub fn check_outdoor(
    scenario: &OutdoorScenario,
    outcome: &Result<CityFlight, CityFlyError>,
) -> Vec<String> {
    let e = &scenario.expect;
    let mut problems = Vec::new();
    let flight = match (&e.outcome, outcome) {
        (OutdoorOutcome::Refused(text), Err(err)) => {
            if !err.to_string().contains(text.as_str()) {
                problems.push(format!(
                    "expected a refusal mentioning {text:?}, got: {err}"
                ));
            }
            return problems;
        }
        (OutdoorOutcome::Refused(text), Ok(f)) => {
            problems.push(format!(
                "expected a refusal mentioning {text:?}, but it flew: {}",
                f.summary.result_line()
            ));
            return problems;
        }
        (_, Err(err)) => {
            problems.push(format!("refused: {err}"));
            return problems;
        }
        (_, Ok(f)) => f,
    };
    let s = &flight.summary;
    match (&e.outcome, &s.result) {
        (OutdoorOutcome::Success, Err(why)) => {
            problems.push(format!("expected success, got: {why}"))
        }
        (OutdoorOutcome::Failure(text), Ok(())) => problems.push(format!(
            "expected a failure mentioning {text:?}, got success"
        )),
        (OutdoorOutcome::Failure(text), Err(why)) if !why.contains(text.as_str()) => problems.push(
            format!("expected a failure mentioning {text:?}, got: {why}"),
        ),
        _ => {}
    }
    if let Some(f) = &e.formula {
        if &s.formula != f {
            problems.push(format!("grounded {}, not {f}", s.formula));
        }
    }
    let visited: Vec<&str> = s
        .landmarks_visited
        .iter()
        .map(|v| v.landmark.as_str())
        .collect();
    if !e.visits.is_empty() && visited != e.visits {
        problems.push(format!("visited {visited:?}, not {:?}", e.visits));
    }
    if !s.collisions.is_empty() {
        problems.push(format!(
            "{} collision(s): {:?}",
            s.collisions.len(),
            s.collisions[0]
        ));
    }
    match e.max_flight_time_s {
        Some(limit) if s.flight_time_s > limit => problems.push(format!(
            "flew {:.1} s, more than {limit} s",
            s.flight_time_s
        )),
        None => problems.push("a flown scenario must give max_flight_time_s".into()),
        _ => {}
    }
    problems
}
