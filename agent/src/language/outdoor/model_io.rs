//! What the translation models share: their error type and the `meta.json` beside the weights.

use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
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

pub fn load_meta<T: DeserializeOwned>(dir: &Path) -> Result<T, ModelError> {
    let path = dir.join("meta.json");
    if !path.is_file() || !dir.join("model.safetensors").is_file() {
        return Err(ModelError::Missing(dir.to_path_buf()));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| ModelError::Io(path.clone(), e))?;
    serde_json::from_str(&text).map_err(|e| ModelError::Meta(format!("{}: {e}", path.display())))
}

pub fn save_meta<T: Serialize>(dir: &Path, meta: &T) -> Result<(), ModelError> {
    let path = dir.join("meta.json");
    let text = serde_json::to_string(meta).map_err(|e| ModelError::Meta(e.to_string()))?;
    std::fs::write(&path, text).map_err(|e| ModelError::Io(path, e))
}
