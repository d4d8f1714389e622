//! `aerie sitl`: the twin as a PX4-like MAVLink vehicle on ADDR, until interrupted (or for
//! `--duration` simulated seconds). Prints where it listens, then nothing until it stops.

use aerie_agent::indoor::world::World;
use aerie_sim::sitl::{Sitl, SitlConfig};
use anyhow::Context;
use clap::Args;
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
}

pub fn run(a: SitlArgs) -> anyhow::Result<()> {
    let world = World::load(&a.world)?;
    let config = SitlConfig {
        speed: a.speed,
        duration_s: a.duration,
        seed: a.seed,
        ..SitlConfig::default()
    };
    let mut sitl = Sitl::open(&world, &a.mavlink, config)
        .with_context(|| format!("aerie sitl on {}", a.mavlink))?;
    match sitl.local_addr() {
        Some(at) => println!("aerie sitl: PX4-like quadrotor (system 1) on udp {at}"),
        None => println!("aerie sitl: PX4-like quadrotor (system 1) on {}", a.mavlink),
    }
    let stop = AtomicBool::new(false);
    sitl.run(&stop)?;
    Ok(())
}
