//! Plans a chain of steps as one task, in order: each goal (a room, a box's photo) is its
//! own reward function solved by value iteration from where the step before ended, moves run
//! as primitive actions (stopping at a wall, and saying so), and the flight verbs become the
//! executive's steps (hold, yaw, land, take off). The whole chain is planned before anything
//! flies, so one impossible step refuses all of it.
//!
//! Solving the rewards one after another is measured against the joint optimum over the
//! whole chain (`bench indoor`, `sequence_vs_joint`): a breadth-first search over (stage,
//! cell, photo), which is what a product of the chain's LTL automaton, `F (a & F (b & ...))`,
//! with the grid would find.

use super::command::{Step, Turn};
use super::mdp::{DroneMdp, DroneState};
use super::planner::{plan_task, PlanningError};
use super::task::{Action, CallableUnit, IndoorTask, TaskError};
use super::world::{Blocked, Cell, World};
use crate::plan::{Frame, Plan, PlanStep};
use std::collections::{HashMap, VecDeque};

/// What one step of the chain became.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    pub step: Step,
    pub actions: Vec<Action>,
    /// The cells the leg visits, starting where it starts (one longer than `actions`).
    pub cells: Vec<Cell>,
    pub plan_steps: Vec<PlanStep>,
    /// A move that met a wall stops there; this says where and why.
    pub stopped: Option<Blocked>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SequencePlan {
    pub legs: Vec<Leg>,
    /// Every leg's steps in order, in room metres.
    pub plan: Plan,
}

impl SequencePlan {
    pub fn end(&self) -> Option<Cell> {
        self.legs.last().and_then(|l| l.cells.last().copied())
    }

