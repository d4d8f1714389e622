//! Indoor planning: value iteration on the drone MDP for goals, direct execution for primitive
//! actions; either way the result is a list of actions, the cells they visit and a `Plan`
//! in room metres. A mission that lands at the end of a room goal goes on to the room's bare
//! floor first ([`plan_task_to_land`]).

use super::landing::path_to_floor;
use super::mdp::{DroneMdp, DroneState};
use super::task::{Action, IndoorTask};
use crate::flying::plan::{Frame, Plan, PlanStep};
use crate::indoor::world::{Blocked, Cell, World};
use crate::mdp::{reachable_states, value_iteration, FiniteMdp, SolveError, SolverConfig};

#[derive(Debug, Clone, PartialEq)]
pub struct IndoorPlan {
    pub actions: Vec<Action>,
    /// The cell after each action, starting with the start cell (so one longer than actions).
    pub cells: Vec<Cell>,
    pub plan: Plan,
    /// A primitive move that hit a wall stops there; this says where and why.
    pub stopped: Option<Blocked>,
    /// Sweeps value iteration needed (0 for primitive actions).
    pub sweeps: usize,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlanningError {
    #[error("start cell {0} is outside the world or blocked")]
    BadStart(Cell),
    #[error("the goal cannot be reached from {0}")]
    Unreachable(Cell),
    #[error(
        "the goal is reachable from {0}, but so far away that the discounted values no longer \
         point the way"
    )]
    TooFar(Cell),
    #[error(
        "the drone cannot land in the {room} room: no cell of it over bare floor (no box, \
         nothing below) can be reached from {from} without leaving it"
    )]
    NoFloor { room: String, from: Cell },
    #[error(transparent)]
    Solver(#[from] SolveError),
}

pub fn plan_task(
    world: &World,
    task: &IndoorTask,
    start: Cell,
) -> Result<IndoorPlan, PlanningError> {
    if !world.is_free(start) {
        return Err(PlanningError::BadStart(start));
    }
    match *task {
        IndoorTask::Primitive { action, count } => Ok(run_primitive(world, start, action, count)),
        _ => plan_goal(world, task.clone(), start),
    }
}

/// As [`plan_task`], for a mission that lands where the plan ends (the executive lands at the
/// end of every mission): a goal that ends in a room goes on, inside the room, to the nearest
/// cell over its bare floor ([`path_to_floor`]), so the drone sets down on the room's floor and
/// not on a box in it. Photos and goals are as [`plan_task`] plans them.
pub fn plan_task_to_land(
    world: &World,
    task: &IndoorTask,
    start: Cell,
) -> Result<IndoorPlan, PlanningError> {
    let mut p = plan_task(world, task, start)?;
    if let Some(room) = task.room() {
        let end = *p.cells.last().expect("a plan starts at its start cell");
        let (cells, actions) = way_to_floor(world, room, end)?;
        p.plan.steps.extend(goto_steps(world, &cells[1..]));
        p.actions.extend(actions);
        p.cells.extend(&cells[1..]);
    }
    Ok(p)
}

/// The way from `end` (in room `room`) to the nearest cell over its bare floor, or why there
/// is none.
pub(crate) fn way_to_floor(
    world: &World,
    room: usize,
    end: Cell,
) -> Result<(Vec<Cell>, Vec<Action>), PlanningError> {
    path_to_floor(world, room, end).ok_or_else(|| PlanningError::NoFloor {
        room: world.rooms[room].colour.clone(),
        from: end,
    })
}

/// One `GoTo` per cell, to its centre.
pub(crate) fn goto_steps(world: &World, cells: &[Cell]) -> Vec<PlanStep> {
    cells
        .iter()
        .map(|c| PlanStep::GoTo {
            position: world.cell_centre_m(*c),
        })
        .collect()
}

fn run_primitive(world: &World, start: Cell, action: Action, count: u32) -> IndoorPlan {
    let mut actions = Vec::new();
    let mut cells = vec![start];
    let mut stopped = None;
    let mut at = start;
    match action.delta() {
        None => {
            actions.push(Action::TakePhoto);
            cells.push(at);
        }
        Some(d) => {
            for _ in 0..count {
                match world.step(at, d) {
                    Ok(next) => {
                        at = next;
                        actions.push(action);
                        cells.push(at);
                    }
                    Err(why) => {
                        stopped = Some(why);
                        break;
                    }
                }
            }
        }
    }
    IndoorPlan {
        plan: to_plan(world, &actions, &cells),
        actions,
        cells,
        stopped,
        sweeps: 0,
    }
}

fn plan_goal(world: &World, task: IndoorTask, start: Cell) -> Result<IndoorPlan, PlanningError> {
    let mdp = DroneMdp::new(world, task);
    let mut state = DroneState {
        cell: start,
        photo: None,
    };
    // Whether a goal can be reached is a question about the graph. The values cannot answer
    // it: with reward 1000, step -1 and discount 0.99, a goal more than about 239 moves away
    // has a negative value though it is reachable.
    let reachable = reachable_states(&mdp, mdp.index(state));
    if !(0..mdp.num_states()).any(|i| reachable[i] && mdp.is_goal(mdp.state(i))) {
        return Err(PlanningError::Unreachable(start));
    }
    let solution = value_iteration(&mdp, SolverConfig::default())?;
    let mut actions = Vec::new();
    let mut cells = vec![start];
    // A deterministic policy that reaches the goal does so within one visit per state.
    let limit = mdp.num_states();
    while !mdp.is_goal(state) {
        let action = match solution.policy[mdp.index(state)] {
            Some(a) if actions.len() < limit => Action::ALL[a],
            _ => return Err(PlanningError::TooFar(start)),
        };
        state = mdp
            .successor(state, action)
            .expect("the policy only picks available actions");
        actions.push(action);
        cells.push(state.cell);
    }
    Ok(IndoorPlan {
        plan: to_plan(world, &actions, &cells),
        actions,
        cells,
        stopped: None,
        sweeps: solution.sweeps,
    })
}

