//! Training and validation examples for the translation models: the two corpora read as
//! lifted sentences, each filled several times with expressions for landmarks of the
//! augmentation maps. The validation split holds out whole corpus sentences (never only
//! their augmented copies), so it measures phrasings the model did not see.

use super::augment::{augment, AugmentedExample};
use super::describe::Categories;
use super::landmark_map::{LandmarkMap, LandmarkMapError};
use super::ltl_corpus::{read_cleanup, read_lifted, LiftedSentence, LtlCorpusError};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error(transparent)]
    Corpus(#[from] LtlCorpusError),
    #[error(transparent)]
    Map(#[from] LandmarkMapError),
    #[error("no augmentation maps given")]
    NoMaps,
}

#[derive(Debug, Clone)]
pub struct DatasetConfig {
    pub corpora_dir: PathBuf,
    pub maps: Vec<PathBuf>,
    pub seed: u64,
    /// Augmented copies of each CleanUp sentence and of each lifted-corpus sentence; CleanUp
    /// holds the thesis's shapes, so it gets more.
    pub cleanup_copies: usize,
    pub lifted_copies: usize,
    pub validation_fraction: f64,
}

impl DatasetConfig {
    pub fn new(corpora_dir: &Path, maps: Vec<PathBuf>, seed: u64) -> Self {
        Self {
            corpora_dir: corpora_dir.to_path_buf(),
            maps,
            seed,
            cleanup_copies: 20,
            lifted_copies: 4,
            validation_fraction: 0.1,
        }
    }
}

pub struct Dataset {
    pub train: Vec<AugmentedExample>,
    pub validation: Vec<AugmentedExample>,
}

pub fn build(config: &DatasetConfig) -> Result<Dataset, DatasetError> {
    if config.maps.is_empty() {
        return Err(DatasetError::NoMaps);
    }
    let mut pool = Vec::new();
    for path in &config.maps {
        pool.extend(
            LandmarkMap::load(path)?
                .landmarks
                .iter()
                .map(Categories::of),
        );
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut sentences: Vec<(LiftedSentence, usize)> = Vec::new();
    for s in read_cleanup(&config.corpora_dir.join("cleanup_corlw.csv"))? {
        sentences.push((s, config.cleanup_copies));
    }
    for s in read_lifted(&config.corpora_dir.join("lifted_batch12_noperm.csv"))? {
        sentences.push((s, config.lifted_copies));
    }
    sentences.shuffle(&mut rng);
    let held_out = (sentences.len() as f64 * config.validation_fraction).round() as usize;
    let mut train = Vec::new();
    let mut validation = Vec::new();
    for (i, (sentence, copies)) in sentences.iter().enumerate() {
        let target = if i < held_out {
            &mut validation
        } else {
            &mut train
        };
        for _ in 0..*copies {
            target.push(augment(&mut rng, sentence, &pool, 0.1));
        }
    }
    train.shuffle(&mut rng);
    Ok(Dataset { train, validation })
}
