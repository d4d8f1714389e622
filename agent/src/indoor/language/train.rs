//! Training the grounding network from the drone corpus, reproducibly from a seed.

use super::argument_words::argument_words;
use super::drone_corpus::DroneExample;
use super::model::{batch_tensors, DropoutRng, GroundingNet, ModelConfig};
use super::predictor::{targets, ModelCard, Predictor, CARD_FILE, WEIGHTS_FILE};
use crate::indoor::CallableUnit;
use crate::io::{OutputError, Outputs};
use crate::text::{tokenize, Vocab};
use candle_core::{DType, Device};
use candle_nn::{Optimizer, VarBuilder, VarMap};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A model's weights by variable name, as saved.
type NamedWeights = Vec<(String, candle_core::Tensor)>;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    pub model: ModelConfig,
    pub epochs: usize,
    pub batch_size: usize,
    pub learning_rate: f64,
    /// Probability of replacing a training word by `<unk>` in the unit encoder's input, so
    /// unknown words at inference look like something the model has seen.
    pub word_dropout: f32,
    /// The same for the argument encoder. Hiding many words from it teaches it to read the
    /// argument itself rather than the unit words around it, so pairs never seen together
    /// still come out right (measured with held-out pairs).
    pub argument_word_dropout: f32,
    pub seed: u64,
    /// Networks in the ensemble.
    pub members: usize,
    /// The unit encoder reads the words that name an argument (`argument_words`) as
    /// `<unk>`, so a unit is never read from its argument (needs independent encoders).
    #[serde(default)]
    pub hide_argument_words_from_unit: bool,
}

impl Default for TrainConfig {
    /// The I-DRAGGN grounder's settings (learning rate 0.01, batch 32) with 8 epochs per member (the
    /// best validation epoch was 5-12 of its 15), word dropout, and 5 members.
    fn default() -> Self {
        Self {
            model: ModelConfig::default(),
            epochs: 8,
            batch_size: 32,
            learning_rate: 0.01,
            word_dropout: 0.05,
            argument_word_dropout: 0.3,
            seed: 0,
            members: 5,
            hide_argument_words_from_unit: true,
        }
    }
}

impl TrainConfig {
    /// Refuses settings that cannot train: no epochs, no members, empty batches, a learning
    /// rate or dropout that is not a usable number.
    pub fn check(&self) -> Result<(), TrainError> {
        let bad =
            |field: &'static str, problem: String| Err(TrainError::BadConfig { field, problem });
        if self.epochs == 0 {
            return bad("epochs", "must be at least 1".into());
        }
        if self.members == 0 {
            return bad(
                "members",
                "must be at least 1 (the ensemble needs a network)".into(),
            );
        }
        if self.batch_size == 0 {
            return bad("batch_size", "must be at least 1".into());
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad(
                "learning_rate",
                format!("{} must be a positive number", self.learning_rate),
            );
        }
        for (field, p) in [
            ("word_dropout", self.word_dropout),
            ("argument_word_dropout", self.argument_word_dropout),
        ] {
            if !(0.0..1.0).contains(&p) {
                return bad(field, format!("{p} must be a probability in [0, 1)"));
            }
        }
        if self.hide_argument_words_from_unit && !self.model.independent {
            return bad(
                "hide_argument_words_from_unit",
                "needs one encoder per head: a shared encoder would hide them from the argument \
                 head too"
                    .into(),
            );
        }
        Ok(())
    }
}

/// Refuses a validation share that leaves no training rows or is not a share at all.
pub fn check_validation_fraction(fraction: f64) -> Result<f64, TrainError> {
    if (0.0..1.0).contains(&fraction) {
        Ok(fraction)
    } else {
        Err(TrainError::BadConfig {
            field: "validation_fraction",
            problem: format!("{fraction} must be in [0, 1) so that rows are left to train on"),
        })
    }
}

/// A named corpus file's rows, split into training and validation parts.
#[derive(Debug, Clone)]
pub struct Split {
    pub name: String,
    pub train: Vec<DroneExample>,
    pub validation: Vec<DroneExample>,
}

