//! `aerie fly` as a library call: ground a command, plan it, fly the plan in the twin with the
//! agent's executive, and describe what happened from the twin's ground truth — trajectory,
//! photos, where the drone ended, and success or the reason for failure. The scenario suite
//! calls `fly` (one callable unit per command); the binary calls `fly_steps`, which flies a
//! chain of steps read by the agent's front end. Reading, planning and judging a chain are
//! shared with `fly_mavlink`, which flies the same chain over MAVLink.

use crate::flight::estimator::EstimatorConfig;
use crate::flight::sensors::SensorNoise;
use crate::render::photo;
use crate::render::{LazyCamera, RenderConfig};
use crate::vehicle::SimVehicle;
use crate::verbs::localisation::{
    localiser_for, score, EstimateRow, LocalisationSummary, LocaliserChoice, StartKnowledge,
};
use aerie_agent::flying::executive::{Execution, Executive, ExecutiveConfig, StepReport};
use aerie_agent::indoor::command::{steps_text, Step};
use aerie_agent::indoor::language::IndoorGrounding;
use aerie_agent::indoor::sequence::{plan_sequence, SequencePlan};
use aerie_agent::indoor::world::{Cell, Column, World};
use aerie_agent::indoor::{plan_task, IndoorTask};
use aerie_agent::indoor::localise::Status;
use aerie_agent::indoor::localise::localised_vehicle::LocalisedVehicle;
use aerie_agent::picture::{self, indoor::IndoorFlightView, Canvas};
use aerie_agent::flying::plan::{Plan, PlanStep};
use aerie_agent::flying::vehicle::{Image, Vehicle, VehicleState};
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
    pub localisation: Localisation,
}