    pub fn action_count(&self) -> usize {
        self.legs.iter().map(|l| l.actions.len()).sum()
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LegError {
    #[error(transparent)]
    Task(#[from] TaskError),
    #[error(transparent)]
    Planning(#[from] PlanningError),
    #[error("the start cell {0} cannot be reached from here")]
    NoWayBack(Cell),
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("step {index} ({step}) cannot be planned, so nothing is flown: {source}")]
pub struct SequenceError {
    /// 1-based.
    pub index: usize,
    pub step: String,
    pub source: LegError,
}

/// The task a goal step asks for.
pub fn goal_task(step: &Step, world: &World) -> Option<Result<IndoorTask, TaskError>> {
    match step {
        Step::Room(c) => Some(IndoorTask::from_grounding(CallableUnit::AgentInRoom, c, world)),
        Step::Photo(c) => Some(IndoorTask::from_grounding(CallableUnit::PhotoInDrone, c, world)),
        _ => None,
    }
}

pub fn plan_sequence(
    world: &World,
    steps: &[Step],
    start: Cell,
) -> Result<SequencePlan, SequenceError> {
    let mut legs = Vec::with_capacity(steps.len());
    let mut at = start;
    for (i, step) in steps.iter().enumerate() {
        let leg = plan_leg(world, step, at, start).map_err(|source| SequenceError {
            index: i + 1,
            step: step.to_string(),
            source,
        })?;
        at = *leg.cells.last().expect("a leg has its start cell");
        legs.push(leg);
    }
    let plan = Plan {
        frame: Frame::Room,
        steps: legs.iter().flat_map(|l| l.plan_steps.clone()).collect(),
    };
    Ok(SequencePlan { legs, plan })
}

fn plan_leg(world: &World, step: &Step, at: Cell, start: Cell) -> Result<Leg, LegError> {
    let still = |plan_steps: Vec<PlanStep>| Leg {
        step: step.clone(),
        actions: Vec::new(),
        cells: vec![at],
        plan_steps,
        stopped: None,
    };
    let primitive = |action: Action, count: u32| -> Result<Leg, LegError> {
        let p = plan_task(world, &IndoorTask::Primitive { action, count }, at)?;
        Ok(Leg {
            step: step.clone(),
            actions: p.actions,
            cells: p.cells,
            plan_steps: p.plan.steps,
            stopped: p.stopped,
        })
    };
    Ok(match step {
        Step::Room(_) | Step::Photo(_) => {
            let task = goal_task(step, world).expect("a goal step")?;
            let p = plan_task(world, &task, at)?;
            Leg {
                step: step.clone(),
                actions: p.actions,
                cells: p.cells,
                plan_steps: p.plan.steps,
                stopped: None,
            }
        }
        Step::TakePhoto => primitive(Action::TakePhoto, 1)?,
        Step::Move { direction, cells } => {
            let action = match direction.name() {
                "forward" => Action::Forward,
                "back" => Action::Back,
                "left" => Action::Left,
                "right" => Action::Right,
                "up" => Action::Up,
                _ => Action::Down,
            };
            primitive(action, *cells)?
        }
        Step::Hover { seconds } => still(vec![PlanStep::Hold { seconds: *seconds }]),
        Step::Stop => still(vec![PlanStep::Hold { seconds: 0.0 }]),
        Step::Yaw { turn, degrees } => still(vec![PlanStep::Yaw {
            degrees: match turn {
                Turn::Left => *degrees,
                Turn::Right => -*degrees,
            },
        }]),
        Step::TakeOff => still(vec![PlanStep::TakeOff]),
        Step::Land => {
            // Back in the air after a landing, the drone is on the first layer.
            let mut leg = still(vec![PlanStep::Land]);
            leg.cells.push(Cell::new(at.x, at.y, 0));
            leg
        }
        Step::Return => {
            let path = shortest_path(world, at, start).ok_or(LegError::NoWayBack(start))?;
            Leg {
                step: step.clone(),
                actions: path.1,
                plan_steps: path.0[1..]
                    .iter()
                    .map(|c| PlanStep::GoTo {
                        position: world.cell_centre_m(*c),
                    })
                    .collect(),
                cells: path.0,
                stopped: None,
            }
        }
    })
}

/// Cells and moves of a shortest path between two cells.
fn shortest_path(world: &World, from: Cell, to: Cell) -> Option<(Vec<Cell>, Vec<Action>)> {
    let mut came: HashMap<Cell, (Cell, Action)> = HashMap::new();
    let mut frontier = VecDeque::from([from]);
    let mut seen = std::collections::HashSet::from([from]);
    while let Some(c) = frontier.pop_front() {
        if c == to {
            let (mut cells, mut actions) = (vec![c], Vec::new());
            let mut at = c;
            while let Some(&(prev, a)) = came.get(&at) {
                cells.push(prev);
                actions.push(a);
                at = prev;
            }
            cells.reverse();
            actions.reverse();
            return Some((cells, actions));
        }
        for a in &Action::ALL[..6] {
            if let Ok(n) = world.step(c, a.delta().expect("a move")) {
                if seen.insert(n) {
                    came.insert(n, (c, *a));
                    frontier.push_back(n);
                }
            }
        }
    }
    None
}

/// The fewest actions that do a chain of goal steps in order, found jointly over the whole
/// chain: breadth-first search over (steps done, cell, photo held). `None` when some goal
/// cannot be reached.
pub fn joint_shortest_length(world: &World, goals: &[IndoorTask], start: Cell) -> Option<usize> {
    let mdps: Vec<DroneMdp> = goals.iter().map(|t| DroneMdp::new(world, t.clone())).collect();
    // Goals already met where the chain stands count as done at once, as the sequence does.
    let advance = |mut stage: usize, s: DroneState| {
        while stage < mdps.len() && mdps[stage].is_goal(s) {
            stage += 1;
        }
        stage
    };
    let s0 = DroneState {
        cell: start,
        photo: None,
    };
    let first = (advance(0, s0), s0);
    // (`advance` only looks at the goals; a stage reached at the start holds no photo.)
    let mut seen = std::collections::HashSet::from([first]);
    let mut frontier = VecDeque::from([(first, 0usize)]);
    while let Some(((stage, s), d)) = frontier.pop_front() {
        if stage == mdps.len() {
            return Some(d);
        }
        for a in Action::ALL {
            if let Some(n) = mdps[stage].successor(s, a) {
                // A photo counts for the goal being worked on only: a later photo goal needs
                // its own photo, as in the sequence, where each leg starts with none held.
                let reached = advance(stage, n);
                let n = if reached > stage {
                    DroneState { photo: None, ..n }
                } else {
                    n
                };
                let next = (reached, n);
                if seen.insert(next) {
                    frontier.push_back((next, d + 1));
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::command::Direction;
    use crate::indoor::world::Column;

    #[test]
    fn a_chain_is_planned_in_order_from_where_each_step_ends() {
        let w = World::demo_room();
        let steps = [
            Step::Photo("red".into()),
            Step::Room("blue".into()),
            Step::Photo("green".into()),
            Step::Room("red".into()),
        ];
        let p = plan_sequence(&w, &steps, w.start).unwrap();
        assert_eq!(p.legs.len(), 4);
        assert_eq!(p.plan.photo_count(), 2);
        for pair in p.legs.windows(2) {
            assert_eq!(pair[0].cells.last(), pair[1].cells.first());
        }
        let blue_end = p.legs[1].cells.last().unwrap();
        assert_eq!(
            w.room_of(Column {
                x: blue_end.x,
                y: blue_end.y
            }),
            w.room_index("blue")
        );
        // Photos happen over the boxes they are of, in the order asked.
        let photo_cells: Vec<usize> = p
            .legs
            .iter()
            .filter(|l| l.actions.last() == Some(&Action::TakePhoto))
            .map(|l| w.box_below(*l.cells.last().unwrap()).unwrap())
            .collect();
        assert_eq!(photo_cells, [w.box_index("red").unwrap(), w.box_index("green").unwrap()]);
    }

    #[test]
    fn one_impossible_step_refuses_the_whole_chain_by_its_number() {
        let w = World::demo_room();
        let steps = [Step::Room("red".into()), Step::Room("purple".into())];
        let err = plan_sequence(&w, &steps, w.start).unwrap_err();
        assert_eq!(err.index, 2);
        assert!(err.to_string().contains("no purple room"), "{err}");
    }

    #[test]
    fn verbs_become_executive_steps_and_return_comes_back_to_the_start() {
        let w = World::demo_room();
        let steps = [
            Step::Move {
                direction: Direction::Right,
                cells: 2,
            },
            Step::Yaw {
                turn: Turn::Right,
                degrees: 90.0,
            },
            Step::Hover { seconds: 2.0 },
            Step::Return,
            Step::Land,
        ];
        let p = plan_sequence(&w, &steps, w.start).unwrap();
        assert_eq!(p.end().map(|c| (c.x, c.y)), Some((w.start.x, w.start.y)));
        assert!(p.plan.steps.contains(&PlanStep::Yaw { degrees: -90.0 }));
        assert!(p.plan.steps.contains(&PlanStep::Hold { seconds: 2.0 }));
        assert_eq!(p.plan.steps.last(), Some(&PlanStep::Land));
        assert_eq!(p.legs[3].actions, [Action::Left, Action::Left]);
    }

    #[test]
    fn a_move_into_a_wall_stops_there_and_the_chain_goes_on() {
        let w = World::demo_room();
        let steps = [
            Step::Move {
                direction: Direction::Forward,
                cells: 3,
            },
            Step::Room("green".into()),
        ];
        let p = plan_sequence(&w, &steps, w.start).unwrap();
        assert!(matches!(p.legs[0].stopped, Some(Blocked::Wall { .. })));
        assert_eq!(p.legs[0].actions.len(), 1);
    }

    #[test]
    fn solving_in_order_is_never_shorter_than_the_joint_optimum() {
        let w = World::large_room();
        let goals = [
            IndoorTask::PhotoInDrone { box_index: 0 },
            IndoorTask::AgentInRoom { room: 2 },
            IndoorTask::PhotoInDrone { box_index: 1 },
        ];
        let steps = [
            Step::Photo(w.boxes[0].colour.clone()),
            Step::Room(w.rooms[2].colour.clone()),
            Step::Photo(w.boxes[1].colour.clone()),
        ];
        let seq = plan_sequence(&w, &steps, w.start).unwrap().action_count();
        let joint = joint_shortest_length(&w, &goals, w.start).unwrap();
        assert!(joint <= seq, "joint {joint} sequence {seq}");
    }
}
