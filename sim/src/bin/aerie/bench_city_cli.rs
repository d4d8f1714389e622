//! `aerie bench city --osm FILE [--center LAT,LON --half-size M]`: the city scene's cold build
//! and cached load, its size, drone-steps per second among its buildings next to the empty
//! world's from the same run, and frames per second of the chase view flying a lap over the
//! city next to the indoor room's from the same run.

use crate::fly_city_cli::parse_lat_lon;
use aerie_agent::cpu_time::{process_cpu_s, thread_cpu_s};
use aerie_agent::indoor::world::World;
use aerie_agent::outdoor::map::Region;
use aerie_sim::flight::controller::BodyState;
use aerie_sim::flight::physics::PHYSICS_HZ;
use aerie_sim::render::{tour, RenderConfig, Renderer, View};
use aerie_sim::scene::city::{self, BuildingShape, CachePolicy, Provenance};
use aerie_sim::verbs::bench;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Copy, ValueEnum)]
enum Shape {
    /// One triangle mesh per building.
    Trimesh,
    /// One compound of convex prisms (a roof triangle each) per building.
    ConvexPrisms,
}

#[derive(Args)]
pub struct CityArgs {
    /// OSM extract (.osm.pbf or .osm XML).
    #[arg(long)]
    osm: PathBuf,
    /// Centre of the square region, `LAT,LON`; without it the whole file is built.
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    center: Option<[f64; 2]>,
    /// Half the side of the square region, metres (with --center).
    #[arg(long, default_value_t = 500.0)]
    half_size: f64,
    /// Drones hovering in the streets while the physics is timed.
    #[arg(long, default_value_t = 1)]
    drones: usize,
    /// Simulated seconds to fly, in each world.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    #[arg(long, value_enum, default_value_t = Shape::Trimesh)]
    shape: Shape,
    /// Hover each drone 0.3 m from a building's wall (the street-canyon case, where the
    /// narrow phase meets the building every step) instead of in open street.
    #[arg(long)]
    near_walls: bool,
    /// Cache folder (default `$AERIE_CACHE_DIR/city`, else `~/.cache/aerie/city`).
    #[arg(long)]
    cache_dir: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Chase-view frames rendered (and read back) along a lap over the city, and as many in
    /// the indoor room; 0 renders nothing.
    #[arg(long, default_value_t = 300)]
    frames: usize,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 240)]
    height: u32,
    /// Altitude of the lap the chase view is timed along, metres.
    #[arg(long, default_value_t = tour::CITY_LAP_ALTITUDE_M)]
    lap_altitude: f64,
    /// Writes the city's chase view at the lap's start here (PNG), to see what was timed.
    #[arg(long)]
    save_frame: Option<PathBuf>,
}

/// Frames drawn before the clock starts: the first ones compile pipelines and upload meshes.
const RENDER_WARM_UP_FRAMES: usize = 10;

struct FrameRates {
    per_second: f64,
    /// Process CPU (bevy's threads and lavapipe's together) per frame: what a frame costs
    /// whatever else shares the machine.
    cpu_ms_per_frame: Option<f64>,
}

