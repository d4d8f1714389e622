//! `bench plan`: planning and ingest speed on the shared extracts. Figures are printed, never
//! asserted; every task is seeded, so reruns time the same work.

use aerie_agent::ltl::{self, Formula};
use aerie_agent::outdoor::map::{self, CityMap, LoadOptions, OsmData, Region};
use aerie_agent::outdoor::planner::{self, PartitionConfig, PartitionKind, Planner, Scene};
use anyhow::Result;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// The shared extracts and a centre of interest in each (as in `assets/maps/SOURCES.md`).
const EXTRACTS: &[(&str, [f64; 2])] = &[
    ("manhattan-midtown.osm.pbf", [40.7484, -73.9857]),
    ("sf-downtown.osm.pbf", [37.7880, -122.4075]),
    ("providence-college-hill.osm", [41.8268, -71.4025]),
    ("porto-centre.osm.pbf", [41.1456, -8.6146]),
    ("monaco.osm.pbf", [43.7393, 7.4279]),
    ("baltimore-downtown.osm.pbf", [39.2860, -76.6050]),
];

fn median_ms(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let v = f();
    (v, t.elapsed().as_secs_f64() * 1e3)
}

/// Wall time of one `osmium fileinfo -e FILE` (or, with no file, `osmium --version`: what
/// starting the process costs), if osmium is installed and succeeds.
fn osmium_once_ms(path: Option<&Path>) -> Option<f64> {
    let args: Vec<&std::ffi::OsStr> = match path {
        Some(p) => vec!["fileinfo".as_ref(), "-e".as_ref(), p.as_os_str()],
        None => vec!["--version".as_ref()],
    };
    let (status, ms) = time_ms(|| {
        Command::new("osmium")
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
    });
    status.ok()?.success().then_some(ms)
}

fn min_ms(xs: &[f64]) -> f64 {
    xs.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Landmarks whose name is unique in the scene (so an atom means one place), by centroid.
fn unique_landmarks(scene: &Scene) -> Vec<(String, [f64; 2])> {
    let mut by_name: BTreeMap<String, Vec<[f64; 2]>> = BTreeMap::new();
    for l in &scene.landmarks {
        let pts: Vec<[f64; 2]> = match &l.shape {
            planner::Shape::Point(p) => vec![*p],
            planner::Shape::Line(v) => v.clone(),
            planner::Shape::Area(rings) => rings.iter().flatten().copied().collect(),
        };
        let n = pts.len() as f64;
        let c = pts
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
        by_name
            .entry(aerie_agent::text::atom_name(&l.name))
            .or_default()
            .push(c);
    }
    let [lo, hi] = scene.bounds;
    by_name
        .into_iter()
        .filter(|(_, cs)| cs.len() == 1)
        .map(|(n, cs)| (n, cs[0]))
        .filter(|(_, c)| c[0] > lo[0] && c[0] < hi[0] && c[1] > lo[1] && c[1] < hi[1])
        .collect()
}

/// Median planning time of `f` from `start` over `runs` runs; `None` if it has no plan.
fn plan_ms(planner: &Planner, f: &Formula, start: [f64; 2], runs: usize) -> Option<(f64, f64)> {
    let mut times = Vec::new();
    let mut length = 0.0;
    for _ in 0..runs {
        let (r, ms) = time_ms(|| planner.plan(f, start));
        length = r.ok()?.length_m;
        times.push(ms);
    }
    Some((median_ms(times), length))
}

struct ShapeStats {
    /// Planning times of the tasks that have a plan; a refusal is not a planning time.
    times_ms: Vec<f64>,
    no_plan: usize,
}

/// Seeded random tasks of the three task shapes over the scene's unique landmarks.
fn three_shapes(
    planner: &Planner,
    seed: u64,
    per_shape: usize,
    runs: usize,
) -> BTreeMap<&'static str, ShapeStats> {
    let lms = unique_landmarks(&planner.scene);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = BTreeMap::new();
    if lms.len() < 2 {
        return out;
    }
    for (shape, text) in [
        ("F_a", "F a"),
        ("F_a_F_b", "F & a F b"),
        ("F_a_not_b", "F & a ! b"),
    ] {
        let mut stats = ShapeStats {
            times_ms: Vec::new(),
            no_plan: 0,
        };
        for _ in 0..per_shape {
            let a = &lms[rng.random_range(0..lms.len())].0;
            let b = loop {
                let b = &lms[rng.random_range(0..lms.len())].0;
                if b != a {
                    break b;
                }
            };
            let f = ltl::parse_prefix(text)
                .expect("fixed pattern")
                .map_atoms(&mut |x| if x == "a" { a.clone() } else { b.clone() });
            // The median of a few runs, so one preempted run on a busy machine is not the
            // figure; the seeded tasks do the same work each run.
            match plan_ms(planner, &f, [0.0, 0.0], runs) {
                Some((ms, _)) => stats.times_ms.push(ms),
                None => stats.no_plan += 1,
            }
        }
        out.insert(shape, stats);
    }
    out
}

