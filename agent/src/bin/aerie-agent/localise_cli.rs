//! Localiser verbs: `localise map`, `localise synth`, `bench localise`.

use aerie_agent::cpu_time::thread_cpu_s;
use aerie_agent::indoor::localise::flight::{
    write_synthetic_flight, FlightFrame, RecordedFlight, SyntheticFlight, WORLD_RON,
};
use aerie_agent::indoor::localise::gray::GrayImage;
use aerie_agent::indoor::localise::orb::{self, OrbConfig};
use aerie_agent::indoor::localise::rigid::wrap_angle;
use aerie_agent::indoor::localise::synthetic::{Sampling, SyntheticOptions};
use aerie_agent::indoor::localise::{
    CameraModel, FloorMap, LocaliseError, Localiser, LocaliserInput, MapParams, MclConfig, Status,
};
use aerie_agent::indoor::world::World;
use aerie_agent::io::Outputs;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args)]
pub struct MapArgs {
    /// A built-in world (`indoor`, `indoor-7x7x4`) or a world file (.ron).
    #[arg(long)]
    world: String,
    /// The floor map file to write (.flm).
    #[arg(long)]
    out: PathBuf,
    /// Scale of the map, and of the frames resampled onto the floor.
    #[arg(long, default_value_t = MapParams::default().pixels_per_m)]
    pixels_per_m: f64,
    /// Features kept per square metre of floor.
    #[arg(long, default_value_t = MapParams::default().features_per_m2)]
    features_per_m2: f64,
}

fn world_inputs(world: &str) -> Vec<PathBuf> {
    let path = Path::new(world);
    if path.exists() {
        vec![path.to_path_buf()]
    } else {
        Vec::new()
    }
}

pub fn map(args: &MapArgs) -> Result<()> {
    let outputs = Outputs::new(world_inputs(&args.world));
    outputs.check(&args.out)?;
    let world = World::load(&args.world)?;
    let params = MapParams {
        pixels_per_m: args.pixels_per_m,
        features_per_m2: args.features_per_m2,
        ..MapParams::default()
    };
    if !(params.pixels_per_m.is_finite() && (16.0..=2048.0).contains(&params.pixels_per_m)) {
        bail!(
            "--pixels-per-m {} must be between 16 and 2048",
            params.pixels_per_m
        );
    }
    let started = Instant::now();
    let map = FloorMap::build(&world, &params)?;
    let build_s = started.elapsed().as_secs_f64();
    map.save(&args.out, &outputs)?;
    let [w, d] = map.extent_m();
    outln!(
        "world: {} floor: {w:.2} x {d:.2} m features: {} ({:.0} per m2) build_s: {build_s:.2} \
         fingerprint: {:016x}",
        world.name,
        map.features().len(),
        map.features().len() as f64 / (w * d),
        map.fingerprint()
    );
    outln!("wrote {}", args.out.display());
    Ok(())
}

#[derive(clap::Args)]
pub struct SynthArgs {
    /// A built-in world (`indoor`, `indoor-7x7x4`) or a world file (.ron).
    #[arg(long)]
    world: String,
    /// The folder to write `world.ron`, `frames.csv` and the PNG frames into.
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 300)]
    frames: usize,
    #[arg(long, default_value_t = 30.0)]
    rate_hz: f64,
    /// Height of the figure of eight above the floor (m).
    #[arg(long, default_value_t = 0.5)]
    altitude: f64,
    /// Per-pixel noise (standard deviation, 0-255).
    #[arg(long, default_value_t = 2.0)]
    noise: f32,
    /// Brightness gain and offset (0-255) over the texture (the twin's lighting).
    #[arg(long, default_value_t = SyntheticOptions::default().gain)]
    gain: f32,
    #[arg(long, default_value_t = SyntheticOptions::default().offset)]
    offset: f32,
    /// Sample the texture bilinearly instead of nearest (as the twin does).
    #[arg(long)]
    bilinear: bool,
    /// Blur each frame with a 3x3 [1 2 1] kernel.
    #[arg(long)]
    blur: bool,
}

