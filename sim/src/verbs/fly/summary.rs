//! What a flight leaves behind: its trajectory rows, the photos' summaries, the summary that
//! `summary.json` holds (with its `result` line), and the `Flight` they make up together.

use super::room_at;
use crate::verbs::localisation::{EstimateRow, LocalisationSummary, LocaliserChoice};
use aerie_agent::flying::executive::StepReport;
use aerie_agent::flying::plan::Plan;
use aerie_agent::flying::vehicle::{Image, VehicleState};
use aerie_agent::indoor::world::{Cell, World};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryRow {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

impl From<&VehicleState> for TrajectoryRow {
    fn from(s: &VehicleState) -> Self {
        let [x, y, z] = s.position_m;
        let [roll, pitch, yaw] = s.attitude_rad;
        Self {
            t: s.time_s,
            x,
            y,
            z,
            roll,
            pitch,
            yaw,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct PhotoSummary {
    pub position_m: [f64; 3],
    /// The box whose colour dominates the image (from its pixels), if any.
    pub shows_box: Option<String>,
    pub box_colour_share: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub command: String,
    pub world: String,
    /// What flew: `twin`, or `mavlink:ADDR`.
    pub vehicle: String,
    /// Where the positions the judge reads come from.
    pub truth: Truth,
    pub start: Cell,
    pub seed: u64,
    pub unit: Option<String>,
    pub argument: Option<String>,
    pub confidence: Option<f32>,
    pub task: Option<String>,
    pub plan: Option<Plan>,
    /// The cells the plan visits, from the start cell (empty when nothing was planned).
    pub planned_cells: Vec<Cell>,
    pub steps: Vec<StepReport>,
    pub photos: Vec<PhotoSummary>,
    /// Where the plan ended (before landing), from ground truth.
    pub final_position_m: [f64; 3],
    pub final_cell: Option<Cell>,
    pub final_room: Option<String>,
    /// Where the drone stood when the mission ended on the ground, from ground truth (`None`
    /// when it ended in the air): a landing in a room is judged on the floor it stands on.
    pub touchdown_m: Option<[f64; 3]>,
    /// The rooms the drone was truly in, in order (each once per visit), from ground truth:
    /// a chain's rooms on the way are judged by it.
    pub rooms_visited: Vec<String>,
    pub flight_time_s: f64,
    /// The twin's physics steps (0 over MAVLink: the physics, if any, is on the other end).
    pub physics_steps: u64,
    pub max_altitude_m: f64,
    pub localiser: LocaliserChoice,
    /// The localiser against ground truth (with `mcl`).
    #[serde(flatten)]
    pub localisation: Option<LocalisationSummary>,
    /// `Ok` or the reason the command failed.
    pub result: Result<(), String>,
}

/// The ground truth a flight is judged on. The twin knows where its drone is; over MAVLink the
/// only account of the flight is the vehicle's own telemetry (its estimate), so a summary says
/// which it was, and the judge never takes the executive's word for a step either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Truth {
    /// The twin's physics state.
    Twin,
    /// LOCAL_POSITION_NED, ATTITUDE and EXTENDED_SYS_STATE as the vehicle reported them.
    Telemetry,
}

impl Summary {
    /// A summary of a flight that has not started, with the drone at `first`.
    pub(crate) fn before_flight(
        world: &World,
        start: Cell,
        command: &str,
        seed: u64,
        first: &VehicleState,
        (vehicle, truth): (String, Truth),
    ) -> Self {
        Summary {
            command: command.to_string(),
            world: world.name.clone(),
            vehicle,
            truth,
            start,
            seed,
            unit: None,
            argument: None,
            confidence: None,
            task: None,
            plan: None,
            planned_cells: Vec::new(),
            steps: Vec::new(),
            photos: Vec::new(),
            final_position_m: first.position_m,
            final_cell: world.cell_at_m(first.position_m),
            final_room: room_at(world, first.position_m),
            touchdown_m: None,
            rooms_visited: Vec::new(),
            flight_time_s: 0.0,
            physics_steps: 0,
            max_altitude_m: first.position_m[2],
            localiser: LocaliserChoice::Truth,
            localisation: None,
            result: Ok(()),
        }
    }

    /// The line the binary ends with.
    pub fn result_line(&self) -> String {
        match &self.result {
            Ok(()) => "result: success".into(),
            Err(why) => format!("result: failure: {why}"),
        }
    }
}

pub struct Flight {
    pub summary: Summary,
    /// Ground truth, every executive tick.
    pub trajectory: Vec<TrajectoryRow>,
    /// The localiser's estimates, one per camera frame (empty on ground truth).
    pub estimates: Vec<EstimateRow>,
    pub photos: Vec<Image>,
}