/// Prints one shape's figures (over the tasks that have a plan); returns the slowest.
fn report(label: &str, s: &ShapeStats) -> f64 {
    if s.times_ms.is_empty() {
        outln!("{label}: no task has a plan ({} without plan)", s.no_plan);
        return 0.0;
    }
    let max = s.times_ms.iter().copied().fold(0.0, f64::max);
    outln!(
        "{label}: median_ms {:.3}  max_ms {max:.3}  (over {} planned tasks; {} without plan, not timed)",
        median_ms(s.times_ms.clone()),
        s.times_ms.len(),
        s.no_plan
    );
    max
}

fn config(kind: PartitionKind) -> PartitionConfig {
    PartitionConfig {
        kind,
        ..Default::default()
    }
}

fn region(city: &CityMap) -> String {
    let b = city.bounds_en;
    format!("{:.0} x {:.0} m", b[1][0] - b[0][0], b[1][1] - b[0][1])
}

/// Reads `path` `runs` times, ours (all tags, and only the tags a map needs) and osmium's
/// interleaved run by run so that all of them see the same machine load; prints the figures
/// and returns the extract.
fn ingest(path: &Path, file: &str, runs: usize) -> Result<OsmData> {
    let interest = map::tag_interest(&LoadOptions::default().filter);
    let (mut ours, mut lean, mut theirs, mut start) = (vec![], vec![], vec![], vec![]);
    let mut osmpbf = vec![];
    let mut osm = None;
    for _ in 0..runs {
        let (r, ms) = time_ms(|| map::read_osm(path));
        osm = Some(r?);
        ours.push(ms);
        lean.push(time_ms(|| map::read_osm_with(path, &interest)).1);
        theirs.extend(osmium_once_ms(Some(path)));
        start.extend(osmium_once_ms(None));
        osmpbf.extend(osmpbf_baseline::decode_ms(path)?);
    }
    let (o, l) = (median_ms(ours), median_ms(lean.clone()));
    osmpbf_baseline::report(file, &osmpbf, o, runs);
    if theirs.len() == runs && start.len() == runs {
        let (t, s) = (median_ms(theirs.clone()), median_ms(start));
        // osmium runs as a process; ours is timed in-process. `osmium --version` measures
        // what starting the process costs, so the last ratio compares reading work alone.
        outln!(
            "[{file}] ingest_ms: {o:.1} (map tags only: {l:.1})  osmium_fileinfo_e_ms: {t:.1} \
             (start-up {s:.1})  osmium/ours: {:.2} (map tags only: {:.2}; best runs {:.2}; \
             start-up taken off {:.2})",
            t / o,
            t / l,
            min_ms(&theirs) / min_ms(&lean),
            (t - s) / o
        );
    } else {
        outln!("[{file}] ingest_ms: {o:.1} (map tags only: {l:.1})  (osmium not installed)");
    }
    Ok(osm.expect("runs >= 1"))
}

/// The reader ours replaced, timed on the same files in the same runs: `osmpbf` decoding every
/// element and its tags (in parallel, as ours does), which is less work than ours (no
/// `OsmData` is built). Only in a build with the `osmpbf-baseline` feature, since the binary
/// otherwise does not link osmpbf (it is the tests' oracle).
mod osmpbf_baseline {
    use super::median_ms;
    use std::path::Path;

    #[cfg(feature = "osmpbf-baseline")]
    pub fn decode_ms(path: &Path) -> anyhow::Result<Option<f64>> {
        use super::time_ms;
        use osmpbf::{Element, ElementReader};
        if !path.to_string_lossy().ends_with(".pbf") {
            return Ok(None);
        }
        let (count, ms) = time_ms(|| {
            ElementReader::from_path(path)?.par_map_reduce(
                |e| match e {
                    Element::Node(n) => 1 + n.tags().count(),
                    Element::DenseNode(n) => 1 + n.tags().count(),
                    Element::Way(w) => 1 + w.tags().count() + w.refs().count(),
                    Element::Relation(r) => 1 + r.tags().count() + r.members().count(),
                },
                || 0usize,
                |a, b| a + b,
            )
        });
        std::hint::black_box(count?);
        Ok(Some(ms))
    }

    #[cfg(not(feature = "osmpbf-baseline"))]
    pub fn decode_ms(_: &Path) -> anyhow::Result<Option<f64>> {
        Ok(None)
    }

