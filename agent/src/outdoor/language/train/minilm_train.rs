//! Training the MiniLM heads end to end: examples (`dataset::build_minilm`), the frozen
//! encoder's word states computed once per sentence, the heads fitted on them; then the
//! validation commands (generated over the training maps only) grounded with the joint
//! grounder under a small grid of its constants, to calibrate them and report refusals.

use crate::ltl::Formula;
use crate::outdoor::language::encoder::embed::{EmbedError, SentenceEncoder, WordStates, Words};
use crate::outdoor::language::ground::{prepare, JointSettings, OutdoorGroundingError, JOINT};
use crate::outdoor::language::names::landmark_map::{LandmarkMap, LandmarkMapError};
use crate::outdoor::language::resolve::index::{IndexError, LandmarkIndex};
use crate::outdoor::language::resolve::ResolverKind;
use crate::outdoor::language::train::dataset::{
    build_minilm, DatasetError, MinilmDataset, MinilmDatasetConfig,
};
use crate::outdoor::language::train::generate::GeneratedCommand;
use crate::outdoor::language::translate::minilm::{train, Heads, MinilmTraining, MinilmTranslator};
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::translate::Translator;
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
            Ok(f)
                if crate::outdoor::language::eval::canonical(f)
                    == crate::outdoor::language::eval::canonical(want) =>
            {
                0
            }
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

/// The joint grounder's settings tried on the validation commands after training: joint
/// weights and thresholds around the shipped [`JOINT`], and two tie margins.
pub fn validation_grid() -> Vec<JointSettings> {
    let mut grid = Vec::new();
    for joint_weight in [0.0, 2.0, 4.0, 8.0] {
        for threshold in [0.3, 0.35, 0.4] {
            grid.push(JointSettings {
                joint_weight,
                threshold: Some(threshold),
                ..JOINT
            });
        }
    }
    for tie_margin in [0.0, 0.02] {
        grid.push(JointSettings {
            tie_margin,
            ..JOINT
        });
    }
    grid
}

/// The validation commands grounded under each setting of [`validation_grid`].
#[derive(Debug, Clone)]
pub struct ValidationGrounding {
    /// Validation commands grounded (generated over the training maps only).
    pub commands: usize,
    /// Each setting with its tally, in grid order.
    pub rows: Vec<(JointSettings, GroundingTally)>,
}

/// Grounds the validation commands under each setting of [`validation_grid`].
pub fn validate_grounding(
    translator: &Translator,
    encoder: &SentenceEncoder,
    commands: &[(PathBuf, GeneratedCommand)],
    cache: Option<&Path>,
) -> Result<ValidationGrounding, MinilmTrainError> {
    let grid = validation_grid();
    let tallies = ground_generated(translator, encoder, commands, &grid, cache)?;
    Ok(ValidationGrounding {
        commands: commands.len(),
        rows: grid.into_iter().zip(tallies).collect(),
    })
}

impl ValidationGrounding {
    /// The report as printed: a title line, then per setting its correct share, refusals,
    /// ties and wrong commands, and the correct share per shape.
    pub fn render(&self) -> String {
        let mut out = format!(
            "validation grounding ({} commands, training maps only):\n",
            self.commands
        );
        for (s, t) in &self.rows {
            let [correct, refused, ambiguous, wrong, n] = t.total();
            let per_shape: Vec<String> = t
                .per_shape
                .iter()
                .map(|(k, v)| format!("{k} {:.3}", v[0] as f64 / v[4].max(1) as f64))
                .collect();
            out += &format!(
                "  weight {:.1} tie {:.3} threshold {:.2}: correct {:.4}, refused {refused}, \
                 ambiguous {ambiguous}, wrong {wrong} of {n}  [{}]\n",
                s.joint_weight,
                s.tie_margin,
                s.threshold.unwrap_or(ResolverKind::Hybrid.threshold()),
                correct as f64 / n.max(1) as f64,
                per_shape.join(", ")
            );
        }
        out
    }
}

/// The translator made of freshly trained heads (the encoder loaded again beside them).
pub fn translator_of(dir: &Path) -> Result<Translator, LtlModelError> {
    Ok(Translator::Minilm(Box::new(MinilmTranslator::load(dir)?)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    #[test]
    fn the_validation_grid_is_weights_by_thresholds_then_tie_margins() {
        let grid = validation_grid();
        assert_eq!(grid.len(), 4 * 3 + 2);
        assert_eq!((grid[0].joint_weight, grid[0].threshold), (0.0, Some(0.3)));
        assert_eq!((grid[12].tie_margin, grid[12].threshold), (0.0, None));
        assert_eq!(grid[13].tie_margin, 0.02);
    }

    #[test]
    fn a_tally_is_printed_with_its_share_per_shape() {
        let want = parse("F a").unwrap();
        let mut tally = GroundingTally::default();
        tally.add("F a".into(), Ok(&want), &want);
        tally.add("F a".into(), Ok(&parse("F b").unwrap()), &want);
        tally.add(
            "F (a & F b)".into(),
            Err(&OutdoorGroundingError::EmptyCommand),
            &want,
        );
        assert_eq!(tally.total(), [1, 1, 0, 1, 3]);
        let report = ValidationGrounding {
            commands: 3,
            rows: vec![(JOINT, tally)],
        };
        assert_eq!(
            report.render(),
            "validation grounding (3 commands, training maps only):\n  \
             weight 4.0 tie 0.005 threshold 0.35: correct 0.3333, refused 1, ambiguous 0, \
             wrong 1 of 3  [F (a & F b) 0.000, F a 0.500]\n"
        );
    }
}
