//! `aerie fly --osm FILE --from LAT,LON "<command>"` (or `--ltl 'FORMULA'`): the outdoor
//! flight over a city twin built from OpenStreetMap, written to `--out` and ending with
//! `result: success` or `result: failure: <why>`.

use aerie_agent::io::Outputs;
use aerie_agent::outdoor::map::Region;
use aerie_agent::outdoor::planner::streets::StreetConfig;
use aerie_sim::scene::city::{self, CachePolicy};
use aerie_sim::verbs::fly_city::{
    fly_city, fly_city_mavlink, write_outputs, CityFlyRequest, CityTask, MavlinkPhotos,
};
use anyhow::Context;
use clap::Args;
use std::path::{Path, PathBuf};

/// The outdoor flight's options (with `--osm`).
#[derive(Args, Debug, Clone)]
pub struct CityArgs {
    /// A `.osm.pbf` or `.osm` extract: fly outdoors over the city built from it.
    #[arg(long)]
    pub osm: Option<PathBuf>,
    /// Take-off point, `LAT,LON` (with --osm).
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    pub from: Option<[f64; 2]>,
    /// Centre of the region to build, `LAT,LON` (default: around the start and the
    /// landmarks the formula names).
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    pub center: Option<[f64; 2]>,
    /// Half the side of the region's square, metres (with --center).
    #[arg(long, requires = "center")]
    pub half_size: Option<f64>,
    /// A formula over landmark atoms instead of a command (skips the language side).
    #[arg(long, allow_hyphen_values = true)]
    pub ltl: Option<String>,
    /// Cruise altitude above the ground, metres; it may be below the roofs, so streets are
    /// canyons.
    #[arg(long, default_value_t = StreetConfig::default().cruise_alt_m)]
    pub cruise_alt: f64,
    /// Being within this many metres of a landmark is being at it.
    #[arg(long, default_value_t = StreetConfig::default().visit_distance_m)]
    pub visit_distance: f64,
    /// With `--vehicle mavlink:`: keep the photos without judging them by their landmarks'
    /// pins (a real drone's photos show no pins; `aerie sitl --osm --mark ...` draws them).
    #[arg(long)]
    pub photos_unjudged: bool,
    /// Folder of built city scenes (default `$AERIE_CACHE_DIR/city`, else
    /// `~/.cache/aerie/city`).
    #[arg(long)]
    pub cache_dir: Option<PathBuf>,
}

pub fn run(
    a: &CityArgs,
    osm: &Path,
    command: Option<String>,
    seed: u64,
    out: &Path,
    headless: bool,
    mavlink: Option<String>,
) -> anyhow::Result<()> {
    let from = a
        .from
        .context("--osm needs --from LAT,LON (the take-off point)")?;
    let task = match (command, &a.ltl) {
        (Some(_), Some(_)) => anyhow::bail!("give a command or --ltl, not both"),
        (Some(c), None) => CityTask::Command(c),
        (None, Some(f)) => CityTask::Formula(f.clone()),
        (None, None) => anyhow::bail!("give a command (or --ltl 'FORMULA')"),
    };
    let region = match (a.center, a.half_size) {
        (Some(c), h) => Some(Region::square(c, h.unwrap_or(300.0))),
        (None, _) => None,
    };
    for (what, v) in [
        ("--cruise-alt", a.cruise_alt),
        ("--visit-distance", a.visit_distance),
    ] {
        anyhow::ensure!(
            v.is_finite() && v > 0.0,
            "{what} must be a positive number of metres, not {v}"
        );
    }
    if let Some(h) = a.half_size {
        anyhow::ensure!(
            h.is_finite() && h > 0.0,
            "--half-size must be a positive number of metres, not {h}"
        );
    }
    let outputs = Outputs::new([osm]);
    let fixed = ["trajectory.csv", "summary.json", "map.png", "flown.geojson"].map(|f| out.join(f));
    outputs.check_all(&fixed.each_ref().map(PathBuf::as_path))?;
    let street = StreetConfig {
        cruise_alt_m: a.cruise_alt,
        visit_distance_m: a.visit_distance,
        ..StreetConfig::default()
    };
    let req = CityFlyRequest {
        osm: osm.to_path_buf(),
        region,
        from,
        task,
        street,
        seed,
        progress: true,
        cache: CachePolicy::Use(
            a.cache_dir
                .clone()
                .unwrap_or_else(city::cache::default_cache_dir),
        ),
    };
    let ground = aerie_sim::verbs::grounding::outdoor().map_err(anyhow::Error::msg)?;
    let flight = match &mavlink {
        Some(address) => {
            let photos = if a.photos_unjudged {
                MavlinkPhotos::Kept
            } else {
                MavlinkPhotos::Judged
            };
            fly_city_mavlink(&req, &ground, address, photos)?
        }
        None => fly_city(
            &req,
            &ground,
            Some(&aerie_sim::verbs::fly_city::forward_camera),
        )?,
    };
    outputs.create_dir(out)?;
    write_outputs(&flight, out, &outputs).with_context(|| format!("writing {}", out.display()))?;
    let s = &flight.summary;
    println!("grounded: {}", s.formula);
    println!(
        "region: {:.5},{:.5} half-size {:.0} m, {} buildings; planned {:.0} m through {} waypoints at {} m",
        s.region_center[0],
        s.region_center[1],
        s.region_half_size_m,
        s.buildings,
        s.planned_length_m,
        s.planned_waypoints.len(),
        s.street.cruise_alt_m
    );
    for v in &s.landmarks_visited {
        println!("visited {} ({}) at t = {:.1} s", v.landmark, v.atom, v.t);
    }
    println!(
        "flew {:.0} m in {:.1} s; formula satisfied: {}; collisions: {}",
        s.distance_m,
        s.flight_time_s,
        s.formula_satisfied,
        s.collisions.len()
    );
    println!(
        "wrote {} (open map.png for the flight seen from above)",
        out.display()
    );
    println!("{}", s.result_line());
    #[cfg(feature = "window")]
    if let (false, Some(scene)) = (headless, &flight.scene) {
        let rows = flight
            .trajectory
            .iter()
            .map(|r| aerie_sim::verbs::fly::TrajectoryRow {
                t: r.t,
                x: r.x_m,
                y: r.y_m,
                z: r.z_m,
                roll: r.roll,
                pitch: r.pitch,
                yaw: r.yaw,
            })
            .collect();
        aerie_sim::window::replay_city(scene, &flight.pins, &s.formula, rows);
    }
    #[cfg(not(feature = "window"))]
    let _ = headless;
    if s.result.is_err() {
        std::process::exit(1);
    }
    Ok(())
}

/// `LAT,LON` in degrees (`fly --osm`, `sitl --osm` and `bench city` read points so).
pub fn parse_lat_lon(s: &str) -> Result<[f64; 2], String> {
    let bad = || format!("{s} is not a latitude,longitude");
    let (lat, lon) = s.split_once(',').ok_or_else(bad)?;
    let (lat, lon): (f64, f64) = (
        lat.trim().parse().map_err(|_| bad())?,
        lon.trim().parse().map_err(|_| bad())?,
    );
    if !(lat.abs() <= 90.0 && lon.abs() <= 180.0) {
        return Err(bad());
    }
    Ok([lat, lon])
}