/// Chase-view frames per second along `poses`, each moved to, rendered and read back, after a
/// warm-up along the same poses.
fn chase_frames_per_second(r: &mut Renderer, poses: &[BodyState]) -> anyhow::Result<FrameRates> {
    for p in poses.iter().cycle().take(RENDER_WARM_UP_FRAMES) {
        r.set_pose(p);
        r.capture(View::Chase)?;
    }
    let started = Instant::now();
    let cpu_started = process_cpu_s();
    for p in poses {
        r.set_pose(p);
        r.capture(View::Chase)?;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let n = poses.len() as f64;
    Ok(FrameRates {
        per_second: n / wall_s,
        cpu_ms_per_frame: process_cpu_s()
            .zip(cpu_started)
            .map(|(end, start)| 1000.0 * (end - start) / n),
    })
}

struct Rates {
    per_second: f64,
    /// On a shared machine the wall clock measures the scheduler too; the thread's CPU time
    /// says what one core does (the physics runs on this thread).
    per_cpu_second: Option<f64>,
    drones: usize,
    first_step_s: f64,
    drift_m: f64,
}

/// Drone-steps per wall second of `physics` flown for `steps`, after one step taken apart
/// and timed on its own: the first step builds the broad phase's tree over every collider,
/// a one-off cost of loading the scene rather than of flying in it.
fn drone_steps_per_second(
    mut physics: aerie_sim::flight::physics::TwinPhysics,
    steps: u64,
) -> Rates {
    let drones = physics.drone_count();
    let started = Instant::now();
    physics.step();
    let first_step_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let cpu_started = thread_cpu_s();
    let drift_m = bench::run_hover(&mut physics, steps);
    let wall_s = started.elapsed().as_secs_f64();
    let cpu_s = thread_cpu_s()
        .zip(cpu_started)
        .map(|(end, start)| end - start);
    let drone_steps = steps as f64 * drones as f64;
    Rates {
        per_second: drone_steps / wall_s,
        per_cpu_second: cpu_s.map(|cpu| drone_steps / cpu),
        drones,
        first_step_s,
        drift_m,
    }
}

pub fn run(a: CityArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.drones > 0 && a.seconds > 0.0,
        "need drones > 0 and seconds > 0"
    );
    let region = a.center.map(|c| Region::square(c, a.half_size));
    let dir = a
        .cache_dir
        .clone()
        .unwrap_or_else(city::cache::default_cache_dir);
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("building the city {bar:40} {pos}/{len} buildings")
            .expect("valid template"),
    );
    let started = Instant::now();
    let (scene, _) = city::load_or_build(&a.osm, region, &CachePolicy::Rebuild(dir.clone()), &bar)?;
    let build_s = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let started = Instant::now();
    let (cached, how) = city::load_or_build(&a.osm, region, &CachePolicy::Use(dir), &bar)?;
    let load_s = started.elapsed().as_secs_f64();
    anyhow::ensure!(
        how == Provenance::Cached && cached == scene,
        "the cache did not give back the scene just built"
    );
    let shape = match a.shape {
        Shape::Trimesh => BuildingShape::Trimesh,
        Shape::ConvexPrisms => BuildingShape::ConvexPrisms,
    };
    let started = Instant::now();
    let colliders = city::building_colliders(&scene, shape);
    let colliders_s = started.elapsed().as_secs_f64();
    let collider_count = colliders.len();
    let steps = (a.seconds * f64::from(PHYSICS_HZ)).round() as u64;
    let city_swarm = if a.near_walls {
        bench::city_wall_swarm(&scene, colliders, a.drones, a.seed)
    } else {
        bench::city_hover_swarm(&scene, colliders, a.drones, a.seed)
    };
    let city_rates = drone_steps_per_second(city_swarm, steps);
    let empty_rates = drone_steps_per_second(bench::hover_swarm(city_rates.drones, a.seed), steps);
    println!("city_build_s: {build_s:.3}");
    println!("city_cache_load_s: {load_s:.3}");
    println!("buildings: {}", scene.buildings.len());
    println!("triangles: {}", scene.mesh.triangle_count());
    let building_triangles: u32 = scene
        .buildings
        .iter()
        .map(|b| b.indices.len() as u32 / 3)
        .sum();
    println!("building_triangles: {building_triangles}");
    println!("colliders: {collider_count}");
    println!("collider_build_s: {colliders_s:.3}");
    println!("first_step_s: {:.4}", city_rates.first_step_s);
    println!("drones: {}", city_rates.drones);
    // A drone knocked about by a wall it should not touch would show here.
    println!("max_hover_drift_m: {:.4}", city_rates.drift_m);
    if let (Some(city), Some(empty)) = (city_rates.per_cpu_second, empty_rates.per_cpu_second) {
        println!("drone_steps_per_cpu_second: {city:.0}");
        println!("empty_world_drone_steps_per_cpu_second: {empty:.0}");
    }
    println!("drone_steps_per_second: {:.0}", city_rates.per_second);
    println!(
        "empty_world_drone_steps_per_second: {:.0}",
        empty_rates.per_second
    );
    if a.frames > 0 {
        let cfg = RenderConfig {
            width: a.width,
            height: a.height,
            ..RenderConfig::default()
        };
        let started = Instant::now();
        let mut renderer = Renderer::city(&scene, &[], cfg)?;
        let start_s = started.elapsed().as_secs_f64();
        let lap = tour::city_lap(&scene, a.lap_altitude, a.frames);
        if let Some(path) = &a.save_frame {
            renderer.set_pose(&lap[0]);
            let frame = renderer.capture(View::Chase)?;
            aerie_sim::render::photo::save_png(&frame, path)?;
        }
        let city_fps = chase_frames_per_second(&mut renderer, &lap)?;
        drop(renderer);
        let room = World::demo_room();
        let mut renderer = Renderer::new(&room, cfg)?;
        let room_fps = chase_frames_per_second(&mut renderer, &tour::room_lap(&room, a.frames))?;
        println!("render_size: {}x{}", a.width, a.height);
        println!("lap_altitude_m: {}", a.lap_altitude);
        println!("renderer_start_s: {start_s:.3}");
        if let (Some(city), Some(room)) = (city_fps.cpu_ms_per_frame, room_fps.cpu_ms_per_frame) {
            println!("cpu_ms_per_frame: {city:.2}");
            println!("indoor_cpu_ms_per_frame: {room:.2}");
        }
        println!("frames_per_second: {:.1}", city_fps.per_second);
        println!("indoor_frames_per_second: {:.1}", room_fps.per_second);
        println!(
            "frames_per_second_over_indoor: {:.2}",
            city_fps.per_second / room_fps.per_second
        );
    }
    Ok(())
}
