//! `aerie fly` as a library call: ground a command, plan it, fly the plan in the twin with the
//! agent's executive, and describe what happened from the twin's ground truth — trajectory,
//! photos, where the drone ended, and success or the reason for failure. The binary and the
//! scenario suite both call `fly`.

use crate::render::photo;
use crate::render::{LazyCamera, RenderConfig};
use crate::vehicle::SimVehicle;
use aerie_agent::executive::{Execution, Executive, ExecutiveConfig, StepReport};
use aerie_agent::indoor::language::IndoorGrounding;
use aerie_agent::indoor::world::{Cell, Column, World};
use aerie_agent::indoor::{plan_task, IndoorTask};
use aerie_agent::plan::Plan;
use aerie_agent::vehicle::{Image, Vehicle, VehicleState};
use serde::Serialize;

/// Turns a command into a task for a world, or says why it cannot.
pub type GroundFn<'a> = &'a dyn Fn(&str, &World) -> Result<IndoorGrounding, String>;

#[derive(Debug, Clone)]
pub struct FlyRequest {
    pub world: World,
    pub start: Cell,
    pub command: String,
    pub seed: u64,
    /// `None` flies without a camera (a photo step then fails).
    pub camera: Option<RenderConfig>,
}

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
    pub start: Cell,
    pub seed: u64,
    pub unit: Option<String>,
    pub argument: Option<String>,
    pub confidence: Option<f32>,
    pub task: Option<String>,
    pub plan: Option<Plan>,
    pub steps: Vec<StepReport>,
    pub photos: Vec<PhotoSummary>,
    /// Where the plan ended (before landing), from ground truth.
    pub final_position_m: [f64; 3],
    pub final_cell: Option<Cell>,
    pub final_room: Option<String>,
    pub flight_time_s: f64,
    pub physics_steps: u64,
    pub max_altitude_m: f64,
    /// `Ok` or the reason the command failed.
    pub result: Result<(), String>,
}

impl Summary {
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
    pub trajectory: Vec<TrajectoryRow>,
    pub photos: Vec<Image>,
}

/// Grounds, plans and flies `req`. Never panics on a user's bad input: every failure is in
/// `summary.result`, and when grounding or planning fails the drone is never armed.
pub fn fly(req: &FlyRequest, ground: GroundFn<'_>) -> Flight {
    let mut vehicle = SimVehicle::new(&req.world, req.start, req.seed);
    if let Some(cfg) = req.camera {
        vehicle = vehicle.with_camera(Box::new(LazyCamera::new(req.world.clone(), cfg)));
    }
    let first = vehicle.state().expect("the twin always has a state");
    let mut trajectory = vec![TrajectoryRow::from(&first)];
    let mut summary = Summary {
        command: req.command.clone(),
        world: req.world.name.clone(),
        start: req.start,
        seed: req.seed,
        unit: None,
        argument: None,
        confidence: None,
        task: None,
        plan: None,
        steps: Vec::new(),
        photos: Vec::new(),
        final_position_m: first.position_m,
        final_cell: req.world.cell_at_m(first.position_m),
        final_room: room_at(&req.world, first.position_m),
        flight_time_s: 0.0,
        physics_steps: 0,
        max_altitude_m: first.position_m[2],
        result: Ok(()),
    };
    let mut photos = Vec::new();
    let outcome = (|| {
        let g = ground(&req.command, &req.world)?;
        summary.unit = Some(g.unit.name().to_string());
        summary.argument = Some(g.argument.clone());
        summary.confidence = Some(g.confidence);
        summary.task = Some(g.task.describe(&req.world));
        let planned = plan_task(&req.world, &g.task, req.start).map_err(|e| e.to_string())?;
        summary.plan = Some(planned.plan.clone());
        let altitude = req.world.cell_centre_m(req.start)[2];
        let executive = Executive::new(ExecutiveConfig::default());
        let execution = executive
            .execute(&planned.plan, altitude, &mut vehicle, &mut |s| {
                trajectory.push(TrajectoryRow::from(s))
            })
            .map_err(|e| e.to_string())?;
        photos = execution.photos.iter().map(|p| p.image.clone()).collect();
        let result = judge(req, &g.task, &execution, &mut summary);
        if let Some(why) = planned.stopped {
            result?;
            return Err(format!("stopped short of the command: {why}"));
        }
        result
    })();
    let last = vehicle.state().expect("the twin always has a state");
    summary.result = outcome;
    summary.flight_time_s = last.time_s;
    summary.physics_steps = vehicle.physics().steps();
    summary.max_altitude_m = trajectory.iter().map(|r| r.z).fold(f64::MIN, f64::max);
    Flight {
        summary,
        trajectory,
        photos,
    }
}

/// Fills the ground-truth parts of the summary and decides success.
fn judge(
    req: &FlyRequest,
    task: &IndoorTask,
    execution: &Execution,
    summary: &mut Summary,
) -> Result<(), String> {
    let world = &req.world;
    let end = execution.plan_end_state.position_m;
    summary.steps = execution.steps.clone();
    summary.final_position_m = end;
    summary.final_cell = world.cell_at_m(end);
    summary.final_room = room_at(world, end);
    summary.photos = execution
        .photos
        .iter()
        .map(|p| {
            let seen = photo::dominant_box(world, &p.image, PHOTO_MIN_SHARE);
            PhotoSummary {
                position_m: p.state.position_m,
                shows_box: seen.map(|(i, _)| world.boxes[i].colour.clone()),
                box_colour_share: seen.map_or(0.0, |(_, s)| s),
            }
        })
        .collect();
    if let Some(f) = &execution.failure {
        return Err(format!(
            "{} {:?} at t = {:.2} s, at {:.2?}",
            f.what, f.status, f.ended_s, f.position_m
        ));
    }
    let wanted_box = match task {
        IndoorTask::PhotoInDrone { box_index } | IndoorTask::PhotoThenRoom { box_index, .. } => {
            Some(world.boxes[*box_index].colour.as_str())
        }
        _ => None,
    };
    if let Some(colour) = wanted_box {
        if !summary
            .photos
            .iter()
            .any(|p| p.shows_box.as_deref() == Some(colour))
        {
            return Err(format!("no photo shows the {colour} box"));
        }
    }
    Ok(())
}

/// A photo shows a box when the box's colour covers at least this share of it.
pub const PHOTO_MIN_SHARE: f64 = 0.05;

fn room_at(world: &World, p: [f64; 3]) -> Option<String> {
    let s = world.geometry.cell_side_m;
    let column = Column {
        x: (p[0] / s).floor() as i32,
        y: (p[1] / s).floor() as i32,
    };
    world.room_of(column).map(|r| world.rooms[r].colour.clone())
}
