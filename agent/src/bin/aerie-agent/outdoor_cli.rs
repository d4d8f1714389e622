//! Outdoor map and planning verbs: `landmarks`, `plan`, `bench plan`, `bench ingest`.

use aerie_agent::io::Outputs;
use aerie_agent::ltl;
use aerie_agent::ltl::avoided_atoms;
use aerie_agent::outdoor::map::{self, LoadOptions, Region};
use aerie_agent::outdoor::picture::{self as outdoor_picture, OutdoorPlanView};
use aerie_agent::outdoor::planner::{self, PartitionConfig, PartitionKind, Planner, Scene};
use aerie_agent::picture::Canvas;
use anyhow::{bail, Context, Result};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod bench;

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

/// Pretty JSON for what people read (name -> tags), compact for bulky geometry; written
/// atomically and never over an input.
fn write_json(
    outputs: &Outputs,
    path: &Path,
    value: &impl serde::Serialize,
    pretty: bool,
) -> Result<()> {
    let text = if pretty {
        serde_json::to_string_pretty(value)?
    } else {
        serde_json::to_string(value)?
    };
    Ok(outputs.write(path, (text + "\n").as_bytes())?)
}

/// An output flag's old name, kept only to say the new one (it once wrote over the extract
/// when given the input's path).
fn renamed(old: &str, new: &str) -> anyhow::Error {
    anyhow::anyhow!("--{old} was renamed --{new} (it names a file to write)")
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
    geometry_out: Option<PathBuf>,
    /// Also write building footprints and heights (GeoJSON) here.
    #[arg(long)]
    buildings_out: Option<PathBuf>,
    /// Old name of --geometry-out.
    #[arg(long, hide = true)]
    geometry: Option<PathBuf>,
    /// Old name of --buildings-out.
    #[arg(long, hide = true)]
    buildings: Option<PathBuf>,
}

