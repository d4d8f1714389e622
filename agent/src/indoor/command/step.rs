//! One step of a spoken command, in the words the evaluation compares: `room red`,
//! `photo blue`, `take_photo`, `move forward 3`, `takeoff`, `land`, `hover 5`, `yaw left 90`,
//! `return`, `stop`. A chain is its steps joined by ` ; `.

use crate::indoor::task::Action;
use crate::indoor::world::World;
use crate::indoor::CallableUnit;
use crate::indoor::IndoorTask;
use std::fmt;

/// A direction of a primitive move, in the room frame the planner uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
}

impl Direction {
    pub const ALL: [Direction; 6] = [
        Self::Forward,
        Self::Back,
        Self::Left,
        Self::Right,
        Self::Up,
        Self::Down,
    ];

    /// The planner's primitive action for a move this way.
    pub fn action(self) -> Action {
        match self {
            Self::Forward => Action::Forward,
            Self::Back => Action::Back,
            Self::Left => Action::Left,
            Self::Right => Action::Right,
            Self::Up => Action::Up,
            Self::Down => Action::Down,
        }
    }

    /// The direction of a move action; `None` for the photo.
    pub fn of_action(action: Action) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.action() == action)
    }

    pub fn name(self) -> &'static str {
        self.action().name()
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.name() == name)
    }

    pub fn is_vertical(self) -> bool {
        matches!(self, Self::Up | Self::Down)
    }
}

/// Which way a turn goes, seen from above: left is counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Turn {
    Left,
    Right,
}

impl Turn {
    pub fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// Reach any cell of the room of this colour.
    Room(String),
    /// Photograph the box of this colour.
    Photo(String),
    /// Take a photo of whatever is below.
    TakePhoto,
    Move {
        direction: Direction,
        cells: u32,
    },
    TakeOff,
    Land,
    Hover {
        seconds: f64,
    },
    Yaw {
        turn: Turn,
        degrees: f64,
    },
    /// Fly back to the cell the command started from.
    Return,
    /// Stop moving and hold where the drone is.
    Stop,
}

impl Step {
    /// Steps that name a place the world must have (rooms and boxes); the rest are verbs.
    pub fn is_goal(&self) -> bool {
        matches!(self, Self::Room(_) | Self::Photo(_))
    }
}

/// Whole numbers print without a decimal point (`hover 5`), others with what they need.
fn number(f: &mut fmt::Formatter<'_>, v: f64) -> fmt::Result {
    if v.fract() == 0.0 && v.abs() < 1e9 {
        write!(f, "{}", v as i64)
    } else {
        write!(f, "{v}")
    }
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Room(c) => write!(f, "room {c}"),
            Self::Photo(c) => write!(f, "photo {c}"),
            Self::TakePhoto => f.write_str("take_photo"),
            Self::Move { direction, cells } => write!(f, "move {} {cells}", direction.name()),
            Self::TakeOff => f.write_str("takeoff"),
            Self::Land => f.write_str("land"),
            Self::Hover { seconds } => {
                f.write_str("hover ")?;
                number(f, *seconds)
            }
            Self::Yaw { turn, degrees } => {
                write!(f, "yaw {} ", turn.name())?;
                number(f, *degrees)
            }
            Self::Return => f.write_str("return"),
            Self::Stop => f.write_str("stop"),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("step {text:?} is not one of: room C, photo C, take_photo, move D N, takeoff, land, hover S, yaw left|right DEG, return, stop")]
pub struct StepParseError {
    pub text: String,
}

impl std::str::FromStr for Step {
    type Err = StepParseError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || StepParseError {
            text: text.to_string(),
        };
        let words: Vec<&str> = text.split_whitespace().collect();
        let colour = |c: &str| {
            if !c.is_empty() && c.bytes().all(|b| b.is_ascii_lowercase()) {
                Ok(c.to_string())
            } else {
                Err(bad())
            }
        };
        let seconds = |s: &str| match s.parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
            _ => Err(bad()),
        };
        Ok(match words[..] {
            ["room", c] => Self::Room(colour(c)?),
            ["photo", c] => Self::Photo(colour(c)?),
            ["take_photo"] => Self::TakePhoto,
            ["move", d, n] => Self::Move {
                direction: Direction::from_name(d).ok_or_else(bad)?,
                cells: n.parse().map_err(|_| bad())?,
            },
            ["takeoff"] => Self::TakeOff,
            ["land"] => Self::Land,
            ["hover", s] => Self::Hover {
                seconds: seconds(s)?,
            },
            ["yaw", t, d] => Self::Yaw {
                turn: match t {
                    "left" => Turn::Left,
                    "right" => Turn::Right,
                    _ => return Err(bad()),
                },
                degrees: seconds(d)?,
            },
            ["return"] => Self::Return,
            ["stop"] => Self::Stop,
            _ => return Err(bad()),
        })
    }
}

/// Steps in the evaluation's words, joined by ` ; `.
pub fn steps_text(steps: &[Step]) -> String {
    steps
        .iter()
        .map(Step::to_string)
        .collect::<Vec<_>>()
        .join(" ; ")
}

/// The steps of a goal task the grounder returned (`None` for a primitive action, whose
/// reading depends on the words around it).
pub fn goal_steps(task: &IndoorTask, world: &World) -> Option<Vec<Step>> {
    let room = |i: usize| Step::Room(world.rooms[i].colour.clone());
    let photo = |i: usize| Step::Photo(world.boxes[i].colour.clone());
    Some(match *task {
        IndoorTask::AgentInRoom { room: r } => vec![room(r)],
        IndoorTask::PhotoInDrone { box_index } => vec![photo(box_index)],
        IndoorTask::PhotoThenRoom { box_index, room: r } => vec![photo(box_index), room(r)],
        IndoorTask::Primitive { .. } | IndoorTask::AgentAtCell { .. } => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_reads_back_what_it_prints() {
        let steps = [
            Step::Room("red".into()),
            Step::Photo("blue".into()),
            Step::TakePhoto,
            Step::Move {
                direction: Direction::Up,
                cells: 3,
            },
            Step::TakeOff,
            Step::Land,
            Step::Hover { seconds: 2.5 },
            Step::Yaw {
                turn: Turn::Left,
                degrees: 90.0,
            },
            Step::Return,
            Step::Stop,
        ];
        for s in steps {
            assert_eq!(s.to_string().parse::<Step>(), Ok(s.clone()), "{s}");
        }
        assert_eq!(Step::Hover { seconds: 5.0 }.to_string(), "hover 5");
    }

    #[test]
    fn malformed_steps_are_named() {
        for bad in [
            "room",
            "move sideways 2",
            "move up two",
            "hover -1",
            "fly",
            "yaw up 9",
        ] {
            assert_eq!(
                bad.parse::<Step>(),
                Err(StepParseError { text: bad.into() })
            );
        }
    }
}

/// Where a step came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The flight-verb rules, or an asked-for thing the world has only one of.
    Rule,
    /// The neural grounder's callable unit and argument, with its confidence.
    Model {
        unit: CallableUnit,
        argument: String,
        confidence: f32,
    },
}
