//! What the translation models share: their error type and the `meta.json` beside the weights.

use crate::io::unique_temp_path;
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum LtlModelError {
    #[error(
        "no translation model in {0}: expected model.safetensors and meta.json there (train one \
         with `aerie-agent train ltl`)"
    )]
    Missing(PathBuf),
    #[error("{0}: {1}")]
    Io(PathBuf, std::io::Error),
    #[error("model metadata: {0}")]
    Meta(String),
    #[error("the command names no landmark (no referring expression found)")]
    NoExpression,
    #[error("the command names more than {0} places; at most that many are supported")]
    TooManyExpressions(usize),
    #[error("no known formula has {0} places")]
    NoTemplate(usize),
    #[error("the translation is not a formula: {0}")]
    BadOutput(String),
    #[error(transparent)]
    Candle(#[from] candle_core::Error),
}

pub fn load_meta<T: DeserializeOwned>(dir: &Path) -> Result<T, LtlModelError> {
    let path = dir.join("meta.json");
    if !path.is_file() || !dir.join("model.safetensors").is_file() {
        return Err(LtlModelError::Missing(dir.to_path_buf()));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| LtlModelError::Io(path.clone(), e))?;
    serde_json::from_str(&text).map_err(|e| LtlModelError::Meta(format!("{}: {e}", path.display())))
}

pub fn save_meta<T: Serialize>(dir: &Path, meta: &T) -> Result<(), LtlModelError> {
    let path = dir.join("meta.json");
    let text = serde_json::to_string(meta).map_err(|e| LtlModelError::Meta(e.to_string()))?;
    let tmp = unique_temp_path(&path);
    std::fs::write(&tmp, text).map_err(|e| LtlModelError::Io(tmp.clone(), e))?;
    rename_or_clean(&tmp, &path)
}

/// Renames a finished temporary file into place, removing it where that fails.
fn rename_or_clean(tmp: &Path, path: &Path) -> Result<(), LtlModelError> {
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        LtlModelError::Io(path.to_path_buf(), e)
    })
}

/// Reads a model's weights, mapped from `dir/model.safetensors`.
pub fn load_weights(
    dir: &Path,
    device: &candle_core::Device,
) -> Result<candle_nn::VarBuilder<'static>, LtlModelError> {
    let weights = dir.join("model.safetensors");
    // SAFETY: a read-only mapping of a file nothing writes while the model lives.
    Ok(unsafe {
        candle_nn::VarBuilder::from_mmaped_safetensors(&[weights], candle_core::DType::F32, device)?
    })
}

/// Writes `model.safetensors` and `meta.json` to `dir`.
pub fn save_model<T: Serialize>(
    varmap: &candle_nn::VarMap,
    meta: &T,
    dir: &Path,
) -> Result<(), LtlModelError> {
    std::fs::create_dir_all(dir).map_err(|e| LtlModelError::Io(dir.to_path_buf(), e))?;
    // Through uniquely named temporaries and renames, so an interrupted run never leaves half
    // a model, and two runs saving to one folder never write into each other's temporary.
    let path = dir.join("model.safetensors");
    let tmp = unique_temp_path(&path);
    if let Err(e) = varmap.save(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e.into());
    }
    rename_or_clean(&tmp, &path)?;
    save_meta(dir, meta)
}

/// AdamW without weight decay, as both models train.
pub fn optimizer(
    varmap: &candle_nn::VarMap,
    learning_rate: f64,
) -> Result<candle_nn::AdamW, LtlModelError> {
    use candle_nn::Optimizer;
    Ok(candle_nn::AdamW::new(
        varmap.all_vars(),
        candle_nn::ParamsAdamW {
            lr: learning_rate,
            weight_decay: 0.0,
            ..Default::default()
        },
    )?)
}

/// Draws batches by walking a seeded shuffle of the examples, reshuffled every epoch.
pub struct Batches {
    order: Vec<usize>,
    cursor: usize,
    rng: rand_chacha::ChaCha8Rng,
}

impl Batches {
    pub fn new(len: usize, seed: u64) -> Self {
        use rand::SeedableRng;
        Self {
            order: (0..len).collect(),
            cursor: len,
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Indices of the next `size` examples.
    pub fn next(&mut self, size: usize) -> Vec<usize> {
        use rand::seq::SliceRandom;
        let mut picked = Vec::with_capacity(size);
        while picked.len() < size && !self.order.is_empty() {
            if self.cursor == self.order.len() {
                self.order.shuffle(&mut self.rng);
                self.cursor = 0;
            }
            picked.push(self.order[self.cursor]);
            self.cursor += 1;
        }
        picked
    }

    /// The generator, for the per-batch randomness (word dropout) that follows from the seed.
    pub fn rng(&mut self) -> &mut rand_chacha::ChaCha8Rng {
        &mut self.rng
    }
}

/// Overwrites every variable with values drawn from `seed`: candle cannot seed its CPU
/// initialiser, and `train ltl` must give the same weights from the same seed. Same scales
/// as candle's defaults: embeddings unit variance, matrices Kaiming-uniform
/// (`sqrt(6 / fan_in)`), biases zero. Variables are visited in name order.
pub fn seeded_init(varmap: &candle_nn::VarMap, seed: u64) -> Result<(), LtlModelError> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_1417);
    crate::seeded::init_uniform(varmap, &mut rng, |name, dims| {
        if name.contains("bias") {
            0.0
        } else if name.contains("embed") || name.starts_with("sym") || name.contains(".sym") {
            3f32.sqrt()
        } else {
            (6.0 / *dims.last().unwrap_or(&1) as f32).sqrt()
        }
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{DType, Device};

    fn seeded(seed: u64) -> Vec<f32> {
        let varmap = candle_nn::VarMap::new();
        let vb = candle_nn::VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        let layer = candle_nn::linear(4, 3, vb.pp("layer")).unwrap();
        seeded_init(&varmap, seed).unwrap();
        let bias: Vec<f32> = layer.bias().unwrap().to_vec1().unwrap();
        assert!(bias.iter().all(|b| *b == 0.0));
        layer.weight().flatten_all().unwrap().to_vec1().unwrap()
    }

    #[test]
    fn initial_weights_follow_the_seed() {
        assert_eq!(seeded(3), seeded(3));
        assert_ne!(seeded(3), seeded(4));
        assert!(seeded(3).iter().all(|w| w.abs() <= (6.0f32 / 4.0).sqrt()));
    }

    #[test]
    fn batches_visit_every_example_once_per_epoch() {
        let mut b = Batches::new(5, 1);
        let mut seen = b.next(3);
        seen.extend(b.next(2));
        seen.sort();
        assert_eq!(seen, vec![0, 1, 2, 3, 4]);
    }
}
