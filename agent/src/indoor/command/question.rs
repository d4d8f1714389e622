//! A question back to the user when a command leaves out which room or box, and the rule
//! that takes the only one when the world has just one.

use std::fmt;

/// What the command is about when it must ask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Asked {
    Room,
    Box,
}

impl Asked {
    pub fn name(self) -> &'static str {
        match self {
            Self::Room => "room",
            Self::Box => "box",
        }
    }
}

/// A question back to the user instead of a guess: "which room: red, green or blue?".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Question {
    pub about: Asked,
    pub choices: Vec<String>,
    /// The clause that left it open.
    pub clause: String,
}

impl fmt::Display for Question {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let choices = match self.choices.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        write!(f, "which {}: {choices}?", self.about.name())
    }
}
