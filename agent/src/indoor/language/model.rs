//! The I-DRAGGN-style grounding network: a stacked GRU encoder over word embeddings with two
//! output heads, one for the callable unit and one for the argument. Predicting the two
//! separately (each head with its own attention over the encoder states) is what lets unit x
//! argument pairs never seen together in training still come out.

use candle_core::{DType, Device, Module, Tensor};
use candle_nn::{Embedding, Linear, VarBuilder, VarMap};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How a head summarises the encoder states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pooling {
    /// The last hidden state only (the I-DRAGGN grounder's encoder).
    Last,
    /// The last hidden state and an attention-weighted sum of all states, per head.
    Attention,
    /// Only the attention-weighted sum: the head cannot lean on the sentence summary.
    AttentionOnly,
    /// Attention scored from the encoder states (context tells which word matters), pooling
    /// the words' own embeddings (what the word is), with `WORD_HEADS` heads so a box colour
    /// and a room colour can be read apart. The pooled features carry no trace of the
    /// other words, so an argument is read the same whatever unit it comes with.
    Words,
}

/// Attention heads of `Pooling::Words`.
pub const WORD_HEADS: usize = 3;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    pub embedding_dim: usize,
    pub hidden_dim: usize,
    pub layers: usize,
    pub dropout: f32,
    /// How the unit head summarises its encoder.
    pub pooling: Pooling,
    /// How the argument head summarises its encoder.
    #[serde(default = "default_argument_pooling")]
    pub argument_pooling: Pooling,
    /// I-DRAGGN: each head reads its own encoder, so the argument is predicted from features
    /// trained for the argument alone (false: one encoder shared by both heads).
    #[serde(default)]
    pub independent: bool,
}

fn default_argument_pooling() -> Pooling {
    Pooling::Attention
}

impl Default for ModelConfig {
    /// The I-DRAGGN grounder's GRU (two layers, embedding 25, dropout 0.1) with per-head attention.
    fn default() -> Self {
        Self {
            embedding_dim: 25,
            hidden_dim: 64,
            layers: 2,
            dropout: 0.1,
            pooling: Pooling::Attention,
            argument_pooling: Pooling::Attention,
            independent: true,
        }
    }
}

pub struct GroundingNet {
    config: ModelConfig,
    /// One encoder shared by both heads, or one per head (unit first).
    encoders: Vec<Encoder>,
    unit_head: Head,
    argument_head: Head,
}

struct Encoder {
    embedding: Embedding,
    layers: Vec<GruLayer>,
}

/// What an encoder gives its heads.
struct Encoded {
    /// Word embeddings (batch, time, embedding).
    words: Tensor,
    /// Top-layer hidden states (batch, time, hidden).
    states: Tensor,
    /// The last hidden state (batch, hidden).
    last: Tensor,
}

/// One classification head with its own attention scorer.
struct Head {
    attention: Option<(Linear, Linear)>,
    pooling: Pooling,
    output: Linear,
}

/// Random draws for one training forward pass (dropout masks), from the training seed so a
/// run is reproducible; candle's own CPU RNG cannot be seeded.
pub struct DropoutRng<'a>(pub &'a mut ChaCha8Rng);

impl GroundingNet {
    pub fn new(
        config: ModelConfig,
        vocab_size: usize,
        units: usize,
        arguments: usize,
        vb: VarBuilder,
    ) -> candle_core::Result<Self> {
        let encoders = if config.independent {
            vec![
                Encoder::new(config, vocab_size, vb.pp("unit"))?,
                Encoder::new(config, vocab_size, vb.pp("argument"))?,
            ]
        } else {
            vec![Encoder::new(config, vocab_size, vb.clone())?]
        };
        let unit_head = Head::new(config, config.pooling, units, vb.pp("unit"))?;
        let argument_head = Head::new(
            config,
            config.argument_pooling,
            arguments,
            vb.pp("argument"),
        )?;
        Ok(Self {
            config,
            encoders,
            unit_head,
            argument_head,
        })
    }

    /// `ids`: (batch, time) u32, left-padded with 0 so the last step is a real word; `mask`:
    /// (batch, time) f32, 1 for words. Returns (unit logits, argument logits).
    pub fn forward(&self, ids: &Tensor, mask: &Tensor) -> candle_core::Result<(Tensor, Tensor)> {
        self.forward_train(ids, ids, mask, None)
    }

