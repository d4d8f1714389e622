//! How a flight knows where it is: ground truth (the twin's rigid body, as motion capture
//! would give), or the agent's Monte Carlo localiser over the downward camera, whose estimate
//! the flight controller flies on. This module sets the localiser up for a world and scores
//! its estimates against ground truth afterwards; the loop itself is the agent's
//! `LocalisedVehicle`.

use aerie_agent::flying::executive::angle_between;
use aerie_agent::flying::vehicle::VehicleState;
use aerie_agent::indoor::localise::{
    CameraModel, Estimate, FloorMap, Localiser, MclConfig, Status,
};
use aerie_agent::indoor::world::{Cell, World};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// Which position the flight controller flies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LocaliserChoice {
    /// The twin's ground truth (motion capture).
    #[default]
    Truth,
    /// The agent's MCL over ORB features, fed back as an external vision pose.
    Mcl,
}

impl std::str::FromStr for LocaliserChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "truth" => Ok(Self::Truth),
            "mcl" => Ok(Self::Mcl),
            other => Err(format!("no localiser {other:?}: choose mcl or truth")),
        }
    }
}

/// What the localiser is told at the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartKnowledge {
    /// The start cell and heading (as the mission says where the drone was put down).
    #[default]
    Known,
    /// Nothing: global localisation from the whole floor map.
    Unknown,
}

/// The localiser for `world`, its floor map read from `map_file` when given (which must be a
/// map of this world), else loaded from the cache (or built once and cached).
pub fn localiser_for(
    world: &World,
    start: Cell,
    knowledge: StartKnowledge,
    map_file: Option<&Path>,
    seed: u64,
) -> Result<Localiser, String> {
    let map = match map_file {
        Some(path) => FloorMap::load(path, world),
        None => FloorMap::for_world(world),
    }
    .map_err(|e| e.to_string())?;
    let mut localiser = Localiser::new(
        Arc::new(map),
        CameraModel::twin_downward(),
        MclConfig::default(),
        seed,
    );
    match knowledge {
        StartKnowledge::Known => {
            let [x, y, _] = world.cell_centre_m(start);
            localiser.start_at(x, y, 0.0, START_SPREAD_M);
        }
        StartKnowledge::Unknown => localiser.start_unknown(),
    }
    Ok(localiser)
}

/// How far from the start cell's centre the drone may have been put down.
pub const START_SPREAD_M: f64 = 0.02;

/// One row of `estimate.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EstimateRow {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
    pub spread_m: f64,
}

impl From<&Estimate> for EstimateRow {
    fn from(e: &Estimate) -> Self {
        let [x, y, z] = e.position_m;
        Self {
            t: e.time_s,
            x,
            y,
            z,
            yaw: e.yaw_rad,
            spread_m: e.spread_m,
        }
    }
}

/// The localiser against ground truth, over every estimate it made.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalisationSummary {
    /// Horizontal (x, y) error.
    pub localisation_rmse_m: f64,
    pub localisation_max_error_m: f64,
    pub yaw_rmse_deg: f64,
    pub altitude_rmse_m: f64,
    pub updates: usize,
    /// Updates the map confirmed (the rest dead-reckoned).
    pub map_fixes: usize,
    pub relocalisations: usize,
}

impl std::fmt::Display for LocalisationSummary {
    /// One line, as `aerie fly` prints it and the scenario suite logs it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "localisation: rmse {:.3} m, max {:.3} m, yaw rmse {:.2} deg over {} updates ({} map fixes, {} relocalisations)",
            self.localisation_rmse_m,
            self.localisation_max_error_m,
            self.yaw_rmse_deg,
            self.updates,
            self.map_fixes,
            self.relocalisations
        )
    }
}

/// Scores `estimates` against the ground truth at each frame (matched by time).
pub fn score(
    estimates: &[Estimate],
    truth_at_frames: &[VehicleState],
) -> Option<LocalisationSummary> {
    let pairs: Vec<(&Estimate, &VehicleState)> = estimates
        .iter()
        .filter_map(|e| {
            truth_at_frames
                .iter()
                .find(|t| (t.time_s - e.time_s).abs() < 1e-6)
                .map(|t| (e, t))
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let n = pairs.len() as f64;
    let horizontal: Vec<f64> = pairs
        .iter()
        .map(|(e, t)| (e.position_m[0] - t.position_m[0]).hypot(e.position_m[1] - t.position_m[1]))
        .collect();
    let yaw_sq: f64 = pairs
        .iter()
        .map(|(e, t)| angle_between(e.yaw_rad, t.attitude_rad[2]).powi(2))
        .sum();
    let z_sq: f64 = pairs
        .iter()
        .map(|(e, t)| (e.position_m[2] - t.position_m[2]).powi(2))
        .sum();
    Some(LocalisationSummary {
        localisation_rmse_m: (horizontal.iter().map(|d| d * d).sum::<f64>() / n).sqrt(),
        localisation_max_error_m: horizontal.iter().copied().fold(0.0, f64::max),
        yaw_rmse_deg: (yaw_sq / n).sqrt().to_degrees(),
        altitude_rmse_m: (z_sq / n).sqrt(),
        updates: estimates.len(),
        map_fixes: estimates
            .iter()
            .filter(|e| matches!(e.status, Status::Tracking | Status::Relocalised))
            .count(),
        relocalisations: estimates
            .iter()
            .filter(|e| e.status == Status::Relocalised)
            .count(),
    })
}
