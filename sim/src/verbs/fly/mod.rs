//! `aerie fly` as a library call: ground a command, plan it, fly the plan in the twin with the
//! agent's executive, and describe what happened from the twin's ground truth — trajectory,
//! photos, where the drone ended, and success or the reason for failure. The scenario suite
//! calls `fly` (one callable unit per command); the binary calls `fly_steps`, which flies a
//! chain of steps read by the agent's front end. Reading, planning and judging a chain are
//! shared with `fly_mavlink`, which flies the same chain over MAVLink.
//!
//! Here the request and the flight; `judge` judges it from ground truth, `summary` holds what
//! it leaves behind, and `output` draws and writes it.

mod judge;
mod output;
mod summary;

use crate::flight::estimator::EstimatorConfig;
use crate::flight::sensors::SensorNoise;
use crate::render::photo;
use crate::render::{LazyCamera, RenderConfig};
use crate::vehicle::SimVehicle;
use crate::verbs::localisation::{
    localiser_for, score, EstimateRow, LocalisationSummary, LocaliserChoice, StartKnowledge,
};
use aerie_agent::flying::executive::{Execution, Executive, ExecutiveConfig};
use aerie_agent::flying::plan::Plan;
use aerie_agent::flying::vehicle::{Image, Vehicle, VehicleState};
use aerie_agent::indoor::command::{steps_text, Step};
use aerie_agent::indoor::language::IndoorGrounding;
use aerie_agent::indoor::localise::localised_vehicle::LocalisedVehicle;
use aerie_agent::indoor::localise::Status;
use aerie_agent::indoor::sequence::plan_sequence;
use aerie_agent::indoor::world::{Cell, Column, World};
use aerie_agent::indoor::{plan_task_to_land, IndoorTask};
pub use judge::{judge, judge_steps, Expected, PHOTO_MIN_SHARE};
use judge::{rooms_visited, truth_at};
pub use output::{localisation_picture, map_picture, write_outputs};
use serde::Serialize;
pub use summary::{Flight, PhotoSummary, Summary, TrajectoryRow, Truth};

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
                // The executive lands at the end of every mission: a room goal ends over the
                // room's floor, not on a box in it.
                let p = plan_task_to_land(&req.world, &g.task, start).map_err(|e| e.to_string())?;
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

/// Fills the ground-truth parts of the summary: steps, where the plan ended and where the drone
/// touched down, what each photo shows by its pixels.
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
    let last = &execution.final_state;
    summary.touchdown_m = last.on_ground.then(|| truly(last));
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

pub(crate) fn room_at(world: &World, p: [f64; 3]) -> Option<String> {
    let s = world.geometry.cell_side_m;
    let column = Column {
        x: (p[0] / s).floor() as i32,
        y: (p[1] / s).floor() as i32,
    };
    world.room_of(column).map(|r| world.rooms[r].colour.clone())
}
