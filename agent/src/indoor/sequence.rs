//! Plans a chain of steps as one task, in order. Moves run as primitive actions (stopping at
//! a wall, and saying so), the flight verbs become the executive's steps (hold, yaw, land,
//! take off), "return" is a shortest path to the start, and each run of consecutive goals (a
//! room, a box's photo) is planned as one task. The whole chain is planned before anything
//! flies, so one impossible step refuses all of it. A room the drone is asked to land in
//! ("land in the green room") is planned on to the room's bare floor, so it does not touch
//! down on a box in the room.
//!
//! Two ways to plan a run of goals were measured (`bench indoor`, `sequence_vs_joint_*`): a
//! sequence of reward functions, each solved by value iteration from where the one before
//! ended, and the joint optimum over the run, a breadth-first search over (goals done, cell,
//! photo) — the product of the run's LTL automaton `F (a & F (b & ...))` with the grid, whose
//! states are exactly the goals done. On every chain of two and three goals in both shipped
//! worlds (180 each) the two plans are equally long; the joint search is never longer by
//! construction and found its plans five to eight times faster, so it is the default, and
//! the in-order planner stays selectable.

use super::command::{Step, Turn};
use super::landing::walk_back;
use super::mdp::{DroneMdp, DroneState};
use super::planner::{goto_steps, plan_task, way_to_floor, PlanningError};
use super::task::{room_named, Action, CallableUnit, IndoorTask, TaskError};
use super::world::{Blocked, Cell, World};
use crate::flying::plan::{Frame, Plan, PlanStep};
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
        Step::Room(c) => Some(IndoorTask::from_grounding(
            CallableUnit::AgentInRoom,
            c,
            world,
        )),
        Step::Photo(c) => Some(IndoorTask::from_grounding(
            CallableUnit::PhotoInDrone,
            c,
            world,
        )),
        _ => None,
    }
}

/// How a run of consecutive goal steps is planned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalPlanner {
    /// Jointly, for the fewest actions over the whole run: breadth-first search over (goals
    /// done, cell, photo held), the product a chain's LTL automaton `F (a & F (b & ...))`
    /// makes with the grid. The default: never longer, and faster (`bench indoor`).
    Joint,
    /// One reward function after another, each solved by value iteration from where the
    /// one before ended.
    InOrder,
}

pub fn plan_sequence(
    world: &World,
    steps: &[Step],
    start: Cell,
) -> Result<SequencePlan, SequenceError> {
    plan_sequence_with(world, steps, start, GoalPlanner::Joint)
}

pub fn plan_sequence_with(
    world: &World,
    steps: &[Step],
    start: Cell,
    planner: GoalPlanner,
) -> Result<SequencePlan, SequenceError> {
    let mut legs = Vec::with_capacity(steps.len());
    let mut at = start;
    let mut i = 0;
    while i < steps.len() {
        let run = steps[i..].iter().take_while(|s| s.is_goal()).count();
        let mut new: Vec<Leg> = if run > 1 && planner == GoalPlanner::Joint {
            match plan_goal_run(world, &steps[i..i + run], at) {
                Some(legs) => legs,
                // No joint plan: the goals one by one say which cannot be reached.
                None => plan_in_order(world, &steps[i..i + run], at, start, i)?,
            }
        } else {
            let n = run.max(1);
            plan_in_order(world, &steps[i..i + n], at, start, i)?
        };
        let last = i + new.len() - 1;
        if lands_in_room(steps, last) {
            let leg = new.last_mut().expect("a run plans at least one leg");
            on_to_floor(world, leg).map_err(|source| SequenceError {
                index: last + 1,
                step: leg.step.to_string(),
                source,
            })?;
        }
        i += new.len();
        at = *new
            .last()
            .and_then(|l| l.cells.last())
            .expect("a leg has its start cell");
        legs.extend(new);
    }
    let plan = Plan {
        frame: Frame::Room,
        steps: legs.iter().flat_map(|l| l.plan_steps.clone()).collect(),
    };
    Ok(SequencePlan { legs, plan })
}

