//! `aerie fly`: read a command into the steps it chains, plan them in order, fly them in the
//! twin (or, with `--vehicle mavlink:ADDR`, a MAVLink autopilot), write what happened, and end
//! with `result: success` or `result: failure: <why>`.

use aerie_agent::flying::mavlink::LinkAddress;
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::io::Outputs;
use aerie_sim::render::RenderConfig;
use aerie_sim::verbs::fly::write_outputs;
use aerie_sim::verbs::fly::{fly_steps, Flight, FlyRequest, Kidnap, Localisation};
use aerie_sim::verbs::fly_mavlink::{fly_steps_mavlink, MavlinkFlyRequest};
use aerie_sim::verbs::localisation::{LocaliserChoice, StartKnowledge};
use anyhow::Context;
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct FlyArgs {
    /// What to do, in plain language.
    command: Option<String>,
    /// A built-in world name ("indoor", "indoor-7x7x4") or a world file.
    #[arg(long, default_value = "indoor")]
    world: String,
    /// Start cell as x,y,z (default: the world's start).
    #[arg(long)]
    start: Option<Cell>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Render offscreen, with no window.
    #[arg(long)]
    headless: bool,
    /// Photos with shadows and 4x MSAA (bevy's PBR materials; slower on a CPU renderer).
    #[arg(long)]
    shadows: bool,
    /// What the flight controller flies on: `truth` (the twin's ground truth, as motion
    /// capture) or `mcl` (the agent's particle filter over the downward camera's ORB features,
    /// fed back as an external vision pose).
    #[arg(long, default_value = "truth")]
    localiser: LocaliserChoice,
    /// With `--localiser mcl`: do not tell the localiser where the drone starts (global
    /// localisation over the whole floor map).
    #[arg(long)]
    unknown_start: bool,
    /// With `--localiser mcl`: at T seconds move the drone by DX,DY metres, unseen by its
    /// sensors (the kidnapped robot), as `T,DX,DY`.
    #[arg(long, value_parser = parse_kidnap)]
    kidnap: Option<Kidnap>,
    /// With `--localiser mcl`: the floor map to localise against (made by `aerie-agent
    /// localise map`), instead of the one cached for the world.
    #[arg(long)]
    floor_map: Option<PathBuf>,
    /// What flies: `twin` (the digital twin in this process) or `mavlink:ADDR`, a MAVLink
    /// autopilot (PX4 offboard, ArduPilot guided, or `aerie sitl`) on a connection string
    /// such as `mavlink:udpout:127.0.0.1:14540`. Over MAVLink the autopilot's local origin is
    /// the start cell's centre on the floor, and the flight is judged from its telemetry.
    #[arg(long, default_value = "twin", value_parser = parse_vehicle)]
    vehicle: VehicleChoice,
    /// Where photos, trajectory.csv, summary.json and map.png go (and estimate.csv and
    /// localisation.png with `--localiser mcl`).
    #[arg(long, default_value = "aerie-out")]
    out: PathBuf,
    #[command(flatten)]
    city: crate::fly_city_cli::CityArgs,
}

#[derive(Debug, Clone, PartialEq)]
enum VehicleChoice {
    Twin,
    Mavlink(String),
}

fn parse_vehicle(text: &str) -> Result<VehicleChoice, String> {
    match text.split_once(':') {
        _ if text == "twin" => Ok(VehicleChoice::Twin),
        Some(("mavlink", address)) => LinkAddress::parse(address)
            .map(|_| VehicleChoice::Mavlink(address.to_string()))
            .map_err(|e| format!("--vehicle {text:?}: {e}")),
        _ => Err(format!(
            "--vehicle {text:?}: give `twin` or `mavlink:ADDR` (udpout:HOST:PORT, \
             udpin:HOST:PORT, tcpout:HOST:PORT, serial:PORT:BAUD)"
        )),
    }
}

fn parse_kidnap(text: &str) -> Result<Kidnap, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("--kidnap {text:?}: {e}; give T,DX,DY in seconds and metres"))?;
    match v[..] {
        [at_s, dx, dy] if v.iter().all(|x| x.is_finite()) && at_s >= 0.0 => Ok(Kidnap {
            at_s,
            by_m: [dx, dy, 0.0],
        }),
        _ => Err(format!(
            "--kidnap {text:?}: give T,DX,DY (three finite numbers, T >= 0)"
        )),
    }
}

