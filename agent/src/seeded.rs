//! Reproducible parameter initialisation for the candle models: candle cannot seed its CPU
//! initialiser, so `train` verbs overwrite every variable with draws from their own seed.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Overwrites each variable of `varmap`, in name order, with values uniform in
/// `[-b, b)` where `b = bound(name, dims)`; a bound of 0 gives zeros and draws nothing.
pub fn init_uniform(
    varmap: &candle_nn::VarMap,
    rng: &mut ChaCha8Rng,
    bound: impl Fn(&str, &[usize]) -> f32,
) -> candle_core::Result<()> {
    let data = varmap
        .data()
        .lock()
        .map_err(|_| candle_core::Error::Msg("poisoned VarMap".into()))?;
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var = &data[name];
        let dims = var.dims().to_vec();
        let count: usize = dims.iter().product();
        let b = bound(name, &dims);
        let values: Vec<f32> = if b == 0.0 {
            vec![0.0; count]
        } else {
            (0..count).map(|_| rng.random_range(-b..b)).collect()
        };
        var.set(&candle_core::Tensor::from_vec(values, dims, var.device())?)?;
    }
    Ok(())
}
