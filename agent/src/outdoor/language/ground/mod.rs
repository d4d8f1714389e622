//! The whole outdoor pipeline: command -> lifted formula (a translation model) -> each
//! referring expression resolved on the map -> grounded formula over landmark atoms.
//!
//! Grounding is joint: the translator proposes several readings (spans and formula), every
//! expression of every reading is resolved, and the reading whose expressions all resolve
//! well wins by its translation log-probability plus `JOINT_WEIGHT` times its resolution
//! scores. One badly cut span ("tai" + "bakery" for "Tai Pan Bakery", a stray "left") then
//! costs that reading, not the command. Only when no reading resolves fully is the command
//! refused, naming the expression of the likeliest reading that failed and its closest
//! landmarks. Two landmarks that fit one expression equally well are never chosen between
//! silently: the grounding is refused as ambiguous, listing both, unless a wider span over
//! the same words tells them apart or they are one place that OSM holds twice.
//!
//! The room:
//! - `prepare`: translates the command and resolves its readings' expressions, flagging
//!   each reading by the rules below (`Prepared`);
//! - `choose`: picks the grounded reading under the joint settings (`Prepared::choose`), its
//!   passes that let another reading stand in for the likeliest good one, and the question
//!   or refusal when none grounds;
//! - `streets`: expressions that name a street or the map's town rather than a place;
//! - `locators`: a landmark said only to say where another is ("x next to y"), and the
//!   clause words every rule stops at;
//! - `naming`: a kind said only to give another place's other name ("the building that
//!   used to be the hunter lab");
//! - `turns`: a landmark said only to turn at or fly along ("take a left at y");
//! - `apposition`: an expression that describes again the landmark beside it over a comma
//!   ("angel cakes, the cafe");
//! - `overrides`: what `choose`'s passes use to find the reading that stands in;
//! - `widen`: a wider span over the words of a tied or cut-short expression;
//! - `spelling`: whether an expression spells a landmark's name, and whether two pieces
//!   spell one;
//! - `ties`: which candidates the best one cannot be told from.

mod apposition;
mod choose;
mod locators;
mod naming;
mod overrides;
mod prepare;
mod spelling;
mod streets;
mod ties;
mod turns;
mod widen;

pub use crate::outdoor::language::ground::prepare::prepare;
pub use crate::outdoor::language::ground::ties::DESCRIPTION_TIE;

use crate::ltl::Formula;
use crate::outdoor::language::encoder::embed::SentenceEncoder;
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::{Candidate, ResolveError, ResolverKind};
use crate::outdoor::language::translate::minilm::Reading;
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::translate::tagger::LiftedTranslation;
use crate::outdoor::language::translate::Translator;
use crate::text::Break;

#[derive(Debug, thiserror::Error)]
pub enum OutdoorGroundingError {
    #[error("the command is empty")]
    EmptyCommand,
    #[error(transparent)]
    Translation(#[from] LtlModelError),
    #[error(transparent)]
    Resolution(#[from] ResolveError),
    #[error(
        "{expression:?} fits more than one landmark about equally well: {}; say which",
        .candidates.iter().map(|c| format!("{} ({:.3})", c.name, c.score)).collect::<Vec<_>>().join(", ")
    )]
    Ambiguous {
        expression: String,
        candidates: Vec<Candidate>,
    },
    #[error(
        "{first:?} and {second:?} both name {landmark}, and no other reading of the command \
         tells them apart; name each place once"
    )]
    OneLandmarkTwice {
        first: String,
        second: String,
        landmark: String,
    },
}

impl OutdoorGroundingError {
    /// The refusal's kind, for counting refusals (`eval landmarks`, `bench language`).
    pub fn refusal_kind(&self) -> &'static str {
        match self {
            Self::EmptyCommand => "empty",
            Self::Translation(_) => "translation",
            Self::Resolution(_) => "no good match",
            Self::Ambiguous { .. } => "ambiguous",
            Self::OneLandmarkTwice { .. } => "one landmark twice",
        }
    }
}

