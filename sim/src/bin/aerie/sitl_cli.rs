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
    /// Fly over the city twin built from this `.osm.pbf` / `.osm` extract instead of a room
    /// (with --from; the region is --center/--half-size, or --half-size around --from).
    #[arg(long)]
    osm: Option<PathBuf>,
    /// Where the drone rests at start, `LAT,LON` (with --osm): its local NED origin and the
    /// home of GLOBAL_POSITION_INT.
    #[arg(long, value_parser = crate::fly_city_cli::parse_lat_lon, allow_hyphen_values = true)]
    from: Option<[f64; 2]>,
    #[arg(long, value_parser = crate::fly_city_cli::parse_lat_lon, allow_hyphen_values = true)]
    center: Option<[f64; 2]>,
    /// Half the side of the city region, metres.
    #[arg(long, default_value_t = 400.0)]
    half_size: f64,
    /// With --osm: a landmark to mark with a task pin (an atom, as in a formula:
    /// `Casino_de_Monte_Carlo`), so that photos of it can be judged by their pixels; repeat
    /// for each. Every other landmark gets a plain marker.
    #[arg(long)]
    mark: Vec<String>,
}

pub fn run(a: SitlArgs) -> anyhow::Result<()> {
    if let Some(osm) = &a.osm {
        return run_city(&a, osm);
    }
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

/// `aerie sitl --osm`: the camera drone among the city's buildings, resting at `--from`, its
/// forward camera answering MAV_CMD_IMAGE_START_CAPTURE over the city with the `--mark`ed
/// landmarks pinned.
fn run_city(a: &SitlArgs, osm: &Path) -> anyhow::Result<()> {
    use aerie_agent::outdoor::map::Region;
    use aerie_agent::outdoor::planner::streets::footprints;
    use aerie_sim::scene::city::{self, CachePolicy, CitySource};
    let from = a
        .from
        .context("--osm needs --from LAT,LON (where the drone rests)")?;
    anyhow::ensure!(
        a.half_size.is_finite() && a.half_size > 0.0,
        "--half-size must be a positive number of metres, not {}",
        a.half_size
    );
    let region = Region::square(a.center.unwrap_or(from), a.half_size);
    let city_map = CitySource::read(osm)?.city_map(Some(region))?;
    let bar = indicatif::ProgressBar::hidden();
    let (scene, _) = city::load_or_build(
        osm,
        Some(region),
        &CachePolicy::Use(city::cache::default_cache_dir()),
        &bar,
    )?;
    let start_en = city_map.frame.to_en(from);
    let prints = footprints(&city_map);
    if prints.iter().any(|f| {
        f.rings
            .iter()
            .any(|r| aerie_agent::geom::point_in_ring(start_en, r))
    }) {
        anyhow::bail!(
            "--from {from:?} is inside a building footprint; start in a street or a square"
        );
    }
    let names = aerie_agent::outdoor::planner::NameIndex::new(
        &aerie_agent::outdoor::planner::Scene::from_city(&city_map),
    );
    let mut task = std::collections::BTreeSet::new();
    for atom in &a.mark {
        for &i in names
            .resolve(atom)
            .map_err(|e| anyhow::anyhow!("--mark {atom}: {e}"))?
        {
            task.insert(city_map.landmarks[i].name.clone());
        }
    }
    let pins = city::city_pins(&city_map, &task);
    let config = SitlConfig {
        speed: a.speed,
        duration_s: a.duration,
        seed: a.seed,
        camera: Some(RenderConfig::default()),
        photos_dir: a.photos.clone(),
        inputs: vec![osm.to_path_buf()],
        ..SitlConfig::default()
    };
    let mut sitl = Sitl::open_city(&scene, pins, prints, start_en, from, &a.mavlink, config)
        .with_context(|| format!("aerie sitl on {}", a.mavlink))?;
    match sitl.local_addr() {
        Some(at) => println!(
            "aerie sitl: PX4-like camera drone (system 1) over {} ({} buildings) on udp {at}",
            osm.display(),
            scene.buildings.len()
        ),
        None => println!(
            "aerie sitl: PX4-like camera drone (system 1) on {}",
            a.mavlink
        ),
    }
    if let Some(dir) = sitl.photos_dir() {
        eprintln!("aerie sitl: photos go to {}", dir.display());
    }
    let stop = AtomicBool::new(false);
    sitl.run(&stop)?;
    Ok(())
}
