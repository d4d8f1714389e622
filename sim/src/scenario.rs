//! Scenario files: a declarative mission and what it must come to, indoors (a world, a start
//! cell, a command) or over a city (an OSM extract, a region, a take-off point, a command or
//! a formula). The headless suite (`headless-tests`) flies and checks them; the desktop app
//! opens at one (`aerie app --scenario FILE`). Typed, with unknown fields refused.

use crate::scene::city::CachePolicy;
use crate::verbs::fly::Localisation;
use crate::verbs::fly_city::{CityFlyRequest, CityTask};
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::outdoor::map::Region;
use aerie_agent::outdoor::planner::streets::StreetConfig;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A built-in world name or a path relative to the scenario file.
    pub world: String,
    pub start: Cell,
    pub command: String,
    #[serde(default)]
    pub seed: u64,
    /// How the drone knows where it is (default: ground truth), and any kidnapping.
    #[serde(default)]
    pub localisation: Localisation,
    pub expect: Expect,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    pub outcome: Outcome,
    /// The room the drone ends in.
    #[serde(default)]
    pub final_room: Option<String>,
    /// The cell the drone ends in.
    #[serde(default)]
    pub final_cell: Option<Cell>,
    /// The box a photo must show (checked on the photo's pixels).
    #[serde(default)]
    pub photographed: Option<String>,
    /// Simulated seconds the whole flight (take-off to touchdown) may take.
    pub max_flight_time_s: f64,
    /// The localiser's horizontal RMSE against ground truth may be at most this.
    #[serde(default)]
    pub max_localisation_rmse_m: Option<f64>,
    /// After the kidnapping, the estimate is back within 5 cm of the truth within this long.
    #[serde(default)]
    pub recovers_within_s: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub enum Outcome {
    Success,
    /// Failure whose message contains this text.
    Failure(String),
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Parse {
        path: PathBuf,
        // Boxed: the error is large, and every `Result` of this type would carry its size.
        source: Box<ron::error::SpannedError>,
    },
    #[error("{path}: world {world:?}: {why}")]
    World {
        path: PathBuf,
        world: String,
        why: String,
    },
}

impl Scenario {
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        read(path)
    }

    pub fn load_world(&self, path: &Path) -> Result<World, ScenarioError> {
        let relative = path.parent().unwrap_or(Path::new(".")).join(&self.world);
        let name = if relative.is_file() {
            relative.to_string_lossy().into_owned()
        } else {
            self.world.clone()
        };
        World::load(&name).map_err(|e| ScenarioError::World {
            path: path.into(),
            world: self.world.clone(),
            why: e.to_string(),
        })
    }
}

/// Reads a scenario file of type `T`.
fn read<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ScenarioError> {
    parse(path, &read_text(path)?)
}

fn read_text(path: &Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.into(),
        source,
    })
}

fn parse<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, ScenarioError> {
    ron::from_str(text).map_err(|source| ScenarioError::Parse {
        path: path.into(),
        source: Box::new(source),
    })
}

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
        read(path)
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

/// A scenario of either kind, told apart by what it holds.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyScenario {
    Indoor(Scenario),
    Outdoor(OutdoorScenario),
}

impl AnyScenario {
    /// Reads `path` as an indoor scenario, else as an outdoor one; when it is neither, the
    /// error is that of the kind its fields point to (an `osm` field: outdoor).
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = read_text(path)?;
        let indoor = match parse(path, &text) {
            Ok(s) => return Ok(AnyScenario::Indoor(s)),
            Err(e) => e,
        };
        let outdoor = match parse(path, &text) {
            Ok(s) => return Ok(AnyScenario::Outdoor(s)),
            Err(e) => e,
        };
        Err(if text.contains("osm:") {
            outdoor
        } else {
            indoor
        })
    }
}
