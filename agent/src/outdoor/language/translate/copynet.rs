//! The landmark-resolution study's translation model: a CopyNet-style sequence-to-sequence GRU with attention.
//! It writes the lifted formula token by token, `F ( lm( medicine store )lm & ~ lm( red
//! bridge )lm )`; at every step one softmax runs jointly over the formula symbols and the
//! source positions, so words of a landmark it never saw are copied rather than generated.
//! A copied word is fed back as the encoder state at its position (CopyNet's selective read).

use crate::ltl::{parse_infix, Formula};
use crate::outdoor::language::lifted::{AugmentedExample, SLOTS};
use crate::outdoor::language::translate::bigru::{masked_max, Batch, BiGru};
use crate::outdoor::language::translate::model_io::{
    load_meta, load_weights, optimizer, save_model, seeded_init, Batches, LtlModelError,
};
use crate::outdoor::language::translate::tagger::LiftedTranslation;
use crate::text::Vocab;
use candle_core::{DType, Device, IndexOp, Module, Tensor, D};
use candle_nn::rnn::{GRUConfig, GRUState, RNN};
use candle_nn::{Embedding, Linear, Optimizer, VarBuilder, VarMap, GRU};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Formula symbols the decoder generates; everything else is copied.
pub const SYMBOLS: [&str; 18] = [
    "<eos>", "F", "G", "X", "U", "W", "R", "M", "&", "|", "~", "->", "<->", "(", ")", "lm(", ")lm",
    "true",
];
const EOS: usize = 0;
/// Longest lifted target (symbols + copied words) trained on and decoded.
pub const MAX_TARGET: usize = 48;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CopyNetMeta {
    pub vocab: Vocab,
    pub embed: usize,
    pub hidden: usize,
    pub decoder: usize,
    pub seed: u64,
    pub steps: usize,
}

pub struct CopyNet {
    pub meta: CopyNetMeta,
    encoder: BiGru,
    init: Linear,
    symbol_embed: Embedding,
    cell: GRU,
    attend: Linear,
    copy_proj: Linear,
    generate: Linear,
    device: Device,
}

/// One decoder target: a symbol, or a word to copy from any of these source positions.
#[derive(Debug, Clone, PartialEq)]
enum Target {
    Symbol(usize),
    Copy(Vec<usize>),
}

/// Infix tokens of a formula, every operand parenthesised the way the landmark-resolution study writes it.
fn formula_tokens(f: &Formula, atom: &mut dyn FnMut(&str) -> Vec<String>, out: &mut Vec<String>) {
    use Formula::*;
    let s = |x: &str| x.to_string();
    match f {
        True => out.push(s("true")),
        False => out.extend([s("~"), s("true")]),
        Atom(a) => out.extend(atom(a)),
        Not(a) | Next(a) | Finally(a) | Globally(a) => {
            out.push(s(match f {
                Not(_) => "~",
                Next(_) => "X",
                Finally(_) => "F",
                _ => "G",
            }));
            out.push(s("("));
            formula_tokens(a, atom, out);
            out.push(s(")"));
        }
        And(a, b)
        | Or(a, b)
        | Implies(a, b)
        | Iff(a, b)
        | Until(a, b)
        | WeakUntil(a, b)
        | Release(a, b)
        | StrongRelease(a, b) => {
            let op = match f {
                And(..) => "&",
                Or(..) => "|",
                Implies(..) => "->",
                Iff(..) => "<->",
                Until(..) => "U",
                WeakUntil(..) => "W",
                Release(..) => "R",
                _ => "M",
            };
            out.push(s("("));
            formula_tokens(a, atom, out);
            out.push(s(op));
            formula_tokens(b, atom, out);
            out.push(s(")"));
        }
    }
}

/// The decoder's target tokens for an example, or `None` if it is too long to train on.
pub fn target_tokens(ex: &AugmentedExample) -> Option<Vec<String>> {
    let mut words_of_slot: Vec<Vec<String>> = vec![Vec::new(); SLOTS.len()];
    for s in &ex.spans {
        if words_of_slot[s.slot].is_empty() {
            words_of_slot[s.slot] = ex.tokens[s.start..s.end].to_vec();
        }
    }
    let mut out = Vec::new();
    formula_tokens(
        &ex.lifted,
        &mut |a| {
            let i = SLOTS.iter().position(|s| *s == a).unwrap_or(0);
            let mut t = vec!["lm(".to_string()];
            t.extend(words_of_slot[i].iter().cloned());
            t.push(")lm".into());
            t
        },
        &mut out,
    );
    (out.len() < MAX_TARGET).then_some(out)
}

