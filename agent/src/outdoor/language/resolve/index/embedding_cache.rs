//! The landmark-embedding cache: a map's MiniLM vectors on disk (one [`cache_file`] per set
//! of texts), so a map is embedded once per encoder.
//!
//! A file is named by a hash of everything its vectors depend on, the encoder's version
//! ([`ENCODER_VERSION`]), the weights' SHA-256 and the exact texts, and holds all three
//! again, checked on read: a file of another encoder, other weights or (through a hash
//! collision) other texts is never used. A missing, stale or damaged file is rebuilt.
//!
//! [`cache_file`]: crate::cache_file

use super::IndexError;
use crate::cache_file::FileFormat;
use crate::hash::Fnv1a;
use crate::io::{OutputError, Outputs};
use crate::outdoor::language::encoder::embed::{SentenceEncoder, EMBEDDING_DIM, ENCODER_VERSION};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const FORMAT: FileFormat = FileFormat {
    magic: *b"AERIEEMB",
    version: 1,
};

/// Texts embedded at once, as `embed_many` batches them.
const BATCH: usize = 64;

/// What a file's vectors were computed by.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(super) struct EncoderId {
    pub version: u32,
    pub weights_sha256: String,
}

impl EncoderId {
    pub fn of(encoder: &SentenceEncoder) -> Self {
        Self {
            version: ENCODER_VERSION,
            weights_sha256: encoder.weights_sha256().to_string(),
        }
    }
}

/// One cache file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Embeddings {
    pub encoder: EncoderId,
    pub texts: Vec<String>,
    /// One unit vector of [`EMBEDDING_DIM`] per text, in order.
    pub vectors: Vec<Vec<f32>>,
}

/// `<key>.emb` in `dir`: the key hashes the encoder and the texts (each ended by a newline).
pub(super) fn file_in(dir: &Path, encoder: &EncoderId, texts: &[String]) -> PathBuf {
    let mut h = Fnv1a::default()
        .bytes(b"all-MiniLM-L6-v2\n")
        .u64(u64::from(encoder.version))
        .bytes(encoder.weights_sha256.as_bytes())
        .bytes(b"\n");
    for t in texts {
        h = h.bytes(t.as_bytes()).bytes(b"\n");
    }
    dir.join(format!("{:016x}.emb", h.finish()))
}

/// The vectors of `texts` in the file at `path`, if it holds exactly those of this encoder.
pub(super) fn load(path: &Path, encoder: &EncoderId, texts: &[String]) -> Option<Vec<Vec<f32>>> {
    let bytes = std::fs::read(path).ok()?;
    let stored: Embeddings = FORMAT.decode(&bytes).ok()?;
    let fits = stored.encoder == *encoder
        && stored.texts == texts
        && stored.vectors.len() == texts.len()
        && stored.vectors.iter().all(|v| v.len() == EMBEDDING_DIM);
    fits.then_some(stored.vectors)
}

/// Writes `embeddings` to `path` (creating its folder) through a uniquely named temporary
/// file and a rename, so writers racing on one key each leave a whole file.
pub(super) fn store(path: &Path, embeddings: &Embeddings) -> Result<(), OutputError> {
    let outputs = Outputs::default();
    if let Some(dir) = path.parent() {
        outputs.create_dir(dir)?;
    }
    outputs.write(path, &FORMAT.encode(embeddings))
}

/// The vectors of `texts`: from `dir`'s cache when it has them, else embedded and cached.
pub(super) fn cached_embeddings(
    texts: &[String],
    encoder: &SentenceEncoder,
    dir: &Path,
) -> Result<Vec<Vec<f32>>, IndexError> {
    let id = EncoderId::of(encoder);
    let path = file_in(dir, &id, texts);
    if let Some(vectors) = load(&path, &id, texts) {
        return Ok(vectors);
    }
    let embeddings = Embeddings {
        encoder: id,
        texts: texts.to_vec(),
        vectors: encoder.embed_many(texts, BATCH)?,
    };
    store(&path, &embeddings)?;
    Ok(embeddings.vectors)
}

#[cfg(test)]
#[path = "embedding_cache_tests.rs"]
mod tests;
