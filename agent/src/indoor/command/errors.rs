//! Why a command, or one step of it, cannot be done: each names the problem, and nothing is
//! flown.

use crate::flying::vehicle::MAX_DURATION_S;
use crate::indoor::language::IndoorGroundingError;

/// Why one step cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    #[error(transparent)]
    Grounding(#[from] IndoorGroundingError),
    #[error(
        "a move {direction} of {cells} cells ({metres:.2} m) would pass {wall}: the room is \
         {size} cells ({size_m:.2} m) {extent}"
    )]
    PastWall {
        direction: &'static str,
        cells: u32,
        metres: f64,
        wall: &'static str,
        size: i32,
        size_m: f64,
        extent: &'static str,
    },
    #[error("a hover of {seconds} s is longer than the drone may hold ({MAX_DURATION_S} s)")]
    TooLong { seconds: f64 },
    #[error("a move of no distance ({amount}) is not a move")]
    NoDistance { amount: String },
    #[error("this world has nothing {word} (rooms: {rooms}; boxes: {boxes})")]
    NoSuchColour {
        word: String,
        rooms: String,
        boxes: String,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    #[error("the command is empty")]
    Empty,
    #[error(
        "no word of {command:?} names a room, a box, a move or a flight verb this drone knows"
    )]
    NothingUnderstood { command: String },
    #[error("step {index} ({clause:?}) cannot be done, so nothing is flown: {reason}")]
    Step {
        /// 1-based, in the order the steps would be flown.
        index: usize,
        clause: String,
        reason: StepError,
    },
}
