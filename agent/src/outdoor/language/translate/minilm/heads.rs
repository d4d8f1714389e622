//! The span and role heads: small MLPs over the features, `meta.members` pairs of them whose
//! probabilities are averaged, read from and written to a model folder.

use super::features::{role_features, tag_features, ROLE_INPUT, TAG_INPUT};
use crate::outdoor::language::encoder::bert_forward::softmax;
use crate::outdoor::language::encoder::embed::WordStates;
use crate::outdoor::language::encoder::panel_linear::PanelLinear;
use crate::outdoor::language::translate::model_io::{load_meta, load_weights, LtlModelError};
use crate::outdoor::language::translate::structure::Role;
use candle_core::{Device, Module, Tensor, D};
use candle_nn::{Linear, VarBuilder};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MinilmMeta {
    pub hidden: usize,
    pub seed: u64,
    pub epochs: usize,
    /// How many pairs of heads, each trained from its own seed, are averaged.
    #[serde(default = "one_member")]
    pub members: usize,
    /// What the heads were trained on, for the record.
    pub trained_on: String,
}

pub(super) struct Mlp {
    first: Linear,
    second: Linear,
}

impl Mlp {
    fn new(
        input: usize,
        hidden: usize,
        output: usize,
        vb: VarBuilder,
    ) -> candle_core::Result<Self> {
        Ok(Self {
            first: candle_nn::linear(input, hidden, vb.pp("l1"))?,
            second: candle_nn::linear(hidden, output, vb.pp("l2"))?,
        })
    }

    pub(super) fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        self.second.forward(&self.first.forward(x)?.relu()?)
    }
}

/// An [`Mlp`] for inference: the same weights in panels (`panel_linear`), so a command's
/// few rows stream each weight once, in order.
pub(super) struct PanelMlp {
    first: PanelLinear,
    second: PanelLinear,
}

impl PanelMlp {
    fn of(mlp: &Mlp) -> candle_core::Result<Self> {
        let panels = |l: &Linear| -> candle_core::Result<PanelLinear> {
            let (outputs, inputs) = l.weight().dims2()?;
            let w = l.weight().flatten_all()?.to_vec1::<f32>()?;
            let b = l.bias().map(|b| b.to_vec1::<f32>()).transpose()?;
            Ok(PanelLinear::new(&w, b.as_deref(), outputs, inputs))
        };
        Ok(Self {
            first: panels(&mlp.first)?,
            second: panels(&mlp.second)?,
        })
    }

    /// `x` is rows of the first layer's width; returns each row's softmax.
    fn probs(&self, x: &[f32]) -> Vec<f32> {
        let mut h = self.first.forward(x);
        for v in &mut h {
            *v = v.max(0.0);
        }
        let mut logits = self.second.forward(&h);
        for row in logits.chunks_exact_mut(self.second.outputs()) {
            softmax(row);
        }
        logits
    }
}

fn one_member() -> usize {
    1
}

/// Which of a member's two heads.
#[derive(Clone, Copy)]
pub(super) enum Head {
    Tag = 0,
    Role = 1,
}

/// One span head and one role head.
pub(super) struct Member {
    pub(super) tag: Mlp,
    pub(super) role: Mlp,
}

/// The heads, without the encoder (what `train` makes and `save` writes): `meta.members`
/// pairs whose probabilities are averaged. Heads trained from different seeds err on
/// different commands; their mean errs less, and one retraining moves the figures less.
pub struct Heads {
    pub meta: MinilmMeta,
    pub(super) members: Vec<Member>,
    /// Each member's span and role heads in panels, when loaded for inference (`load`);
    /// training reads `members`, whose weights it changes.
    pub(super) frozen: Option<Vec<[PanelMlp; 2]>>,
    device: Device,
}

impl Heads {
    pub(super) fn build(
        meta: MinilmMeta,
        vb: VarBuilder,
        device: Device,
    ) -> Result<Self, LtlModelError> {
        if meta.members == 0 {
            return Err(LtlModelError::Meta("minilm heads with no members".into()));
        }
        let members = (0..meta.members)
            .map(|m| {
                let vb = vb.pp(format!("m{m}"));
                Ok(Member {
                    tag: Mlp::new(TAG_INPUT, meta.hidden, 3, vb.pp("tag"))?,
                    role: Mlp::new(ROLE_INPUT, meta.hidden, Role::ALL.len(), vb.pp("role"))?,
                })
            })
            .collect::<Result<Vec<_>, LtlModelError>>()?;
        Ok(Self {
            members,
            meta,
            frozen: None,
            device,
        })
    }

    pub fn load(dir: &Path) -> Result<Self, LtlModelError> {
        let meta: MinilmMeta = load_meta(dir)?;
        let device = Device::Cpu;
        let vb = load_weights(dir, &device)?;
        let mut heads = Self::build(meta, vb, device)?;
        heads.frozen = Some(
            heads
                .members
                .iter()
                .map(|m| Ok([PanelMlp::of(&m.tag)?, PanelMlp::of(&m.role)?]))
                .collect::<candle_core::Result<_>>()?,
        );
        Ok(heads)
    }

    /// log of the members' mean probabilities.
    pub(super) fn log_probs(
        &self,
        head: Head,
        rows: Vec<f32>,
        width: usize,
    ) -> Result<Vec<Vec<f32>>, LtlModelError> {
        if let Some(frozen) = &self.frozen {
            let mut sum: Vec<f32> = Vec::new();
            for member in frozen {
                let p = member[head as usize].probs(&rows);
                if sum.is_empty() {
                    sum = p;
                } else {
                    sum.iter_mut().zip(&p).for_each(|(s, p)| *s += p);
                }
            }
            let classes = frozen[0][head as usize].second.outputs();
            let n = frozen.len() as f32;
            return Ok(sum
                .chunks_exact(classes)
                .map(|row| row.iter().map(|s| (s / n).clamp(1e-30, 1.0).ln()).collect())
                .collect());
        }
        let head: fn(&Member) -> &Mlp = match head {
            Head::Tag => |m: &Member| &m.tag,
            Head::Role => |m: &Member| &m.role,
        };
        let n = rows.len() / width;
        let x = Tensor::from_vec(rows, (n, width), &self.device)?;
        let mut sum: Option<Tensor> = None;
        for m in &self.members {
            let p = candle_nn::ops::softmax(&head(m).forward(&x)?, D::Minus1)?;
            sum = Some(match sum {
                Some(s) => (s + p)?,
                None => p,
            });
        }
        let mean = (sum.expect("at least one member") / self.members.len() as f64)?;
        Ok(mean.clamp(1e-30, 1.0)?.log()?.to_vec2()?)
    }

    /// log P(O), log P(B), log P(I) of every word.
    pub fn tag_log_probs(&self, states: &WordStates) -> Result<Vec<Vec<f32>>, LtlModelError> {
        if states.words == 0 {
            return Ok(Vec::new());
        }
        let rows = (0..states.words)
            .flat_map(|i| tag_features(states, i))
            .collect();
        self.log_probs(Head::Tag, rows, TAG_INPUT)
    }

    /// log P(role) of each span (`spans` are the distinct expressions, in order).
    pub fn role_log_probs(
        &self,
        tokens: &[String],
        states: &WordStates,
        spans: &[(usize, usize)],
    ) -> Result<Vec<Vec<f32>>, LtlModelError> {
        if spans.is_empty() {
            return Ok(Vec::new());
        }
        let rows = (0..spans.len())
            .flat_map(|k| role_features(tokens, states, spans, k))
            .collect();
        self.log_probs(Head::Role, rows, ROLE_INPUT)
    }
}