pub fn synth(args: &SynthArgs) -> Result<()> {
    let outputs = Outputs::new(world_inputs(&args.world));
    let world = World::load(&args.world)?;
    if !(args.rate_hz.is_finite() && args.rate_hz > 0.0) {
        bail!("--rate-hz must be a positive number");
    }
    if !(args.altitude.is_finite() && (0.1..=10.0).contains(&args.altitude)) {
        bail!("--altitude must be between 0.1 and 10 m");
    }
    let look = SyntheticOptions {
        noise_sigma: args.noise,
        gain: args.gain,
        offset: args.offset,
        sampling: if args.bilinear {
            Sampling::Bilinear
        } else {
            Sampling::Nearest
        },
        blur: args.blur,
        seed: 0,
    };
    write_synthetic_flight(
        &world,
        &CameraModel::twin_downward(),
        &args.out,
        &SyntheticFlight {
            frames: args.frames,
            rate_hz: args.rate_hz,
            altitude_m: args.altitude,
            look,
        },
        &outputs,
    )?;
    outln!(
        "wrote {} frames of a figure of eight over {} into {}",
        args.frames,
        world.name,
        args.out.display()
    );
    Ok(())
}

#[derive(clap::Args)]
pub struct BenchLocaliseArgs {
    /// A recorded flight (`frames.csv` + `world.ron`); default: a synthetic figure of eight
    /// over the demo room, 300 frames at 30 Hz, written to a temporary folder.
    #[arg(long)]
    frames: Option<PathBuf>,
    /// Particle counts to time after the PiDrone baseline.
    #[arg(long, value_delimiter = ',', default_value = "30,300,1000,3000")]
    particles: Vec<usize>,
    /// Features per frame for our configurations.
    #[arg(long, default_value_t = MclConfig::default().features_per_frame)]
    features: usize,
    /// Map (and ground view) scale; other than the default the map is built, not cached.
    #[arg(long, default_value_t = MapParams::default().pixels_per_m)]
    pixels_per_m: f64,
}

/// A temporary folder removed on drop.
struct TempDir(PathBuf);
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

struct RunFigures {
    frames: usize,
    features_s: f64,
    filter_s: f64,
    wall_s: f64,
    rmse_m: f64,
    yaw_rmse_deg: f64,
    z_rmse_m: f64,
    max_error_m: f64,
    /// Frames before the first range reading, which cannot be read.
    skipped: usize,
    tracking: usize,
    lost: usize,
    relocalised: usize,
}