/// Reads decoder output back: each `lm( ... )lm` becomes a slot (equal texts share one).
pub fn read_output(tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
    let mut expressions: Vec<String> = Vec::new();
    let mut text = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if tokens[i] == "lm(" {
            let end = tokens[i..]
                .iter()
                .position(|t| t == ")lm")
                .map(|p| p + i)
                .ok_or_else(|| LtlModelError::BadOutput(tokens.join(" ")))?;
            let expr = tokens[i + 1..end].join(" ");
            if expr.is_empty() {
                return Err(LtlModelError::BadOutput(tokens.join(" ")));
            }
            let slot = expressions
                .iter()
                .position(|e| *e == expr)
                .unwrap_or_else(|| {
                    expressions.push(expr);
                    expressions.len() - 1
                });
            let name = SLOTS
                .get(slot)
                .ok_or(LtlModelError::TooManyExpressions(SLOTS.len()))?;
            text.push(name.to_string());
            i = end + 1;
        } else {
            text.push(tokens[i].clone());
            i += 1;
        }
    }
    if expressions.is_empty() {
        return Err(LtlModelError::NoExpression);
    }
    let formula = parse_infix(&text.join(" "))
        .map_err(|e| LtlModelError::BadOutput(format!("{}: {e}", tokens.join(" "))))?;
    Ok(LiftedTranslation {
        expressions,
        formula,
    })
}

impl CopyNet {
    fn build(meta: CopyNetMeta, vb: VarBuilder, device: Device) -> Result<Self, LtlModelError> {
        let two_h = 2 * meta.hidden;
        Ok(Self {
            encoder: BiGru::new(meta.vocab.len(), meta.embed, meta.hidden, vb.pp("enc"))?,
            init: candle_nn::linear(two_h, meta.decoder, vb.pp("init"))?,
            symbol_embed: candle_nn::embedding(SYMBOLS.len() + 1, meta.embed, vb.pp("sym"))?,
            cell: candle_nn::rnn::gru(
                meta.embed + two_h,
                meta.decoder,
                GRUConfig::default(),
                vb.pp("dec"),
            )?,
            attend: candle_nn::linear(two_h, meta.decoder, vb.pp("att"))?,
            copy_proj: candle_nn::linear(two_h, meta.decoder, vb.pp("copy"))?,
            generate: candle_nn::linear(meta.decoder + two_h, SYMBOLS.len(), vb.pp("gen"))?,
            meta,
            device,
        })
    }

    pub fn load(dir: &Path) -> Result<Self, LtlModelError> {
        let mut meta: CopyNetMeta = load_meta(dir)?;
        meta.vocab = meta.vocab.reindexed();
        let device = Device::Cpu;
        let vb = load_weights(dir, &device)?;
        Self::build(meta, vb, device)
    }

    /// Encoder states, their attention and copy keys, the source mask penalty and h0.
    fn start(
        &self,
        rows: &[Vec<u32>],
    ) -> Result<(Tensor, Tensor, Tensor, Tensor, GRUState), LtlModelError> {
        let batch = Batch::new(rows, &self.device)?;
        let states = self.encoder.encode(&batch)?;
        let keys = self.attend.forward(&states)?;
        let copy_keys = self.copy_proj.forward(&states)?.tanh()?;
        let penalty = ((&batch.mask - 1.0)? * 1e4)?;
        let h0 = self
            .init
            .forward(&masked_max(&states, &batch.mask)?)?
            .tanh()?;
        Ok((states, keys, copy_keys, penalty, GRUState { h: h0 }))
    }

    /// One decoder step: the joint log-probabilities over [symbols ; source positions].
    fn step(
        &self,
        input: &Tensor,
        state: &GRUState,
        enc: (&Tensor, &Tensor, &Tensor, &Tensor),
    ) -> Result<(Tensor, GRUState), LtlModelError> {
        let (states, keys, copy_keys, penalty) = enc;
        let state = self.cell.step(input, state)?;
        let h = state.h.unsqueeze(2)?; // (b, d, 1)
        let attention = (keys.matmul(&h)?.squeeze(2)? + penalty)?;
        let weights = candle_nn::ops::softmax(&attention, D::Minus1)?.unsqueeze(1)?;
        let context = weights.matmul(states)?.squeeze(1)?;
        let gen = self
            .generate
            .forward(&Tensor::cat(&[&state.h, &context], 1)?)?;
        let copy = (copy_keys.matmul(&h)?.squeeze(2)? + penalty)?;
        let logp = candle_nn::ops::log_softmax(&Tensor::cat(&[gen, copy], 1)?, D::Minus1)?;
        Ok((logp, state))
    }

