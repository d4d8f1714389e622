//! The default translation model, after Lang2LTL: a referring-expression tagger plus a lifted
//! translator sharing one bidirectional GRU. The tagger marks each token B/I/O; the spans are
//! replaced by slot tokens `<a>`, `<b>`, ... (one per distinct expression, by first mention)
//! and the lifted sentence is classified into one of the lifted formulas seen in training.
//! Classifying whole formulas means every output is well formed.

use crate::ltl::{parse_infix, Formula};
use crate::outdoor::language::lifted::{AugmentedExample, SLOTS};
use crate::outdoor::language::translate::bigru::{masked_max, masked_nll, Batch, BiGru};
use crate::outdoor::language::translate::model_io::{
    load_meta, load_weights, optimizer, save_model, seeded_init, Batches, LtlModelError,
};
use crate::text::Vocab;
use candle_core::{DType, Device, Module, Tensor, D};
use candle_nn::{Linear, Optimizer, VarBuilder, VarMap};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;

const O: u32 = 0;
const B: u32 = 1;
const I: u32 = 2;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaggerMeta {
    pub vocab: Vocab,
    /// Lifted formulas over slots, infix, in class order.
    pub templates: Vec<String>,
    pub embed: usize,
    pub hidden: usize,
    pub seed: u64,
    pub steps: usize,
}

pub struct Tagger {
    pub meta: TaggerMeta,
    encoder: BiGru,
    tag_head: Linear,
    class_head: Linear,
    template_formulas: Vec<Formula>,
    template_slots: Vec<usize>,
    device: Device,
}

/// A lifted translation: the expressions (by slot) and the formula over slot names.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftedTranslation {
    pub expressions: Vec<String>,
    pub formula: Formula,
}

pub fn slot_token(slot: usize) -> String {
    format!("<{}>", SLOTS[slot])
}

/// The example with each span replaced by its slot token.
pub fn lifted_tokens(tokens: &[String], spans: &[(usize, usize, usize)]) -> Vec<String> {
    let mut out = Vec::new();
    let mut i = 0;
    for &(start, end, slot) in spans {
        out.extend(tokens[i..start].iter().cloned());
        out.push(slot_token(slot));
        i = end;
    }
    out.extend(tokens[i..].iter().cloned());
    out
}

fn example_spans(ex: &AugmentedExample) -> Vec<(usize, usize, usize)> {
    ex.spans.iter().map(|s| (s.start, s.end, s.slot)).collect()
}

