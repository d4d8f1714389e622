//! `y = x Wᵀ + b` for the few rows one command has (a sentence's 5 to 40 word pieces, a
//! span's 3 to 8), with `W` stored once in panels of 16 outputs.
//!
//! Why not candle's matmul: for so few rows the product is bound by reading the weights, not
//! by arithmetic. candle hands gemm `W` as a strided operand and gemm either packs (copies)
//! all of it on every call or walks it 6 KiB apart, one cache line per step, so a forward of
//! a three-piece span read its 42 MB of weights at a third of the memory's speed. Here each
//! panel (`inputs x 16` floats, 24 KiB for MiniLM's 384 inputs) is one contiguous run: it is
//! streamed once from memory, in order, and reused from L1 for every group of six rows.

/// Outputs per panel: two 8-lane vectors.
const PANEL: usize = 16;
/// Rows (word pieces) per pass over a panel: 6 rows x 2 vectors = 12 accumulators, which
/// leaves registers for the two weight vectors and a broadcast.
const ROWS: usize = 6;

/// Rows per thread in a big batch: each chunk streams every panel once more, so a chunk
/// must be long enough that its arithmetic outweighs that (96 rows: 16 six-row groups).
const CHUNK_ROWS: usize = 96;

/// A linear layer's weights in panels, and its bias.
#[derive(Debug, Clone)]
pub struct PanelLinear {
    inputs: usize,
    outputs: usize,
    /// `ceil(outputs / 16)` panels, each `inputs x 16` row-major: output `p * 16 + j` of input
    /// `i` at `p * inputs * 16 + i * 16 + j`; outputs past the end are zeros.
    panels: Vec<f32>,
    bias: Vec<f32>,
}

impl PanelLinear {
    /// From a weight stored `outputs x inputs` row-major (PyTorch's `nn.Linear` layout) and
    /// an optional bias of `outputs`.
    pub fn new(weight: &[f32], bias: Option<&[f32]>, outputs: usize, inputs: usize) -> Self {
        assert_eq!(
            weight.len(),
            outputs * inputs,
            "weight is not outputs x inputs"
        );
        let n_panels = outputs.div_ceil(PANEL);
        let mut panels = vec![0f32; n_panels * inputs * PANEL];
        for o in 0..outputs {
            let (p, j) = (o / PANEL, o % PANEL);
            for i in 0..inputs {
                panels[p * inputs * PANEL + i * PANEL + j] = weight[o * inputs + i];
            }
        }
        let bias = match bias {
            Some(b) => {
                assert_eq!(b.len(), outputs, "bias is not outputs long");
                b.to_vec()
            }
            None => vec![0.0; outputs],
        };
        Self {
            inputs,
            outputs,
            panels,
            bias,
        }
    }

    pub fn inputs(&self) -> usize {
        self.inputs
    }

    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// `x` is `rows x inputs` row-major; returns `rows x outputs` row-major.
    ///
    /// A batch of more than [`CHUNK_ROWS`] rows (training's sentences, a new map's names) is
    /// cut into chunks of rows computed on rayon's threads; each output is summed in the same
    /// order either way, so the result does not depend on the threads.
    pub fn forward(&self, x: &[f32]) -> Vec<f32> {
        use rayon::prelude::*;
        assert_eq!(x.len() % self.inputs, 0, "x is not rows x inputs");
        let rows = x.len() / self.inputs;
        let mut y = vec![0f32; rows * self.outputs];
        if rows > CHUNK_ROWS && rayon::current_num_threads() > 1 {
            y.par_chunks_mut(CHUNK_ROWS * self.outputs)
                .zip(x.par_chunks(CHUNK_ROWS * self.inputs))
                .for_each(|(y, x)| self.forward_rows(x, y));
        } else {
            self.forward_rows(x, &mut y);
        }
        y
    }

