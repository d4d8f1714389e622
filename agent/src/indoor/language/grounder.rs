//! From a typed command to a checked indoor task: refuses empty commands, commands about
//! things the world lacks, and guesses below a confidence threshold, before any planning.

use super::predictor::{DroneModelError, Prediction, Predictor};
use crate::indoor::world::{is_colour_word, World};
use crate::indoor::{CallableUnit, IndoorTask, TaskError};
use crate::text::tokenize;
use std::path::Path;

/// Below this probability the grounder refuses rather than guesses.
pub const DEFAULT_CONFIDENCE_THRESHOLD: f32 = 0.5;

#[derive(Debug, Clone, PartialEq)]
pub struct IndoorGrounding {
    pub unit: CallableUnit,
    pub argument: String,
    pub confidence: f32,
    pub task: IndoorTask,
}

#[derive(Debug, thiserror::Error)]
pub enum IndoorGroundingError {
    #[error("the command is empty")]
    Empty,
    #[error("no word of {command:?} is one the model knows")]
    NoKnownWords { command: String },
    #[error("the command mentions {word:?}, but this world has no {word} room or box ({known})")]
    NotInWorld { word: String, known: String },
    #[error(
        "not confident enough to act: best guess `{unit} {argument}` has probability {confidence:.2} (threshold {threshold:.2}); please rephrase"
    )]
    LowConfidence {
        unit: CallableUnit,
        argument: String,
        confidence: f32,
        threshold: f32,
    },
    #[error(transparent)]
    Task(#[from] TaskError),
    #[error(transparent)]
    Model(#[from] DroneModelError),
}

impl IndoorGroundingError {
    /// The refusal's kind, for counting refusals (`bench indoor`'s `grounding_errors`): a
    /// figure timed over refusals as well as answers is only honest beside how many there were
    /// and why.
    pub fn refusal_kind(&self) -> &'static str {
        match self {
            Self::Empty => "empty",
            Self::NoKnownWords { .. } => "no_known_words",
            Self::LowConfidence { .. } => "low_confidence",
            Self::NotInWorld { .. } | Self::Task(_) => "not_in_world",
            Self::Model(_) => "model",
        }
    }
}

impl From<candle_core::Error> for IndoorGroundingError {
    fn from(e: candle_core::Error) -> Self {
        Self::Model(DroneModelError::Weights(e))
    }
}

pub struct Grounder {
    predictor: Predictor,
    threshold: f32,
}

impl Grounder {
    /// The shipped model, compiled into the binary so it works from any directory.
    /// `train drone --out assets/models/drone-grounding` replaces it at the next build.
    pub fn builtin() -> Result<Self, IndoorGroundingError> {
        const CARD: &[u8] = include_bytes!("../../../../assets/models/drone-grounding/model.json");
        const WEIGHTS: &[u8] =
            include_bytes!("../../../../assets/models/drone-grounding/model.safetensors");
        let predictor =
            Predictor::from_bytes(CARD, WEIGHTS.to_vec(), "<built-in drone-grounding>")?;
        Ok(Self {
            predictor,
            threshold: DEFAULT_CONFIDENCE_THRESHOLD,
        })
    }

    pub fn load(dir: &Path) -> Result<Self, IndoorGroundingError> {
        Ok(Self {
            predictor: Predictor::load(dir)?,
            threshold: DEFAULT_CONFIDENCE_THRESHOLD,
        })
    }

    pub fn with_threshold(mut self, threshold: f32) -> Self {
        self.threshold = threshold;
        self
    }

    pub fn predictor(&self) -> &Predictor {
        &self.predictor
    }

    pub fn ground(
        &self,
        command: &str,
        world: &World,
    ) -> Result<IndoorGrounding, IndoorGroundingError> {
        let tokens = tokenize(command);
        if tokens.is_empty() {
            return Err(IndoorGroundingError::Empty);
        }
        if tokens
            .iter()
            .all(|t| self.predictor.vocab().id(t).is_none())
        {
            return Err(IndoorGroundingError::NoKnownWords {
                command: command.to_string(),
            });
        }
        check_colours_exist(&tokens, world)?;
        let Prediction {
            unit,
            argument,
            confidence,
        } = self.predictor.predict(command)?;
        if confidence < self.threshold {
            return Err(IndoorGroundingError::LowConfidence {
                unit,
                argument,
                confidence,
                threshold: self.threshold,
            });
        }
        let task = IndoorTask::from_grounding(unit, &argument, world)?;
        Ok(IndoorGrounding {
            unit,
            argument,
            confidence,
            task,
        })
    }
}

/// A colour word the world has neither a room nor a box of means the command is about
/// something absent; the model would otherwise map it to the nearest colour it knows.
fn check_colours_exist(tokens: &[String], world: &World) -> Result<(), IndoorGroundingError> {
    let present = world.colour_words();
    for t in tokens {
        if is_colour_word(t) && !present.contains(t.as_str()) {
            let rooms: Vec<&str> = world.rooms.iter().map(|r| r.colour.as_str()).collect();
            let boxes: Vec<&str> = world.boxes.iter().map(|b| b.colour.as_str()).collect();
            return Err(IndoorGroundingError::NotInWorld {
                word: t.clone(),
                known: format!("rooms: {}; boxes: {}", rooms.join(", "), boxes.join(", ")),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::world::{PALETTE, UNPAINTABLE_COLOUR_WORDS};

    #[test]
    fn refusals_are_counted_by_kind() {
        let grounder = Grounder::builtin().unwrap();
        let world = World::demo_room();
        let kind = |command: &str| grounder.ground(command, &world).unwrap_err().refusal_kind();
        assert_eq!(kind(""), "empty");
        let present = world.colour_words();
        let absent = PALETTE
            .iter()
            .map(|c| c.word)
            .find(|w| !present.contains(w));
        let command = format!(
            "go to the {} room",
            absent.expect("a colour the room lacks")
        );
        assert_eq!(kind(&command), "not_in_world");
        assert_eq!(IndoorGroundingError::Empty.refusal_kind(), "empty");
        let unknown = IndoorGroundingError::NoKnownWords {
            command: "qwzx".into(),
        };
        assert_eq!(unknown.refusal_kind(), "no_known_words");
    }

    #[test]
    fn every_colour_word_a_world_lacks_is_refused_by_name() {
        let grounder = Grounder::builtin().unwrap();
        let world = World::demo_room();
        let present = world.colour_words();
        let words = PALETTE
            .iter()
            .map(|c| c.word)
            .chain(UNPAINTABLE_COLOUR_WORDS);
        for word in words.filter(|w| !present.contains(w)) {
            let command = format!("go to the {word} room");
            match grounder.ground(&command, &world) {
                Err(IndoorGroundingError::NotInWorld { word: w, .. }) => assert_eq!(w, word),
                other => panic!("{command:?} gave {other:?}"),
            }
        }
    }
}