pub fn run(a: FlyArgs) -> anyhow::Result<()> {
    if !a.headless && !cfg!(feature = "window") {
        anyhow::bail!("this build has no window (build with `--features window`); pass --headless");
    }
    if let Some(osm) = &a.city.osm {
        let over = match &a.vehicle {
            VehicleChoice::Mavlink(address) => Some(address.clone()),
            _ => None,
        };
        return crate::fly_city_cli::run(&a.city, osm, a.command, a.seed, &a.out, a.headless, over);
    }
    let Some(command) = a.command else {
        anyhow::bail!("give a command, e.g. aerie fly \"go to the green room\" --headless");
    };
    let world = World::load(&a.world)?;
    // A world file is the one input; nothing written into --out may replace it.
    let mut outputs = Outputs::new(Path::new(&a.world).is_file().then_some(Path::new(&a.world)));
    if let Some(map) = &a.floor_map {
        outputs.also_reads(map);
    }
    if matches!(a.vehicle, VehicleChoice::Mavlink(_)) {
        let twin_only = [
            (a.localiser == LocaliserChoice::Mcl, "--localiser mcl"),
            (a.unknown_start, "--unknown-start"),
            (a.kidnap.is_some(), "--kidnap"),
            (a.floor_map.is_some(), "--floor-map"),
            (a.shadows, "--shadows"),
        ];
        if let Some((_, flag)) = twin_only.iter().find(|(given, _)| *given) {
            anyhow::bail!(
                "{flag} is for the twin only: over MAVLink the autopilot localises itself and \
                 its own camera takes the photos (drop {flag}, or fly --vehicle twin)"
            );
        }
    }
    let needs_mcl = a.unknown_start || a.kidnap.is_some() || a.floor_map.is_some();
    if needs_mcl && a.localiser != LocaliserChoice::Mcl {
        anyhow::bail!(
            "--unknown-start, --kidnap and --floor-map need --localiser mcl (ground truth \
             always knows)"
        );
    }
    let fixed = [
        "trajectory.csv",
        "summary.json",
        "map.png",
        "estimate.csv",
        "localisation.png",
    ]
    .map(|f| a.out.join(f));
    outputs.check_all(&fixed.each_ref().map(PathBuf::as_path))?;
    outputs.create_dir(&a.out)?;
    let read = aerie_sim::verbs::grounding::front_end().map_err(anyhow::Error::msg)?;
    let start = a.start.unwrap_or(world.start);
    if let VehicleChoice::Mavlink(address) = &a.vehicle {
        let req = MavlinkFlyRequest::new(world, start, command, a.seed, address.clone());
        let flight = fly_steps_mavlink(&req, &read);
        return report(&req.world, &flight, &a.out, &outputs, a.headless);
    }
    let req = FlyRequest {
        start,
        world,
        command,
        seed: a.seed,
        camera: Some(if a.shadows {
            RenderConfig::default().with_shadows()
        } else {
            RenderConfig::default()
        }),
        localisation: Localisation {
            localiser: a.localiser,
            start: if a.unknown_start {
                StartKnowledge::Unknown
            } else {
                StartKnowledge::Known
            },
            kidnap: a.kidnap,
            floor_map: a.floor_map.clone(),
        },
    };
    let flight = fly_steps(&req, &read);
    report(&req.world, &flight, &a.out, &outputs, a.headless)
}

/// Writes the flight's outputs and says what happened; the exit status is 1 on a failure.
fn report(
    world: &World,
    flight: &Flight,
    out: &Path,
    outputs: &Outputs,
    headless: bool,
) -> anyhow::Result<()> {
    write_outputs(world, flight, out, outputs)
        .with_context(|| format!("writing {}", out.display()))?;
    let s = &flight.summary;
    if let (Some(unit), Some(arg)) = (&s.unit, &s.argument) {
        println!(
            "grounded: {unit}({arg}) confidence {:.2}",
            s.confidence.unwrap_or(0.0)
        );
    }
    if let Some(task) = &s.task {
        println!("steps: {task}");
    }
    for p in &s.photos {
        println!("photo at {:.2?}: shows {:?}", p.position_m, p.shows_box);
    }
    println!(
        "ended at {:.2?} (cell {:?}, room {:?}) after {:.2} s",
        s.final_position_m, s.final_cell, s.final_room, s.flight_time_s
    );
    if let Some(l) = &s.localisation {
        println!("{l}");
    }
    println!(
        "wrote {} (open map.png for the flight seen from above)",
        out.display()
    );
    println!("{}", s.result_line());
    #[cfg(feature = "window")]
    if !headless {
        aerie_sim::window::replay(world, flight.trajectory.clone());
    }
    #[cfg(not(feature = "window"))]
    let _ = headless;
    if s.result.is_err() {
        // The result line says why; the exit status lets scripts tell without parsing it.
        std::process::exit(1);
    }
    Ok(())
}
