//! `aerie sitl`: the twin as a PX4-like MAVLink vehicle on ADDR, until interrupted (or for
//! `--duration` simulated seconds). Prints where it listens on stdout, then nothing there
//! until it stops; each photo its camera takes is reported on stderr.

use aerie_agent::indoor::world::World;
use aerie_sim::render::RenderConfig;
use aerie_sim::sitl::{Sitl, SitlConfig};
use anyhow::Context;
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

#[derive(Args)]
pub struct SitlArgs {
    /// A built-in world name ("indoor", "indoor-7x7x4") or a world file.
    #[arg(long, default_value = "indoor")]
    world: String,
    /// Where to speak MAVLink: udpin:HOST:PORT (ground stations send first; port 0 picks a
    /// free one), udpout:HOST:PORT, tcpin:HOST:PORT, serial:PORT:BAUD.
    #[arg(long, default_value = "udpin:127.0.0.1:14540")]
    mavlink: String,
    /// Simulated seconds per wall second (the peer's timeouts must allow it).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Stop after this many simulated seconds.
    #[arg(long)]
    duration: Option<f64>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where the onboard camera writes the photos MAV_CMD_IMAGE_START_CAPTURE asks for
    /// (default: a fresh directory under the system's temporary directory).
    #[arg(long)]
    photos: Option<PathBuf>,
}

pub fn run(a: SitlArgs) -> anyhow::Result<()> {
    let world = World::load(&a.world)?;
    let config = SitlConfig {
        speed: a.speed,
        duration_s: a.duration,
        seed: a.seed,
        camera: Some(RenderConfig::default()),
        photos_dir: a.photos.clone(),
        // A world file is the one input; no photo may replace it.
        inputs: Path::new(&a.world)
            .is_file()
            .then(|| PathBuf::from(&a.world))
            .into_iter()
            .collect(),
        ..SitlConfig::default()
    };
    let mut sitl = Sitl::open(&world, &a.mavlink, config)
        .with_context(|| format!("aerie sitl on {}", a.mavlink))?;
    match sitl.local_addr() {
        Some(at) => println!("aerie sitl: PX4-like quadrotor (system 1) on udp {at}"),
        None => println!("aerie sitl: PX4-like quadrotor (system 1) on {}", a.mavlink),
    }
    if let Some(dir) = sitl.photos_dir() {
        eprintln!("aerie sitl: photos go to {}", dir.display());
    }
    let stop = AtomicBool::new(false);
    sitl.run(&stop)?;
    Ok(())
}