/// Whether step `k` asks to land in a room: a room step followed by a landing, with only steps
/// that stay where they are (hover, turn, stop, take off) between. A photo between keeps the drone where
/// the room was reached, so the photo is of what the plan found there. The executive's own
/// landing after a chain that ends in a room is a safe end, not a landing that was asked for,
/// so such a chain is planned as before (and the joint plan stays the optimum
/// `joint_shortest_length` finds).
fn lands_in_room(steps: &[Step], k: usize) -> bool {
    if !matches!(steps[k], Step::Room(_)) {
        return false;
    }
    for s in &steps[k + 1..] {
        match s {
            Step::Land => return true,
            Step::Hover { .. } | Step::Yaw { .. } | Step::Stop | Step::TakeOff => {}
            _ => return false,
        }
    }
    false
}

/// Carries a room leg on, inside the room, to the nearest cell over its bare floor.
fn on_to_floor(world: &World, leg: &mut Leg) -> Result<(), LegError> {
    let Step::Room(colour) = &leg.step else {
        unreachable!("only a room leg lands in its room")
    };
    let room = room_named(world, colour)?;
    let end = *leg.cells.last().expect("a leg has its start cell");
    let (cells, actions) = way_to_floor(world, room, end)?;
    leg.plan_steps.extend(goto_steps(world, &cells[1..]));
    leg.actions.extend(actions);
    leg.cells.extend(&cells[1..]);
    Ok(())
}

fn plan_in_order(
    world: &World,
    steps: &[Step],
    mut at: Cell,
    start: Cell,
    first_index: usize,
) -> Result<Vec<Leg>, SequenceError> {
    let mut legs = Vec::with_capacity(steps.len());
    for (k, step) in steps.iter().enumerate() {
        let leg = plan_leg(world, step, at, start).map_err(|source| SequenceError {
            index: first_index + k + 1,
            step: step.to_string(),
            source,
        })?;
        at = *leg.cells.last().expect("a leg has its start cell");
        legs.push(leg);
    }
    Ok(legs)
}

/// The fewest actions that do a run of goal steps in order, one leg per goal; `None` when
/// some goal (or the world) rules a joint plan out.
fn plan_goal_run(world: &World, goals: &[Step], start: Cell) -> Option<Vec<Leg>> {
    let tasks: Vec<IndoorTask> = goals
        .iter()
        .map(|g| goal_task(g, world).and_then(Result::ok))
        .collect::<Option<_>>()?;
    let path = joint_search(world, &tasks, start)?;
    let mut legs: Vec<Leg> = Vec::with_capacity(goals.len());
    let mut stage_of_leg = 0;
    let mut current = Leg {
        step: goals[0].clone(),
        actions: Vec::new(),
        cells: vec![start],
        plan_steps: Vec::new(),
        stopped: None,
    };
    let push_done = |legs: &mut Vec<Leg>, current: &mut Leg, stage: &mut usize, upto: usize| {
        while *stage < upto {
            let at = *current.cells.last().expect("a leg has its start cell");
            let next = Leg {
                step: goals
                    .get(*stage + 1)
                    .cloned()
                    .unwrap_or_else(|| goals[0].clone()),
                actions: Vec::new(),
                cells: vec![at],
                plan_steps: Vec::new(),
                stopped: None,
            };
            legs.push(std::mem::replace(current, next));
            *stage += 1;
        }
    };
    push_done(&mut legs, &mut current, &mut stage_of_leg, path.first_stage);
    for (action, cell, stage) in path.moves {
        current.actions.push(action);
        current.cells.push(cell);
        current.plan_steps.push(match action {
            Action::TakePhoto => PlanStep::TakePhoto,
            _ => PlanStep::GoTo {
                position: world.cell_centre_m(cell),
            },
        });
        push_done(&mut legs, &mut current, &mut stage_of_leg, stage);
    }
    debug_assert_eq!(legs.len(), goals.len());
    Some(legs)
}

