//! What an indoor command asks for: a reward function (callable unit + argument, I-DRAGGN
//! style) or a primitive action repeated a number of times.

use crate::indoor::world::{Cell, World};
use serde::{Deserialize, Serialize};

/// The callable units of the drone corpus. Goal units are reward functions; the others are
/// primitive actions run as they are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CallableUnit {
    PhotoInDroneAgentInRoom,
    AgentInRoom,
    PhotoInDrone,
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
    TakePhoto,
}

impl CallableUnit {
    pub const ALL: [CallableUnit; 10] = [
        Self::PhotoInDroneAgentInRoom,
        Self::AgentInRoom,
        Self::PhotoInDrone,
        Self::Forward,
        Self::Back,
        Self::Left,
        Self::Right,
        Self::Up,
        Self::Down,
        Self::TakePhoto,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::PhotoInDroneAgentInRoom => "photo_in_drone_agent_in_room",
            Self::AgentInRoom => "agent_in_room",
            Self::PhotoInDrone => "photo_in_drone",
            Self::Forward => "forward",
            Self::Back => "back",
            Self::Left => "left",
            Self::Right => "right",
            Self::Up => "up",
            Self::Down => "down",
            Self::TakePhoto => "take_photo",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|u| u.name() == name)
    }

    pub fn is_goal(self) -> bool {
        matches!(
            self,
            Self::PhotoInDroneAgentInRoom | Self::AgentInRoom | Self::PhotoInDrone
        )
    }

    /// Whether an argument has the shape this unit takes (without looking at a world).
    pub fn accepts(self, argument: &str) -> bool {
        let is_word = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_lowercase());
        match self {
            Self::PhotoInDroneAgentInRoom => argument
                .split_once('_')
                .is_some_and(|(a, b)| is_word(a) && is_word(b)),
            Self::AgentInRoom | Self::PhotoInDrone => is_word(argument),
            Self::TakePhoto => argument == "0",
            _ => argument.parse::<u32>().is_ok(),
        }
    }

    fn action(self) -> Option<Action> {
        Some(match self {
            Self::Forward => Action::Forward,
            Self::Back => Action::Back,
            Self::Left => Action::Left,
            Self::Right => Action::Right,
            Self::Up => Action::Up,
            Self::Down => Action::Down,
            Self::TakePhoto => Action::TakePhoto,
            _ => return None,
        })
    }
}

impl std::fmt::Display for CallableUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The drone's primitive actions, in the MDP's action numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
    TakePhoto,
}

impl Action {
    pub const ALL: [Action; 7] = [
        Self::Forward,
        Self::Back,
        Self::Left,
        Self::Right,
        Self::Up,
        Self::Down,
        Self::TakePhoto,
    ];

    /// The cell offset of a move; `None` for the photo.
    pub fn delta(self) -> Option<(i32, i32, i32)> {
        Some(match self {
            Self::Forward => (0, 1, 0),
            Self::Back => (0, -1, 0),
            Self::Right => (1, 0, 0),
            Self::Left => (-1, 0, 0),
            Self::Up => (0, 0, 1),
            Self::Down => (0, 0, -1),
            Self::TakePhoto => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Back => "back",
            Self::Left => "left",
            Self::Right => "right",
            Self::Up => "up",
            Self::Down => "down",
            Self::TakePhoto => "take_photo",
        }
    }
}

/// A grounded indoor task, checked against a world.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum IndoorTask {
    /// Reach any cell of a room.
    AgentInRoom { room: usize },
    /// Photograph a box (from a cell above it).
    PhotoInDrone { box_index: usize },
    /// Photograph a box, then reach a room with that photo taken.
    PhotoThenRoom { box_index: usize, room: usize },
    /// Run a primitive action `count` times (a photo runs once).
    Primitive { action: Action, count: u32 },
    /// Reach one cell: a goal placed by hand (the desktop app's markers), never by language.
    AgentAtCell { cell: Cell },
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum TaskError {
    #[error("unknown callable unit {0:?}")]
    UnknownUnit(String),
    #[error("argument {argument:?} does not fit callable unit {unit}")]
    BadArgument {
        unit: CallableUnit,
        argument: String,
    },
    #[error("this world has no {colour} room (rooms: {known})")]
    NoSuchRoom { colour: String, known: String },
    #[error("this world has no {colour} box (boxes: {known})")]
    NoSuchBox { colour: String, known: String },
    #[error("a move of {0} cells is more than this planner runs at once (at most 100)")]
    TooManySteps(u32),
}

impl IndoorTask {
    /// Checks a callable unit and argument against the world.
    pub fn from_grounding(
        unit: CallableUnit,
        argument: &str,
        world: &World,
    ) -> Result<Self, TaskError> {
        if !unit.accepts(argument) {
            return Err(TaskError::BadArgument {
                unit,
                argument: argument.to_string(),
            });
        }
        let room = |colour: &str| room_named(world, colour);
        let box_index = |colour: &str| box_named(world, colour);
        Ok(match unit {
            CallableUnit::AgentInRoom => Self::AgentInRoom {
                room: room(argument)?,
            },
            CallableUnit::PhotoInDrone => Self::PhotoInDrone {
                box_index: box_index(argument)?,
            },
            CallableUnit::PhotoInDroneAgentInRoom => {
                let (b, r) = argument.split_once('_').expect("checked by accepts");
                Self::PhotoThenRoom {
                    box_index: box_index(b)?,
                    room: room(r)?,
                }
            }
            _ => {
                let action = unit.action().expect("non-goal units are actions");
                let count = argument.parse::<u32>().expect("checked by accepts");
                if count > 100 {
                    return Err(TaskError::TooManySteps(count));
                }
                Self::Primitive {
                    action,
                    count: if action == Action::TakePhoto {
                        1
                    } else {
                        count
                    },
                }
            }
        })
    }