fn run(
    flight: &RecordedFlight,
    images: &[GrayImage],
    map: &Arc<FloorMap>,
    config: MclConfig,
) -> Result<RunFigures> {
    let camera = CameraModel::twin_downward();
    let mut localiser = Localiser::new(Arc::clone(map), camera, config, 1);
    let start = flight.frames[0].truth;
    localiser.start_at(
        start.position_m[0],
        start.position_m[1],
        start.yaw_rad,
        0.02,
    );
    let (mut features_s, mut filter_s) = (0.0, 0.0);
    let (mut sq, mut sq_yaw, mut sq_z, mut max_error) = (0.0, 0.0, 0.0, 0.0f64);
    let mut skipped = 0;
    let (mut tracking, mut lost, mut relocalised) = (0, 0, 0);
    let wall = Instant::now();
    let cpu = || thread_cpu_s().unwrap_or(0.0);
    for (frame, image) in flight.frames.iter().zip(images) {
        let input = recorded_input(frame, image);
        let t0 = cpu();
        let features = match localiser.frame_features(&input) {
            Err(LocaliseError::NoHeight) => {
                skipped += 1;
                continue;
            }
            other => other?,
        };
        let t1 = cpu();
        let estimate = localiser.update_with_features(&input, features);
        let t2 = cpu();
        features_s += t1 - t0;
        filter_s += t2 - t1;
        let t = frame.truth.position_m;
        let e = (estimate.position_m[0] - t[0]).hypot(estimate.position_m[1] - t[1]);
        sq += e * e;
        sq_z += (estimate.position_m[2] - t[2]).powi(2);
        max_error = max_error.max(e);
        sq_yaw += wrap_angle(estimate.yaw_rad - frame.truth.yaw_rad)
            .to_degrees()
            .powi(2);
        match estimate.status {
            Status::Tracking => tracking += 1,
            Status::Lost => lost += 1,
            Status::Relocalised => relocalised += 1,
            Status::DeadReckoning => {}
        }
    }
    let n = flight.frames.len() - skipped;
    if n == 0 {
        bail!("no frame of the flight has a range reading");
    }
    Ok(RunFigures {
        frames: n,
        skipped,
        z_rmse_m: (sq_z / n as f64).sqrt(),
        features_s,
        filter_s,
        wall_s: wall.elapsed().as_secs_f64(),
        rmse_m: (sq / n as f64).sqrt(),
        yaw_rmse_deg: (sq_yaw / n as f64).sqrt(),
        max_error_m: max_error,
        tracking,
        lost,
        relocalised,
    })
}

/// Whole-map localisation from nothing, on single frames spread over the flight: how long
/// it takes and how often and how well it finds the drone.
fn global_localisation(
    flight: &RecordedFlight,
    images: &[GrayImage],
    map: &Arc<FloorMap>,
) -> Result<()> {
    let step = (flight.frames.len() / 20).max(1);
    let (mut tried, mut found, mut cpu_s, mut sq) = (0, 0, 0.0, 0.0);
    for (frame, image) in flight.frames.iter().zip(images).step_by(step) {
        if frame.range_m.is_none() {
            continue;
        }
        let mut localiser = Localiser::new(
            Arc::clone(map),
            CameraModel::twin_downward(),
            MclConfig::default(),
            1,
        );
        let input = recorded_input(frame, image);
        let t0 = thread_cpu_s().unwrap_or(0.0);
        let estimate = localiser.update(&input)?;
        cpu_s += thread_cpu_s().unwrap_or(0.0) - t0;
        tried += 1;
        if estimate.status == Status::Relocalised {
            found += 1;
            let t = frame.truth.position_m;
            sq += (estimate.position_m[0] - t[0]).powi(2) + (estimate.position_m[1] - t[1]).powi(2);
        }
    }
    if tried > 0 {
        outln!(
            "global: found: {found}/{tried} ms: {:.2} rmse_m: {:.4} (one frame, whole map, {} \
             map features)",
            1e3 * cpu_s / tried as f64,
            if found > 0 {
                (sq / found as f64).sqrt()
            } else {
                f64::NAN
            },
            map.features().len()
        );
    }
    Ok(())
}

fn describe(label: &str, config: &MclConfig, f: &RunFigures) -> String {
    let ms_per_frame = 1e3 * (f.features_s + f.filter_s) / f.frames as f64;
    format!(
        "{label}particles: {} features: {} updates_per_second: {:.1} ms_per_frame: {:.2} \
         features_ms: {:.2} filter_ms: {:.2} wall_ms_per_frame: {:.2} rmse_m: {:.4} \
         max_error_m: {:.4} yaw_rmse_deg: {:.2} z_rmse_m: {:.4} tracking: {}/{} relocalised: {} \
         lost: {} skipped: {}",
        config.particles,
        config.features_per_frame,
        1e3 / ms_per_frame,
        ms_per_frame,
        1e3 * f.features_s / f.frames as f64,
        1e3 * f.filter_s / f.frames as f64,
        1e3 * f.wall_s / f.frames as f64,
        f.rmse_m,
        f.max_error_m,
        f.yaw_rmse_deg,
        f.z_rmse_m,
        f.tracking,
        f.frames,
        f.relocalised,
        f.lost,
        f.skipped,
    )
}