    /// The next decoder input: a symbol's embedding, or a copy marker and the copied state.
    fn input(
        &self,
        choices: &[Option<usize>],
        copied: &[Option<usize>],
        states: &Tensor,
    ) -> Result<Tensor, LtlModelError> {
        let copy_marker = SYMBOLS.len() as u32;
        let ids: Vec<u32> = choices
            .iter()
            .map(|c| c.map_or(copy_marker, |s| s as u32))
            .collect();
        let ids = Tensor::from_vec(ids, choices.len(), &self.device)?;
        let embedded = self.symbol_embed.forward(&ids)?;
        let two_h = 2 * self.meta.hidden;
        let mut rows = Vec::with_capacity(copied.len());
        for (b, c) in copied.iter().enumerate() {
            rows.push(match c {
                Some(p) => states.i((b, *p))?,
                None => Tensor::zeros(two_h, DType::F32, &self.device)?,
            });
        }
        Ok(Tensor::cat(&[embedded, Tensor::stack(&rows, 0)?], 1)?)
    }

    pub fn translate(&self, tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
        if tokens.is_empty() {
            return Err(LtlModelError::NoExpression);
        }
        let (states, keys, copy_keys, penalty, mut state) =
            self.start(&[self.meta.vocab.encode(tokens)])?;
        let mut out = Vec::new();
        let mut choice = Some(EOS);
        let mut copied = None;
        for _ in 0..MAX_TARGET {
            let input = self.input(&[choice], &[copied], &states)?;
            let (logp, next) = self.step(&input, &state, (&states, &keys, &copy_keys, &penalty))?;
            state = next;
            let best = logp.squeeze(0)?.argmax(0)?.to_scalar::<u32>()? as usize;
            if best == EOS {
                break;
            }
            if best < SYMBOLS.len() {
                out.push(SYMBOLS[best].to_string());
                choice = Some(best);
                copied = None;
            } else {
                let p = best - SYMBOLS.len();
                out.push(tokens[p].clone());
                choice = None;
                copied = Some(p);
            }
        }
        read_output(&out)
    }
}

#[derive(Debug, Clone)]
pub struct CopyNetTraining {
    pub embed: usize,
    pub hidden: usize,
    pub decoder: usize,
    pub steps: usize,
    pub batch: usize,
    pub learning_rate: f64,
    /// As in the tagger: expression words hidden behind `<unk>` so copying keys on context.
    pub expression_dropout: f64,
    pub seed: u64,
}

impl Default for CopyNetTraining {
    fn default() -> Self {
        Self {
            embed: 64,
            hidden: 96,
            decoder: 128,
            steps: 1200,
            batch: 24,
            learning_rate: 3e-3,
            expression_dropout: 0.5,
            seed: 17,
        }
    }
}

fn targets_of(tokens: &[String], target: &[String]) -> Vec<Target> {
    let mut out: Vec<Target> = target
        .iter()
        .map(|t| match SYMBOLS.iter().position(|s| s == t) {
            Some(i) => Target::Symbol(i),
            None => Target::Copy(
                tokens
                    .iter()
                    .enumerate()
                    .filter(|(_, w)| *w == t)
                    .map(|(i, _)| i)
                    .collect(),
            ),
        })
        .collect();
    out.push(Target::Symbol(EOS));
    out
}