pub fn landmarks(args: &LandmarksArgs) -> Result<()> {
    if args.geometry.is_some() {
        return Err(renamed("geometry", "geometry-out"));
    }
    if args.buildings.is_some() {
        return Err(renamed("buildings", "buildings-out"));
    }
    let geometry = args
        .geometry_out
        .clone()
        .unwrap_or_else(|| args.out.with_extension("geojson"));
    let outputs = Outputs::new([&args.region.osm]);
    let mut all = vec![args.out.as_path(), geometry.as_path()];
    all.extend(args.buildings_out.as_deref());
    outputs.check_all(&all)?;
    let city = args.region.load()?;
    let names = map::export::name_to_tags(&city);
    write_json(&outputs, &args.out, &names, true)?;
    write_json(
        &outputs,
        &geometry,
        &map::export::landmarks_geojson(&city),
        false,
    )?;
    if let Some(b) = &args.buildings_out {
        write_json(&outputs, b, &map::export::buildings_geojson(&city), false)?;
    }
    outln!(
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
pub struct BenchPlanArgs {
    /// Folder of the shared OSM extracts (missing files are skipped); default: $AERIE_OSM_DIR,
    /// else `../shared/data/osm` beside the repository.
    #[arg(long)]
    osm_dir: Option<PathBuf>,
    /// Repetitions per figure (the median is printed).
    #[arg(long, default_value_t = 5)]
    runs: usize,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PartitionArg {
    Voronoi,
    Grid,
}

#[derive(clap::Args)]
pub struct PlanArgs {
    /// OSM extract (.osm.pbf or .osm XML).
    #[arg(long)]
    osm: PathBuf,
    /// The task, infix (`F ( a & F ( b ) )`) or prefix (`F & a F b`); atoms are landmark
    /// names, case ignored, spaces written as `_`.
    #[arg(long, allow_hyphen_values = true)]
    ltl: String,
    /// Take-off point `LAT,LON`; default: the region's centre.
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    from: Option<[f64; 2]>,
    /// Centre of the square planned over; default: --from, else the whole file.
    #[arg(long, value_parser = parse_lat_lon, allow_hyphen_values = true)]
    center: Option<[f64; 2]>,
    /// Half the side of the square, metres (the landmark-resolution study planned over a 300 m square).
    #[arg(long, default_value_t = 150.0)]
    half_size: f64,
    /// Cells: seeded Voronoi cells of the free region, or the landmark-resolution study's uniform grid.
    #[arg(long, value_enum, default_value = "voronoi")]
    partition: PartitionArg,
    /// Grid side, or mean spacing of Voronoi sites, metres.
    #[arg(long, default_value_t = 10.0)]
    cell_size: f64,
    /// Seed of the Voronoi sites.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Cruise altitude above the take-off point, metres.
    #[arg(long, default_value_t = 30.0)]
    alt: f64,
    /// GeoJSON output: the flight and the landmarks visited.
    #[arg(long)]
    out: PathBuf,
    /// Also write the `Plan` (WGS84 waypoints) as JSON here.
    #[arg(long)]
    plan_out: Option<PathBuf>,
    /// The plan drawn from above (PNG); default: `map.png` beside --out.
    #[arg(long)]
    map_out: Option<PathBuf>,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

pub fn plan(args: &PlanArgs) -> Result<()> {
    let map_png = args
        .map_out
        .clone()
        .unwrap_or_else(|| args.out.with_file_name("map.png"));
    let outputs = Outputs::new([&args.osm]);
    let mut all = vec![args.out.as_path(), map_png.as_path()];
    all.extend(args.plan_out.as_deref());
    outputs.check_all(&all)?;
    let formula = ltl::parse(&args.ltl).with_context(|| {
        // Echo a long formula only in part: the error says what is wrong with the rest.
        let shown: String = args.ltl.chars().take(80).collect();
        let more = if shown.len() < args.ltl.len() {
            "..."
        } else {
            ""
        };
        format!("reading --ltl {shown:?}{more}")
    })?;
    let opts = LoadOptions {
        region: args
            .center
            .or(args.from)
            .map(|c| Region::square(c, args.half_size)),
        ..Default::default()
    };
    let t = Instant::now();
    let city = map::load(&args.osm, &opts)?;
    let load_ms = ms(t.elapsed());
    let cfg = PartitionConfig {
        kind: match args.partition {
            PartitionArg::Voronoi => PartitionKind::Voronoi,
            PartitionArg::Grid => PartitionKind::Grid,
        },
        cell_size_m: args.cell_size,
        seed: args.seed,
        ..Default::default()
    };
    let t = Instant::now();
    let planner = Planner::new(Scene::from_city(&city), &cfg).context(
        "partitioning the map (for a large file, plan over a --center square or use a larger --cell-size)",
    )?;
    let build_ms = ms(t.elapsed());
    let start = args.from.map_or([0.0, 0.0], |p| city.frame.to_en(p));
    let t = Instant::now();
    let result = match planner.plan(&formula, start) {
        Err(planner::PlanError::UnknownLandmark(unknown)) if opts.region.is_some() => {
            return Err(outside_region(args, &formula, &opts, unknown));
        }
        r => r?,
    };
    let plan_ms = ms(t.elapsed());
    let plan = result.to_wgs84_plan(&city.frame, args.alt);
    let name = match args.partition {
        PartitionArg::Voronoi => "voronoi",
        PartitionArg::Grid => "grid",
    };
    write_json(
        &outputs,
        &args.out,
        &planner::geojson::plan_geojson(&city, &result, &plan, name),
        false,
    )?;
    if let Some(p) = &args.plan_out {
        write_json(&outputs, p, &plan, true)?;
    }
    plan_picture(&planner, &city, &result).save_png(&map_png, &outputs)?;
    outln!("formula: {}", result.formula);
    if result.planned != result.formula {
        outln!("planned as: {} (avoiding all the way)", result.planned);
    }
    for (atom, hits) in &result.visited {
        outln!("  {atom}: {} landmark(s) reached", hits.len());
    }
    outln!("path_length_m: {:.1}", result.length_m);
    outln!("waypoints: {}", plan.steps.len());
    if let Some(w) = result.loop_waypoint {
        outln!("patrol: the last waypoint is waypoint {w} again; repeat from there");
    }
    outln!(
        "cells: {} ({name}), automaton states: {}, product states settled: {}",
        planner.graph.cells.len(),
        result.automaton_states,
        result.settled
    );
    outln!("load_ms: {load_ms:.1}  partition_ms: {build_ms:.1}  planning_ms: {plan_ms:.3}");
    outln!("wrote {} and {}", args.out.display(), map_png.display());
    Ok(())
}

/// Why an atom is unknown in the region: if the whole file has it, it lies outside the
/// square, and the error says the `--half-size` that would hold it; otherwise the unknown
/// landmark as it was.
fn outside_region(
    args: &PlanArgs,
    formula: &ltl::Formula,
    opts: &LoadOptions,
    unknown: planner::UnknownLandmark,
) -> anyhow::Error {
    let region = opts.region.expect("a region was asked for");
    let Ok(whole) = map::load(&args.osm, &LoadOptions::default()) else {
        return unknown.into();
    };
    let scene = Scene::from_city(&whole);
    let names = planner::NameIndex::new(&scene);
    let centre = whole.frame.to_en(region.center);
    let mut outside = Vec::new();
    let mut needed = region.half_size_m;
    for atom in formula.atoms() {
        let Ok(found) = names.resolve(&atom) else {
            continue;
        };
        for &i in found {
            let l = &scene.landmarks[i];
            let points: Vec<[f64; 2]> = match &l.shape {
                planner::Shape::Point(p) => vec![*p],
                planner::Shape::Line(ps) => ps.clone(),
                planner::Shape::Area(rings) => rings.iter().flatten().copied().collect(),
            };
            let reach = points
                .iter()
                .map(|p| (p[0] - centre[0]).abs().max((p[1] - centre[1]).abs()))
                .fold(0.0, f64::max);
            if reach > region.half_size_m {
                needed = needed.max(reach);
                outside.push(l.name.clone());
            }
        }
    }
    if outside.is_empty() {
        return unknown.into();
    }
    outside.dedup();
    anyhow::anyhow!(
        "{} {} in {} but outside the {} m square around {:?}; --half-size {:.0} would hold it",
        outside.join(", "),
        if outside.len() == 1 { "is" } else { "are" },
        args.osm.display(),
        2.0 * region.half_size_m,
        region.center,
        (needed + 20.0).ceil()
    )
}

/// The plan seen from above: the landmarks the formula avoids in red, those it visits in
/// green, the path in magenta.
fn plan_picture(planner: &Planner, city: &map::CityMap, result: &planner::OutdoorPlan) -> Canvas {
    let avoided_atoms: Vec<String> = avoided_atoms(&result.formula).into_iter().collect();
    let avoided: BTreeSet<usize> = planner
        .ground(&avoided_atoms)
        .map(|ls| ls.into_iter().flatten().collect())
        .unwrap_or_default();
    let visited: BTreeSet<usize> = result
        .visited
        .values()
        .flat_map(|hits| hits.iter().map(|&(l, _)| l))
        .collect();
    let path: Vec<[f64; 2]> = result.waypoints_en.iter().map(|p| [p[0], p[1]]).collect();
    outdoor_picture::draw(&OutdoorPlanView {
        city,
        path_en: &path,
        flown_en: &[],
        avoided: &avoided,
        visited: &visited,
        title: &result.formula.to_string(),
    })
}

/// `--osm-dir`, else `$AERIE_OSM_DIR`, else `shared/data/osm` beside the repository whose
/// assets this binary found.
fn osm_dir(args: &BenchPlanArgs) -> Result<PathBuf> {
    if let Some(d) = args
        .osm_dir
        .clone()
        .or_else(|| std::env::var_os("AERIE_OSM_DIR").map(PathBuf::from))
    {
        return Ok(d);
    }
    let assets = aerie_agent::assets::assets_dir()?;
    Ok(assets.join("../../shared/data/osm"))
}

pub fn bench(args: &BenchPlanArgs) -> Result<()> {
    if args.runs == 0 {
        bail!("--runs must be at least 1");
    }
    bench::run(&osm_dir(args)?, args.runs)
}

/// `bench ingest`: the ingest figures of `bench plan` alone.
pub fn bench_ingest(args: &BenchPlanArgs) -> Result<()> {
    if args.runs == 0 {
        bail!("--runs must be at least 1");
    }
    bench::run_ingest(&osm_dir(args)?, args.runs)
}
