//! A plain-Rust forward pass of the grounding ensemble for one command at a time.
//!
//! candle pays a few microseconds per tensor operation, and a GRU step is some twenty of
//! them: for one short command through ten encoders that overhead, not arithmetic, is the
//! cost. This path reads the same weights and computes the same function with loops over
//! slices; `Predictor` checks it against the candle network in tests.

use super::model::{ModelConfig, Pooling, WORD_HEADS};
use candle_core::{DType, Device};
use std::collections::HashMap;

struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f32>,
}

impl Matrix {
    /// `out = self * x + bias`.
    fn affine(&self, x: &[f32], bias: Option<&[f32]>, out: &mut Vec<f32>) {
        out.clear();
        for r in 0..self.rows {
            let row = &self.data[r * self.cols..(r + 1) * self.cols];
            out.push(dot(row, x) + bias.map_or(0.0, |b| b[r]));
        }
    }
}

/// A dot product in eight independent lanes, which the compiler turns into SIMD (a single
/// running sum may not be reordered, so it would stay scalar).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut lanes = [0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            lanes[i] += x[i] * y[i];
        }
    }
    lanes.iter().sum::<f32>() + tail
}

struct GruLayer {
    w_ih: Matrix,
    w_hh: Matrix,
    b_ih: Vec<f32>,
    b_hh: Vec<f32>,
}

struct Encoder {
    embedding: Matrix,
    layers: Vec<GruLayer>,
}

struct Head {
    attention: Option<(Matrix, Vec<f32>, Matrix)>,
    output: (Matrix, Vec<f32>),
}

struct Member {
    encoders: Vec<Encoder>,
    unit_head: Head,
    argument_head: Head,
}

pub struct FastEnsemble {
    config: ModelConfig,
    members: Vec<Member>,
}

type Tensors = HashMap<String, candle_core::Tensor>;

fn matrix(t: &Tensors, name: &str) -> candle_core::Result<Matrix> {
    let tensor = t
        .get(name)
        .ok_or_else(|| candle_core::Error::Msg(format!("missing tensor {name}")))?;
    let (rows, cols) = tensor.dims2()?;
    Ok(Matrix {
        rows,
        cols,
        data: tensor.to_dtype(DType::F32)?.flatten_all()?.to_vec1()?,
    })
}

