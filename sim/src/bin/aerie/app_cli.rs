//! `aerie app`: the interactive desktop simulation (the `window` feature), and `aerie bench
//! app`: its frames per second at a window size with the twin flying, beside the same window
//! without the panels (each run is a child process: winit opens one event loop per process).

use crate::fly_city_cli::parse_lat_lon;
use aerie_agent::indoor::world::{Cell, World};
use anyhow::{bail, Context};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct AppArgs {
    /// A built-in world name ("indoor", "indoor-7x7x4") or a world file.
    #[arg(long, default_value = "indoor")]
    world: String,
    /// Open at a scenario file of the headless suite (`scenarios/`): its world and start, or
    /// its city, region and take-off point, with its command in the command box.
    #[arg(long, conflicts_with_all = ["osm", "start", "from", "center"])]
    scenario: Option<PathBuf>,
    /// An OSM extract (`.osm.pbf` or `.osm`) to fly over instead of the room: a region of it
    /// is built into a 3D city (cached), its landmarks labelled.
    #[arg(long)]
    osm: Vec<PathBuf>,
    /// With --osm: the take-off point, `LAT,LON`, on open ground.
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    from: Option<[f64; 2]>,
    /// With --osm: the centre of the region built, `LAT,LON` (default: the take-off point).
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    center: Option<[f64; 2]>,
    /// With --osm: half the side of the region's square, metres.
    #[arg(long, default_value_t = aerie_sim::live::city::DEFAULT_HALF_SIZE_M)]
    half_size: f64,
    /// Twin seconds per wall second (1: real time): faster for demonstrations and tests.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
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

/// What flies, as the app's options say it (read only by a build with the window).
#[derive(Debug, Clone)]
#[cfg_attr(not(feature = "window"), allow(dead_code))]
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

/// Where the app flies, as its options say it (read only by a build with the window).
#[cfg_attr(not(feature = "window"), allow(dead_code))]
pub enum PlaceArg {
    Room { world: Box<World>, start: Cell },
    City(std::sync::Arc<aerie_sim::live::city::CityPlace>),
}

pub fn run(a: AppArgs) -> anyhow::Result<()> {
    let vehicle = parse_vehicle(&a.vehicle)?;
    let (width, height) = parse_size(&a.size)?;
    if let Some(s) = a.bench_seconds {
        if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
            bail!("--bench-seconds {s}: expected 0 to 3600 seconds");
        }
    }
    if !(a.speed.is_finite() && a.speed > 0.0 && a.speed <= 50.0) {
        bail!("--speed {}: expected more than 0 and at most 50", a.speed);
    }
    if let Some(path) = &a.scenario {
        let (place, command, seed) = from_scenario(path, &a)?;
        return open(place, vehicle, (width, height), command, seed, &a);
    }
    let place = match a.osm.as_slice() {
        [] => {
            for (flag, given) in [
                ("--from", a.from.is_some()),
                ("--center", a.center.is_some()),
            ] {
                if given {
                    bail!("{flag} is for a city: give it with --osm FILE");
                }
            }
            let world = World::load(&a.world)?;
            let start = a.start.unwrap_or(world.start);
            check_display()?;
            PlaceArg::Room {
                world: Box::new(world),
                start,
            }
        }
        [osm] => {
            let from = city_arguments(&a)?;
            // Before the city is built: a build of minutes should not end in "no display".
            check_display()?;
            PlaceArg::City(std::sync::Arc::new(city(osm, from, &a)?))
        }
        [_, second, ..] => bail!(
            "--osm {}: the app flies one extract at a time",
            second.display()
        ),
    };
    open(place, vehicle, (width, height), None, a.seed, &a)
}

/// The place, command and seed of a scenario file (its world or extract found beside it).
fn from_scenario(
    path: &std::path::Path,
    _a: &AppArgs,
) -> anyhow::Result<(PlaceArg, Option<String>, u64)> {
    use aerie_sim::scenario::AnyScenario;
    use aerie_sim::scene::city::CachePolicy;
    Ok(match AnyScenario::from_file(path)? {
        AnyScenario::Indoor(s) => {
            let world = s.load_world(path)?;
            check_display()?;
            let place = PlaceArg::Room {
                world: Box::new(world),
                start: s.start,
            };
            (place, Some(s.command.clone()), s.seed)
        }
        AnyScenario::Outdoor(s) => {
            let req = s
                .request(path, CachePolicy::Off)
                .map_err(|why| anyhow::anyhow!("{}: {why}", path.display()))?;
            check_display()?;
            // The region the headless suite would fly it in, so its landmarks are in the one
            // the app builds.
            let region = match req.region {
                Some(r) => r,
                None => {
                    let ground =
                        aerie_sim::verbs::grounding::outdoor().map_err(anyhow::Error::msg)?;
                    aerie_sim::verbs::fly_city::region_for(&req, &ground)?
                }
            };
            let place = build_city(&req.osm, req.from, region, req.street)?;
            // A formula goes in the box as it is: the app flies a formula typed there.
            let command = s.command.clone().or_else(|| s.ltl.clone());
            (PlaceArg::City(std::sync::Arc::new(place)), command, s.seed)
        }
    })
}