    pub fn report(file: &str, times: &[f64], ours_ms: f64, runs: usize) {
        if times.len() == runs {
            let t = median_ms(times.to_vec());
            outln!(
                "[{file}] osmpbf_decode_ms: {t:.1}  ours/osmpbf: {:.2} (ours also builds the OsmData)",
                ours_ms / t
            );
        } else if !cfg!(feature = "osmpbf-baseline") && file.ends_with(".pbf") {
            outln!("[{file}] osmpbf baseline: build with `--features osmpbf-baseline`");
        }
    }
}

/// `bench ingest`: only the ingest figures, for every extract.
pub fn run_ingest(osm_dir: &Path, runs: usize) -> Result<()> {
    outln!(
        "# bench ingest (osm dir {}), medians of {runs} runs",
        osm_dir.display()
    );
    for (file, _) in EXTRACTS {
        let path = osm_dir.join(file);
        if path.exists() {
            ingest(&path, file, runs)?;
        } else {
            outln!("[{file}] skipped: not found");
        }
    }
    Ok(())
}

pub fn run(osm_dir: &Path, runs: usize) -> Result<()> {
    outln!(
        "# bench plan (osm dir {}), medians of {runs} runs",
        osm_dir.display()
    );
    let mut worst: BTreeMap<&str, f64> = BTreeMap::new();
    let mut bump = |key: &'static str, v: f64| {
        let e = worst.entry(key).or_insert(0.0);
        *e = e.max(v);
    };
    for (file, centre) in EXTRACTS {
        let path: PathBuf = osm_dir.join(file);
        if !path.exists() {
            outln!("[{file}] skipped: not found");
            continue;
        }
        let osm = ingest(&path, file, runs)?;
        let opts = |half: f64| LoadOptions {
            region: Some(Region::square(*centre, half)),
            ..Default::default()
        };
        // The landmark-resolution study's 300 m square.
        let city = CityMap::from_osm(&osm, &opts(150.0))?;
        let scene = Scene::from_city(&city);
        let lms = unique_landmarks(&scene);
        for kind in [PartitionKind::Voronoi, PartitionKind::Grid] {
            let name = if kind == PartitionKind::Voronoi {
                "voronoi"
            } else {
                "grid"
            };
            let (planner, build_ms) = time_ms(|| Planner::new(scene.clone(), &config(kind)));
            let planner = planner?;
            outln!(
                "[{file}] {name} 300m ({}): {} cells, partition_ms: {build_ms:.1}",
                region(&city),
                planner.graph.cells.len()
            );
            // The landmark pair nearest 48 m apart that has a plan.
            let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
            for i in 0..lms.len() {
                for j in 0..lms.len() {
                    if i != j {
                        let d = aerie_agent::geom::dist(lms[i].1, lms[j].1);
                        pairs.push(((d - 48.0).abs(), i, j));
                    }
                }
            }
            pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
            let found = pairs.iter().take(50).find_map(|&(_, i, j)| {
                let f = Formula::Finally(Box::new(Formula::atom(lms[j].0.clone())));
                plan_ms(&planner, &f, lms[i].1, runs.max(20)).map(|r| (i, j, r))
            });
            match found {
                Some((i, j, (ms, len))) => {
                    outln!(
                        "[{file}] {name}_48m_ms: {ms:.3}  ({} -> {}, {:.0} m apart, path {len:.0} m)",
                        lms[i].0,
                        lms[j].0,
                        aerie_agent::geom::dist(lms[i].1, lms[j].1)
                    );
                    bump(
                        if name == "voronoi" {
                            "voronoi_48m_ms"
                        } else {
                            "grid_48m_ms"
                        },
                        ms,
                    );
                }
                None => outln!("[{file}] {name}_48m: no landmark pair with a plan"),
            }
            for (shape, s) in three_shapes(&planner, 7, 20, runs) {
                bump(
                    "three_shape_300m_max_ms",
                    report(&format!("[{file}] {name} 300m {shape}"), &s),
                );
            }
        }
        // A 2 km square (or what the extract holds of it).
        let city = CityMap::from_osm(&osm, &opts(1000.0))?;
        let (planner, build_ms) =
            time_ms(|| Planner::new(Scene::from_city(&city), &config(PartitionKind::Voronoi)));
        let planner = planner?;
        outln!(
            "[{file}] voronoi 2km ({}): {} cells, {} landmarks, partition_ms: {build_ms:.1}",
            region(&city),
            planner.graph.cells.len(),
            city.landmarks.len()
        );
        bump("partition_2km_ms", build_ms);
        for (shape, s) in three_shapes(&planner, 11, 5, runs.min(3)) {
            bump(
                "three_shape_2km_max_ms",
                report(&format!("[{file}] voronoi 2km {shape}"), &s),
            );
        }
    }
    outln!("# worst over the extracts");
    for (k, v) in worst {
        outln!("{k}: {v:.3}");
    }
    Ok(())
}