fn to_plan(world: &World, actions: &[Action], cells: &[Cell]) -> Plan {
    let steps = actions
        .iter()
        .zip(&cells[1..])
        .map(|(a, c)| match a {
            Action::TakePhoto => PlanStep::TakePhoto,
            _ => PlanStep::GoTo {
                position: world.cell_centre_m(*c),
            },
        })
        .collect();
    Plan {
        frame: Frame::Room,
        steps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::world::Column;

    fn demo() -> World {
        World::demo_room()
    }

    #[test]
    fn room_goal_goes_through_the_door() {
        let w = demo();
        let green = w.room_index("green").unwrap();
        let p = plan_task(&w, &IndoorTask::AgentInRoom { room: green }, w.start).unwrap();
        assert_eq!(
            w.room_of(Column {
                x: p.cells.last().unwrap().x,
                y: p.cells.last().unwrap().y
            }),
            Some(green)
        );
        // Shortest: right, forward (to the door at (1,1)), forward into (1,2).
        assert_eq!(p.actions.len(), 3);
        for pair in p.cells.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            assert!(!w.wall_between(Column { x: a.x, y: a.y }, Column { x: b.x, y: b.y }));
        }
    }

    #[test]
    fn photo_then_room_photographs_first() {
        let w = demo();
        let task = IndoorTask::PhotoThenRoom {
            box_index: w.box_index("blue").unwrap(),
            room: w.room_index("green").unwrap(),
        };
        let p = plan_task(&w, &task, w.start).unwrap();
        let photo_at = p
            .actions
            .iter()
            .position(|a| *a == Action::TakePhoto)
            .unwrap();
        let c = p.cells[photo_at + 1];
        assert_eq!(w.box_below(c), w.box_index("blue"));
        assert_eq!(p.plan.photo_count(), 1);
        let end = p.cells.last().unwrap();
        assert_eq!(
            w.room_of(Column { x: end.x, y: end.y }),
            w.room_index("green")
        );
    }

    #[test]
    fn a_mission_that_lands_after_photo_then_room_ends_over_the_rooms_floor() {
        let w = demo();
        // The red box stands in the green room: its photo already puts the drone in green,
        // over the box.
        let task = IndoorTask::PhotoThenRoom {
            box_index: w.box_index("red").unwrap(),
            room: w.room_index("green").unwrap(),
        };
        let bare = plan_task(&w, &task, w.start).unwrap();
        assert_eq!(w.box_below(*bare.cells.last().unwrap()), w.box_index("red"));
        let p = plan_task_to_land(&w, &task, w.start).unwrap();
        assert_eq!(p.cells[..bare.cells.len()], bare.cells[..]);
        assert_eq!(p.plan.photo_count(), 1);
        let end = *p.cells.last().unwrap();
        assert!(crate::indoor::landing::lands_on_floor(&w, end), "{end}");
        assert_eq!(
            w.room_of(Column { x: end.x, y: end.y }),
            w.room_index("green")
        );
        assert_eq!(p.plan.steps.len(), p.actions.len());
        // A task that names no room lands where it ends, as before.
        let photo = IndoorTask::PhotoInDrone {
            box_index: w.box_index("red").unwrap(),
        };
        assert_eq!(
            plan_task_to_land(&w, &photo, w.start),
            plan_task(&w, &photo, w.start)
        );
    }

    #[test]
    fn primitive_move_stops_at_a_wall_and_says_so() {
        let w = demo();
        let p = plan_task(
            &w,
            &IndoorTask::Primitive {
                action: Action::Forward,
                count: 3,
            },
            w.start,
        )
        .unwrap();
        assert_eq!(p.actions.len(), 1);
        assert!(matches!(p.stopped, Some(Blocked::Wall { .. })));
        assert_eq!(p.plan.steps.len(), 1);
    }

    /// A 1 x `length` corridor: red on the left half, green on the right, one door between.
    fn corridor(length: i32) -> World {
        let half = length / 2;
        let text = format!(
            "(name: \"corridor\", size: (x: {length}, y: 1, z: 1), rooms: [
                (colour: \"red\", cells: [(min: (x: 0, y: 0), max: (x: {}, y: 0))]),
                (colour: \"green\", cells: [(min: (x: {half}, y: 0), max: (x: {}, y: 0))]),
             ],
             doors: [(a: (x: {}, y: 0), b: (x: {half}, y: 0))],
             start: (x: 0, y: 0, z: 0))",
            half - 1,
            length - 1,
            half - 1,
        );
        World::from_ron_str(&text, "<corridor>").unwrap()
    }

    #[test]
    fn a_goal_300_moves_away_is_reachable_though_its_value_is_negative() {
        let w = corridor(600);
        let task = IndoorTask::AgentInRoom {
            room: w.room_index("green").unwrap(),
        };
        let p = plan_task(&w, &task, w.start).unwrap();
        assert_eq!(p.actions.len(), 300);
        assert!(
            p.actions.iter().all(|a| *a == Action::Right),
            "{:?}",
            p.actions
        );
        assert_eq!(p.cells.last(), Some(&Cell::new(300, 0, 0)));
    }

    #[test]
    fn unreachable_goal_is_an_error() {
        let mut w = demo();
        // Close both doors: green can no longer be reached from the red room.
        w.doors.clear();
        let task = IndoorTask::AgentInRoom {
            room: w.room_index("green").unwrap(),
        };
        assert_eq!(
            plan_task(&w, &task, w.start).unwrap_err(),
            PlanningError::Unreachable(w.start)
        );
    }
}
