//! Outdoor map and planning verbs: `landmarks`, `plan`, `bench plan`. (Issue 4.)

use aerie_agent::map::{self, LoadOptions, Region};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// `LAT,LON` in degrees.
fn parse_lat_lon(s: &str) -> Result<[f64; 2], String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("{s:?} is not LAT,LON"))?;
    let lat: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("latitude {a:?} is not a number"))?;
    let lon: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("longitude {b:?} is not a number"))?;
    if !(-90.0..=90.0).contains(&lat) || !(-180.0..=180.0).contains(&lon) {
        return Err(format!("{lat},{lon} is not a latitude,longitude"));
    }
    Ok([lat, lon])
}

#[derive(clap::Args)]
pub struct RegionArgs {
    /// OSM extract (.osm.pbf or .osm XML).
    #[arg(long)]
    osm: PathBuf,
    /// Centre of the square region, `LAT,LON`; without it the whole file is used.
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    center: Option<[f64; 2]>,
    /// Half the side of the square region, metres.
    #[arg(long, default_value_t = 150.0)]
    half_size: f64,
}

impl RegionArgs {
    fn load(&self) -> Result<map::CityMap> {
        let opts = LoadOptions {
            region: self.center.map(|c| Region::square(c, self.half_size)),
            ..Default::default()
        };
        Ok(map::load(&self.osm, &opts)?)
    }
}

/// Pretty JSON for what people read (name -> tags), compact for bulky geometry.
fn write_json(path: &Path, value: &impl serde::Serialize, pretty: bool) -> Result<()> {
    let text = if pretty {
        serde_json::to_string_pretty(value)?
    } else {
        serde_json::to_string(value)?
    };
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

#[derive(clap::Args)]
pub struct LandmarksArgs {
    #[command(flatten)]
    region: RegionArgs,
    /// Where to write the name -> tags JSON object.
    #[arg(long)]
    out: PathBuf,
    /// GeoJSON of every landmark's geometry; default: beside --out as `<stem>.geojson`.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Also write building footprints and heights (GeoJSON) here.
    #[arg(long)]
    buildings: Option<PathBuf>,
}

pub fn landmarks(args: &LandmarksArgs) -> Result<()> {
    let city = args.region.load()?;
    let names = map::export::name_to_tags(&city);
    write_json(&args.out, &names, true)?;
    let geometry = args
        .geometry
        .clone()
        .unwrap_or_else(|| args.out.with_extension("geojson"));
    write_json(&geometry, &map::export::landmarks_geojson(&city), false)?;
    if let Some(b) = &args.buildings {
        write_json(b, &map::export::buildings_geojson(&city), false)?;
    }
    println!(
        "{} landmarks ({} distinct names), {} buildings -> {} and {}",
        city.landmarks.len(),
        names.len(),
        city.buildings.len(),
        args.out.display(),
        geometry.display()
    );
    Ok(())
}

#[derive(clap::Args)]
pub struct PlanArgs {}

#[derive(clap::Args)]
pub struct BenchPlanArgs {}

pub fn plan(_args: &PlanArgs) -> Result<()> {
    bail!("`plan` is not built yet")
}

pub fn bench(_args: &BenchPlanArgs) -> Result<()> {
    bail!("`bench plan` is not built yet")
}
