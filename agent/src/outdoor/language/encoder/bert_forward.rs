//! BERT's encoder forward pass for inference on the CPU, in plain `f32` slices: the model
//! `candle_transformers::models::bert::BertModel` computes, with every linear layer a
//! [`PanelLinear`].
//!
//! Why our own: a command costs two MiniLM passes (its words, then the spans it names), each
//! over a handful of word pieces, so each pass is bound by reading the 42 MB of weights, and
//! candle reads them in an order the memory cannot stream (see `panel_linear`). The tests
//! hold this pass to candle's `BertModel` on the real weights.

use crate::outdoor::language::encoder::panel_linear::PanelLinear;
use candle_core::Tensor;
use candle_transformers::models::bert::{Config, HiddenAct};
use rayon::prelude::*;
use std::collections::HashMap;

/// Elements per task where a big batch's elementwise work is spread over threads.
const PARALLEL_CHUNK: usize = 16 * 1024;

#[derive(Debug, thiserror::Error)]
pub enum BertLoadError {
    #[error("the weights have no tensor {0}")]
    Missing(String),
    #[error("tensor {name} is {got:?}, expected {expected:?}")]
    Shape {
        name: String,
        got: Vec<usize>,
        expected: Vec<usize>,
    },
    #[error("this forward pass computes {0:?} as exact GELU only")]
    Activation(HiddenAct),
    #[error("hidden size {hidden} does not split into {heads} heads")]
    Heads { hidden: usize, heads: usize },
    #[error("reading a tensor: {0}")]
    Candle(#[from] candle_core::Error),
}

/// The input of one pass: `rows` sequences padded to `cols` word pieces, row-major.
pub struct Batch<'a> {
    pub ids: &'a [u32],
    pub type_ids: &'a [u32],
    /// 1 for a real piece, 0 for padding.
    pub mask: &'a [u32],
    pub rows: usize,
    pub cols: usize,
}

struct LayerNorm {
    weight: Vec<f32>,
    bias: Vec<f32>,
}

struct Layer {
    /// Query, key and value in one layer (`3 * hidden` outputs): one pass over the pieces.
    qkv: PanelLinear,
    attention_out: PanelLinear,
    attention_norm: LayerNorm,
    intermediate: PanelLinear,
    output: PanelLinear,
    output_norm: LayerNorm,
}

pub struct BertForward {
    hidden: usize,
    heads: usize,
    eps: f32,
    word_embeddings: Vec<f32>,
    position_embeddings: Vec<f32>,
    type_embeddings: Vec<f32>,
    embeddings_norm: LayerNorm,
    layers: Vec<Layer>,
    vocab: usize,
    positions: usize,
    types: usize,
}

/// The tensors of a BERT checkpoint by name, flattened to `f32`, their shapes checked.
struct Weights {
    tensors: HashMap<String, Tensor>,
}