/// Splits off `fraction` of the rows for validation, after a shuffle seeded by `seed`.
pub fn split(name: &str, mut examples: Vec<DroneExample>, fraction: f64, seed: u64) -> Split {
    examples.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let n_val = ((examples.len() as f64) * fraction).round() as usize;
    let train = examples.split_off(n_val);
    Split {
        name: name.to_string(),
        train,
        validation: examples,
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochReport {
    pub member: usize,
    pub epoch: usize,
    pub mean_loss: f64,
    /// Validation accuracy (unit and argument both right) per split name.
    pub validation: BTreeMap<String, f64>,
}

pub enum TrainEvent<'a> {
    Step { done: usize, total: usize },
    Epoch(&'a EpochReport),
}

pub struct TrainedModel {
    members: Vec<VarMap>,
    ensemble: Predictor,
    card: ModelCard,
    /// Every epoch of every member.
    pub epochs: Vec<EpochReport>,
    /// The epoch kept, per member.
    pub best_epochs: Vec<usize>,
    /// Validation accuracy of the whole ensemble, per split.
    pub validation: BTreeMap<String, f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("no training rows")]
    NoData,
    #[error("training setting {field}: {problem}")]
    BadConfig {
        field: &'static str,
        problem: String,
    },
    #[error(transparent)]
    Candle(#[from] candle_core::Error),
    #[error(transparent)]
    Output(#[from] OutputError),
}

struct Encoded {
    ids: Vec<u32>,
    unit: u32,
    argument: u32,
}

/// The training rows turned into ids, with the vocabulary and label sets they define.
struct Prepared {
    vocab: Vocab,
    arguments: Vec<String>,
    /// Words the unit encoder reads as `<unk>`.
    unit_hidden_words: Vec<String>,
    rows: Vec<Encoded>,
}

impl Prepared {
    fn predictor(&self, nets: Vec<GroundingNet>, device: &Device) -> Predictor {
        Predictor::from_parts(
            nets,
            self.vocab.clone(),
            self.arguments.clone(),
            &self.unit_hidden_words,
            device.clone(),
        )
    }
}

fn prepare(splits: &[Split], config: &TrainConfig) -> Result<Prepared, TrainError> {
    let train_rows: Vec<&DroneExample> = splits.iter().flat_map(|s| &s.train).collect();
    if train_rows.is_empty() {
        return Err(TrainError::NoData);
    }
    let tokens: Vec<Vec<String>> = train_rows.iter().map(|e| tokenize(&e.command)).collect();
    let vocab = Vocab::build(tokens.iter().map(Vec::as_slice), 1);
    let arguments: Vec<String> = train_rows
        .iter()
        .map(|e| e.argument.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let arg_index: BTreeMap<&str, u32> = arguments
        .iter()
        .enumerate()
        .map(|(i, a)| (a.as_str(), i as u32))
        .collect();
    let unit_index =
        |u: CallableUnit| CallableUnit::ALL.iter().position(|x| *x == u).unwrap() as u32;
    let rows = train_rows
        .iter()
        .zip(&tokens)
        .map(|(e, t)| Encoded {
            ids: vocab.encode(t),
            unit: unit_index(e.unit),
            argument: arg_index[e.argument.as_str()],
        })
        .collect();
    let unit_hidden_words = if config.hide_argument_words_from_unit {
        argument_words(&train_rows)
    } else {
        Vec::new()
    };
    Ok(Prepared {
        vocab,
        arguments,
        unit_hidden_words,
        rows,
    })
}

/// Trains `config.members` networks from different seeds and keeps them as an ensemble whose
/// probabilities are averaged: single networks disagree most on unit x argument pairs never
/// seen together, and the average is steadier than any one of them.
pub fn train(
    splits: &[Split],
    config: &TrainConfig,
    on_event: &mut dyn FnMut(TrainEvent),
) -> Result<TrainedModel, TrainError> {
    config.check()?;
    let prepared = prepare(splits, config)?;
    let device = Device::Cpu;
    let steps_per_member = prepared.rows.len().div_ceil(config.batch_size) * config.epochs;
    let total = steps_per_member * config.members;
    let mut members = Vec::new();
    let mut epochs = Vec::new();
    let mut best_epochs = Vec::new();
    for member in 0..config.members {
        let seed = config.seed.wrapping_mul(1000).wrapping_add(member as u64);
        let mut on_step = |done: usize, report: Option<&EpochReport>| match report {
            Some(r) => on_event(TrainEvent::Epoch(r)),
            None => on_event(TrainEvent::Step {
                done: member * steps_per_member + done,
                total,
            }),
        };
        let (varmap, reports, best) = train_member(
            &prepared,
            splits,
            config,
            member,
            seed,
            &device,
            &mut on_step,
        )?;
        members.push(varmap);
        epochs.extend(reports);
        best_epochs.push(best);
    }
    let nets = members
        .iter()
        .map(|m| {
            new_net(
                config.model,
                &prepared,
                VarBuilder::from_varmap(m, DType::F32, &device),
            )
        })
        .collect::<candle_core::Result<Vec<_>>>()?;
    let ensemble = prepared.predictor(nets, &device);
    let mut validation = BTreeMap::new();
    for s in splits.iter().filter(|s| !s.validation.is_empty()) {
        validation.insert(s.name.clone(), accuracy(&ensemble, &s.validation)?);
    }
    let training = serde_json::json!({
        "seed": config.seed,
        "config": config,
        "splits": splits.iter().map(|s| serde_json::json!({"name": s.name, "train": s.train.len(), "validation": s.validation.len()})).collect::<Vec<_>>(),
        "best_epoch_per_member": best_epochs,
        "unit_hidden_words": prepared.unit_hidden_words.len(),
        "ensemble_validation": validation,
    });
    let card = ModelCard {
        config: config.model,
        members: config.members,
        vocab: prepared.vocab.tokens().to_vec(),
        arguments: prepared.arguments,
        unit_hidden_words: prepared.unit_hidden_words,
        training,
    };
    Ok(TrainedModel {
        members,
        ensemble,
        card,
        epochs,
        best_epochs,
        validation,
    })
}

fn new_net(config: ModelConfig, p: &Prepared, vb: VarBuilder) -> candle_core::Result<GroundingNet> {
    GroundingNet::new(
        config,
        p.vocab.len(),
        CallableUnit::ALL.len(),
        p.arguments.len(),
        vb,
    )
}

/// One member: returns its variables at the best epoch, every epoch's report, and the best
/// epoch's number.
fn train_member(
    prepared: &Prepared,
    splits: &[Split],
    config: &TrainConfig,
    member: usize,
    seed: u64,
    device: &Device,
    on_step: &mut dyn FnMut(usize, Option<&EpochReport>),
) -> Result<(VarMap, Vec<EpochReport>, usize), TrainError> {
    let varmap = VarMap::new();
    let vb = VarBuilder::from_varmap(&varmap, DType::F32, device);
    let net = new_net(config.model, prepared, vb.clone())?;
    GroundingNet::seed_parameters(&varmap, seed)?;
    // A second view of the same variables, for validation while training.
    let predictor = prepared.predictor(vec![new_net(config.model, prepared, vb)?], device);
    let params = candle_nn::ParamsAdamW {
        lr: config.learning_rate,
        weight_decay: 0.0,
        ..Default::default()
    };
    let mut optimizer = candle_nn::AdamW::new(varmap.all_vars(), params)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut order: Vec<usize> = (0..prepared.rows.len()).collect();
    let steps_per_epoch = order.len().div_ceil(config.batch_size);
    let mut reports = Vec::new();
    // (selection score, epoch, weights) of the best epoch so far.
    let mut best: Option<(f64, usize, NamedWeights)> = None;
    for epoch in 1..=config.epochs {
        order.shuffle(&mut rng);
        let mut loss_sum = 0.0;
        for (b, chunk) in order.chunks(config.batch_size).enumerate() {
            let batch: Vec<&Encoded> = chunk.iter().map(|&i| &prepared.rows[i]).collect();
            let mut hide = |p: f32, unit: bool| -> Vec<Vec<u32>> {
                let mut keep = |t: u32| if rng.random::<f32>() < p { 1 } else { t };
                batch
                    .iter()
                    .map(|e| {
                        let ids: Vec<u32> = e.ids.iter().map(|&t| keep(t)).collect();
                        if unit {
                            predictor.unit_ids(&ids)
                        } else {
                            ids
                        }
                    })
                    .collect()
            };
            let (unit_ids, mask) = batch_tensors(&hide(config.word_dropout, true), device)?;
            let (arg_ids, _) = batch_tensors(&hide(config.argument_word_dropout, false), device)?;
            let (unit_logits, arg_logits) =
                net.forward_train(&unit_ids, &arg_ids, &mask, Some(DropoutRng(&mut rng)))?;
            let unit_t = targets(&batch.iter().map(|e| e.unit).collect::<Vec<_>>(), device)?;
            let arg_t = targets(
                &batch.iter().map(|e| e.argument).collect::<Vec<_>>(),
                device,
            )?;
            let loss = (candle_nn::loss::cross_entropy(&unit_logits, &unit_t)?
                + candle_nn::loss::cross_entropy(&arg_logits, &arg_t)?)?;
            optimizer.backward_step(&loss)?;
            loss_sum += loss.to_scalar::<f32>()? as f64;
            on_step((epoch - 1) * steps_per_epoch + b + 1, None);
        }
        let mut validation = BTreeMap::new();
        for s in splits.iter().filter(|s| !s.validation.is_empty()) {
            validation.insert(s.name.clone(), accuracy(&predictor, &s.validation)?);
        }
        let report = EpochReport {
            member,
            epoch,
            mean_loss: loss_sum / steps_per_epoch as f64,
            validation,
        };
        on_step((epoch - 1) * steps_per_epoch, Some(&report));
        // Keep the epoch with the best mean validation accuracy over the splits that also
        // train (the last epoch if none). Splits with no training rows (held-out unit x
        // argument pairs) are measured but never choose the model.
        let selecting: Vec<f64> = splits
            .iter()
            .filter(|s| !s.train.is_empty())
            .filter_map(|s| report.validation.get(&s.name).copied())
            .collect();
        let score = if selecting.is_empty() {
            epoch as f64
        } else {
            selecting.iter().sum::<f64>() / selecting.len() as f64
        };
        if best.as_ref().is_none_or(|(s, _, _)| score > *s) {
            best = Some((score, epoch, snapshot(&varmap)?));
        }
        reports.push(report);
    }
    let (_, best_epoch, weights) = best.expect("at least one epoch");
    for (name, t) in weights {
        varmap.data().lock().expect("varmap lock")[&name].set(&t)?;
    }
    Ok((varmap, reports, best_epoch))
}

fn snapshot(varmap: &VarMap) -> candle_core::Result<Vec<(String, candle_core::Tensor)>> {
    let data = varmap.data().lock().expect("varmap lock");
    data.iter()
        .map(|(k, v)| Ok((k.clone(), v.as_tensor().copy()?)))
        .collect()
}

/// Share of rows whose unit and argument are both predicted right.
pub fn accuracy(predictor: &Predictor, rows: &[DroneExample]) -> candle_core::Result<f64> {
    let mut correct = 0;
    for chunk in rows.chunks(256) {
        let tokens: Vec<Vec<String>> = chunk.iter().map(|e| tokenize(&e.command)).collect();
        for (p, e) in predictor.predict_batch(&tokens)?.iter().zip(chunk) {
            correct += usize::from(p.unit == e.unit && p.argument == e.argument);
        }
    }
    Ok(correct as f64 / rows.len().max(1) as f64)
}

impl TrainedModel {
    /// Writes `model.json` and `model.safetensors` into `dir`, each atomically and never over
    /// one of `outputs`' inputs.
    pub fn save(&self, dir: &Path, outputs: &Outputs) -> Result<(), TrainError> {
        outputs.create_dir(dir)?;
        let card = serde_json::to_string_pretty(&self.card).expect("card serialises");
        outputs.write(&dir.join(CARD_FILE), (card + "\n").as_bytes())?;
        let mut tensors = std::collections::HashMap::new();
        for (i, member) in self.members.iter().enumerate() {
            for (name, var) in member.data().lock().expect("varmap lock").iter() {
                tensors.insert(format!("member{i}.{name}"), var.as_tensor().clone());
            }
        }
        outputs.write_via_path(&dir.join(WEIGHTS_FILE), |temp| {
            candle_core::safetensors::save(&tensors, temp).map_err(std::io::Error::other)
        })?;
        Ok(())
    }

    /// The trained ensemble, to measure it on rows training never saw.
    pub fn predictor(&self) -> &Predictor {
        &self.ensemble
    }

    pub fn card(&self) -> &ModelCard {
        &self.card
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(config: TrainConfig, field: &str) {
        match config.check() {
            Err(TrainError::BadConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }

    #[test]
    fn zero_epochs_or_members_and_bad_rates_are_named_errors() {
        let d = TrainConfig::default();
        assert!(d.check().is_ok());
        refused(TrainConfig { epochs: 0, ..d }, "epochs");
        refused(TrainConfig { members: 0, ..d }, "members");
        refused(TrainConfig { batch_size: 0, ..d }, "batch_size");
        refused(
            TrainConfig {
                learning_rate: f64::NAN,
                ..d
            },
            "learning_rate",
        );
        refused(
            TrainConfig {
                word_dropout: 1.0,
                ..d
            },
            "word_dropout",
        );
    }

    #[test]
    fn train_refuses_zero_epochs_before_touching_data() {
        let config = TrainConfig {
            epochs: 0,
            ..TrainConfig::default()
        };
        let err = train(&[], &config, &mut |_| {}).err().unwrap().to_string();
        assert!(err.contains("epochs"), "{err}");
    }

    #[test]
    fn a_validation_fraction_outside_zero_to_one_is_refused() {
        for f in [1.5, 1.0, -0.1, f64::NAN] {
            assert!(check_validation_fraction(f).is_err(), "{f}");
        }
        assert_eq!(check_validation_fraction(0.1).unwrap(), 0.1);
    }
}