/// How the flight knows where it is, and what is done to it on the way.
#[derive(Debug, Clone, PartialEq, Default, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Localisation {
    #[serde(default)]
    pub localiser: LocaliserChoice,
    #[serde(default)]
    pub start: StartKnowledge,
    /// Moves the drone instantly, unseen by its sensors, at a time: the kidnapped robot.
    #[serde(default)]
    pub kidnap: Option<Kidnap>,
    /// A floor map file to localise against, instead of the one cached for the world (a
    /// corrupt file, or one of another world, is an error and nothing flies).
    #[serde(default)]
    pub floor_map: Option<std::path::PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kidnap {
    pub at_s: f64,
    pub by_m: [f64; 3],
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

/// What a flight records as it goes, kept even when it fails half way.
#[derive(Default)]
struct Log {
    trajectory: Vec<TrajectoryRow>,
    estimates: Vec<EstimateRow>,
    localisation: Option<LocalisationSummary>,
}

/// The twin for `req` (with its camera when asked) and a summary of a flight that has not
/// started, with the first row of the trajectory.
fn begin(req: &FlyRequest) -> (SimVehicle, Log, Summary) {
    let mut vehicle = SimVehicle::new(&req.world, req.start, req.seed);
    if let Some(cfg) = req.camera {
        vehicle = vehicle.with_camera(Box::new(LazyCamera::new(req.world.clone(), cfg)));
    }
    if req.localisation.localiser == LocaliserChoice::Mcl {
        vehicle = vehicle.with_sensors(
            SensorNoise::default(),
            Some(EstimatorConfig::default()),
            req.seed,
        );
    }
    if req.localisation.start == StartKnowledge::Unknown {
        vehicle = vehicle.with_unknown_start();
    }
    if let Some(k) = req.localisation.kidnap {
        vehicle = vehicle.with_kidnap(k.at_s, k.by_m);
    }
    let first = vehicle.truth_state();
    let log = Log {
        trajectory: vec![TrajectoryRow::from(&first)],
        ..Log::default()
    };
    let mut summary = Summary::before_flight(
        &req.world,
        req.start,
        &req.command,
        req.seed,
        &first,
        ("twin".into(), Truth::Twin),
    );
    summary.localiser = req.localisation.localiser;
    (vehicle, log, summary)
}

/// Plans the mission from a start cell (the request's, or where global localisation found
/// the drone).
pub(crate) type PlanFrom<'a> = &'a mut dyn FnMut(Cell, &mut Summary) -> Result<Plan, String>;

/// Plans and flies the mission with the default executive, on ground truth or on the
/// localiser's estimate, recording the ground-truth trajectory (and the estimates) even when
/// the flight fails, and filling the summary's ground truth. With a start the localiser is
/// not told, the drone first takes off and localises, and the mission is planned from there.
fn execute(
    req: &FlyRequest,
    plan_from: PlanFrom<'_>,
    vehicle: &mut SimVehicle,
    log: &mut Log,
    summary: &mut Summary,
) -> Result<(Executive, Execution), String> {
    let executive = Executive::new(ExecutiveConfig::default());
    let altitude = |cell: Cell| req.world.cell_centre_m(cell)[2];
    let outcome = match req.localisation.localiser {
        LocaliserChoice::Truth => {
            let plan = plan_from(req.start, summary)?;
            executive
                .execute(&plan, altitude(req.start), vehicle, &mut |_| {})
                .map_err(|e| e.to_string())
        }
        LocaliserChoice::Mcl => {
            if req.camera.is_none() {
                return Err("the mcl localiser needs the onboard camera".into());
            }
            let l = &req.localisation;
            let localiser = localiser_for(
                &req.world,
                req.start,
                l.start,
                l.floor_map.as_deref(),
                req.seed,
            )?;
            let mut localised =
                LocalisedVehicle::new(vehicle, localiser).map_err(|e| e.to_string())?;
            let outcome = (|| {
                let start = match l.start {
                    StartKnowledge::Known => req.start,
                    StartKnowledge::Unknown => {
                        localise_in_place(&mut localised, &req.world, altitude(req.start))?
                    }
                };
                let plan = match plan_from(start, summary) {
                    Ok(plan) => plan,
                    Err(why) => {
                        // Airborne after localising: come down where it is.
                        let _ = localised.land();
                        return Err(why);
                    }
                };
                executive
                    .execute(&plan, altitude(start), &mut localised, &mut |_| {})
                    .map_err(|e| e.to_string())
            })();
            let estimates = localised.into_estimates();
            log.estimates = estimates.iter().map(EstimateRow::from).collect();
            log.localisation = score(&estimates, vehicle.truth_at_frames());
            outcome
        }
    };
    log.trajectory = vehicle
        .truth_track()
        .iter()
        .map(TrajectoryRow::from)
        .collect();
    let execution = outcome?;
    fill_ground_truth(&req.world, &execution, vehicle.truth_track(), summary);
    Ok((executive, execution))
}

/// The longest the drone hovers over its unknown start waiting for the localiser to agree.
pub const GLOBAL_LOCALISATION_TIMEOUT_S: f64 = 20.0;
/// The localiser has found the drone once its spread is under this.
pub const LOCALISED_SPREAD_M: f64 = 0.05;

/// Takes off straight up where the drone stands and hovers until the localiser knows where it
/// is (the map confirmed it and the spread is small); returns the cell it is over.
fn localise_in_place(
    v: &mut LocalisedVehicle<'_>,
    world: &World,
    altitude_m: f64,
) -> Result<Cell, String> {
    let err = |e: aerie_agent::flying::vehicle::VehicleError| e.to_string();
    v.arm().map_err(err)?;
    v.take_off(altitude_m).map_err(err)?;
    let tick = ExecutiveConfig::default().tick_s;
    let began = v.state().map_err(err)?.time_s;
    loop {
        let state = v.advance(tick).map_err(err)?;
        let found = v.estimates().last().is_some_and(|e| {
            e.spread_m < LOCALISED_SPREAD_M
                && matches!(e.status, Status::Tracking | Status::Relocalised)
        });
        if found && state.position_m[2] > altitude_m * 0.8 {
            // The controller may still aim at the take-off point it believed in before it
            // knew; hold where it now knows it is.
            v.hold().map_err(err)?;
            let p = v.estimates().last().expect("found").position_m;
            return world.cell_at_m([p[0], p[1], altitude_m]).ok_or_else(|| {
                format!("the localiser placed the drone outside the room, at {p:.2?}")
            });
        }
        if state.time_s - began > GLOBAL_LOCALISATION_TIMEOUT_S {
            let _ = v.land();
            return Err(format!(
                "lost: global localisation found no pose in {GLOBAL_LOCALISATION_TIMEOUT_S} s"
            ));
        }
    }
}

/// Fills what is left of the summary after a flight, and hands the flight over.
fn finish(vehicle: &SimVehicle, log: Log, mut summary: Summary, photos: Vec<Image>) -> Flight {
    summary.flight_time_s = vehicle.truth_state().time_s;
    summary.physics_steps = vehicle.physics().steps();
    summary.max_altitude_m = log.trajectory.iter().map(|r| r.z).fold(f64::MIN, f64::max);
    summary.localisation = log.localisation;
    Flight {
        summary,
        trajectory: log.trajectory,
        estimates: log.estimates,
        photos,
    }
}

/// Grounds, plans and flies `req`. Never panics on a user's bad input: every failure is in
/// `summary.result`, and when grounding or planning fails the drone is never armed.
pub fn fly(req: &FlyRequest, ground: GroundFn<'_>) -> Flight {
    let (mut vehicle, mut log, mut summary) = begin(req);
    let mut photos = Vec::new();
    let outcome = (|| {
        let g = ground(&req.command, &req.world)?;
        summary.unit = Some(g.unit.name().to_string());
        summary.argument = Some(g.argument.clone());
        summary.confidence = Some(g.confidence);
        summary.task = Some(g.task.describe(&req.world));
        // What the summary says was asked is the unit and argument; the flight is judged
        // against the task they name in this world, so a grounding whose task disagrees
        // with its own words cannot pass.
        let asked = IndoorTask::from_grounding(g.unit, &g.argument, &req.world)
            .map_err(|e| format!("cannot ground {:?}: {e}", req.command))?;
        let mut planned = None;
        let (executive, execution) = execute(
            req,
            &mut |start, summary| {
                let p = plan_task(&req.world, &g.task, start).map_err(|e| e.to_string())?;
                summary.plan = Some(p.plan.clone());
                summary.planned_cells = p.cells.clone();
                let plan = p.plan.clone();
                planned = Some(p);
                Ok(plan)
            },
            &mut vehicle,
            &mut log,
            &mut summary,
        )?;
        let planned = planned.expect("a flight that ran was planned");
        let end_cell = *planned
            .cells
            .last()
            .expect("a plan starts at its start cell");
        photos = execution.photos.iter().map(|p| p.image.clone()).collect();
        let expected = Expected {
            task: &asked,
            end_cell,
            photos: planned.plan.photo_count(),
            lands: executive.config().land,
        };
        let result = judge(&req.world, &expected, &execution, &summary);
        if let Some(why) = planned.stopped {
            result?;
            return Err(format!("stopped short of the command: {why}"));
        }
        result
    })();
    summary.result = outcome;
    finish(&vehicle, log, summary, photos)
}

/// Reads a command into the steps it chains, or says why it cannot (a refusal, a question).
pub type ReadFn<'a> = &'a dyn Fn(&str, &World) -> Result<Vec<Step>, String>;

/// As [`fly`], for a command read into a chain of steps (goals, moves, flight verbs), planned
/// in order as one plan and flown as one mission. Judged from ground truth: each photographed
/// box shows in some photo, the drone ends where the last step says (the room of a last room
/// step, the planned cell of a last move), the photos are as many as planned, the landing
/// touched down.
pub fn fly_steps(req: &FlyRequest, read: ReadFn<'_>) -> Flight {
    let (mut vehicle, mut log, mut summary) = begin(req);
    let mut photos = Vec::new();
    summary.result = steps_mission(
        &req.world,
        &req.command,
        read,
        &mut summary,
        &mut photos,
        &mut |plan_from, summary| {
            execute(req, plan_from, &mut vehicle, &mut log, summary).map(|(_, e)| e)
        },
    );
    finish(&vehicle, log, summary, photos)
}

/// Flies a plan (planned by the `PlanFrom` it is handed, from wherever the vehicle starts),
/// filling the summary's truth (steps, where the plan ended, the photos' contents), and returns
/// the execution; an error is why the mission could not be flown or stopped.
pub(crate) type FlyPlan<'a> =
    &'a mut dyn FnMut(PlanFrom<'_>, &mut Summary) -> Result<Execution, String>;

