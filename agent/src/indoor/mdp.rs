//! The drone MDP of a world and a goal: states are (cell, which box has been photographed),
//! actions the six moves and the photo, reward 1000 on reaching the goal and -1 per step.

use super::task::{Action, IndoorTask};
use crate::indoor::world::{Cell, Column, World};
use crate::mdp::FiniteMdp;

pub const GOAL_REWARD: f64 = 1000.0;
pub const STEP_REWARD: f64 = -1.0;

/// A state: a cell and the box whose photo the drone holds (the last one taken).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DroneState {
    pub cell: Cell,
    pub photo: Option<usize>,
}

/// Goal tasks only; primitive actions are run, not planned.
pub struct DroneMdp<'w> {
    world: &'w World,
    task: IndoorTask,
    photo_slots: usize,
    /// Room of each floor-plan column, precomputed: the solver asks it millions of times.
    room_by_column: Vec<Option<usize>>,
}

impl<'w> DroneMdp<'w> {
    pub fn new(world: &'w World, task: IndoorTask) -> Self {
        let room_by_column = (0..world.size.y)
            .flat_map(|y| (0..world.size.x).map(move |x| Column { x, y }))
            .map(|c| world.room_of(c))
            .collect();
        Self {
            world,
            task,
            photo_slots: world.boxes.len() + 1,
            room_by_column,
        }
    }

    pub fn world(&self) -> &World {
        self.world
    }

    pub fn index(&self, s: DroneState) -> usize {
        let size = self.world.size;
        let cell = ((s.cell.z * size.y + s.cell.y) * size.x + s.cell.x) as usize;
        cell * self.photo_slots + s.photo.map_or(0, |b| b + 1)
    }

    pub fn state(&self, index: usize) -> DroneState {
        let size = self.world.size;
        let (cell, slot) = (index / self.photo_slots, index % self.photo_slots);
        let cell = cell as i32;
        DroneState {
            cell: Cell::new(
                cell % size.x,
                (cell / size.x) % size.y,
                cell / (size.x * size.y),
            ),
            photo: slot.checked_sub(1),
        }
    }

    fn room_at(&self, c: Cell) -> Option<usize> {
        self.room_by_column[(c.y * self.world.size.x + c.x) as usize]
    }

    pub fn is_goal(&self, s: DroneState) -> bool {
        match self.task {
            IndoorTask::AgentInRoom { room } => self.room_at(s.cell) == Some(room),
            IndoorTask::PhotoInDrone { box_index } => s.photo == Some(box_index),
            IndoorTask::PhotoThenRoom { box_index, room } => {
                s.photo == Some(box_index) && self.room_at(s.cell) == Some(room)
            }
            IndoorTask::AgentAtCell { cell } => s.cell == cell,
            IndoorTask::Primitive { .. } => false,
        }
    }

    /// The deterministic successor of an action, or `None` when it cannot be taken (a wall,
    /// the grid's edge, an obstacle, or a photo with no box below).
    pub fn successor(&self, s: DroneState, action: Action) -> Option<DroneState> {
        match action.delta() {
            Some(d) => self
                .world
                .step(s.cell, d)
                .ok()
                .map(|cell| DroneState { cell, ..s }),
            None => self.world.box_below(s.cell).map(|b| DroneState {
                photo: Some(b),
                ..s
            }),
        }
    }
}

impl FiniteMdp for DroneMdp<'_> {
    fn num_states(&self) -> usize {
        let s = self.world.size;
        (s.x * s.y * s.z) as usize * self.photo_slots
    }

    fn num_actions(&self) -> usize {
        Action::ALL.len()
    }

    fn is_terminal(&self, state: usize) -> bool {
        let s = self.state(state);
        self.is_goal(s) || !self.world.is_free(s.cell)
    }

    fn outcomes(&self, state: usize, action: usize, visit: &mut dyn FnMut(f64, usize, f64)) {
        let s = self.state(state);
        if let Some(next) = self.successor(s, Action::ALL[action]) {
            let reward = if self.is_goal(next) {
                GOAL_REWARD
            } else {
                STEP_REWARD
            };
            visit(1.0, self.index(next), reward);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_index_round_trips() {
        let w = World::large_room();
        let mdp = DroneMdp::new(&w, IndoorTask::AgentInRoom { room: 0 });
        for i in 0..mdp.num_states() {
            assert_eq!(mdp.index(mdp.state(i)), i);
        }
    }
}
