//! What a city flight leaves behind: its trajectory rows (with latitude and longitude), the
//! collisions, landmark visits and photos it judged, the summary `summary.json` holds, and the
//! `CityFlight` they make up together.

use super::Marked;
use crate::scene::city::{CityScene, LandmarkPin};
use aerie_agent::flying::executive::StepReport;
use aerie_agent::flying::vehicle::Image;
use aerie_agent::outdoor::map::CityMap;
use aerie_agent::outdoor::planner::streets::{StreetConfig, StreetPlan};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Clone, Serialize)]
pub struct CityCollision {
    pub t: f64,
    pub position_m: [f64; 3],
    pub speed_m_s: f64,
    pub what: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Visit {
    pub atom: String,
    pub landmark: String,
    /// When the trajectory first came within the visit distance.
    pub t: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct CityPhoto {
    pub atom: String,
    pub landmark: String,
    pub position_m: [f64; 3],
    pub heading_deg: f64,
    /// The share of the photo in the landmark's tint, from its pixels.
    pub tint_share: f64,
    pub shows_landmark: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct CitySummary {
    pub osm: PathBuf,
    pub command: Option<String>,
    /// What the judge read: `"twin"` (the twin's ground truth) or `"telemetry"`.
    pub truth: &'static str,
    /// `"twin"` or `"mavlink:ADDR"`.
    pub vehicle: String,
    /// The grounded formula.
    pub formula: String,
    /// What the planner read ("avoid" as "never on the way").
    pub planned_formula: String,
    pub region_center: [f64; 2],
    pub region_half_size_m: f64,
    pub start_lat_lon: [f64; 2],
    pub street: StreetConfig,
    pub buildings: usize,
    pub planned_length_m: f64,
    /// The plan's waypoints, `[lat, lon, alt_m]`.
    pub planned_waypoints: Vec<[f64; 3]>,
    pub steps: Vec<StepReport>,
    pub photos: Vec<CityPhoto>,
    /// Judged on the flown trajectory (ground truth), by the agent's trace checker.
    pub formula_satisfied: bool,
    pub collisions: Vec<CityCollision>,
    pub landmarks_visited: Vec<Visit>,
    /// Footprints the formula avoids that the trajectory entered.
    pub avoided_entered: Vec<String>,
    pub distance_m: f64,
    pub flight_time_s: f64,
    pub max_altitude_m: f64,
    pub physics_steps: u64,
    #[serde(serialize_with = "crate::verbs::fly_city::result_text")]
    pub result: Result<(), String>,
}

pub fn result_text<S: serde::Serializer>(r: &Result<(), String>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&match r {
        Ok(()) => "success".to_string(),
        Err(why) => format!("failure: {why}"),
    })
}

impl CitySummary {
    pub fn result_line(&self) -> String {
        match &self.result {
            Ok(()) => "result: success".into(),
            Err(why) => format!("result: failure: {why}"),
        }
    }
}

/// One row of ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CityRow {
    pub t: f64,
    pub lat: f64,
    pub lon: f64,
    pub alt_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

pub struct CityFlight {
    pub summary: CitySummary,
    pub trajectory: Vec<CityRow>,
    pub photos: Vec<Image>,
    /// The map of the region (for `map.png` and `flown.geojson`).
    pub city: CityMap,
    pub plan: StreetPlan,
    pub marked: Vec<Marked>,
    /// The city twin it flew in (`None` over MAVLink), and the pins drawn in it.
    pub scene: Option<CityScene>,
    pub pins: Vec<LandmarkPin>,
}
