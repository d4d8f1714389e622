//! Training and validation examples for the translation models: the two corpora read as
//! lifted sentences, each filled several times with expressions for landmarks of the
//! augmentation maps. The validation split holds out whole corpus sentences (never only
//! their augmented copies), so it measures phrasings the model did not see.

use crate::outdoor::language::lifted::AugmentedExample;
use crate::outdoor::language::names::describe::Categories;
use crate::outdoor::language::names::landmark_map::{LandmarkMap, LandmarkMapError};
use crate::outdoor::language::train::augment::augment;
use crate::outdoor::language::train::ltl_corpus::{
    read_cleanup, read_lifted, LiftedSentence, LtlCorpusError,
};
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
    /// holds the three task shapes, so it gets more.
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

/// Examples for the MiniLM heads: commands from the generator over the maps' landmarks (the
/// training share of its phrasings), plus the corpora's sentences whose formula is of the
/// task family (`structure::roles_of`), filled with landmark expressions. Validation commands
/// are generated apart, from a seed of their own, over the same maps.
pub struct MinilmDataset {
    pub train: Vec<crate::outdoor::language::translate::minilm::TrainingExample>,
    /// Validation commands with the map each was drawn from (and is grounded against).
    pub validation: Vec<(
        PathBuf,
        crate::outdoor::language::train::generate::GeneratedCommand,
    )>,
}

#[derive(Debug, Clone)]
pub struct MinilmDatasetConfig {
    pub corpora_dir: PathBuf,
    pub maps: Vec<PathBuf>,
    pub seed: u64,
    /// Generated commands per shape (visit, sequence, avoidance).
    pub generated_per_shape: usize,
    /// Augmented copies of each corpus sentence of the family.
    pub corpus_copies: usize,
    pub validation_per_shape: usize,
    /// Which phrase lists the generator draws from: the shipped heads learn from all of
    /// them; the cross-city evaluation trains on `Training` and tests on `All`, so it meets
    /// wordings its heads never saw.
    pub phrasing: crate::outdoor::language::train::generate::Phrasing,
    /// Share of the generated commands that name invented landmarks (`synthetic`) instead
    /// of the maps' own, so the heads learn names by their shape, not their words.
    pub invented_share: f64,
}

impl MinilmDatasetConfig {
    pub fn new(corpora_dir: &Path, maps: Vec<PathBuf>, seed: u64) -> Self {
        Self {
            corpora_dir: corpora_dir.to_path_buf(),
            maps,
            seed,
            generated_per_shape: 3000,
            corpus_copies: 2,
            validation_per_shape: 150,
            phrasing: crate::outdoor::language::train::generate::Phrasing::All,
            invented_share: 0.4,
        }
    }
}

/// The landmarks of the given maps, as the generator draws them.
pub fn landmark_pool(maps: &[PathBuf]) -> Result<Vec<Categories>, DatasetError> {
    if maps.is_empty() {
        return Err(DatasetError::NoMaps);
    }
    let mut pool = Vec::new();
    for path in maps {
        pool.extend(
            LandmarkMap::load(path)?
                .landmarks
                .iter()
                .map(Categories::of),
        );
    }
    Ok(pool)
}

/// The share of generated training commands read with their punctuation left out.
const PUNCTUATION_DROPPED: f64 = 0.2;
/// The share read with no names of the map marked.
const NAMES_DROPPED: f64 = 0.15;

pub fn build_minilm(config: &MinilmDatasetConfig) -> Result<MinilmDataset, DatasetError> {
    use crate::outdoor::language::names::gazetteer::Gazetteer;
    use crate::outdoor::language::train::generate::{generate, plannable, Pool};
    use crate::outdoor::language::translate::minilm::TrainingExample;
    use crate::outdoor::language::translate::structure::roles_of;
    use rand::Rng;
    let categories = landmark_pool(&config.maps)?;
    let pool = Pool::new(plannable(categories.clone()));
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    // As many invented landmarks as the maps hold real ones, drawn from a seed of their own.
    let invented = Pool::new(crate::outdoor::language::train::synthetic::landmarks(
        &mut ChaCha8Rng::seed_from_u64(config.seed ^ 0x1a_e47e),
        &categories,
        pool.landmarks.len(),
    ));
    let names_of = |p: &Pool| Gazetteer::of_names(p.landmarks.iter().map(|c| c.name.as_str()));
    let (pool_names, invented_names) = (names_of(&pool), names_of(&invented));
    let corpus_names = Gazetteer::of_names(categories.iter().map(|c| c.name.as_str()));
    let mut train = Vec::new();
    for i in 0..3 * config.generated_per_shape {
        let from = if rng.random_bool(config.invented_share) {
            &invented
        } else {
            &pool
        };
        let invented_pool = std::ptr::eq(from, &invented);
        let g = generate(&mut rng, from, config.phrasing, i % 3, false);
        // People leave punctuation out as often as not: some commands are read without it.
        let breaks = if rng.random_bool(PUNCTUATION_DROPPED) {
            Vec::new()
        } else {
            g.breaks
        };
        // Read against the names of the pool it was drawn from, as a command is read against
        // its map; now and then with no names known, so the head never leans on them alone.
        let names = if rng.random_bool(NAMES_DROPPED) {
            Vec::new()
        } else if invented_pool {
            invented_names.marks(&g.tokens, &breaks)
        } else {
            pool_names.marks(&g.tokens, &breaks)
        };
        train.push(TrainingExample {
            tokens: g.tokens,
            breaks,
            names,
            spans: g.spans,
        });
    }
    let sentences = read_cleanup(&config.corpora_dir.join("cleanup_corlw.csv"))?
        .into_iter()
        .chain(read_lifted(
            &config.corpora_dir.join("lifted_batch12_noperm.csv"),
        )?);
    for sentence in sentences {
        for _ in 0..config.corpus_copies {
            let ex = augment(&mut rng, &sentence, &categories, 0.1);
            let Some(roles) = roles_of(&ex.lifted) else {
                break;
            };
            let role_of = |slot: usize| {
                roles
                    .iter()
                    .find(|(a, _)| *a == crate::outdoor::language::lifted::SLOTS[slot])
                    .map(|(_, r)| *r)
            };
            let spans: Option<Vec<_>> = ex
                .spans
                .iter()
                .map(|s| role_of(s.slot).map(|r| (s.start, s.end, r)))
                .collect();
            if let Some(spans) = spans {
                let names = corpus_names.marks(&ex.tokens, &[]);
                train.push(TrainingExample {
                    tokens: ex.tokens,
                    breaks: Vec::new(),
                    names,
                    spans,
                });
            }
        }
    }
    train.shuffle(&mut rng);
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ 0x7a11_da7e);
    let mut validation = Vec::new();
    for path in &config.maps {
        let pool = Pool::new(plannable(landmark_pool(std::slice::from_ref(path))?));
        let per_shape = config.validation_per_shape.div_ceil(config.maps.len());
        for i in 0..3 * per_shape {
            let g = generate(&mut rng, &pool, config.phrasing, i % 3, true);
            validation.push((path.clone(), g));
        }
    }
    Ok(MinilmDataset { train, validation })
}