impl Weights {
    fn get(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, BertLoadError> {
        let t = self
            .tensors
            .get(name)
            .ok_or_else(|| BertLoadError::Missing(name.to_string()))?;
        if t.dims() != shape {
            return Err(BertLoadError::Shape {
                name: name.to_string(),
                got: t.dims().to_vec(),
                expected: shape.to_vec(),
            });
        }
        Ok(t.to_dtype(candle_core::DType::F32)?
            .flatten_all()?
            .to_vec1::<f32>()?)
    }

    fn linear(
        &self,
        prefix: &str,
        outputs: usize,
        inputs: usize,
    ) -> Result<PanelLinear, BertLoadError> {
        let w = self.get(&format!("{prefix}.weight"), &[outputs, inputs])?;
        let b = self.get(&format!("{prefix}.bias"), &[outputs])?;
        Ok(PanelLinear::new(&w, Some(&b), outputs, inputs))
    }

    fn norm(&self, prefix: &str, width: usize) -> Result<LayerNorm, BertLoadError> {
        Ok(LayerNorm {
            weight: self.get(&format!("{prefix}.weight"), &[width])?,
            bias: self.get(&format!("{prefix}.bias"), &[width])?,
        })
    }
}

impl BertForward {
    /// From a checkpoint's tensors (named as Hugging Face's `BertModel` saves them, with or
    /// without a `bert.` prefix).
    pub fn load(tensors: HashMap<String, Tensor>, config: &Config) -> Result<Self, BertLoadError> {
        if config.hidden_act != HiddenAct::Gelu {
            return Err(BertLoadError::Activation(config.hidden_act));
        }
        let (hidden, heads, inner) = (
            config.hidden_size,
            config.num_attention_heads,
            config.intermediate_size,
        );
        if heads == 0 || hidden % heads != 0 {
            return Err(BertLoadError::Heads { hidden, heads });
        }
        let prefix = if tensors.contains_key("bert.embeddings.word_embeddings.weight") {
            "bert."
        } else {
            ""
        };
        let w = Weights { tensors };
        let name = |s: &str| format!("{prefix}{s}");
        let layers = (0..config.num_hidden_layers)
            .map(|l| {
                let p = name(&format!("encoder.layer.{l}"));
                let [q, k, v] = ["query", "key", "value"].map(|part| {
                    w.get(
                        &format!("{p}.attention.self.{part}.weight"),
                        &[hidden, hidden],
                    )
                });
                let [qb, kb, vb] = ["query", "key", "value"]
                    .map(|part| w.get(&format!("{p}.attention.self.{part}.bias"), &[hidden]));
                let qkv_w: Vec<f32> = [q?, k?, v?].concat();
                let qkv_b: Vec<f32> = [qb?, kb?, vb?].concat();
                Ok(Layer {
                    qkv: PanelLinear::new(&qkv_w, Some(&qkv_b), 3 * hidden, hidden),
                    attention_out: w.linear(
                        &format!("{p}.attention.output.dense"),
                        hidden,
                        hidden,
                    )?,
                    attention_norm: w.norm(&format!("{p}.attention.output.LayerNorm"), hidden)?,
                    intermediate: w.linear(&format!("{p}.intermediate.dense"), inner, hidden)?,
                    output: w.linear(&format!("{p}.output.dense"), hidden, inner)?,
                    output_norm: w.norm(&format!("{p}.output.LayerNorm"), hidden)?,
                })
            })
            .collect::<Result<Vec<_>, BertLoadError>>()?;
        Ok(Self {
            hidden,
            heads,
            eps: config.layer_norm_eps as f32,
            word_embeddings: w.get(
                &name("embeddings.word_embeddings.weight"),
                &[config.vocab_size, hidden],
            )?,
            position_embeddings: w.get(
                &name("embeddings.position_embeddings.weight"),
                &[config.max_position_embeddings, hidden],
            )?,
            type_embeddings: w.get(
                &name("embeddings.token_type_embeddings.weight"),
                &[config.type_vocab_size, hidden],
            )?,
            embeddings_norm: w.norm(&name("embeddings.LayerNorm"), hidden)?,
            layers,
            vocab: config.vocab_size,
            positions: config.max_position_embeddings,
            types: config.type_vocab_size,
        })
    }

    pub fn hidden_size(&self) -> usize {
        self.hidden
    }

    /// The last layer's states, `rows x cols x hidden` row-major. Panics on ids past the
    /// vocabulary or sequences past the position table (the tokenizer truncates well before).
    pub fn forward(&self, batch: &Batch) -> Vec<f32> {
        let (rows, cols, d) = (batch.rows, batch.cols, self.hidden);
        let n = rows * cols;
        assert!(
            batch.ids.len() == n && batch.type_ids.len() == n && batch.mask.len() == n,
            "a batch of {rows} x {cols} pieces"
        );
        assert!(
            cols <= self.positions,
            "{cols} pieces, positions for {}",
            self.positions
        );
        let mut h = vec![0f32; n * d];
        for (p, out) in h.chunks_exact_mut(d).enumerate() {
            let (id, ty) = (batch.ids[p] as usize, batch.type_ids[p] as usize);
            assert!(
                id < self.vocab && ty < self.types,
                "piece id {id} or type {ty} out of range"
            );
            let word = &self.word_embeddings[id * d..(id + 1) * d];
            let ty = &self.type_embeddings[ty * d..(ty + 1) * d];
            let pos = &self.position_embeddings[(p % cols) * d..(p % cols + 1) * d];
            for (((o, w), t), q) in out.iter_mut().zip(word).zip(ty).zip(pos) {
                // candle's order: (word + type) + position.
                *o = (w + t) + q;
            }
        }
        layer_norm(&mut h, &self.embeddings_norm, self.eps);
        // torch.finfo(f32).min on padding, as BertModel adds it.
        let mask_add: Vec<f32> = batch
            .mask
            .iter()
            .map(|&m| (1.0 - m as f32) * f32::MIN)
            .collect();
        for layer in &self.layers {
            let context = self.attention(&layer.qkv.forward(&h), &mask_add, rows, cols);
            let mut attended = layer.attention_out.forward(&context);
            for (a, x) in attended.iter_mut().zip(&h) {
                *a += x;
            }
            layer_norm(&mut attended, &layer.attention_norm, self.eps);
            let mut inner = layer.intermediate.forward(&attended);
            // Per element, so threads change nothing but the time (a big batch's erf is a
            // sixth of its pass on one thread).
            inner.par_chunks_mut(PARALLEL_CHUNK).for_each(|chunk| {
                for v in chunk {
                    *v = gelu_erf(*v);
                }
            });
            let mut out = layer.output.forward(&inner);
            for (o, x) in out.iter_mut().zip(&attended) {
                *o += x;
            }
            layer_norm(&mut out, &layer.output_norm, self.eps);
            h = out;
        }
        h
    }