pub fn train(
    examples: &[AugmentedExample],
    settings: &CopyNetTraining,
    mut report: impl FnMut(usize, f32),
) -> Result<(CopyNet, VarMap), LtlModelError> {
    let usable: Vec<(&AugmentedExample, Vec<Target>)> = examples
        .iter()
        .filter_map(|e| target_tokens(e).map(|t| (e, targets_of(&e.tokens, &t))))
        .collect();
    let vocab = Vocab::build(usable.iter().map(|(e, _)| e.tokens.as_slice()), 2);
    let meta = CopyNetMeta {
        vocab,
        embed: settings.embed,
        hidden: settings.hidden,
        decoder: settings.decoder,
        seed: settings.seed,
        steps: settings.steps,
    };
    let device = Device::Cpu;
    let varmap = VarMap::new();
    let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
    let model = CopyNet::build(meta, vb, device.clone())?;
    seeded_init(&varmap, settings.seed)?;
    let mut opt = optimizer(&varmap, settings.learning_rate)?;
    let mut batches = Batches::new(usable.len(), settings.seed);
    let n_symbols = SYMBOLS.len();
    for step in 0..settings.steps {
        let picked: Vec<&(&AugmentedExample, Vec<Target>)> = batches
            .next(settings.batch)
            .into_iter()
            .map(|i| &usable[i])
            .collect();
        let rng = batches.rng();
        let rows: Vec<Vec<u32>> = picked
            .iter()
            .map(|(e, targets)| {
                let copied: Vec<usize> = targets
                    .iter()
                    .filter_map(|t| match t {
                        Target::Copy(p) => Some(p.clone()),
                        _ => None,
                    })
                    .flatten()
                    .collect();
                let mut ids = model.meta.vocab.encode(&e.tokens);
                for p in copied {
                    if rng.random_bool(settings.expression_dropout) {
                        ids[p] = 1;
                    }
                }
                ids
            })
            .collect();
        let (states, keys, copy_keys, penalty, mut state) = model.start(&rows)?;
        let src_len = states.dim(1)?;
        let width = n_symbols + src_len;
        let longest = picked.iter().map(|(_, t)| t.len()).max().unwrap_or(1);
        let mut choices: Vec<Option<usize>> = vec![Some(EOS); picked.len()];
        let mut copied: Vec<Option<usize>> = vec![None; picked.len()];
        let mut losses = Vec::new();
        let mut weight_total = 0.0f32;
        for t in 0..longest {
            let input = model.input(&choices, &copied, &states)?;
            let (logp, next) =
                model.step(&input, &state, (&states, &keys, &copy_keys, &penalty))?;
            state = next;
            // log of a 0/1 mask over correct outputs; rows already finished weigh nothing.
            let mut mask = vec![-1e4f32; picked.len() * width];
            let mut weights = vec![0.0f32; picked.len()];
            for (b, (_, targets)) in picked.iter().enumerate() {
                let Some(target) = targets.get(t) else {
                    mask[b * width] = 0.0;
                    continue;
                };
                weights[b] = 1.0;
                match target {
                    Target::Symbol(s) => {
                        mask[b * width + s] = 0.0;
                        choices[b] = Some(*s);
                        copied[b] = None;
                    }
                    Target::Copy(positions) => {
                        for p in positions {
                            mask[b * width + n_symbols + p] = 0.0;
                        }
                        choices[b] = None;
                        copied[b] = positions.first().copied();
                    }
                }
            }
            weight_total += weights.iter().sum::<f32>();
            let mask = Tensor::from_vec(mask, (picked.len(), width), &device)?;
            let weights = Tensor::from_vec(weights, picked.len(), &device)?;
            let picked_logp = (logp + mask)?.log_sum_exp(1)?;
            losses.push((picked_logp * weights)?.sum_all()?);
        }
        let loss =
            (Tensor::stack(&losses, 0)?.sum_all()?.neg()? / f64::from(weight_total.max(1.0)))?;
        opt.backward_step(&loss)?;
        if step % 100 == 0 || step + 1 == settings.steps {
            report(step, loss.to_scalar::<f32>()?);
        }
    }
    Ok((model, varmap))
}

pub fn save(model: &CopyNet, varmap: &VarMap, dir: &Path) -> Result<(), LtlModelError> {
    save_model(varmap, &model.meta, dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse_infix;
    use crate::outdoor::language::lifted::Span;

    #[test]
    fn targets_read_back_to_the_same_translation() {
        let ex = AugmentedExample {
            tokens: "go to the medicine store but avoid the red bridge"
                .split(' ')
                .map(String::from)
                .collect(),
            spans: vec![
                Span {
                    start: 3,
                    end: 5,
                    slot: 0,
                },
                Span {
                    start: 8,
                    end: 10,
                    slot: 1,
                },
            ],
            lifted: parse_infix("F ( a & ~ b )").unwrap(),
            source: "test".into(),
        };
        let target = target_tokens(&ex).unwrap();
        assert_eq!(
            target.join(" "),
            "F ( ( lm( medicine store )lm & ~ ( lm( red bridge )lm ) ) )"
        );
        let back = read_output(&target).unwrap();
        assert_eq!(back.expressions, ["medicine store", "red bridge"]);
        assert_eq!(back.formula, ex.lifted);
    }
}