    fn forward_rows(&self, x: &[f32], y: &mut [f32]) {
        let rows = x.len() / self.inputs;
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU has AVX2 and FMA (checked just above).
                unsafe { self.forward_avx2(x, rows, y) };
                return;
            }
        }
        self.forward_portable(x, rows, y);
    }

    /// Any CPU: the same loop order, the compiler's vectorisation.
    fn forward_portable(&self, x: &[f32], rows: usize, y: &mut [f32]) {
        for (p, panel) in self.panels.chunks_exact(self.inputs * PANEL).enumerate() {
            for r in 0..rows {
                let xr = &x[r * self.inputs..(r + 1) * self.inputs];
                let mut acc = [0f32; PANEL];
                for (xi, w) in xr.iter().zip(panel.chunks_exact(PANEL)) {
                    for (a, wj) in acc.iter_mut().zip(w) {
                        *a += xi * wj;
                    }
                }
                self.store(p, r, &acc, y);
            }
        }
    }

    /// Writes one row's panel of sums plus bias, dropping the padding outputs.
    fn store(&self, panel: usize, row: usize, acc: &[f32; PANEL], y: &mut [f32]) {
        let first = panel * PANEL;
        let n = PANEL.min(self.outputs - first);
        let out = &mut y[row * self.outputs + first..row * self.outputs + first + n];
        for ((o, a), b) in out.iter_mut().zip(acc).zip(&self.bias[first..first + n]) {
            *o = a + b;
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn forward_avx2(&self, x: &[f32], rows: usize, y: &mut [f32]) {
        for (p, panel) in self.panels.chunks_exact(self.inputs * PANEL).enumerate() {
            let mut r = 0;
            while r < rows {
                let n = ROWS.min(rows - r);
                let sums = match n {
                    6 => panel_rows::<6>(panel, x, self.inputs, r),
                    5 => pad(panel_rows::<5>(panel, x, self.inputs, r)),
                    4 => pad(panel_rows::<4>(panel, x, self.inputs, r)),
                    3 => pad(panel_rows::<3>(panel, x, self.inputs, r)),
                    2 => pad(panel_rows::<2>(panel, x, self.inputs, r)),
                    _ => pad(panel_rows::<1>(panel, x, self.inputs, r)),
                };
                for (k, acc) in sums.iter().take(n).enumerate() {
                    self.store(p, r + k, acc, y);
                }
                r += n;
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
fn pad<const R: usize>(sums: [[f32; PANEL]; R]) -> [[f32; PANEL]; ROWS] {
    let mut out = [[0f32; PANEL]; ROWS];
    out[..R].copy_from_slice(&sums);
    out
}

/// Sums of `R` rows of `x` (from `first`) against one panel: 2R accumulators in registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn panel_rows<const R: usize>(
    panel: &[f32],
    x: &[f32],
    inputs: usize,
    first: usize,
) -> [[f32; PANEL]; R] {
    use std::arch::x86_64::*;
    debug_assert!(panel.len() == inputs * PANEL && x.len() >= (first + R) * inputs);
    let mut lo = [_mm256_setzero_ps(); R];
    let mut hi = [_mm256_setzero_ps(); R];
    let w = panel.as_ptr();
    let xs = x[first * inputs..].as_ptr();
    for i in 0..inputs {
        // SAFETY: i < inputs, so both loads lie inside the panel (inputs x 16 floats), and
        // xs + r * inputs + i lies inside the R rows of x checked above.
        unsafe {
            let w0 = _mm256_loadu_ps(w.add(i * PANEL));
            let w1 = _mm256_loadu_ps(w.add(i * PANEL + 8));
            for r in 0..R {
                let b = _mm256_broadcast_ss(&*xs.add(r * inputs + i));
                lo[r] = _mm256_fmadd_ps(b, w0, lo[r]);
                hi[r] = _mm256_fmadd_ps(b, w1, hi[r]);
            }
        }
    }
    let mut out = [[0f32; PANEL]; R];
    for r in 0..R {
        // SAFETY: each row of `out` holds 16 floats, two unaligned stores of 8.
        unsafe {
            _mm256_storeu_ps(out[r].as_mut_ptr(), lo[r]);
            _mm256_storeu_ps(out[r].as_mut_ptr().add(8), hi[r]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(w: &[f32], b: &[f32], x: &[f32], outputs: usize, inputs: usize) -> Vec<f32> {
        let rows = x.len() / inputs;
        let mut y = vec![0f32; rows * outputs];
        for r in 0..rows {
            for o in 0..outputs {
                let dot: f64 = (0..inputs)
                    .map(|i| x[r * inputs + i] as f64 * w[o * inputs + i] as f64)
                    .sum();
                y[r * outputs + o] = dot as f32 + b[o];
            }
        }
        y
    }

    fn numbers(n: usize, seed: u32) -> Vec<f32> {
        // A fixed, cheap sequence in [-1, 1); no RNG needed for a shape test.
        (0..n)
            .map(|i| {
                let h = (i as u32).wrapping_mul(2_654_435_761).wrapping_add(seed) >> 8;
                (h % 2000) as f32 / 1000.0 - 1.0
            })
            .collect()
    }

    #[test]
    fn every_row_count_and_a_ragged_last_panel_match_the_plain_product() {
        // 37 outputs: two full panels and 5 of a third; rows 1 to 13 cover every tail of
        // the six-row groups.
        let (outputs, inputs) = (37, 29);
        let w = numbers(outputs * inputs, 1);
        let b = numbers(outputs, 2);
        let layer = PanelLinear::new(&w, Some(&b), outputs, inputs);
        for rows in 1..=13 {
            let x = numbers(rows * inputs, 3 + rows as u32);
            let want = naive(&w, &b, &x, outputs, inputs);
            for (name, got) in [
                ("dispatched", layer.forward(&x)),
                ("portable", {
                    let mut y = vec![0f32; rows * outputs];
                    layer.forward_portable(&x, rows, &mut y);
                    y
                }),
            ] {
                let worst = want
                    .iter()
                    .zip(&got)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0f32, f32::max);
                assert!(worst < 1e-4, "{name}, {rows} rows: off by {worst}");
            }
        }
    }

    #[test]
    fn a_batch_cut_into_chunks_gives_the_same_bits_as_one_pass() {
        let (outputs, inputs) = (40, 24);
        let w = numbers(outputs * inputs, 7);
        let layer = PanelLinear::new(&w, None, outputs, inputs);
        let rows = 3 * CHUNK_ROWS + 5;
        let x = numbers(rows * inputs, 8);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let chunked = pool.install(|| layer.forward(&x));
        let mut whole = vec![0f32; rows * outputs];
        layer.forward_rows(&x, &mut whole);
        assert_eq!(chunked, whole);
    }

    #[test]
    fn no_bias_is_a_zero_bias_and_no_rows_give_no_output() {
        let w = numbers(16 * 8, 5);
        let layer = PanelLinear::new(&w, None, 16, 8);
        assert!(layer.forward(&[]).is_empty());
        let x = numbers(8, 6);
        let want = naive(&w, &[0.0; 16], &x, 16, 8);
        let got = layer.forward(&x);
        assert!(want.iter().zip(&got).all(|(a, b)| (a - b).abs() < 1e-5));
    }
}
