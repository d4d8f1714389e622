//! Outdoor scenarios: an OSM extract, a region, a take-off point, a command (or a formula) and
//! the outcome expected, flown over the city twin by `fly_city` and checked from its ground
//! truth: the result, the landmarks visited in order, the avoided ones never entered, no
//! collision, and the flight time.

use super::ScenarioError;
use aerie_agent::outdoor::map::Region;
use aerie_agent::outdoor::planner::streets::StreetConfig;
use aerie_sim::scene::city::CachePolicy;
use aerie_sim::verbs::fly_city::{
    fly_city, CameraFn, CityFlight, CityFlyError, CityFlyRequest, CityTask, GroundOutdoorFn,
};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutdoorScenario {
    /// The extract, relative to the scenario file.
    pub osm: PathBuf,
    /// `(center: (lat, lon), half_size_m: M)`; default: around the start and the landmarks.
    #[serde(default)]
    pub region: Option<RegionSpec>,
    /// Take-off point, `(lat, lon)`.
    pub from: (f64, f64),
    /// A command in plain language, or (`ltl`) a formula over landmark atoms: one of the two.
    #[serde(default)]
    pub command: Option<String>,
    #[serde(default)]
    pub ltl: Option<String>,
    #[serde(default)]
    pub cruise_alt_m: Option<f64>,
    #[serde(default)]
    pub seed: u64,
    pub expect: OutdoorExpect,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    pub center: (f64, f64),
    pub half_size_m: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutdoorExpect {
    pub outcome: OutdoorOutcome,
    /// The grounded formula, as printed.
    #[serde(default)]
    pub formula: Option<String>,
    /// Landmarks the trajectory must reach, in this order (by name).
    #[serde(default)]
    pub visits: Vec<String>,
    /// Simulated seconds the flight may take (a flown scenario must give it).
    #[serde(default)]
    pub max_flight_time_s: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub enum OutdoorOutcome {
    Success,
    /// Flown, and failed with a result mentioning this text.
    Failure(String),
    /// Refused before anything flew (bad input, an ungroundable command, an unreachable
    /// landmark), with an error mentioning this text.
    Refused(String),
}

impl OutdoorScenario {
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.into(),
            source,
        })?;
        ron::from_str(&text).map_err(|source| ScenarioError::Parse {
            path: path.into(),
            source: Box::new(source),
        })
    }

    /// The request `path`'s scenario makes (its extract found beside the file).
    pub fn request(&self, path: &Path, cache: CachePolicy) -> Result<CityFlyRequest, String> {
        let task = match (&self.command, &self.ltl) {
            (Some(c), None) => CityTask::Command(c.clone()),
            (None, Some(f)) => CityTask::Formula(f.clone()),
            _ => return Err("give exactly one of `command` and `ltl`".into()),
        };
        Ok(CityFlyRequest {
            osm: path.parent().unwrap_or(Path::new(".")).join(&self.osm),
            region: self
                .region
                .map(|r| Region::square([r.center.0, r.center.1], r.half_size_m)),
            from: [self.from.0, self.from.1],
            task,
            street: StreetConfig {
                cruise_alt_m: self
                    .cruise_alt_m
                    .unwrap_or(StreetConfig::default().cruise_alt_m),
                ..StreetConfig::default()
            },
            seed: self.seed,
            cache,
            progress: false,
        })
    }
}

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