impl Tagger {
    fn build(meta: TaggerMeta, vb: VarBuilder, device: Device) -> Result<Self, LtlModelError> {
        let encoder = BiGru::new(meta.vocab.len(), meta.embed, meta.hidden, vb.pp("enc"))?;
        let tag_head = candle_nn::linear(2 * meta.hidden, 3, vb.pp("tag"))?;
        let class_head = candle_nn::linear(2 * meta.hidden, meta.templates.len(), vb.pp("cls"))?;
        let template_formulas = meta
            .templates
            .iter()
            .map(|t| {
                parse_infix(t).map_err(|e| LtlModelError::Meta(format!("template {t:?}: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let template_slots = template_formulas.iter().map(|f| f.atoms().len()).collect();
        Ok(Self {
            meta,
            encoder,
            tag_head,
            class_head,
            template_formulas,
            template_slots,
            device,
        })
    }

    pub fn load(dir: &Path) -> Result<Self, LtlModelError> {
        let mut meta: TaggerMeta = load_meta(dir)?;
        meta.vocab = meta.vocab.reindexed();
        let device = Device::Cpu;
        let vb = load_weights(dir, &device)?;
        Self::build(meta, vb, device)
    }

    fn tag_logits(&self, rows: &[Vec<u32>]) -> Result<(Tensor, Batch), LtlModelError> {
        let batch = Batch::new(rows, &self.device)?;
        let states = self.encoder.encode(&batch)?;
        Ok((self.tag_head.forward(&states)?, batch))
    }

    fn class_logits(&self, rows: &[Vec<u32>]) -> Result<Tensor, LtlModelError> {
        let batch = Batch::new(rows, &self.device)?;
        let states = self.encoder.encode(&batch)?;
        Ok(self
            .class_head
            .forward(&masked_max(&states, &batch.mask)?)?)
    }

    /// Token spans of the referring expressions: B starts one, I continues it (an I after O is
    /// read as a start).
    pub fn spans(&self, tokens: &[String]) -> Result<Vec<(usize, usize)>, LtlModelError> {
        if tokens.is_empty() {
            return Ok(Vec::new());
        }
        let (logits, _) = self.tag_logits(&[self.meta.vocab.encode(tokens)])?;
        let tags: Vec<u32> = logits.squeeze(0)?.argmax(D::Minus1)?.to_vec1()?;
        let mut spans: Vec<(usize, usize)> = Vec::new();
        for (i, &tag) in tags.iter().enumerate() {
            match tag {
                B => spans.push((i, i + 1)),
                I if spans.last().is_some_and(|s| s.1 == i) => spans.last_mut().unwrap().1 = i + 1,
                I => spans.push((i, i + 1)),
                _ => {}
            }
        }
        // The tagger tends to start a multi-word unknown name one word late ("nice [slice]",
        // "tai [pan bakery]"): a word outside the vocabulary right before an expression is
        // taken into it, since the words of commands are in the vocabulary and names are not.
        let mut previous_end = 0;
        for span in &mut spans {
            while span.0 > previous_end && self.meta.vocab.id(&tokens[span.0 - 1]).is_none() {
                span.0 -= 1;
            }
            previous_end = span.1;
        }
        Ok(spans)
    }

    /// Tags, assigns slots (equal expressions share one) and classifies.
    pub fn translate(&self, tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
        let spans = self.spans(tokens)?;
        if spans.is_empty() {
            return Err(LtlModelError::NoExpression);
        }
        let mut expressions: Vec<String> = Vec::new();
        let mut slotted = Vec::new();
        for (start, end) in spans {
            let text = tokens[start..end].join(" ");
            let slot = match expressions.iter().position(|e| *e == text) {
                Some(s) => s,
                None => {
                    expressions.push(text);
                    expressions.len() - 1
                }
            };
            if slot >= SLOTS.len() {
                return Err(LtlModelError::TooManyExpressions(SLOTS.len()));
            }
            slotted.push((start, end, slot));
        }
        let lifted = lifted_tokens(tokens, &slotted);
        let logits: Vec<f32> = self
            .class_logits(&[self.meta.vocab.encode(&lifted)])?
            .squeeze(0)?
            .to_vec1()?;
        // Only formulas with as many slots as there are expressions can be filled.
        let best = (0..logits.len())
            .filter(|&c| self.template_slots[c] == expressions.len())
            .max_by(|&a, &b| logits[a].total_cmp(&logits[b]))
            .ok_or(LtlModelError::NoTemplate(expressions.len()))?;
        Ok(LiftedTranslation {
            expressions,
            formula: self.template_formulas[best].clone(),
        })
    }
}

/// Training settings; the defaults are what the shipped model was trained with.
#[derive(Debug, Clone)]
pub struct TaggerTraining {
    pub embed: usize,
    pub hidden: usize,
    pub steps: usize,
    pub batch: usize,
    pub learning_rate: f64,
    /// Chance of hiding a word of an expression behind `<unk>`: landmark names at test time
    /// are mostly unknown words, so the tagger must find expressions from their context.
    pub expression_dropout: f64,
    /// The same for the other words, so that `<unk>` alone does not mean "landmark" and an
    /// unknown filler word ("please") is less often tagged as a place.
    pub word_dropout: f64,
    pub seed: u64,
}

impl Default for TaggerTraining {
    fn default() -> Self {
        Self {
            embed: 64,
            hidden: 96,
            steps: 1500,
            batch: 32,
            learning_rate: 3e-3,
            expression_dropout: 0.5,
            word_dropout: 0.12,
            seed: 17,
        }
    }
}

fn tag_targets(ex: &AugmentedExample) -> Vec<u32> {
    let mut tags = vec![O; ex.tokens.len()];
    for s in &ex.spans {
        tags[s.start] = B;
        tags[s.start + 1..s.end].iter_mut().for_each(|t| *t = I);
    }
    tags
}

/// Trains from examples; `report` hears (step, loss) every 100 steps.
pub fn train(
    examples: &[AugmentedExample],
    settings: &TaggerTraining,
    mut report: impl FnMut(usize, f32),
) -> Result<(Tagger, VarMap), LtlModelError> {
    let sentences: Vec<Vec<String>> = examples
        .iter()
        .flat_map(|e| {
            [
                e.tokens.clone(),
                lifted_tokens(&e.tokens, &example_spans(e)),
            ]
        })
        .collect();
    let vocab = Vocab::build(sentences.iter().map(|s| s.as_slice()), 2);
    let templates: BTreeSet<String> = examples.iter().map(|e| e.lifted.to_string()).collect();
    let templates: Vec<String> = templates.into_iter().collect();
    let meta = TaggerMeta {
        vocab,
        templates,
        embed: settings.embed,
        hidden: settings.hidden,
        seed: settings.seed,
        steps: settings.steps,
    };
    let device = Device::Cpu;
    let varmap = VarMap::new();
    let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
    let model = Tagger::build(meta, vb, device.clone())?;
    seeded_init(&varmap, settings.seed)?;
    let mut opt = optimizer(&varmap, settings.learning_rate)?;
    let class_of = |e: &AugmentedExample| {
        let t = e.lifted.to_string();
        model
            .meta
            .templates
            .binary_search(&t)
            .expect("template of a training example") as u32
    };
    let mut batches = Batches::new(examples.len(), settings.seed);
    for step in 0..settings.steps {
        let picked: Vec<&AugmentedExample> = batches
            .next(settings.batch)
            .into_iter()
            .map(|i| &examples[i])
            .collect();
        let rng = batches.rng();
        let mut raw_rows = Vec::new();
        let mut lifted_rows = Vec::new();
        let mut tag_rows = Vec::new();
        let mut classes = Vec::new();
        for ex in &picked {
            let tags = tag_targets(ex);
            let mut ids = model.meta.vocab.encode(&ex.tokens);
            for (id, tag) in ids.iter_mut().zip(&tags) {
                let p = if *tag == O {
                    settings.word_dropout
                } else {
                    settings.expression_dropout
                };
                if rng.random_bool(p) {
                    *id = 1;
                }
            }
            raw_rows.push(ids);
            tag_rows.push(tags);
            lifted_rows.push(
                model
                    .meta
                    .vocab
                    .encode(&lifted_tokens(&ex.tokens, &example_spans(ex))),
            );
            classes.push(class_of(ex));
        }
        let (tag_logits, batch) = model.tag_logits(&raw_rows)?;
        let (b, t) = batch.ids.dims2()?;
        let targets: Vec<u32> = tag_rows
            .iter()
            .flat_map(|r| (0..t).map(move |i| r.get(i).copied().unwrap_or(O)))
            .collect();
        let targets = Tensor::from_vec(targets, b * t, &device)?;
        let tag_loss = masked_nll(
            &tag_logits.reshape((b * t, 3))?,
            &targets,
            &batch.mask.reshape(b * t)?,
        )?;
        let class_logits = model.class_logits(&lifted_rows)?;
        let class_targets = Tensor::from_vec(classes, b, &device)?;
        let class_loss = candle_nn::loss::cross_entropy(&class_logits, &class_targets)?;
        let loss = (tag_loss + class_loss)?;
        opt.backward_step(&loss)?;
        if step % 100 == 0 || step + 1 == settings.steps {
            report(step, loss.to_scalar::<f32>()?);
        }
    }
    Ok((model, varmap))
}

/// Writes `model.safetensors` and `meta.json` to `dir`.
pub fn save(model: &Tagger, varmap: &VarMap, dir: &Path) -> Result<(), LtlModelError> {
    save_model(varmap, &model.meta, dir)
}
