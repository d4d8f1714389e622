//! `aerie app`: the interactive desktop simulation (the `window` feature), and `aerie bench
//! app`: its frames per second at a window size with the twin flying, beside the same window
//! without the panels (each run is a child process: winit opens one event loop per process).

use aerie_agent::indoor::world::{Cell, World};
use anyhow::{bail, Context};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct AppArgs {
    /// A built-in world name ("indoor", "indoor-7x7x4") or a world file.
    #[arg(long, default_value = "indoor")]
    world: String,
    /// An OSM extract to fly over instead of the room.
    #[arg(long)]
    osm: Vec<PathBuf>,
    /// What flies: `twin` (the digital twin, live), or `mavlink:ADDR` (a MAVLink autopilot:
    /// a real drone, or `aerie sitl`; ADDR as for `aerie fly --vehicle`, e.g.
    /// `udpout:127.0.0.1:14540`), judged from its telemetry.
    #[arg(long, default_value = "twin")]
    vehicle: String,
    /// Start cell as x,y,z (default: the world's start).
    #[arg(long)]
    start: Option<Cell>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The window's size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Print "ready" once the window has drawn, where each floor cell is on screen, and the
    /// drone's state four times a second (for scripts and tests that drive the window).
    #[arg(long)]
    trace: bool,
    /// Measure: after a warm-up, count frames for this many seconds, print them and close.
    #[arg(long, hide = true)]
    bench_seconds: Option<f64>,
    /// With --bench-seconds: the scene alone, no panels (the baseline).
    #[arg(long, hide = true)]
    bench_no_ui: bool,
    /// With --bench-seconds: a command flown while measuring.
    #[arg(long, hide = true)]
    bench_command: Option<String>,
}

pub fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || format!("--size {s:?}: expected WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = s.split_once('x').with_context(bad)?;
    let (w, h): (u32, u32) = (w.parse().with_context(bad)?, h.parse().with_context(bad)?);
    if !(64..=8192).contains(&w) || !(64..=8192).contains(&h) {
        bail!("--size {s}: each side must be 64 to 8192 pixels");
    }
    Ok((w, h))
}

/// What flies, as the app's options say it.
#[derive(Debug, Clone)]
pub enum VehicleArg {
    Twin,
    Mavlink(String),
}

fn parse_vehicle(v: &str) -> anyhow::Result<VehicleArg> {
    match v.strip_prefix("mavlink:") {
        _ if v == "twin" => Ok(VehicleArg::Twin),
        Some(address) if !address.is_empty() => Ok(VehicleArg::Mavlink(address.to_string())),
        _ => bail!("--vehicle {v}: expected `twin` or `mavlink:ADDR`"),
    }
}

pub fn run(a: AppArgs) -> anyhow::Result<()> {
    if let Some(f) = a.osm.first() {
        bail!(
            "--osm {}: the city is not in the desktop app yet; fly a city headless with \
             `aerie fly --osm FILE --from LAT,LON --ltl ... --headless`",
            f.display()
        );
    }
    let vehicle = parse_vehicle(&a.vehicle)?;
    let (width, height) = parse_size(&a.size)?;
    let world = World::load(&a.world)?;
    let start = a.start.unwrap_or(world.start);
    if let Some(s) = a.bench_seconds {
        if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
            bail!("--bench-seconds {s}: expected 0 to 3600 seconds");
        }
    }
    open(world, vehicle, start, (width, height), &a)
}

#[cfg(feature = "window")]
fn open(
    world: World,
    vehicle: VehicleArg,
    start: Cell,
    size: (u32, u32),
    a: &AppArgs,
) -> anyhow::Result<()> {
    use aerie_sim::app::{AppOptions, BenchRun, VehicleChoice};
    let bench = a.bench_seconds.map(|seconds| BenchRun {
        seconds,
        warmup_seconds: 3.0,
        ui: !a.bench_no_ui,
        command: a.bench_command.clone(),
    });
    aerie_sim::app::run(AppOptions {
        world,
        vehicle: match vehicle {
            VehicleArg::Twin => VehicleChoice::Twin,
            VehicleArg::Mavlink(address) => VehicleChoice::Mavlink(address),
        },
        start,
        seed: a.seed,
        width: size.0,
        height: size.1,
        bench,
        trace: a.trace,
    })
    .map_err(anyhow::Error::msg)
}

#[cfg(not(feature = "window"))]
fn open(_: World, _: VehicleArg, _: Cell, _: (u32, u32), _: &AppArgs) -> anyhow::Result<()> {
    bail!(
        "this aerie was built without its window; build the desktop app with \
         `cargo build --release -p aerie-sim --features window`"
    )
}

#[derive(Args)]
pub struct BenchAppArgs {
    /// Seconds measured per run (after 3 s of warm-up).
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// The command flown while measuring.
    #[arg(
        long,
        default_value = "take a photo of the blue box, then go to the green room"
    )]
    command: String,
}

/// Two runs of the app in child processes, panels on and off, and their frames per second.
pub fn bench(a: BenchAppArgs) -> anyhow::Result<()> {
    parse_size(&a.size)?;
    let exe = std::env::current_exe().context("cannot find the aerie binary")?;
    let mut fps = Vec::new();
    for ui in [true, false] {
        let mut cmd = std::process::Command::new(&exe);
        cmd.args([
            "app",
            "--size",
            &a.size,
            "--bench-seconds",
            &a.seconds.to_string(),
        ])
        .args(["--bench-command", &a.command]);
        if !ui {
            cmd.arg("--bench-no-ui");
        }
        let out = cmd.output().context("cannot run the app")?;
        let stdout = String::from_utf8_lossy(&out.stdout);
        let Some(line) = stdout.lines().find(|l| l.starts_with("bench app:")) else {
            bail!(
                "the app printed no figures (exit {}): {}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
        };
        println!("{line}");
        let f: f64 = line
            .split(" = ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|v| v.parse().ok())
            .context("unreadable figures")?;
        fps.push(f);
    }
    println!(
        "panels cost: {:.1} frames/s with them, {:.1} without (ratio {:.2})",
        fps[0],
        fps[1],
        fps[0] / fps[1]
    );
    Ok(())
}
