//! Judging a flight from the twin's ground truth: what each step asked for against where the
//! drone was and what its photos show, down to the rooms it passed through and, for a mission
//! that sets down in a room, the floor it stands on.

use super::room_at;
use super::summary::Summary;
use aerie_agent::flying::executive::{Execution, ExecutiveConfig};
use aerie_agent::flying::plan::PlanStep;
use aerie_agent::flying::vehicle::VehicleState;
use aerie_agent::indoor::command::Step;
use aerie_agent::indoor::sequence::{Leg, SequencePlan};
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::indoor::IndoorTask;

/// The chain's judge, from ground truth alone (see [`fly_steps`]).
pub fn judge_steps(
    world: &World,
    planned: &SequencePlan,
    execution: &Execution,
    summary: &Summary,
) -> Result<(), String> {
    stopped_early(execution)?;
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
    let moves = |l: &&Leg| !l.actions.is_empty() || l.step.is_goal();
    let last_moving = planned.legs.iter().rev().find(moves);
    let lands_after_last_move = planned
        .legs
        .iter()
        .rev()
        .take_while(|l| !moves(l))
        .any(|l| l.step == Step::Land);
    match last_moving.map(|l| &l.step) {
        Some(Step::Room(colour)) if summary.final_room.as_deref() != Some(colour) => {
            let at = summary.final_room.as_deref().unwrap_or("no");
            return Err(format!("ended in the {at} room, not the {colour} room"));
        }
        // Asked to land in the room the chain ends in: on its floor.
        Some(Step::Room(colour)) if lands_after_last_move => {
            on_the_floor_of(world, colour, summary)?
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

/// Ground truth at `time_s`: the last recorded state at or before it.
pub(super) fn truth_at(truth: &[VehicleState], time_s: f64) -> Option<VehicleState> {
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
    stopped_early(execution)?;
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
        if expected.lands {
            on_the_floor_of(world, colour, summary)?;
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

/// Whether the drone touched down on the floor of the room of `colour`, from ground truth:
/// inside the room, and lower than a box is tall (standing on a box, or on anything else in the
/// room, puts it at least that much higher).
fn on_the_floor_of(world: &World, colour: &str, summary: &Summary) -> Result<(), String> {
    let Some(p) = summary.touchdown_m else {
        return Err(format!(
            "no ground truth of where the drone touched down in the {colour} room"
        ));
    };
    let room = room_at(world, p);
    if room.as_deref() != Some(colour) {
        let at = room.as_deref().unwrap_or("no");
        return Err(format!(
            "touched down in the {at} room at {p:.2?}, not in the {colour} room"
        ));
    }
    if p[2] < world.geometry.box_height_m {
        return Ok(());
    }
    let side = world.geometry.cell_side_m;
    let column = Cell::new(
        (p[0] / side).floor() as i32,
        (p[1] / side).floor() as i32,
        0,
    );
    Err(match world.box_below(column) {
        Some(b) => format!(
            "landed on the {} box, not on the {colour} room's floor",
            world.boxes[b].colour
        ),
        None => format!(
            "touched down {:.2} m above the {colour} room's floor, not on it",
            p[2]
        ),
    })
}

/// A photo shows a box when the box's colour covers at least this share of it.
pub const PHOTO_MIN_SHARE: f64 = 0.05;

/// The rooms a track was in, in order, a room again only after another one.
pub(super) fn rooms_visited(world: &World, truth: &[VehicleState]) -> Vec<String> {
    let mut rooms: Vec<String> = Vec::new();
    for room in truth.iter().filter_map(|s| room_at(world, s.position_m)) {
        if rooms.last() != Some(&room) {
            rooms.push(room);
        }
    }
    rooms
}

/// The executive's own failure, when it stopped the mission (a blocked step, a timeout): a
/// flight that stopped early failed, whatever the truth says.
fn stopped_early(execution: &Execution) -> Result<(), String> {
    match &execution.failure {
        Some(f) => Err(format!(
            "{} {:?} at t = {:.2} s, at {:.2?}",
            f.what, f.status, f.ended_s, f.position_m
        )),
        None => Ok(()),
    }
}