fn vector(t: &Tensors, name: &str) -> candle_core::Result<Vec<f32>> {
    let tensor = t
        .get(name)
        .ok_or_else(|| candle_core::Error::Msg(format!("missing tensor {name}")))?;
    tensor.to_dtype(DType::F32)?.to_vec1()
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

fn softmax_in_place(v: &mut [f32]) {
    let max = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for x in v.iter_mut() {
        *x = (*x - max).exp();
        sum += *x;
    }
    for x in v.iter_mut() {
        *x /= sum;
    }
}

impl FastEnsemble {
    pub fn from_safetensors(
        bytes: &[u8],
        config: ModelConfig,
        members: usize,
    ) -> candle_core::Result<Self> {
        let t: Tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)?;
        let members = (0..members.max(1))
            .map(|m| {
                let p = format!("member{m}.");
                let encoder = |prefix: &str| -> candle_core::Result<Encoder> {
                    let layers = (0..config.layers)
                        .map(|l| {
                            let g = format!("{p}{prefix}gru{l}.");
                            Ok(GruLayer {
                                w_ih: matrix(&t, &format!("{g}weight_ih_l0"))?,
                                w_hh: matrix(&t, &format!("{g}weight_hh_l0"))?,
                                b_ih: vector(&t, &format!("{g}bias_ih_l0"))?,
                                b_hh: vector(&t, &format!("{g}bias_hh_l0"))?,
                            })
                        })
                        .collect::<candle_core::Result<Vec<_>>>()?;
                    Ok(Encoder {
                        embedding: matrix(&t, &format!("{p}{prefix}embedding.weight"))?,
                        layers,
                    })
                };
                let head = |prefix: &str, pooling: Pooling| -> candle_core::Result<Head> {
                    let attention = match pooling {
                        Pooling::Last => None,
                        _ => Some((
                            matrix(&t, &format!("{p}{prefix}.attn_proj.weight"))?,
                            vector(&t, &format!("{p}{prefix}.attn_proj.bias"))?,
                            matrix(&t, &format!("{p}{prefix}.attn_score.weight"))?,
                        )),
                    };
                    let output = (
                        matrix(&t, &format!("{p}{prefix}.out.weight"))?,
                        vector(&t, &format!("{p}{prefix}.out.bias"))?,
                    );
                    Ok(Head { attention, output })
                };
                let encoders = if config.independent {
                    vec![encoder("unit.")?, encoder("argument.")?]
                } else {
                    vec![encoder("")?]
                };
                Ok(Member {
                    encoders,
                    unit_head: head("unit", config.pooling)?,
                    argument_head: head("argument", config.argument_pooling)?,
                })
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        Ok(Self { config, members })
    }

    /// Averaged (unit, argument) probabilities for one command's token ids, as the unit
    /// encoder reads them (`unit_ids`, argument words hidden) and as they are (`ids`). With
    /// one encoder shared by both heads, it reads `unit_ids`, as in training.
    pub fn probabilities(&self, unit_ids: &[u32], ids: &[u32]) -> (Vec<f32>, Vec<f32>) {
        let nonempty = |ids: &[u32]| -> Vec<u32> {
            if ids.is_empty() {
                vec![0]
            } else {
                ids.to_vec()
            }
        };
        let (unit_ids, ids) = (nonempty(unit_ids), nonempty(ids));
        let mut unit_sum: Vec<f32> = Vec::new();
        let mut arg_sum: Vec<f32> = Vec::new();
        for m in &self.members {
            let shared = m.encoders[0].run(&unit_ids);
            let own = m.encoders.get(1).map(|e| e.run(&ids));
            let u = m.unit_head.run(&shared, self.config.pooling);
            let a = m.argument_head.run(
                own.as_ref().unwrap_or(&shared),
                self.config.argument_pooling,
            );
            add_into(&mut unit_sum, &u);
            add_into(&mut arg_sum, &a);
        }
        let n = self.members.len() as f32;
        (
            unit_sum.iter().map(|x| x / n).collect(),
            arg_sum.iter().map(|x| x / n).collect(),
        )
    }
}

fn add_into(sum: &mut Vec<f32>, v: &[f32]) {
    if sum.is_empty() {
        sum.extend_from_slice(v);
    } else {
        sum.iter_mut().zip(v).for_each(|(s, x)| *s += x);
    }
}

/// Word embeddings and top-layer states, one vector per token.
struct Run {
    words: Vec<Vec<f32>>,
    states: Vec<Vec<f32>>,
}

impl Encoder {
    fn run(&self, ids: &[u32]) -> Run {
        let e = &self.embedding;
        let words: Vec<Vec<f32>> = ids
            .iter()
            .map(|&i| e.data[i as usize * e.cols..(i as usize + 1) * e.cols].to_vec())
            .collect();
        let mut xs = words.clone();
        let (mut gi, mut gh) = (Vec::new(), Vec::new());
        for layer in &self.layers {
            let hidden = layer.w_hh.cols;
            let mut h = vec![0f32; hidden];
            let mut out = Vec::with_capacity(xs.len());
            for x in &xs {
                layer.w_ih.affine(x, Some(&layer.b_ih), &mut gi);
                layer.w_hh.affine(&h, Some(&layer.b_hh), &mut gh);
                for j in 0..hidden {
                    let r = sigmoid(gi[j] + gh[j]);
                    let z = sigmoid(gi[hidden + j] + gh[hidden + j]);
                    let n = (gi[2 * hidden + j] + r * gh[2 * hidden + j]).tanh();
                    h[j] = z * h[j] + (1.0 - z) * n;
                }
                out.push(h.clone());
            }
            xs = out;
        }
        Run { words, states: xs }
    }
}

impl Head {
    fn run(&self, run: &Run, pooling: Pooling) -> Vec<f32> {
        let last = run.states.last().expect("at least one token");
        let features: Vec<f32> = match &self.attention {
            None => last.clone(),
            Some((proj, proj_bias, score)) => {
                let heads = score.rows;
                let mut scores = vec![Vec::with_capacity(run.states.len()); heads];
                let (mut projected, mut s) = (Vec::new(), Vec::new());
                for state in &run.states {
                    proj.affine(state, Some(proj_bias), &mut projected);
                    projected.iter_mut().for_each(|v| *v = v.tanh());
                    score.affine(&projected, None, &mut s);
                    for k in 0..heads {
                        scores[k].push(s[k]);
                    }
                }
                let values = if pooling == Pooling::Words {
                    &run.words
                } else {
                    &run.states
                };
                let mut pooled = Vec::new();
                for weights in scores.iter_mut() {
                    softmax_in_place(weights);
                    let mut v = vec![0f32; values[0].len()];
                    for (w, value) in weights.iter().zip(values) {
                        v.iter_mut().zip(value).for_each(|(acc, x)| *acc += w * x);
                    }
                    pooled.extend(v);
                }
                debug_assert!(pooling != Pooling::Words || heads == WORD_HEADS);
                if pooling == Pooling::Attention {
                    last.iter().copied().chain(pooled).collect()
                } else {
                    pooled
                }
            }
        };
        let (w, b) = &self.output;
        let mut logits = Vec::new();
        w.affine(&features, Some(b), &mut logits);
        softmax_in_place(&mut logits);
        logits
    }
}