#[cfg(feature = "window")]
fn check_display() -> anyhow::Result<()> {
    match aerie_sim::app::display_problem() {
        Some(problem) => bail!(problem),
        None => Ok(()),
    }
}

#[cfg(not(feature = "window"))]
fn check_display() -> anyhow::Result<()> {
    Ok(())
}

/// The take-off point, once the city's options are checked.
fn city_arguments(a: &AppArgs) -> anyhow::Result<[f64; 2]> {
    if a.start.is_some() {
        bail!("--start is a cell of a room; over a city the drone starts at --from LAT,LON");
    }
    if !(a.half_size.is_finite() && a.half_size >= 50.0 && a.half_size <= 3000.0) {
        bail!("--half-size {}: expected 50 to 3000 metres", a.half_size);
    }
    a.from
        .context("--osm needs --from LAT,LON (the take-off point, on open ground)")
}

/// Builds the region of the city the app flies (from the cache when it was built before).
fn city(
    osm: &std::path::Path,
    from: [f64; 2],
    a: &AppArgs,
) -> anyhow::Result<aerie_sim::live::city::CityPlace> {
    use aerie_agent::outdoor::map::Region;
    use aerie_agent::outdoor::planner::streets::StreetConfig;
    let region = Region::square(a.center.unwrap_or(from), a.half_size);
    build_city(osm, from, region, StreetConfig::default())
}

fn build_city(
    osm: &std::path::Path,
    from: [f64; 2],
    region: aerie_agent::outdoor::map::Region,
    street: aerie_agent::outdoor::planner::streets::StreetConfig,
) -> anyhow::Result<aerie_sim::live::city::CityPlace> {
    use aerie_sim::scene::city::{cache::default_cache_dir, CachePolicy};
    let bar = indicatif::ProgressBar::new(0).with_style(
        indicatif::ProgressStyle::with_template("building the city {bar:40} {pos}/{len} buildings")
            .expect("a valid template"),
    );
    let place = aerie_sim::live::city::CityPlace::load(
        osm,
        from,
        Some(region),
        street,
        &CachePolicy::Use(default_cache_dir()),
        &bar,
    )?;
    bar.finish_and_clear();
    Ok(place)
}

#[cfg(feature = "window")]
fn open(
    place: PlaceArg,
    vehicle: VehicleArg,
    size: (u32, u32),
    command: Option<String>,
    seed: u64,
    a: &AppArgs,
) -> anyhow::Result<()> {
    use aerie_sim::app::{AppOptions, BenchRun, PlaceChoice, VehicleChoice};
    let bench = a.bench_seconds.map(|seconds| BenchRun {
        seconds,
        warmup_seconds: 3.0,
        ui: !a.bench_no_ui,
        command: a.bench_command.clone(),
    });
    aerie_sim::app::run(AppOptions {
        place: match place {
            PlaceArg::Room { world, start } => PlaceChoice::Room { world, start },
            PlaceArg::City(city) => PlaceChoice::City(city),
        },
        vehicle: match vehicle {
            VehicleArg::Twin => VehicleChoice::Twin,
            VehicleArg::Mavlink(address) => VehicleChoice::Mavlink(address),
        },
        seed,
        command,
        speed: a.speed,
        width: size.0,
        height: size.1,
        bench,
        trace: a.trace,
    })
    .map_err(anyhow::Error::msg)
}

#[cfg(not(feature = "window"))]
fn open(
    _: PlaceArg,
    _: VehicleArg,
    _: (u32, u32),
    _: Option<String>,
    _: u64,
    _: &AppArgs,
) -> anyhow::Result<()> {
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
    /// The command flown while measuring (default: the indoor demo's, or over a city the
    /// landmark nearest the take-off point).
    #[arg(long)]
    command: Option<String>,
    /// Measure the app over this OSM extract's city instead of the room (with --from).
    #[arg(long)]
    osm: Option<PathBuf>,
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    from: Option<[f64; 2]>,
}

/// Two runs of the app in child processes, panels on and off, and their frames per second.
pub fn bench(a: BenchAppArgs) -> anyhow::Result<()> {
    parse_size(&a.size)?;
    let exe = std::env::current_exe().context("cannot find the aerie binary")?;
    let mut fps = Vec::new();
    let command = match (&a.command, &a.osm) {
        (Some(c), _) => c.clone(),
        (None, None) => "take a photo of the blue box, then go to the green room".into(),
        (None, Some(_)) => bail!("over a city, give the command flown with --command"),
    };
    let city: Vec<String> = match (&a.osm, a.from) {
        (Some(osm), Some([lat, lon])) => vec![
            "--osm".into(),
            osm.display().to_string(),
            format!("--from={lat},{lon}"),
        ],
        (Some(_), None) => bail!("--osm needs --from LAT,LON"),
        (None, _) => Vec::new(),
    };
    for ui in [true, false] {
        let mut cmd = std::process::Command::new(&exe);
        cmd.args([
            "app",
            "--size",
            &a.size,
            "--bench-seconds",
            &a.seconds.to_string(),
        ])
        .args(&city)
        .args(["--bench-command", &command]);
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