/// The part of a chain's flight that does not care what flies it: read the command into its
/// steps, plan them as one plan from the start `fly_plan` gives, let `fly_plan` fly it, and
/// judge the result from the truth it filled in. The twin and a MAVLink vehicle share it.
pub(crate) fn steps_mission(
    world: &World,
    command: &str,
    read: ReadFn<'_>,
    summary: &mut Summary,
    photos: &mut Vec<Image>,
    fly_plan: FlyPlan<'_>,
) -> Result<(), String> {
    let steps = read(command, world)?;
    summary.task = Some(steps_text(&steps));
    let mut planned = None;
    let execution = fly_plan(
        &mut |start, summary| {
            let p = plan_sequence(world, &steps, start).map_err(|e| e.to_string())?;
            summary.plan = Some(p.plan.clone());
            summary.planned_cells = p
                .legs
                .iter()
                .enumerate()
                .flat_map(|(i, l)| l.cells.iter().skip(usize::from(i > 0)).copied())
                .collect();
            let plan = p.plan.clone();
            planned = Some(p);
            Ok(plan)
        },
        summary,
    )?;
    let planned = planned.expect("a flight that ran was planned");
    *photos = execution.photos.iter().map(|p| p.image.clone()).collect();
    judge_steps(world, &planned, &execution, summary)
}

