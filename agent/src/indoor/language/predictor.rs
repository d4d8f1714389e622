//! Runs the grounding network and decodes its two heads into the most probable callable unit
//! and argument that fit together.

use super::fast::FastEnsemble;
use super::model::{batch_tensors, GroundingNet, ModelConfig};
use crate::indoor::CallableUnit;
use crate::text::{tokenize, Vocab};
use candle_core::{DType, Device, Tensor};
use candle_nn::VarBuilder;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What the model file says besides the weights: architecture, vocabulary and label sets.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelCard {
    pub config: ModelConfig,
    /// Networks in the ensemble; their weights are stored under `member{i}.`.
    pub members: usize,
    pub vocab: Vec<String>,
    pub arguments: Vec<String>,
    /// Words the unit encoder reads as `<unk>` (`argument_words`): they name an argument,
    /// never a unit. Empty for models trained before this was measured.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unit_hidden_words: Vec<String>,
    /// How the weights were made (seed, data, validation accuracy), for the record.
    #[serde(default)]
    pub training: serde_json::Value,
}

pub const WEIGHTS_FILE: &str = "model.safetensors";
pub const CARD_FILE: &str = "model.json";

#[derive(Debug, thiserror::Error)]
pub enum DroneModelError {
    #[error("cannot read model file {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("model card {path} is malformed: {message}")]
    Card { path: String, message: String },
    #[error("model weights do not fit the model card: {0}")]
    Weights(#[from] candle_core::Error),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub unit: CallableUnit,
    pub argument: String,
    /// Probability of this (unit, argument) among the pairs that fit together.
    pub confidence: f32,
}

pub struct Predictor {
    /// The ensemble; its probabilities are averaged.
    nets: Vec<GroundingNet>,
    /// The same ensemble as plain loops, for one command at a time (see `fast`).
    fast: Option<FastEnsemble>,
    vocab: Vocab,
    arguments: Vec<String>,
    /// Per vocabulary id: whether the unit encoder reads it as `<unk>`.
    unit_hidden: Vec<bool>,
    /// For each unit, the argument indices it accepts.
    compatible: Vec<Vec<usize>>,
    device: Device,
}

impl Predictor {
    pub fn load(dir: &Path) -> Result<Self, DroneModelError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|source| DroneModelError::Io {
                path: path.display().to_string(),
                source,
            })
        };
        let card_bytes = read(CARD_FILE)?;
        Self::from_bytes(
            &card_bytes,
            read(WEIGHTS_FILE)?,
            &dir.join(CARD_FILE).display().to_string(),
        )
    }

    pub fn from_bytes(
        card: &[u8],
        weights: Vec<u8>,
        origin: &str,
    ) -> Result<Self, DroneModelError> {
        let card: ModelCard = serde_json::from_slice(card).map_err(|e| DroneModelError::Card {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        let device = Device::Cpu;
        let fast = FastEnsemble::from_safetensors(&weights, card.config, card.members)?;
        let vb = VarBuilder::from_buffered_safetensors(weights, DType::F32, &device)?;
        let nets = (0..card.members.max(1))
            .map(|i| {
                let vb = vb.pp(format!("member{i}"));
                GroundingNet::new(
                    card.config,
                    card.vocab.len(),
                    CallableUnit::ALL.len(),
                    card.arguments.len(),
                    vb,
                )
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        let predictor = Self::from_parts(
            nets,
            Vocab::from_tokens(card.vocab),
            card.arguments,
            &card.unit_hidden_words,
            device,
        );
        Ok(Self {
            fast: Some(fast),
            ..predictor
        })
    }

    pub fn from_parts(
        nets: Vec<GroundingNet>,
        vocab: Vocab,
        arguments: Vec<String>,
        unit_hidden_words: &[String],
        device: Device,
    ) -> Self {
        let mut unit_hidden = vec![false; vocab.len()];
        for id in unit_hidden_words.iter().filter_map(|w| vocab.id(w)) {
            unit_hidden[id as usize] = true;
        }
        let compatible = CallableUnit::ALL
            .iter()
            .map(|u| {
                (0..arguments.len())
                    .filter(|&a| u.accepts(&arguments[a]))
                    .collect()
            })
            .collect();
        Self {
            nets,
            fast: None,
            vocab,
            arguments,
            unit_hidden,
            compatible,
            device,
        }
    }

    /// The ids the unit encoder reads: each argument word as `<unk>` (id 1).
    pub fn unit_ids(&self, ids: &[u32]) -> Vec<u32> {
        ids.iter()
            .map(|&i| {
                if self.unit_hidden.get(i as usize).copied().unwrap_or(false) {
                    1
                } else {
                    i
                }
            })
            .collect()
    }

    pub fn vocab(&self) -> &Vocab {
        &self.vocab
    }

    /// One command: through the plain-Rust path when the model was loaded from its files,
    /// else through candle.
    pub fn predict(&self, command: &str) -> Result<Prediction, candle_core::Error> {
        let tokens = tokenize(command);
        match &self.fast {
            Some(fast) => {
                let ids = self.vocab.encode(&tokens);
                let (unit_p, arg_p) = fast.probabilities(&self.unit_ids(&ids), &ids);
                Ok(self.decode(&unit_p, &arg_p))
            }
            None => Ok(self.predict_batch(&[tokens])?.remove(0)),
        }
    }

    /// Runs the candle network only, even for one command (for checking the fast path).
    pub fn predict_with_candle(&self, command: &str) -> Result<Prediction, candle_core::Error> {
        Ok(self.predict_batch(&[tokenize(command)])?.remove(0))
    }

    pub fn predict_batch(
        &self,
        commands: &[Vec<String>],
    ) -> Result<Vec<Prediction>, candle_core::Error> {
        let ids: Vec<Vec<u32>> = commands.iter().map(|t| self.vocab.encode(t)).collect();
        let unit_ids: Vec<Vec<u32>> = ids.iter().map(|i| self.unit_ids(i)).collect();
        let (ids, mask) = batch_tensors(&ids, &self.device)?;
        let (unit_ids, _) = batch_tensors(&unit_ids, &self.device)?;
        let mut unit_sum: Option<Tensor> = None;
        let mut arg_sum: Option<Tensor> = None;
        for net in &self.nets {
            let (unit_logits, arg_logits) = net.forward_train(&unit_ids, &ids, &mask, None)?;
            let u = candle_nn::ops::softmax_last_dim(&unit_logits)?;
            let a = candle_nn::ops::softmax_last_dim(&arg_logits)?;
            unit_sum = Some(match unit_sum {
                Some(s) => (s + u)?,
                None => u,
            });
            arg_sum = Some(match arg_sum {
                Some(s) => (s + a)?,
                None => a,
            });
        }
        let n = self.nets.len() as f64;
        let unit_p = (unit_sum.expect("at least one network") / n)?.to_vec2::<f32>()?;
        let arg_p = (arg_sum.expect("at least one network") / n)?.to_vec2::<f32>()?;
        Ok(unit_p
            .iter()
            .zip(&arg_p)
            .map(|(u, a)| self.decode(u, a))
            .collect())
    }

    /// The most probable (unit, argument) pair under P(unit) x P(argument | unit), where
    /// P(argument | unit) is the argument head's distribution restricted to the arguments
    /// that fit the unit. The unit head decides what kind of argument is wanted (a number, a
    /// room, a box and a room) and the argument head only which one, so a direction never
    /// gets a colour and "go to the green room" is not pulled towards `green_green` by the
    /// many photo-then-room commands.
    fn decode(&self, unit_p: &[f32], arg_p: &[f32]) -> Prediction {
        let mut best = (0usize, 0usize, -1f32);
        let mut total = 0f32;
        for (u, args) in self.compatible.iter().enumerate() {
            let mass: f32 = args.iter().map(|&a| arg_p[a]).sum();
            if mass <= 0.0 {
                continue;
            }
            total += unit_p[u];
            for &a in args {
                let p = unit_p[u] * arg_p[a] / mass;
                if p > best.2 {
                    best = (u, a, p);
                }
            }
        }
        Prediction {
            unit: CallableUnit::ALL[best.0],
            argument: self.arguments[best.1].clone(),
            confidence: if total > 0.0 { best.2 / total } else { 0.0 },
        }
    }
}

/// Converts a tensor of class indices for the loss.
pub fn targets(indices: &[u32], device: &Device) -> candle_core::Result<Tensor> {
    Tensor::from_vec(indices.to_vec(), indices.len(), device)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unit_encoder_reads_argument_words_as_unknown_and_the_rest_as_they_are() {
        let vocab: Vec<String> = ["<pad>", "<unk>", "fly", "right", "3", "cells", "blue"]
            .map(String::from)
            .to_vec();
        let hidden = ["3".to_string(), "blue".to_string(), "absent".to_string()];
        let p = Predictor::from_parts(
            Vec::new(),
            Vocab::from_tokens(vocab),
            Vec::new(),
            &hidden,
            Device::Cpu,
        );
        let ids = p.vocab().encode(&tokenize("fly right 3 cells blue zebra"));
        assert_eq!(ids, [2, 3, 4, 5, 6, 1]);
        assert_eq!(p.unit_ids(&ids), [2, 3, 1, 5, 1, 1]);
    }
}