    /// Like `forward`, but each head's encoder may see its own copy of the words (training
    /// hides different words from each) and dropout may be on. With a shared encoder the
    /// unit copy feeds both heads.
    pub fn forward_train(
        &self,
        unit_ids: &Tensor,
        argument_ids: &Tensor,
        mask: &Tensor,
        mut dropout: Option<DropoutRng>,
    ) -> candle_core::Result<(Tensor, Tensor)> {
        let p = self.config.dropout;
        let shared = self.encoders[0].forward(unit_ids, p, dropout.as_mut())?;
        let unit = self.unit_head.forward(&shared, mask)?;
        let argument = match self.encoders.get(1) {
            Some(encoder) => {
                let own = encoder.forward(argument_ids, p, dropout.as_mut())?;
                self.argument_head.forward(&own, mask)?
            }
            None => self.argument_head.forward(&shared, mask)?,
        };
        Ok((unit, argument))
    }

    /// Re-draws every parameter from `seed` (PyTorch's default schemes), so training starts
    /// from the same point on every machine.
    pub fn seed_parameters(varmap: &VarMap, seed: u64) -> candle_core::Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        crate::seeded::init_uniform(varmap, &mut rng, |name, dims| {
            if name.contains("embedding") {
                3f32.sqrt()
            } else if name.contains("gru") {
                // Every GRU tensor stacks the three gates: its first dimension is 3 x hidden.
                1.0 / ((dims[0] / 3) as f32).sqrt()
            } else if name.ends_with("bias") {
                0.0
            } else {
                1.0 / (*dims.last().unwrap() as f32).sqrt()
            }
        })
    }
}

/// One GRU layer with PyTorch's gate layout and parameter names (`weight_ih_l0`, ...), the
/// same as `candle_nn::GRU`, but projecting the inputs of every time step in one matrix
/// product before the recurrence; candle's layer does that product step by step.
struct GruLayer {
    w_ih: Tensor,
    w_hh: Tensor,
    b_ih: Tensor,
    b_hh: Tensor,
    hidden: usize,
}

impl GruLayer {
    fn new(input: usize, hidden: usize, vb: VarBuilder) -> candle_core::Result<Self> {
        let init = candle_nn::init::DEFAULT_KAIMING_UNIFORM;
        let zero = candle_nn::Init::Const(0.0);
        Ok(Self {
            w_ih: vb.get_with_hints((3 * hidden, input), "weight_ih_l0", init)?,
            w_hh: vb.get_with_hints((3 * hidden, hidden), "weight_hh_l0", init)?,
            b_ih: vb.get_with_hints(3 * hidden, "bias_ih_l0", zero)?,
            b_hh: vb.get_with_hints(3 * hidden, "bias_hh_l0", zero)?,
            hidden,
        })
    }

    /// (batch, time, input) -> (batch, time, hidden), from a zero state.
    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        let (batch, time, _) = x.dims3()?;
        let h_dim = self.hidden;
        let gates_in = x
            .broadcast_matmul(&self.w_ih.t()?)?
            .broadcast_add(&self.b_ih)?;
        let w_hh_t = self.w_hh.t()?.contiguous()?;
        let mut h = Tensor::zeros((batch, h_dim), x.dtype(), x.device())?;
        let mut outputs = Vec::with_capacity(time);
        for t in 0..time {
            let gi = gates_in.narrow(1, t, 1)?.squeeze(1)?;
            let gh = h.matmul(&w_hh_t)?.broadcast_add(&self.b_hh)?;
            let r = candle_nn::ops::sigmoid(&(gi.narrow(1, 0, h_dim)? + gh.narrow(1, 0, h_dim)?)?)?;
            let z = candle_nn::ops::sigmoid(
                &(gi.narrow(1, h_dim, h_dim)? + gh.narrow(1, h_dim, h_dim)?)?,
            )?;
            let n = (gi.narrow(1, 2 * h_dim, h_dim)? + (r * gh.narrow(1, 2 * h_dim, h_dim)?)?)?
                .tanh()?;
            // h' = z * h + (1 - z) * n, written as n + z * (h - n).
            h = (&n + (z * (&h - &n)?)?)?;
            outputs.push(h.clone());
        }
        Tensor::stack(&outputs, 1)
    }
}

