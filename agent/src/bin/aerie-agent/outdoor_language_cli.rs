//! Outdoor language verbs: `ground --map`, `eval landmarks`, `train ltl`, `bench language`.
//! (Issue 5.)

use anyhow::{bail, Result};
use std::path::Path;

/// Options of `ground` that only apply with `--map`.
#[derive(clap::Args)]
pub struct OutdoorGroundArgs {}

#[derive(clap::Args)]
pub struct EvalLandmarksArgs {}

#[derive(clap::Args)]
pub struct TrainLtlArgs {}

#[derive(clap::Args)]
pub struct BenchLanguageArgs {}

pub fn ground(_command: &str, _map: &Path, _args: &OutdoorGroundArgs) -> Result<()> {
    bail!("outdoor grounding is not built yet")
}

pub fn eval(_args: &EvalLandmarksArgs) -> Result<()> {
    bail!("`eval landmarks` is not built yet")
}

pub fn train(_args: &TrainLtlArgs) -> Result<()> {
    bail!("`train ltl` is not built yet")
}

pub fn bench(_args: &BenchLanguageArgs) -> Result<()> {
    bail!("`bench language` is not built yet")
}
