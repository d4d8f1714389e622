//! The missions the live twin flies indoors, planned from wherever the drone is when the
//! mission starts and judged from the twin's ground truth, as `aerie fly` judges its flights:
//! a spoken command read into steps (the same planner and judge as `aerie fly`), and markers
//! placed by hand.

use super::twin::{Flying, Mission};
use crate::verbs::fly::{fill_ground_truth, steps_mission, Summary};
use aerie_agent::flying::executive::{Execution, Executive, ExecutiveConfig};
use aerie_agent::flying::plan::Plan;
use aerie_agent::flying::vehicle::VehicleState;
use aerie_agent::indoor::command::Step;
use aerie_agent::indoor::markers::{plan_markers, Marker, MarkerKind, MarkerPlan};
use aerie_agent::indoor::world::{Cell, World};

/// The cell a mission starts from: the column the drone is over, at the layer it flies in (the
/// first layer when it stands on the floor).
pub fn start_cell(world: &World, at: &VehicleState) -> Result<Cell, String> {
    let g = world.geometry;
    let [x, y, z] = at.position_m;
    let z = z.max(g.first_layer_altitude_m);
    let cell = world
        .cell_at_m([x, y, z])
        .or_else(|| world.cell_at_m([x, y, g.first_layer_altitude_m]))
        .ok_or_else(|| format!("the drone at {:.2?} m is outside the room", at.position_m))?;
    if !world.is_free(cell) {
        return Err(format!("the drone is inside {cell}, which is not free air"));
    }
    Ok(cell)
}

/// Flies `plan` on the live vehicle from `start` and fills the summary's ground truth.
fn fly_plan(
    world: &World,
    start: Cell,
    plan: &Plan,
    vehicle: &mut Flying<'_>,
    summary: &mut Summary,
) -> Result<Execution, String> {
    vehicle.announce(plan);
    let altitude = world.cell_centre_m(start)[2];
    let execution = Executive::new(ExecutiveConfig::default())
        .execute(plan, altitude, vehicle, &mut |_| {})
        .map_err(|e| format!("stopped: {e}"))?;
    fill_ground_truth(world, &execution, vehicle.track(), summary);
    Ok(execution)
}

/// A spoken command already read into `steps` (the app shows the reading before it flies).
pub fn command_mission(world: World, command: String, steps: Vec<Step>) -> Mission {
    Mission {
        what: command.clone(),
        fly: Box::new(move |vehicle| {
            let now = vehicle.truth_state();
            let start = start_cell(&world, &now)?;
            let mut summary =
                Summary::before_flight(&world, start, &command, 0, &now, vehicle.truth());
            let read = |_: &str, _: &World| Ok(steps.clone());
            let mut photos = Vec::new();
            steps_mission(
                &world,
                &command,
                &read,
                &mut summary,
                &mut photos,
                &mut |plan_from, summary| {
                    let plan = plan_from(start, summary)?;
                    fly_plan(&world, start, &plan, vehicle, summary)
                },
            )
        }),
    }
}

/// Markers in their order; judged from ground truth: the drone truly passed through each
/// marker's cell in order, took a photo at each photo marker, and landed.
pub fn marker_mission(world: World, markers: Vec<Marker>) -> Mission {
    let what = match markers.len() {
        1 => "1 marker".to_string(),
        n => format!("{n} markers"),
    };
    Mission {
        what: what.clone(),
        fly: Box::new(move |vehicle| {
            let now = vehicle.truth_state();
            let start = start_cell(&world, &now)?;
            let planned = plan_markers(&world, &markers, start).map_err(|e| e.to_string())?;
            let mut summary =
                Summary::before_flight(&world, start, &what, 0, &now, vehicle.truth());
            let execution = fly_plan(&world, start, &planned.plan, vehicle, &mut summary)?;
            judge_markers(&world, &planned, &execution, vehicle.track())
        }),
    }
}

/// The markers' judge, from ground truth alone (`truth`: the mission's track).
pub fn judge_markers(
    world: &World,
    planned: &MarkerPlan,
    execution: &Execution,
    truth: &[VehicleState],
) -> Result<(), String> {
    if let Some(f) = &execution.failure {
        return Err(format!("{} {:?} at {:.2?}", f.what, f.status, f.position_m));
    }
    if !execution.final_state.on_ground {
        return Err("did not touch down".into());
    }
    // Each marker's cell, in order, somewhere along the true track of this flight.
    let started =
        truth.partition_point(|s| s.time_s < execution.steps.first().map_or(0.0, |s| s.started_s));
    let mut from = started;
    for (i, leg) in planned.legs.iter().enumerate() {
        let cell = leg.marker.cell;
        match truth[from..]
            .iter()
            .position(|s| world.cell_at_m(s.position_m) == Some(cell))
        {
            Some(k) => from += k,
            None => {
                let centre = world.cell_centre_m(cell);
                let closest = truth[from..]
                    .iter()
                    .map(|s| s.distance_to(centre))
                    .fold(f64::INFINITY, f64::min);
                return Err(format!(
                    "never reached marker {} at {cell}: came within {closest:.2} m of its centre",
                    i + 1
                ));
            }
        }
    }
    let wanted = planned
        .legs
        .iter()
        .filter(|l| l.marker.kind == MarkerKind::Photo)
        .count();
    if execution.photos.len() != wanted {
        return Err(format!(
            "took {} photo(s), the markers ask for {wanted}",
            execution.photos.len()
        ));
    }
    Ok(())
}
