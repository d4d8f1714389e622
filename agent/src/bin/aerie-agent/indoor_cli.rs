//! Indoor verbs: `ground`, `eval drone`, `train drone`, `bench indoor`.

use anyhow::{bail, Result};

#[derive(clap::Args)]
pub struct IndoorGroundArgs {}
#[derive(clap::Args)]
pub struct EvalDroneArgs {}
#[derive(clap::Args)]
pub struct TrainDroneArgs {}
#[derive(clap::Args)]
pub struct BenchIndoorArgs {}

pub fn ground(_command: &str, _args: &IndoorGroundArgs) -> Result<()> {
    bail!("todo")
}
pub fn eval(_args: &EvalDroneArgs) -> Result<()> {
    bail!("todo")
}
pub fn train(_args: &TrainDroneArgs) -> Result<()> {
    bail!("todo")
}
pub fn bench(_args: &BenchIndoorArgs) -> Result<()> {
    bail!("todo")
}