/// The chain's judge, from ground truth alone (see [`fly_steps`]).
pub fn judge_steps(
    world: &World,
    planned: &SequencePlan,
    execution: &Execution,
    summary: &Summary,
) -> Result<(), String> {
    if let Some(f) = &execution.failure {
        return Err(format!(
            "{} {:?} at t = {:.2} s, at {:.2?}",
            f.what, f.status, f.ended_s, f.position_m
        ));
    }
    let ends_landed = planned.plan.steps.last() == Some(&PlanStep::Land);
    if (ends_landed || ExecutiveConfig::default().land) && !execution.final_state.on_ground {
        let p = execution.final_state.position_m;
        return Err(format!("did not touch down: still in the air at {p:.2?}"));
    }
    for leg in &planned.legs {
        if let Step::Photo(colour) = &leg.step {
            if !summary
                .photos
                .iter()
                .any(|p| p.shows_box.as_deref() == Some(colour))
            {
                return Err(format!("no photo shows the {colour} box"));
            }
        }
    }
    // Every room the chain names, in its order, truly entered on the way (the executive's
    // word that a leg was reached is not enough).
    let mut visited = summary.rooms_visited.iter();
    for leg in &planned.legs {
        if let Step::Room(colour) = &leg.step {
            if !visited.any(|r| r == colour) {
                return Err(format!(
                    "never entered the {colour} room where the command asks for it (rooms \
                     entered: {})",
                    summary.rooms_visited.join(", ")
                ));
            }
        }
    }
    // Where the mission must end: the last leg that moves the drone says.
    let last_moving = planned
        .legs
        .iter()
        .rev()
        .find(|l| !l.actions.is_empty() || l.step.is_goal());
    match last_moving.map(|l| &l.step) {
        Some(Step::Room(colour)) if summary.final_room.as_deref() != Some(colour) => {
            let at = summary.final_room.as_deref().unwrap_or("no");
            return Err(format!("ended in the {at} room, not the {colour} room"));
        }
        Some(Step::Move { .. } | Step::Return) => {
            // By column: a plan that lands at its end is below the first layer by then.
            let end = planned.end().expect("a plan starts at its start cell");
            let side = world.geometry.cell_side_m;
            let [x, y, _] = summary.final_position_m;
            let column = ((x / side).floor() as i32, (y / side).floor() as i32);
            if column != (end.x, end.y) {
                return Err(format!(
                    "ended over column {column:?}, not the planned {end}'s"
                ));
            }
        }
        _ => {}
    }
    if summary.photos.len() != planned.plan.photo_count() {
        return Err(format!(
            "took {} photo(s), the plan has {}",
            summary.photos.len(),
            planned.plan.photo_count()
        ));
    }
    if let Some(why) = planned.legs.iter().find_map(|l| l.stopped) {
        return Err(format!("stopped short of the command: {why}"));
    }
    Ok(())
}