pub fn bench(args: &BenchLocaliseArgs) -> Result<()> {
    let _temp;
    let dir = match &args.frames {
        Some(dir) => dir.clone(),
        None => {
            let dir =
                std::env::temp_dir().join(format!("aerie-bench-localise-{}", std::process::id()));
            _temp = TempDir(dir.clone());
            write_synthetic_flight(
                &World::demo_room(),
                &CameraModel::twin_downward(),
                &dir,
                &SyntheticFlight::default(),
                &Outputs::default(),
            )?;
            outln!("flight: synthetic figure of eight over the demo room, 300 frames at 30 Hz");
            dir
        }
    };
    let flight = RecordedFlight::load(&dir)
        .with_context(|| format!("reading the flight in {}", dir.display()))?;
    if args.frames.is_some() {
        outln!(
            "flight: {} frames from {} (world {} from {WORLD_RON})",
            flight.frames.len(),
            dir.display(),
            flight.world.name
        );
    }
    let images = flight
        .frames
        .iter()
        .map(|f| flight.image(f))
        .collect::<Result<Vec<_>, _>>()?;
    let started = Instant::now();
    let map = if args.pixels_per_m == MapParams::default().pixels_per_m {
        FloorMap::for_world(&flight.world)?
    } else {
        let params = MapParams {
            pixels_per_m: args.pixels_per_m,
            ..MapParams::default()
        };
        FloorMap::build(&flight.world, &params)?
    };
    outln!(
        "map: {} features at {} px/m, ready in {:.2} s",
        map.features().len(),
        map.params().pixels_per_m,
        started.elapsed().as_secs_f64()
    );
    let map = Arc::new(map);

    // ORB alone on the camera's own 320x240 frames (no resampling), for the extraction figure.
    let orb_config = OrbConfig {
        max_features: 500,
        ..OrbConfig::default()
    };
    let sample = &images[..images.len().min(100)];
    let t0 = thread_cpu_s().unwrap_or(0.0);
    let found: usize = sample
        .iter()
        .map(|img| orb::extract(img, &orb_config).len())
        .sum();
    let orb_ms = 1e3 * (thread_cpu_s().unwrap_or(0.0) - t0) / sample.len() as f64;
    outln!(
        "orb_320x240: features: {:.0} ms: {orb_ms:.2} (up to 500 a frame, one thread)",
        found as f64 / sample.len() as f64
    );

    global_localisation(&flight, &images, &map)?;

    let pidrone = MclConfig::pidrone();
    let base = run(&flight, &images, &map, pidrone.clone())?;
    outln!("{}", describe("baseline: pidrone ", &pidrone, &base));
    let base_ms = (base.features_s + base.filter_s) / base.frames as f64;
    for &particles in &args.particles {
        let config = MclConfig {
            particles,
            features_per_frame: args.features,
            ..MclConfig::default()
        };
        let f = run(&flight, &images, &map, config.clone())?;
        let ms = (f.features_s + f.filter_s) / f.frames as f64;
        outln!(
            "{} speed_vs_pidrone: {:.2} rmse_vs_pidrone: {:.3}",
            describe("", &config, &f),
            base_ms / ms,
            f.rmse_m / base.rmse_m
        );
    }
    Ok(())
}

/// The localiser's input for a recorded frame: its range reading and attitude, no odometry
/// (the bench measures the camera alone).
fn recorded_input<'a>(frame: &FlightFrame, image: &'a GrayImage) -> LocaliserInput<'a> {
    LocaliserInput {
        time_s: frame.time_s,
        image,
        range_m: frame.range_m,
        roll_rad: frame.truth.roll_rad,
        pitch_rad: frame.truth.pitch_rad,
        odometry: None,
    }
}
