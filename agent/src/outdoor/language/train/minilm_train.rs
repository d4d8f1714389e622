//! Training the MiniLM heads end to end: examples (`dataset::build_minilm`), the frozen
//! encoder's word states computed once per sentence, the heads fitted on them; then the
//! validation commands (generated over the training maps only) grounded with the joint
//! grounder under a small grid of its constants, to calibrate them and report refusals.

use crate::outdoor::language::train::dataset::{build_minilm, DatasetError, MinilmDataset, MinilmDatasetConfig};
use crate::outdoor::language::encoder::embed::{EmbedError, SentenceEncoder, WordStates, Words};
use crate::outdoor::language::train::generate::GeneratedCommand;
use crate::outdoor::language::ground::{prepare, JointSettings, OutdoorGroundingError};
use crate::outdoor::language::resolve::index::{IndexError, LandmarkIndex};
use crate::outdoor::language::names::landmark_map::{LandmarkMap, LandmarkMapError};
use crate::outdoor::language::translate::minilm::{train, Heads, MinilmTraining, MinilmTranslator};
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::resolve::ResolverKind;
use crate::outdoor::language::translate::Translator;
use crate::ltl::Formula;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum MinilmTrainError {
    #[error(transparent)]
    Data(#[from] DatasetError),
    #[error(transparent)]
    Embed(#[from] EmbedError),
    #[error(transparent)]
    Model(#[from] LtlModelError),
    #[error(transparent)]
    Map(#[from] LandmarkMapError),
    #[error(transparent)]
    Index(#[from] IndexError),
}

/// Word states of many sentences, in order, batched by length; `progress` hears the count done.
pub fn word_states_of(
    encoder: &SentenceEncoder,
    sentences: &[Words],
    mut progress: impl FnMut(usize),
) -> Result<Vec<WordStates>, EmbedError> {
    let mut order: Vec<usize> = (0..sentences.len()).collect();
    order.sort_by_key(|&i| sentences[i].tokens.len());
    let mut out: Vec<Option<WordStates>> = vec![None; sentences.len()];
    for (done, chunk) in order.chunks(32).enumerate() {
        let batch: Vec<Words> = chunk.iter().map(|&i| sentences[i].clone()).collect();
        for (&i, s) in chunk.iter().zip(encoder.word_states(&batch)?) {
            out[i] = Some(s);
        }
        progress((done + 1) * 32);
    }
    Ok(out
        .into_iter()
        .map(|s| s.expect("every sentence encoded"))
        .collect())
}

/// Builds the examples and trains the heads.
pub fn train_heads(
    config: &MinilmDatasetConfig,
    settings: &MinilmTraining,
    encoder: &SentenceEncoder,
    mut report: impl FnMut(&str),
) -> Result<(Heads, candle_nn::VarMap, MinilmDataset), MinilmTrainError> {
    let data = build_minilm(config)?;
    report(&format!(
        "examples: {} train, {} validation commands",
        data.train.len(),
        data.validation.len()
    ));
    let sentences: Vec<Words> = data
        .train
        .iter()
        .map(|e| Words {
            tokens: e.tokens.clone(),
            breaks: e.breaks.clone(),
            names: e.names.clone(),
        })
        .collect();
    let started = std::time::Instant::now();
    let states = word_states_of(encoder, &sentences, |n| {
        if n % 2048 == 0 {
            report(&format!("  encoded {n} sentences"));
        }
    })?;
    report(&format!(
        "MiniLM word states: {:.0} s",
        started.elapsed().as_secs_f64()
    ));
    let maps: Vec<String> = config
        .maps
        .iter()
        .map(|p| {
            p.file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let trained_on = format!(
        "seed {}, maps {}, {} examples",
        config.seed,
        maps.join(" "),
        data.train.len()
    );
    let (heads, varmap) = train(&data.train, &states, settings, trained_on, |step, loss| {
        report(&format!("step {step:>6}  loss {loss:.4}"))
    })?;
    Ok((heads, varmap, data))
}

/// Outcome counts of grounding some commands, per shape.
#[derive(Debug, Clone, Default)]
pub struct GroundingTally {
    /// shape -> (correct, refused, ambiguous, wrong, n)
    pub per_shape: BTreeMap<String, [usize; 5]>,
}

impl GroundingTally {
    pub fn add(
        &mut self,
        shape: String,
        result: Result<&Formula, &OutdoorGroundingError>,
        want: &Formula,
    ) {
        let e = self.per_shape.entry(shape).or_default();
        let k = match result {
            Ok(f) if crate::outdoor::language::eval::canonical(f) == crate::outdoor::language::eval::canonical(want) => 0,
            Err(OutdoorGroundingError::Ambiguous { .. }) => 2,
            Err(_) => 1,
            Ok(_) => 3,
        };
        e[k] += 1;
        e[4] += 1;
    }

    pub fn total(&self) -> [usize; 5] {
        let mut t = [0; 5];
        for v in self.per_shape.values() {
            for (a, b) in t.iter_mut().zip(v) {
                *a += b;
            }
        }
        t
    }
}

/// Grounds generated commands, each against the map it was drawn from, under each setting.
pub fn ground_generated(
    translator: &Translator,
    encoder: &SentenceEncoder,
    commands: &[(PathBuf, GeneratedCommand)],
    settings: &[JointSettings],
    cache: Option<&Path>,
) -> Result<Vec<GroundingTally>, MinilmTrainError> {
    let mut indices: BTreeMap<PathBuf, LandmarkIndex> = BTreeMap::new();
    let mut tallies = vec![GroundingTally::default(); settings.len()];
    for (path, command) in commands {
        if !indices.contains_key(path) {
            let map = LandmarkMap::load(path)?;
            indices.insert(
                path.clone(),
                LandmarkIndex::build(map, Some(encoder), cache)?,
            );
        }
        let index = &indices[path];
        let want = command.reference();
        let shape = crate::outdoor::language::eval::shape(&want);
        // Translation and resolution do not depend on the settings: done once per command.
        let prepared = prepare(
            translator,
            ResolverKind::Hybrid,
            index,
            Some(encoder),
            &command.text,
            settings,
        );
        for (s, tally) in settings.iter().zip(&mut tallies) {
            let chosen = prepared.as_ref().map(|p| p.choose(index, s));
            let result = match &chosen {
                Ok(Ok(g)) => Ok(&g.grounded),
                Ok(Err(e)) => Err(e),
                Err(e) => Err(*e),
            };
            tally.add(shape.clone(), result, &want);
        }
    }
    Ok(tallies)
}

/// The translator made of freshly trained heads (the encoder loaded again beside them).
pub fn translator_of(dir: &Path) -> Result<Translator, LtlModelError> {
    Ok(Translator::Minilm(Box::new(MinilmTranslator::load(dir)?)))
}
