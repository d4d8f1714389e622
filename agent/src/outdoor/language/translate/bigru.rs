//! A bidirectional GRU sentence encoder shared by the translation models. candle's GRU is
//! single-layer and single-direction; the backward direction runs over each row reversed
//! within its own length, so padding never flows into real tokens.

use candle_core::{DType, Device, Module, Tensor, D};
use candle_nn::rnn::{GRUConfig, RNN};
use candle_nn::{Embedding, VarBuilder, GRU};

/// A padded batch of token ids.
pub struct Batch {
    /// (batch, time) ids, `0` = padding.
    pub ids: Tensor,
    /// (batch, time) ids of each row reversed within its length.
    pub reversed: Tensor,
    /// (batch, time, 1) positions each backward output goes back to.
    pub unreverse: Vec<Vec<u32>>,
    /// (batch, time) 1.0 on real tokens.
    pub mask: Tensor,
    pub lengths: Vec<usize>,
}

impl Batch {
    pub fn new(rows: &[Vec<u32>], device: &Device) -> candle_core::Result<Self> {
        let time = rows.iter().map(Vec::len).max().unwrap_or(1).max(1);
        let mut ids = Vec::with_capacity(rows.len() * time);
        let mut reversed = Vec::with_capacity(rows.len() * time);
        let mut mask = Vec::with_capacity(rows.len() * time);
        let mut unreverse = Vec::with_capacity(rows.len());
        for row in rows {
            let n = row.len();
            let mut back = Vec::with_capacity(time);
            for t in 0..time {
                ids.push(row.get(t).copied().unwrap_or(0));
                reversed.push(if t < n { row[n - 1 - t] } else { 0 });
                mask.push(if t < n { 1.0f32 } else { 0.0 });
                back.push(if t < n { (n - 1 - t) as u32 } else { t as u32 });
            }
            unreverse.push(back);
        }
        let shape = (rows.len(), time);
        Ok(Self {
            ids: Tensor::from_vec(ids, shape, device)?,
            reversed: Tensor::from_vec(reversed, shape, device)?,
            unreverse,
            mask: Tensor::from_vec(mask, shape, device)?,
            lengths: rows.iter().map(Vec::len).collect(),
        })
    }
}

pub struct BiGru {
    pub embedding: Embedding,
    forward: GRU,
    backward: GRU,
    pub hidden: usize,
}

impl BiGru {
    pub fn new(
        vocab: usize,
        embed: usize,
        hidden: usize,
        vb: VarBuilder,
    ) -> candle_core::Result<Self> {
        Ok(Self {
            embedding: candle_nn::embedding(vocab, embed, vb.pp("embed"))?,
            forward: candle_nn::rnn::gru(embed, hidden, GRUConfig::default(), vb.pp("fwd"))?,
            backward: candle_nn::rnn::gru(embed, hidden, GRUConfig::default(), vb.pp("bwd"))?,
            hidden,
        })
    }

    /// (batch, time, 2 * hidden) states; rows past their length hold junk the mask hides.
    pub fn encode(&self, batch: &Batch) -> candle_core::Result<Tensor> {
        let fwd_in = self.embedding.forward(&batch.ids)?;
        let bwd_in = self.embedding.forward(&batch.reversed)?;
        let fwd = self.forward.states_to_tensor(&self.forward.seq(&fwd_in)?)?;
        let bwd = self
            .backward
            .states_to_tensor(&self.backward.seq(&bwd_in)?)?;
        let (b, t) = batch.ids.dims2()?;
        let fwd = fwd.reshape((b, t, self.hidden))?;
        let bwd = bwd.reshape((b, t, self.hidden))?;
        let index: Vec<u32> = batch.unreverse.iter().flatten().copied().collect();
        let index = Tensor::from_vec(index, (b, t, 1), fwd.device())?
            .broadcast_as((b, t, self.hidden))?
            .contiguous()?;
        let bwd = bwd.contiguous()?.gather(&index, 1)?;
        Tensor::cat(&[fwd, bwd], D::Minus1)
    }
}

/// Max over real time steps: (batch, time, dim) -> (batch, dim).
pub fn masked_max(states: &Tensor, mask: &Tensor) -> candle_core::Result<Tensor> {
    let penalty = ((mask.unsqueeze(2)? - 1.0)? * 1e4)?;
    states.broadcast_add(&penalty)?.max(1)
}

/// Mean negative log-likelihood of `targets` under `logits` (rows, classes), counting only
/// rows whose weight is 1.
pub fn masked_nll(
    logits: &Tensor,
    targets: &Tensor,
    weights: &Tensor,
) -> candle_core::Result<Tensor> {
    let logp = candle_nn::ops::log_softmax(logits, D::Minus1)?;
    let picked = logp.gather(&targets.unsqueeze(1)?, 1)?.squeeze(1)?;
    let total = weights
        .sum_all()?
        .to_dtype(DType::F32)?
        .clamp(1.0, f64::MAX)?;
    (picked * weights)?.sum_all()?.neg()?.div(&total)
}
