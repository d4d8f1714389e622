//! Training the heads on precomputed word states, and writing them out.

use super::features::{role_features, tag_features, ROLE_INPUT, TAG_INPUT};
use super::heads::{Heads, MinilmMeta};
use super::spans::{B, I, O};
use crate::outdoor::language::encoder::embed::WordStates;
use crate::outdoor::language::names::gazetteer::NameMark;
use crate::outdoor::language::translate::model_io::{
    optimizer, save_model, seeded_init, Batches, LtlModelError,
};
use crate::outdoor::language::translate::structure::Role;
use crate::text::Break;
use candle_core::{DType, Device, Tensor};
use candle_nn::{Optimizer, VarBuilder, VarMap};
use std::path::Path;

/// One training sentence: words and each expression's span and role.
#[derive(Debug, Clone)]
pub struct TrainingExample {
    pub tokens: Vec<String>,
    /// The punctuation cuts (`text::tokenize_with_breaks`); empty where none are known.
    pub breaks: Vec<Break>,
    /// The gazetteer's marks over the example's own map; empty where none are known.
    pub names: Vec<NameMark>,
    pub spans: Vec<(usize, usize, Role)>,
}

impl TrainingExample {
    fn tags(&self) -> Vec<usize> {
        let mut tags = vec![O; self.tokens.len()];
        for &(s, e, _) in &self.spans {
            tags[s] = B;
            tags[s + 1..e].iter_mut().for_each(|t| *t = I);
        }
        tags
    }

    /// The distinct expressions' spans and roles, as `read` sees them.
    fn distinct(&self) -> (Vec<(usize, usize)>, Vec<Role>) {
        let mut texts: Vec<String> = Vec::new();
        let mut spans = Vec::new();
        let mut roles = Vec::new();
        for &(s, e, r) in &self.spans {
            let text = self.tokens[s..e].join(" ");
            if !texts.contains(&text) {
                texts.push(text);
                spans.push((s, e));
                roles.push(r);
            }
        }
        (spans, roles)
    }
}

/// Training settings; the defaults are what the shipped heads were trained with.
#[derive(Debug, Clone)]
pub struct MinilmTraining {
    pub hidden: usize,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
    /// Pairs of heads trained, each from its own seed, and averaged.
    pub members: usize,
}

impl Default for MinilmTraining {
    fn default() -> Self {
        Self {
            hidden: 192,
            epochs: 4,
            batch: 128,
            learning_rate: 1e-3,
            seed: 17,
            // Six, not three: on the hand-written tuning sets six heads averaged (three of
            // one training and three of another) read 11 to 13 more commands of 1,624 right than
            // either three alone.
            members: 6,
        }
    }
}

/// Trains both heads on precomputed word states (`states[i]` for `examples[i]`); `report`
/// hears (step, loss) now and then.
pub fn train(
    examples: &[TrainingExample],
    states: &[WordStates],
    settings: &MinilmTraining,
    trained_on: String,
    mut report: impl FnMut(usize, f32),
) -> Result<(Heads, VarMap), LtlModelError> {
    let device = Device::Cpu;
    let varmap = VarMap::new();
    let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
    let meta = MinilmMeta {
        hidden: settings.hidden,
        seed: settings.seed,
        epochs: settings.epochs,
        members: settings.members,
        trained_on,
    };
    let heads = Heads::build(meta, vb, device.clone())?;
    seeded_init(&varmap, settings.seed)?;
    let words: Vec<(usize, usize, usize)> = examples
        .iter()
        .enumerate()
        .flat_map(|(i, ex)| {
            ex.tags()
                .into_iter()
                .enumerate()
                .map(move |(w, t)| (i, w, t))
        })
        .collect();
    let spans: Vec<(usize, usize, Role)> = examples
        .iter()
        .enumerate()
        .flat_map(|(i, ex)| {
            let (_, roles) = ex.distinct();
            roles.into_iter().enumerate().map(move |(k, r)| (i, k, r))
        })
        .collect();
    let distinct: Vec<Vec<(usize, usize)>> = examples.iter().map(|e| e.distinct().0).collect();
    let steps = settings.epochs * words.len().div_ceil(settings.batch);
    let span_batch = (settings.batch * spans.len() / words.len().max(1)).max(8);
    // Each member in turn, on batches of its own order; the optimiser only moves the
    // variables the member's loss reaches.
    for (m, member) in heads.members.iter().enumerate() {
        let seed = settings.seed.wrapping_add(1000 * m as u64);
        let mut opt = optimizer(&varmap, settings.learning_rate)?;
        let mut word_batches = Batches::new(words.len(), seed);
        let mut span_batches = Batches::new(spans.len(), seed ^ 1);
        for step in 0..steps {
            let picked = word_batches.next(settings.batch);
            let rows: Vec<f32> = picked
                .iter()
                .flat_map(|&j| tag_features(&states[words[j].0], words[j].1))
                .collect();
            let targets: Vec<u32> = picked.iter().map(|&j| words[j].2 as u32).collect();
            let x = Tensor::from_vec(rows, (picked.len(), TAG_INPUT), &device)?;
            let y = Tensor::from_vec(targets, picked.len(), &device)?;
            let tag_loss = candle_nn::loss::cross_entropy(&member.tag.forward(&x)?, &y)?;
            let picked = span_batches.next(span_batch);
            let rows: Vec<f32> = picked
                .iter()
                .flat_map(|&j| {
                    let i = spans[j].0;
                    role_features(&examples[i].tokens, &states[i], &distinct[i], spans[j].1)
                })
                .collect();
            let targets: Vec<u32> = picked.iter().map(|&j| spans[j].2.index() as u32).collect();
            let x = Tensor::from_vec(rows, (picked.len(), ROLE_INPUT), &device)?;
            let y = Tensor::from_vec(targets, picked.len(), &device)?;
            let role_loss = candle_nn::loss::cross_entropy(&member.role.forward(&x)?, &y)?;
            let loss = (tag_loss + role_loss)?;
            opt.backward_step(&loss)?;
            if step % 500 == 0 || step + 1 == steps {
                report(m * steps + step, loss.to_scalar::<f32>()?);
            }
        }
    }
    Ok((heads, varmap))
}

/// Writes `model.safetensors` and `meta.json` to `dir`.
pub fn save(heads: &Heads, varmap: &VarMap, dir: &Path) -> Result<(), LtlModelError> {
    save_model(varmap, &heads.meta, dir)
}
