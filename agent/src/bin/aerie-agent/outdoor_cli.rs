//! Outdoor map and planning verbs: `landmarks`, `plan`, `bench plan`. (Issue 4.)

use anyhow::{bail, Result};

#[derive(clap::Args)]
pub struct LandmarksArgs {}

#[derive(clap::Args)]
pub struct PlanArgs {}

#[derive(clap::Args)]
pub struct BenchPlanArgs {}

pub fn landmarks(_args: &LandmarksArgs) -> Result<()> {
    bail!("`landmarks` is not built yet")
}

pub fn plan(_args: &PlanArgs) -> Result<()> {
    bail!("`plan` is not built yet")
}

pub fn bench(_args: &BenchPlanArgs) -> Result<()> {
    bail!("`bench plan` is not built yet")
}