/// The joint grounder's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSettings {
    /// Nats of translation log-probability one unit of resolution score is worth when
    /// readings compete.
    pub joint_weight: f32,
    /// What an expression must score to add to its reading: each expression adds
    /// `joint_weight * (score - span_baseline)`, so a stray span that resolves only loosely
    /// ("for my lunch" -> Panera Bread, 0.38) costs its reading instead of paying for it.
    pub span_baseline: f32,
    /// Two candidates closer than this in score are a tie the user must settle.
    pub tie_margin: f32,
    /// An expression whose best candidate scores below this resolves to nothing; `None`
    /// takes the resolver's own (`ResolverKind::threshold`).
    pub threshold: Option<f32>,
}

/// The weight and threshold were chosen on generated validation commands over the training
/// maps (`train ltl --ltl-model minilm` prints that grid); the span baseline on the
/// hand-written tuning set (`eval landmarks --calibrate` on `assets/devset-crowd`). Never on
/// a blind set.
pub const JOINT: JointSettings = JointSettings {
    joint_weight: 4.0,
    span_baseline: 0.5,
    tie_margin: 0.005,
    threshold: None,
};

/// One referring expression and the landmarks it may mean, best first.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedExpression {
    pub expression: String,
    pub candidates: Vec<Candidate>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutdoorGrounding {
    pub lifted: LiftedTranslation,
    pub expressions: Vec<ResolvedExpression>,
    /// The formula over landmark atoms (`atom_name` of each chosen landmark).
    pub grounded: Formula,
}

impl OutdoorGrounding {
    /// The lifted formula with each slot written `lm( expression )lm`.
    pub fn lifted_text(&self) -> String {
        lifted_text(&self.lifted)
    }
}

pub fn lifted_text(lifted: &LiftedTranslation) -> String {
    lifted
        .formula
        .map_atoms(&mut |slot| match slot_index(slot) {
            Some(i) if i < lifted.expressions.len() => {
                format!("lm( {} )lm", lifted.expressions[i])
            }
            _ => slot.to_string(),
        })
        .to_string()
}

fn slot_index(slot: &str) -> Option<usize> {
    crate::outdoor::language::lifted::SLOTS
        .iter()
        .position(|s| *s == slot)
}

/// Translates, resolves the expressions of every candidate reading, and keeps the best
/// reading whose every expression resolves (see the module's notes).
pub fn ground(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
) -> Result<OutdoorGrounding, OutdoorGroundingError> {
    ground_with(translator, resolver, index, encoder, command, &JOINT)
}

/// `ground` with the joint weight and tie margin given (for calibrating them).
pub fn ground_with(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
    settings: &JointSettings,
) -> Result<OutdoorGrounding, OutdoorGroundingError> {
    prepare(
        translator,
        resolver,
        index,
        encoder,
        command,
        std::slice::from_ref(settings),
    )?
    .choose(index, settings)
}

/// A command's readings with their expressions resolved: the part of grounding that does
/// not depend on the joint settings, so calibration computes it once per command.
pub struct Prepared {
    resolver: ResolverKind,
    readings: Vec<Reading>,
    /// Per reading, whether one of its expressions names a street or the map's town
    /// (`names_a_street`, `names_the_city`).
    streets: Vec<bool>,
    /// Per reading, whether two of its expressions are pieces of one name (`splits_a_name`).
    splits: Vec<bool>,
    /// Per reading, whether an expression only says where the one before it is
    /// (`locates_by_another`), or what kind of place the one beside it is, under its other
    /// name (`renamed_by_another`).
    locators: Vec<bool>,
    /// Per reading, whether an expression only says where to turn or which way to fly along
    /// (`turns_at`).
    turns: Vec<bool>,
    /// Per reading, the spans of its expressions that are no place of the task: the landmark
    /// that locates another, the kind that gives another's other name, the one turned at or
    /// flown along.
    idle: Vec<Vec<(usize, usize)>>,
    texts: Vec<String>,
    tops: Vec<Vec<Candidate>>,
    /// Every landmark's score for each of `texts`, in the index's order.
    scores: Vec<Vec<f32>>,
    /// The command's words and the punctuation before each (`text::tokenize_with_breaks`).
    tokens: Vec<String>,
    breaks: Vec<Break>,
}

#[cfg(test)]
mod tests;