    /// The room a goal ends in, if it names one.
    pub fn room(&self) -> Option<usize> {
        match *self {
            Self::AgentInRoom { room } | Self::PhotoThenRoom { room, .. } => Some(room),
            _ => None,
        }
    }

    /// The reward function (or action) in words.
    pub fn describe(&self, world: &World) -> String {
        match self {
            Self::AgentInRoom { room } => format!(
                "reward 1000 when the drone is anywhere in the {} room; -1 per step",
                world.rooms[*room].colour
            ),
            Self::PhotoInDrone { box_index } => format!(
                "reward 1000 once the drone holds a photo of the {} box; -1 per step",
                world.boxes[*box_index].colour
            ),
            Self::PhotoThenRoom { box_index, room } => format!(
                "reward 1000 when the drone holds a photo of the {} box and is in the {} room; -1 per step",
                world.boxes[*box_index].colour, world.rooms[*room].colour
            ),
            Self::AgentAtCell { cell } => {
                format!("reward 1000 when the drone is in cell {cell}; -1 per step")
            }
            Self::Primitive { action: Action::TakePhoto, .. } => {
                "primitive action: take a photo of what is below".to_string()
            }
            Self::Primitive { action, count } => {
                format!("primitive action: move {} {} cell(s)", action.name(), count)
            }
        }
    }
}

/// The index of the room of this colour, or an error listing the rooms there are.
pub fn room_named(world: &World, colour: &str) -> Result<usize, TaskError> {
    world
        .room_index(colour)
        .ok_or_else(|| TaskError::NoSuchRoom {
            colour: colour.to_string(),
            known: colours(world.rooms.iter().map(|r| r.colour.as_str())),
        })
}

/// The index of the box of this colour, or an error listing the boxes there are.
pub fn box_named(world: &World, colour: &str) -> Result<usize, TaskError> {
    world.box_index(colour).ok_or_else(|| TaskError::NoSuchBox {
        colour: colour.to_string(),
        known: colours(world.boxes.iter().map(|b| b.colour.as_str())),
    })
}

fn colours<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names.collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grounding_checks_the_world() {
        let w = World::demo_room();
        assert_eq!(
            IndoorTask::from_grounding(CallableUnit::AgentInRoom, "green", &w),
            Ok(IndoorTask::AgentInRoom { room: 1 })
        );
        let err = IndoorTask::from_grounding(CallableUnit::AgentInRoom, "purple", &w).unwrap_err();
        assert_eq!(
            err.to_string(),
            "this world has no purple room (rooms: red, green, blue)"
        );
        assert!(matches!(
            IndoorTask::from_grounding(CallableUnit::Forward, "blue", &w),
            Err(TaskError::BadArgument { .. })
        ));
        assert_eq!(
            IndoorTask::from_grounding(CallableUnit::PhotoInDroneAgentInRoom, "blue_green", &w),
            Ok(IndoorTask::PhotoThenRoom {
                box_index: 2,
                room: 1
            })
        );
    }
}
