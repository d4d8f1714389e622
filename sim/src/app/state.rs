//! What the panels hold between frames (`Ui`), a question or refusal waiting for the user's
//! choice (`Choice`), the command text edited by that choice (`replace_phrase`), and the
//! app's lines on stdout (`say`). A leaf of the app: the panels, the markers, the pins, the
//! city's panel parts and the per-frame sync all use it, and it uses none of them.

use crate::live::Live;
use bevy::prelude::*;
use std::collections::VecDeque;
use std::io::Write;
use std::time::Instant;

/// Lines on stdout, flushed at once: a test or a script reads them while the app runs.
pub fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

/// A question or a refusal, waiting for the user's choice.
#[derive(Debug, Clone)]
pub enum Choice {
    Ask {
        question: String,
        /// Each answer's button, and the command it sends.
        answers: Vec<(String, String)>,
    },
    Refused {
        reason: String,
        suggestions: Vec<String>,
    },
}

#[derive(Resource, Default)]
pub struct Ui {
    pub command: String,
    pub(super) focused_once: bool,
    pub(super) refocus: bool,
    /// The last command's reading, in words.
    pub reading: Vec<String>,
    pub choice: Option<Choice>,
    pub(super) log: VecDeque<String>,
    pub photos: Vec<(Handle<Image>, [f64; 3])>,
    pub last_result: Option<String>,
    pub live: Option<Live>,
    /// When the last command was sent, until the drone moves.
    pub submitted_at: Option<Instant>,
    pub latencies_ms: Vec<f64>,
    pub(super) frame_s: VecDeque<f32>,
}

impl Ui {
    /// With `command` in the command box.
    pub fn with_command(command: String) -> Self {
        Self {
            command,
            ..Self::default()
        }
    }

    pub fn log(&mut self, line: String) {
        if self.log.len() == 200 {
            self.log.pop_front();
        }
        self.log.push_back(line);
    }
}

/// `command` with `phrase` (matched without regard to case) replaced by `with`; `None` when
/// the phrase is not in it.
pub fn replace_phrase(command: &str, phrase: &str, with: &str) -> Option<String> {
    let i = command.to_lowercase().find(&phrase.to_lowercase())?;
    // Lower-casing keeps byte offsets only in ASCII.
    (!phrase.is_empty() && command.is_ascii())
        .then(|| format!("{}{with}{}", &command[..i], &command[i + phrase.len()..]))
}