/// Fills the ground-truth parts of the summary: steps, where the plan ended, what each photo
/// shows by its pixels.
pub(crate) fn fill_ground_truth(
    world: &World,
    execution: &Execution,
    truth: &[VehicleState],
    summary: &mut Summary,
) {
    // The executive's states are what the vehicle believed; where it was is the truth then.
    let truly = |s: &VehicleState| truth_at(truth, s.time_s).unwrap_or(*s).position_m;
    let end = truly(&execution.plan_end_state);
    summary.steps = execution.steps.clone();
    summary.final_position_m = end;
    summary.final_cell = world.cell_at_m(end);
    summary.final_room = room_at(world, end);
    summary.rooms_visited = rooms_visited(world, truth);
    summary.photos = execution
        .photos
        .iter()
        .map(|p| {
            let seen = photo::dominant_box(world, &p.image, PHOTO_MIN_SHARE);
            PhotoSummary {
                position_m: truly(&p.state),
                shows_box: seen.map(|(i, _)| world.boxes[i].colour.clone()),
                box_colour_share: seen.map_or(0.0, |(_, s)| s),
            }
        })
        .collect();
}

/// Ground truth at `time_s`: the last recorded state at or before it.
fn truth_at(truth: &[VehicleState], time_s: f64) -> Option<VehicleState> {
    let after = truth.partition_point(|s| s.time_s <= time_s + 1e-9);
    after.checked_sub(1).map(|i| truth[i])
}

/// What a flight must show to count as done.
#[derive(Debug, Clone, Copy)]
pub struct Expected<'a> {
    /// The task the command was grounded to.
    pub task: &'a IndoorTask,
    /// The cell the plan ends in (a primitive move must end exactly there).
    pub end_cell: Cell,
    /// Photos the plan takes.
    pub photos: usize,
    /// Whether the mission ends with a landing, which must touch down.
    pub lands: bool,
}

/// Decides success from ground truth alone (the summary's final room and cell, the photos'
/// pixels, whether the vehicle is on the ground), never from the executive's word that each
/// step was reached.
pub fn judge(
    world: &World,
    expected: &Expected<'_>,
    execution: &Execution,
    summary: &Summary,
) -> Result<(), String> {
    if let Some(f) = &execution.failure {
        return Err(format!(
            "{} {:?} at t = {:.2} s, at {:.2?}",
            f.what, f.status, f.ended_s, f.position_m
        ));
    }
    if expected.lands && !execution.final_state.on_ground {
        let p = execution.final_state.position_m;
        return Err(format!("did not touch down: still in the air at {p:.2?}"));
    }
    let (wanted_box, wanted_room) = match *expected.task {
        IndoorTask::PhotoInDrone { box_index } => (Some(box_index), None),
        IndoorTask::PhotoThenRoom { box_index, room } => (Some(box_index), Some(room)),
        IndoorTask::AgentInRoom { room } => (None, Some(room)),
        IndoorTask::Primitive { .. } | IndoorTask::AgentAtCell { .. } => (None, None),
    };
    if let Some(b) = wanted_box {
        let colour = world.boxes[b].colour.as_str();
        if !summary
            .photos
            .iter()
            .any(|p| p.shows_box.as_deref() == Some(colour))
        {
            return Err(format!("no photo shows the {colour} box"));
        }
    }
    if let Some(r) = wanted_room {
        let colour = world.rooms[r].colour.as_str();
        if summary.final_room.as_deref() != Some(colour) {
            let at = summary.final_room.as_deref().unwrap_or("no");
            return Err(format!("ended in the {at} room, not the {colour} room"));
        }
    }
    if matches!(
        expected.task,
        IndoorTask::Primitive { .. } | IndoorTask::AgentAtCell { .. }
    ) && summary.final_cell != Some(expected.end_cell)
    {
        return Err(format!(
            "ended in cell {:?}, not the planned {}",
            summary.final_cell, expected.end_cell
        ));
    }
    if summary.photos.len() != expected.photos {
        return Err(format!(
            "took {} photo(s), the plan has {}",
            summary.photos.len(),
            expected.photos
        ));
    }
    Ok(())
}

