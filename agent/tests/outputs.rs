//! No verb of `aerie-agent` writes over one of its inputs: each output flag given an input's
//! path (or a link to it) is refused before anything is written, the input is left byte for
//! byte, and the old output flag names say the new ones. Also the outdoor plan's `map.png`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn agent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerie-agent"))
        .args(args)
        .output()
        .unwrap()
}

fn monaco() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/maps/monaco.osm.pbf")
}

/// A copy of the Monaco extract in a temporary folder, so a failure cannot harm the shipped one.
fn extract(dir: &tempfile::TempDir) -> PathBuf {
    let path = dir.path().join("monaco.osm.pbf");
    std::fs::copy(monaco(), &path).unwrap();
    path
}

/// Runs `args`, expects a refusal whose message contains `needle`, and checks that `input`
/// still holds `before`.
fn refused(args: &[&str], needle: &str, input: &Path, before: &[u8]) {
    let o = agent(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        std::fs::read(input).unwrap(),
        before,
        "{args:?} changed the input"
    );
}

const CASINO: [&str; 4] = ["--center", "43.7393,7.4279", "--half-size", "150"];

#[test]
fn landmarks_never_writes_over_the_extract() {
    let dir = tempfile::tempdir().unwrap();
    let osm = extract(&dir);
    let before = std::fs::read(&osm).unwrap();
    let (o, json) = (osm.to_str().unwrap(), dir.path().join("m.json"));
    let json = json.to_str().unwrap();
    let base = |extra: &[&str]| -> Vec<String> {
        ["landmarks", "--osm", o]
            .iter()
            .chain(&CASINO)
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let run = |extra: &[&str], needle: &str| {
        let args = base(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, needle, &osm, &before);
    };
    // The old bug: the buildings output given the extract's path.
    run(&["--out", json, "--buildings-out", o], "it is the input");
    run(&["--out", o], "it is the input");
    run(&["--out", json, "--geometry-out", o], "it is the input");
    // A hard link to the extract is the same file.
    let link = dir.path().join("link.osm.pbf");
    std::fs::hard_link(&osm, &link).unwrap();
    run(
        &["--out", json, "--buildings-out", link.to_str().unwrap()],
        "it is the input",
    );
    // Two outputs on one path would lose the first.
    run(&["--out", json, "--geometry-out", json], "two outputs");
    // The old flag names say the new ones.
    run(
        &["--out", json, "--buildings", "b.geojson"],
        "--buildings-out",
    );
    run(
        &["--out", json, "--geometry", "g.geojson"],
        "--geometry-out",
    );
    assert!(
        !dir.path().join("m.json").exists(),
        "nothing is written before the refusal"
    );
    let ok = base(&[
        "--out",
        json,
        "--buildings-out",
        dir.path().join("b.geojson").to_str().unwrap(),
    ]);
    let ok: Vec<&str> = ok.iter().map(String::as_str).collect();
    assert!(agent(&ok).status.success());
    assert!(dir.path().join("b.geojson").exists() && dir.path().join("m.geojson").exists());
}

const LTL: &str = "F ( Casino_de_Monte_Carlo ) & G ( ~ Café_de_Paris )";

fn plan(osm: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "plan",
        "--osm",
        osm.to_str().unwrap(),
        "--from",
        "43.7393,7.4279",
        "--ltl",
        LTL,
    ];
    args.extend(extra);
    agent(&args)
}

#[test]
fn plan_never_writes_over_the_extract() {
    let dir = tempfile::tempdir().unwrap();
    let osm = extract(&dir);
    let before = std::fs::read(&osm).unwrap();
    let o = osm.to_str().unwrap();
    let geo = dir.path().join("plan.geojson");
    let g = geo.to_str().unwrap();
    for extra in [
        vec!["--out", o],
        vec!["--out", g, "--plan-out", o],
        vec!["--out", g, "--map-out", o],
    ] {
        let mut args = vec!["plan", "--osm", o, "--from", "43.7393,7.4279", "--ltl", LTL];
        args.extend(&extra);
        refused(&args, "it is the input", &osm, &before);
    }
    assert!(!geo.exists());
}

#[test]
fn plan_draws_map_png_beside_the_geojson_with_the_path_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let geo = dir.path().join("plan.geojson");
    let o = plan(&monaco(), &["--out", geo.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("map.png"), "{out}");
    let png = image::open(dir.path().join("map.png")).unwrap().to_rgb8();
    assert_eq!(png.dimensions(), (1120, 900));
    let path_px = png
        .pixels()
        .filter(|p| p.0 == aerie_agent::outdoor::picture::PATH)
        .count();
    assert!(path_px > 50, "only {path_px} pixels of the path colour");
    // The avoided café is drawn in the avoided colour.
    let red = png.pixels().filter(|p| p.0 == [245, 150, 150]).count();
    assert!(red > 20, "only {red} pixels of the avoided colour");
}