struct JointPath {
    /// Goals already met where the run starts.
    first_stage: usize,
    /// Each action, the cell after it and how many goals are done after it.
    moves: Vec<(Action, Cell, usize)>,
}

/// Breadth-first search over (goals done, drone state); a photo counts for the goal being
/// worked on only, so each photo goal takes its own photo, as in the in-order planner.
fn joint_search(world: &World, goals: &[IndoorTask], start: Cell) -> Option<JointPath> {
    if !world.is_free(start) {
        return None;
    }
    let mdps: Vec<DroneMdp> = goals
        .iter()
        .map(|t| DroneMdp::new(world, t.clone()))
        .collect();
    // Each goal met drops the photo held, so the next goal needs a photo of its own, taken
    // after this one: a photo taken early never counts for a later goal.
    let advance = |mut stage: usize, mut s: DroneState| {
        while stage < mdps.len() && mdps[stage].is_goal(s) {
            stage += 1;
            s.photo = None;
        }
        (stage, s)
    };
    type Node = (usize, DroneState);
    let first: Node = advance(
        0,
        DroneState {
            cell: start,
            photo: None,
        },
    );
    let mut came: HashMap<Node, (Node, Action)> = HashMap::new();
    let mut seen = std::collections::HashSet::from([first]);
    let mut frontier = VecDeque::from([first]);
    while let Some(node) = frontier.pop_front() {
        let (stage, s) = node;
        if stage == mdps.len() {
            let mut moves = Vec::new();
            let mut at = node;
            while let Some(&(prev, a)) = came.get(&at) {
                moves.push((a, at.1.cell, at.0));
                at = prev;
            }
            moves.reverse();
            return Some(JointPath {
                first_stage: first.0,
                moves,
            });
        }
        for a in Action::ALL {
            if let Some(n) = mdps[stage].successor(s, a) {
                let next = advance(stage, n);
                if seen.insert(next) {
                    came.insert(next, (node, a));
                    frontier.push_back(next);
                }
            }
        }
    }
    None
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
        Step::Move { direction, cells } => primitive(direction.action(), *cells)?,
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
            return Some(walk_back(&came, c));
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

/// The fewest actions that do a chain of goals in order, found jointly over the chain; `None`
/// when some goal cannot be reached.
pub fn joint_shortest_length(world: &World, goals: &[IndoorTask], start: Cell) -> Option<usize> {
    joint_search(world, goals, start).map(|p| p.moves.len())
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
        assert_eq!(
            photo_cells,
            [w.box_index("red").unwrap(), w.box_index("green").unwrap()]
        );
    }

    /// Where the drone touches down: the cell the landing leg comes down from.
    fn touch_down_from(p: &SequencePlan) -> Cell {
        let land = p.legs.iter().rposition(|l| l.step == Step::Land).unwrap();
        p.legs[land].cells[0]
    }

    #[test]
    fn blue_room_red_box_then_land_in_green_lands_on_the_green_floor_beside_the_box() {
        // The red box stands in the green room, so its photo already has the drone in green,
        // over the box: the landing goes one cell on, to bare floor.
        let w = World::demo_room();
        let steps = [
            Step::Room("blue".into()),
            Step::Photo("red".into()),
            Step::Room("green".into()),
            Step::Land,
        ];
        let p = plan_sequence(&w, &steps, w.start).unwrap();
        let photo_at = *p.legs[1].cells.last().unwrap();
        assert_eq!(w.box_below(photo_at), w.box_index("red"));
        assert_eq!(p.legs[2].cells.first(), Some(&photo_at));
        // Of the two bare cells one move away, (0, 2) comes first in cell order.
        let down = touch_down_from(&p);
        assert_eq!((down.x, down.y), (0, 2));
        assert_eq!(p.end(), Some(Cell::new(0, 2, 0)));
        assert_eq!(p.plan.photo_count(), 1);
        assert_eq!(p.plan.steps.last(), Some(&PlanStep::Land));
    }

    #[test]
    fn a_land_in_room_plan_never_ends_above_a_box_and_keeps_its_photos() {
        for w in [World::demo_room(), World::large_room()] {
            let starts: Vec<Cell> = w.cells().filter(|c| w.is_free(*c)).collect();
            for room in &w.rooms {
                let c = room.colour.clone();
                let mut chains = vec![vec![Step::Room(c.clone())]];
                for b in &w.boxes {
                    chains.push(vec![Step::Photo(b.colour.clone()), Step::Room(c.clone())]);
                }
                for chain in chains {
                    for &start in &starts {
                        let mut landing = chain.clone();
                        landing.push(Step::Land);
                        let p = plan_sequence(&w, &landing, start).unwrap();
                        let down = touch_down_from(&p);
                        assert!(
                            w.box_below(down).is_none()
                                && crate::indoor::landing::lands_on_floor(&w, down),
                            "{landing:?} from {start} in {} comes down from {down}",
                            w.name
                        );
                        assert_eq!(
                            w.room_of(Column {
                                x: down.x,
                                y: down.y
                            }),
                            w.room_index(&c)
                        );
                        // The photos are those of the same chain planned without landing.
                        let flying = plan_sequence(&w, &chain, start).unwrap();
                        let photos = |p: &SequencePlan| -> Vec<(usize, Cell)> {
                            p.legs
                                .iter()
                                .enumerate()
                                .filter(|(_, l)| l.actions.last() == Some(&Action::TakePhoto))
                                .map(|(i, l)| (i, *l.cells.last().unwrap()))
                                .collect()
                        };
                        assert_eq!(photos(&p), photos(&flying));
                    }
                }
            }
        }
    }

    #[test]
    fn a_room_with_no_floor_to_land_on_refuses_the_landing_by_its_step() {
        let text = "(name: \"cupboard\", size: (x: 2, y: 1, z: 1),
            rooms: [(colour: \"red\", cells: [(min: (x: 0, y: 0), max: (x: 0, y: 0))]),
                    (colour: \"blue\", cells: [(min: (x: 1, y: 0), max: (x: 1, y: 0))])],
            doors: [(a: (x: 0, y: 0), b: (x: 1, y: 0))],
            boxes: [(colour: \"green\", cell: (x: 1, y: 0))],
            start: (x: 0, y: 0, z: 0))";
        let w = World::from_ron_str(text, "<cupboard>").unwrap();
        // Flying into the blue room is fine; landing in it is not.
        plan_sequence(
            &w,
            &[
                Step::Room("blue".into()),
                Step::Hover { seconds: 1.0 },
                Step::Move {
                    direction: Direction::Left,
                    cells: 1,
                },
            ],
            w.start,
        )
        .unwrap();
        let err = plan_sequence(&w, &[Step::Room("blue".into()), Step::Land], w.start).unwrap_err();
        assert_eq!(err.index, 1);
        assert!(
            err.to_string().contains("cannot land in the blue room"),
            "{err}"
        );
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
    fn the_joint_plan_is_never_longer_than_solving_in_order_and_keeps_one_leg_per_goal() {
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
        let in_order = plan_sequence_with(&w, &steps, w.start, GoalPlanner::InOrder).unwrap();
        let joint = plan_sequence(&w, &steps, w.start).unwrap();
        assert!(joint.action_count() <= in_order.action_count());
        assert_eq!(
            Some(joint.action_count()),
            joint_shortest_length(&w, &goals, w.start)
        );
        // The joint plan is still one leg per goal, each ending where its goal holds.
        assert_eq!(joint.legs.len(), 3);
        for pair in joint.legs.windows(2) {
            assert_eq!(pair[0].cells.last(), pair[1].cells.first());
        }
        let photo_leg = |l: &Leg| {
            l.actions.last() == Some(&Action::TakePhoto)
                && w.box_below(*l.cells.last().unwrap()).is_some()
        };
        assert!(photo_leg(&joint.legs[0]) && photo_leg(&joint.legs[2]));
        let blue = joint.legs[1].cells.last().unwrap();
        assert_eq!(
            w.room_of(Column {
                x: blue.x,
                y: blue.y
            }),
            Some(2)
        );
    }
}
