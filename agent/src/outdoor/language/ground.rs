//! The whole outdoor pipeline: command -> lifted formula (a translation model) -> each
//! referring expression resolved on the map -> grounded formula over landmark atoms.

use super::embed::SentenceEncoder;
use super::index::LandmarkIndex;
use super::model_io::LtlModelError;
use super::resolve::{resolve, Candidate, ResolveError, ResolverKind};
use super::tagger::LiftedTranslation;
use super::translate::Translator;
use crate::ltl::Formula;
use crate::text::atom_name;
use crate::text::tokenize;

#[derive(Debug, thiserror::Error)]
pub enum OutdoorGroundingError {
    #[error("the command is empty")]
    EmptyCommand,
    #[error(transparent)]
    Translation(#[from] LtlModelError),
    #[error(transparent)]
    Resolution(#[from] ResolveError),
}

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
    super::augment::SLOTS.iter().position(|s| *s == slot)
}

/// Translates, then resolves every expression; the first expression that matches nothing
/// well stops the grounding with the closest candidates in the error.
pub fn ground(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
) -> Result<OutdoorGrounding, OutdoorGroundingError> {
    let tokens = tokenize(command);
    if tokens.is_empty() {
        return Err(OutdoorGroundingError::EmptyCommand);
    }
    let lifted = translator.translate(&tokens)?;
    let mut expressions = Vec::new();
    for expression in &lifted.expressions {
        let candidates = resolve(resolver, index, encoder, expression)?;
        expressions.push(ResolvedExpression {
            expression: expression.clone(),
            candidates,
        });
    }
    let grounded = lifted.formula.map_atoms(&mut |slot| {
        slot_index(slot)
            .and_then(|i| expressions.get(i))
            .map_or(slot.to_string(), |e| atom_name(&e.candidates[0].name))
    });
    Ok(OutdoorGrounding {
        lifted,
        expressions,
        grounded,
    })
}
