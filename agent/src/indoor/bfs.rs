//! Breadth-first search over the drone MDP's states: the baseline value iteration is measured
//! against (`bench indoor`). With unit step costs it finds the shortest plan's length, which
//! value iteration's greedy policy must match.

use super::mdp::{DroneMdp, DroneState};
use super::task::{Action, IndoorTask};
use super::world::{Cell, World};
use std::collections::{HashSet, VecDeque};

/// Actions in the shortest plan from `start` to the task's goal; `None` if it is unreachable.
pub fn shortest_plan_length(world: &World, task: &IndoorTask, start: Cell) -> Option<usize> {
    let mdp = DroneMdp::new(world, task.clone());
    let start = DroneState {
        cell: start,
        photo: None,
    };
    let mut seen = HashSet::from([start]);
    let mut frontier = VecDeque::from([(start, 0)]);
    while let Some((s, d)) = frontier.pop_front() {
        if mdp.is_goal(s) {
            return Some(d);
        }
        for a in Action::ALL {
            if let Some(n) = mdp.successor(s, a) {
                if seen.insert(n) {
                    frontier.push_back((n, d + 1));
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::plan_task;

    #[test]
    fn value_iteration_plans_are_as_short_as_breadth_first_search() {
        for world in [World::demo_room(), World::large_room()] {
            for room in 0..world.rooms.len() {
                for box_index in 0..world.boxes.len() {
                    for task in [
                        IndoorTask::AgentInRoom { room },
                        IndoorTask::PhotoInDrone { box_index },
                        IndoorTask::PhotoThenRoom { box_index, room },
                    ] {
                        let vi = plan_task(&world, &task, world.start).unwrap();
                        let bfs = shortest_plan_length(&world, &task, world.start);
                        assert_eq!(Some(vi.actions.len()), bfs, "{task:?} in {}", world.name);
                    }
                }
            }
        }
    }

    #[test]
    fn an_already_reached_goal_is_zero_actions() {
        let w = World::demo_room();
        let red = w.room_index("red").unwrap();
        assert_eq!(
            shortest_plan_length(&w, &IndoorTask::AgentInRoom { room: red }, w.start),
            Some(0)
        );
    }
}