    /// Multi-head self-attention over each sequence: `qkv` is `n x 3d` (queries, keys, values
    /// side by side); returns the heads' contexts side by side, `n x d`.
    fn attention(&self, qkv: &[f32], mask_add: &[f32], rows: usize, cols: usize) -> Vec<f32> {
        let d = self.hidden;
        let dh = d / self.heads;
        let scale = (dh as f64).sqrt() as f32;
        let mut context = vec![0f32; rows * cols * d];
        // One sequence per task: the sequences of a batch attend only to themselves.
        context
            .par_chunks_mut(cols * d)
            .enumerate()
            .for_each(|(b, context)| {
                let mut probs = vec![0f32; cols];
                let piece = |i: usize| &qkv[(b * cols + i) * 3 * d..(b * cols + i + 1) * 3 * d];
                let mask = &mask_add[b * cols..(b + 1) * cols];
                for head in 0..self.heads {
                    let part = head * dh..(head + 1) * dh;
                    for i in 0..cols {
                        let q = &piece(i)[part.clone()];
                        for (j, p) in probs.iter_mut().enumerate() {
                            let k = &piece(j)[d + part.start..d + part.end];
                            *p = dot(q, k) / scale + mask[j];
                        }
                        softmax(&mut probs);
                        let out = &mut context[i * d + part.start..i * d + part.end];
                        for (j, p) in probs.iter().enumerate() {
                            let v = &piece(j)[2 * d + part.start..2 * d + part.end];
                            for (o, x) in out.iter_mut().zip(v) {
                                *o += p * x;
                            }
                        }
                    }
                }
            });
        context
    }
}

fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// In place, as candle's `softmax_last_dim`: less the maximum, exponentiated, normalised.
pub fn softmax(v: &mut [f32]) {
    let max = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0f32;
    for x in v.iter_mut() {
        *x = (*x - max).exp();
        sum += *x;
    }
    for x in v.iter_mut() {
        *x /= sum;
    }
}

/// As candle's `LayerNorm`: the variance as E[x²] - mean², in `f32`.
fn layer_norm(x: &mut [f32], norm: &LayerNorm, eps: f32) {
    let d = norm.weight.len();
    for row in x.chunks_exact_mut(d) {
        let (mut sum, mut sum2) = (0f32, 0f32);
        for &v in row.iter() {
            sum += v;
            sum2 += v * v;
        }
        let mean = sum / d as f32;
        let var = sum2 / d as f32 - mean * mean;
        let inv_std = (var + eps).sqrt().recip();
        for ((v, w), b) in row.iter_mut().zip(&norm.weight).zip(&norm.bias) {
            *v = (*v - mean) * inv_std * w + b;
        }
    }
}

/// GELU with the exact erf, as candle's `gelu_erf`.
fn gelu_erf(v: f32) -> f32 {
    (candle_core::cpu::erf::erf_f32(v * std::f32::consts::FRAC_1_SQRT_2) + 1.0) * 0.5 * v
}