/// The flight seen from above (`map.png`): rooms, boxes, the plan, the path flown (ground
/// truth), the localiser's estimate when it flew on one, and the photo spots.
pub fn map_picture(world: &World, flight: &Flight) -> Canvas {
    let s = &flight.summary;
    let flown: Vec<[f64; 3]> = flight.trajectory.iter().map(|r| [r.x, r.y, r.z]).collect();
    let estimated: Vec<[f64; 3]> = flight.estimates.iter().map(|e| [e.x, e.y, e.z]).collect();
    let photos: Vec<[f64; 3]> = s.photos.iter().map(|p| p.position_m).collect();
    picture::indoor::draw(&IndoorFlightView {
        world,
        planned: &s.planned_cells,
        flown_m: &flown,
        estimated_m: &estimated,
        photos_m: &photos,
        command: &s.command,
        result: &s.result_line(),
    })
}

/// The localiser's horizontal error against ground truth and its own spread over the flight,
/// in centimetres (`localisation.png`).
pub fn localisation_picture(flight: &Flight) -> Canvas {
    let truth = &flight.trajectory;
    let error: Vec<(f64, f64)> = flight
        .estimates
        .iter()
        .filter_map(|e| {
            let after = truth.partition_point(|r| r.t <= e.t + 1e-9);
            let r = truth.get(after.checked_sub(1)?)?;
            Some((e.t, 100.0 * (e.x - r.x).hypot(e.y - r.y)))
        })
        .collect();
    let spread: Vec<(f64, f64)> = flight
        .estimates
        .iter()
        .map(|e| (e.t, 100.0 * e.spread_m))
        .collect();
    picture::series::draw(
        "LOCALISATION: ERROR AGAINST GROUND TRUTH AND SPREAD",
        "CM",
        &[
            picture::series::Series {
                label: "HORIZONTAL ERROR",
                colour: [230, 0, 230],
                points: &error,
            },
            picture::series::Series {
                label: "SPREAD (1 SIGMA)",
                colour: [0, 150, 255],
                points: &spread,
            },
        ],
        50.0,
    )
}

/// A photo shows a box when the box's colour covers at least this share of it.
pub const PHOTO_MIN_SHARE: f64 = 0.05;

/// The rooms a track was in, in order, a room again only after another one.
fn rooms_visited(world: &World, truth: &[VehicleState]) -> Vec<String> {
    let mut rooms: Vec<String> = Vec::new();
    for room in truth.iter().filter_map(|s| room_at(world, s.position_m)) {
        if rooms.last() != Some(&room) {
            rooms.push(room);
        }
    }
    rooms
}

pub(crate) fn room_at(world: &World, p: [f64; 3]) -> Option<String> {
    let s = world.geometry.cell_side_m;
    let column = Column {
        x: (p[0] / s).floor() as i32,
        y: (p[1] / s).floor() as i32,
    };
    world.room_of(column).map(|r| world.rooms[r].colour.clone())
}
