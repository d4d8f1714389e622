//! `aerie bench physics|render|city`: drone-steps per second and photos per second, the
//! figures the twin's speed targets are stated in, and the city scene's build and load times. Timing lives here, in the binary, never in the
//! library or the tests.

use aerie_agent::cpu_time::thread_cpu_s;
use aerie_agent::indoor::world::World;
use aerie_sim::render::{RenderConfig, Shading, View};
use aerie_sim::verbs::bench;
use clap::{Args, Subcommand};
use std::time::Instant;

#[path = "bench_city_cli.rs"]
mod city;

#[derive(Subcommand)]
pub enum BenchVerb {
    /// K drones holding hover, controller in the loop, no rendering.
    Physics(PhysicsArgs),
    /// The onboard camera rendering offscreen and read back to the CPU.
    Render(RenderArgs),
    /// MavlinkVehicle flying `aerie sitl` on loopback: setpoint rate and jitter, ACK and
    /// telemetry latency.
    Mavlink(crate::bench_mavlink::MavlinkBenchArgs),
    /// The city scene from an OSM extract: cold build, cached load, and drone-steps per
    /// second among its buildings beside the empty world's.
    City(city::CityArgs),
    /// The desktop app's frames per second with the twin flying, panels on and off (needs a
    /// display: `xvfb-run -s "-screen 0 1280x720x24" aerie bench app`).
    App(crate::app_cli::BenchAppArgs),
}

#[derive(Args)]
pub struct PhysicsArgs {
    #[arg(long, default_value_t = 1)]
    drones: usize,
    /// Simulated seconds to fly.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args)]
pub struct RenderArgs {
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 240)]
    height: u32,
    #[arg(long, default_value_t = 200)]
    frames: usize,
    /// 4x MSAA on the camera.
    #[arg(long)]
    msaa: bool,
    /// Shadow maps on the light (implies --pbr).
    #[arg(long)]
    shadows: bool,
    /// bevy's PBR materials instead of the matte ones.
    #[arg(long)]
    pbr: bool,
    #[arg(long, default_value = "indoor")]
    world: String,
}

pub fn run(verb: BenchVerb) -> anyhow::Result<()> {
    match verb {
        BenchVerb::Physics(a) => physics(a),
        BenchVerb::Render(a) => render(a),
        BenchVerb::Mavlink(a) => crate::bench_mavlink::run(a),
        BenchVerb::City(a) => city::run(a),
        BenchVerb::App(a) => crate::app_cli::bench(a),
    }
}

fn physics(a: PhysicsArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.drones > 0 && a.seconds > 0.0,
        "need drones > 0 and seconds > 0"
    );
    let mut swarm = bench::hover_swarm(a.drones, a.seed);
    let steps = (a.seconds * aerie_sim::flight::physics::PHYSICS_HZ as f64).round() as u64;
    let started = Instant::now();
    let cpu_started = thread_cpu_s();
    let drift = bench::run_hover(&mut swarm, steps);
    let wall = started.elapsed().as_secs_f64();
    let cpu = thread_cpu_s()
        .zip(cpu_started)
        .map(|(end, start)| end - start);
    let drone_steps = steps as f64 * a.drones as f64;
    println!("drones: {}", a.drones);
    println!("physics_hz: {}", aerie_sim::flight::physics::PHYSICS_HZ);
    println!(
        "simulated_seconds: {:.3}",
        steps as f64 / aerie_sim::flight::physics::PHYSICS_HZ as f64
    );
    println!("wall_seconds: {wall:.3}");
    println!("real_time_factor: {:.1}", a.seconds / wall);
    println!("max_hover_drift_m: {drift:.4}");
    // On a shared machine the wall clock measures the scheduler as much as the code; the
    // thread's own CPU time says what one core does.
    if let Some(cpu) = cpu {
        println!("cpu_seconds: {cpu:.3}");
        println!("drone_steps_per_cpu_second: {:.0}", drone_steps / cpu);
    }
    println!("drone_steps_per_second: {:.0}", drone_steps / wall);
    Ok(())
}

fn render(a: RenderArgs) -> anyhow::Result<()> {
    let world = World::load(&a.world)?;
    let cfg = RenderConfig {
        width: a.width,
        height: a.height,
        msaa: a.msaa,
        shadows: a.shadows,
        shading: if a.pbr || a.shadows {
            Shading::Pbr
        } else {
            Shading::Matte
        },
    };
    anyhow::ensure!(a.frames > 0, "--frames must be at least 1");
    let mut renderer = bench::warm_renderer(&world, cfg)?;
    // Baseline in the same run: the same frames drawn with nothing read back, so the ratio
    // says what the copy to the CPU costs on this machine, whatever its load.
    let started = Instant::now();
    renderer.render_only(View::Onboard, a.frames);
    let baseline_wall = started.elapsed().as_secs_f64();
    let started = Instant::now();
    renderer.render_frames(View::Onboard, a.frames)?;
    let wall = started.elapsed().as_secs_f64();
    println!("size: {}x{}", a.width, a.height);
    println!(
        "msaa: {} shadows: {} shading: {:?}",
        a.msaa, a.shadows, cfg.shading
    );
    println!("frames: {}", a.frames);
    println!(
        "render_only_frames_per_second: {:.1}",
        a.frames as f64 / baseline_wall
    );
    println!("read_back_over_render_only: {:.2}", wall / baseline_wall);
    println!("wall_seconds: {wall:.3}");
    println!("frames_per_second: {:.1}", a.frames as f64 / wall);
    Ok(())
}