impl Encoder {
    fn new(config: ModelConfig, vocab_size: usize, vb: VarBuilder) -> candle_core::Result<Self> {
        let embedding = candle_nn::embedding(vocab_size, config.embedding_dim, vb.pp("embedding"))?;
        let layers = (0..config.layers)
            .map(|i| {
                let input = if i == 0 {
                    config.embedding_dim
                } else {
                    config.hidden_dim
                };
                GruLayer::new(input, config.hidden_dim, vb.pp(format!("gru{i}")))
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        Ok(Self { embedding, layers })
    }

    fn forward(
        &self,
        ids: &Tensor,
        p: f32,
        mut dropout: Option<&mut DropoutRng>,
    ) -> candle_core::Result<Encoded> {
        let words = self.embedding.forward(ids)?;
        let mut x = words.clone();
        for gru in &self.layers {
            if let Some(rng) = dropout.as_mut() {
                x = apply_dropout(&x, p, rng.0)?;
            }
            x = gru.forward(&x)?;
        }
        if let Some(rng) = dropout.as_mut() {
            x = apply_dropout(&x, p, rng.0)?;
        }
        let time = x.dim(1)?;
        let last = x.narrow(1, time - 1, 1)?.squeeze(1)?;
        Ok(Encoded {
            words,
            states: x,
            last,
        })
    }
}

impl Head {
    fn new(
        config: ModelConfig,
        pooling: Pooling,
        classes: usize,
        vb: VarBuilder,
    ) -> candle_core::Result<Self> {
        let h = config.hidden_dim;
        let heads = if pooling == Pooling::Words {
            WORD_HEADS
        } else {
            1
        };
        let attention = match pooling {
            Pooling::Last => None,
            _ => Some((
                candle_nn::linear(h, h, vb.pp("attn_proj"))?,
                candle_nn::linear_no_bias(h, heads, vb.pp("attn_score"))?,
            )),
        };
        let input = match pooling {
            Pooling::Last | Pooling::AttentionOnly => h,
            Pooling::Attention => 2 * h,
            Pooling::Words => heads * config.embedding_dim,
        };
        Ok(Self {
            attention,
            pooling,
            output: candle_nn::linear(input, classes, vb.pp("out"))?,
        })
    }

    fn forward(&self, enc: &Encoded, mask: &Tensor) -> candle_core::Result<Tensor> {
        let Some((proj, score)) = &self.attention else {
            return self.output.forward(&enc.last);
        };
        // (batch, time, heads) -> (batch, heads, time); padding gets -1e4 so softmax gives it
        // no weight.
        let scores = score
            .forward(&proj.forward(&enc.states)?.tanh()?)?
            .transpose(1, 2)?;
        let scores = scores.broadcast_add(&((mask - 1.0)? * 1e4)?.unsqueeze(1)?)?;
        let weights = candle_nn::ops::softmax_last_dim(&scores.contiguous()?)?;
        let features = match self.pooling {
            Pooling::Words => weights.matmul(&enc.words)?.flatten_from(1)?,
            Pooling::AttentionOnly => weights.matmul(&enc.states)?.squeeze(1)?,
            _ => Tensor::cat(&[&enc.last, &weights.matmul(&enc.states)?.squeeze(1)?], 1)?,
        };
        self.output.forward(&features)
    }
}

fn apply_dropout(x: &Tensor, p: f32, rng: &mut ChaCha8Rng) -> candle_core::Result<Tensor> {
    if p <= 0.0 {
        return Ok(x.clone());
    }
    let keep = 1.0 - p;
    let n = x.elem_count();
    let mask: Vec<f32> = (0..n)
        .map(|_| {
            if rng.random::<f32>() < keep {
                1.0 / keep
            } else {
                0.0
            }
        })
        .collect();
    x * Tensor::from_vec(mask, x.dims(), x.device())?
}

/// Left-pads token id sequences into an (ids, mask) pair of tensors.
pub fn batch_tensors(
    sequences: &[Vec<u32>],
    device: &Device,
) -> candle_core::Result<(Tensor, Tensor)> {
    let time = sequences.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let mut ids = Vec::with_capacity(sequences.len() * time);
    let mut mask = Vec::with_capacity(sequences.len() * time);
    for s in sequences {
        let pad = time - s.len();
        ids.extend(std::iter::repeat_n(0u32, pad).chain(s.iter().copied()));
        mask.extend(std::iter::repeat_n(0f32, pad).chain(std::iter::repeat_n(1f32, s.len())));
    }
    let shape = (sequences.len(), time);
    Ok((
        Tensor::from_vec(ids, shape, device)?,
        Tensor::from_vec(mask, shape, device)?.to_dtype(DType::F32)?,
    ))
}
