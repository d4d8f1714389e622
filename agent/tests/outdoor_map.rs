//! OSM ingest, landmark export and the `landmarks` / `plan` verbs, on the shipped Monaco
//! extract and on small XML files written here.

use aerie_agent::outdoor::map::{self, export, Geometry, LoadOptions, MapError, OsmKind, Region};
use std::path::{Path, PathBuf};
use std::process::Command;

fn monaco() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/maps/monaco.osm.pbf")
}

/// Around the Casino de Monte-Carlo, the landmark-resolution study's 300 m square.
fn casino_square() -> LoadOptions {
    LoadOptions {
        region: Some(Region::square([43.7393, 7.4279], 150.0)),
        ..Default::default()
    }
}

const EXCLUDED: [&str; 5] = ["highway", "railway", "place", "boundary", "waterway"];

#[test]
fn pbf_landmarks_follow_the_default_filter() {
    let city = map::load(&monaco(), &casino_square()).unwrap();
    assert!(
        city.landmarks.len() > 20,
        "{} landmarks",
        city.landmarks.len()
    );
    for l in &city.landmarks {
        assert_eq!(l.tags.get("name"), Some(&l.name));
        for k in EXCLUDED {
            assert!(!l.tags.contains_key(k), "{} has {k}", l.name);
        }
    }
    for kind in [OsmKind::Node, OsmKind::Way] {
        assert!(
            city.landmarks.iter().any(|l| l.kind == kind),
            "no {kind:?} landmarks"
        );
    }
    assert!(city
        .buildings
        .iter()
        .all(|b| b.height_m > 0.0 && !b.footprint.is_empty()));
    // Everything kept reaches into the square (its box overlaps it).
    let h = 150.0 + 1e-6;
    for l in &city.landmarks {
        let en: Vec<[f64; 2]> = l.geometry.vertices().map(|p| city.frame.to_en(p)).collect();
        let lo = en
            .iter()
            .fold([f64::MAX; 2], |a, p| [a[0].min(p[0]), a[1].min(p[1])]);
        let hi = en
            .iter()
            .fold([f64::MIN; 2], |a, p| [a[0].max(p[0]), a[1].max(p[1])]);
        let overlaps = lo[0] <= h && hi[0] >= -h && lo[1] <= h && hi[1] >= -h;
        assert!(overlaps, "{} lies outside the square", l.name);
    }
}

#[test]
fn name_to_tags_has_every_name_once_with_its_tags() {
    let city = map::load(&monaco(), &casino_square()).unwrap();
    let names = export::name_to_tags(&city);
    let distinct: std::collections::BTreeSet<&String> =
        city.landmarks.iter().map(|l| &l.name).collect();
    assert_eq!(names.len(), distinct.len());
    for (name, tags) in &names {
        assert_eq!(tags.get("name"), Some(name));
    }
    let geo = export::landmarks_geojson(&city);
    assert_eq!(
        geo["features"].as_array().unwrap().len(),
        city.landmarks.len()
    );
}

#[test]
fn whole_file_and_region_agree_on_what_is_inside() {
    let whole = map::load(&monaco(), &LoadOptions::default()).unwrap();
    let part = map::load(&monaco(), &casino_square()).unwrap();
    assert!(whole.landmarks.len() > part.landmarks.len());
    for l in &part.landmarks {
        assert!(whole
            .landmarks
            .iter()
            .any(|w| w.kind == l.kind && w.osm_id == l.osm_id));
    }
}

const SMALL_OSM: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6" generator="test">
 <node id="1" lat="41.8260" lon="-71.4030"><tag k="name" v="Taipan Bakery"/><tag k="shop" v="bakery"/></node>
 <node id="2" lat="41.8261" lon="-71.4030"/>
 <node id="3" lat="41.8261" lon="-71.4028"/>
 <node id="4" lat="41.8260" lon="-71.4028"/>
 <node id="5" lat="41.8262" lon="-71.4031"/>
 <node id="6" lat="41.8262" lon="-71.4027"/>
 <way id="10"><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="2"/>
  <tag k="building" v="yes"/><tag k="building:levels" v="4"/><tag k="name" v="Hall &amp; Tower"/></way>
 <way id="11"><nd ref="5"/><nd ref="6"/><tag k="highway" v="residential"/><tag k="name" v="Thayer Street"/></way>
 <way id="12"><nd ref="3"/><nd ref="6"/><nd ref="5"/></way>
 <way id="13"><nd ref="5"/><nd ref="3"/></way>
 <relation id="20"><member type="way" ref="12" role="outer"/><member type="way" ref="13" role="outer"/>
  <tag k="type" v="multipolygon"/><tag k="name" v="Quiet Garden"/><tag k="leisure" v="garden"/><tag k="height" v="7 m"/><tag k="building" v="roof"/></relation>
</osm>
"#;

fn write_tmp(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn xml_nodes_ways_and_multipolygons() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_tmp(&dir, "small.osm", SMALL_OSM.as_bytes());
    let city = map::load(&path, &LoadOptions::default()).unwrap();
    let names: Vec<&str> = city.landmarks.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["Hall & Tower", "Quiet Garden", "Taipan Bakery"]);
    assert!(matches!(city.landmarks[2].geometry, Geometry::Point(_)));
    match &city.landmarks[1].geometry {
        Geometry::Polygons(polygons) => assert_eq!(polygons[0].outer.len(), 3),
        g => panic!("garden should be a polygon, is {g:?}"),
    }
    let heights: Vec<(i64, f64)> = city
        .buildings
        .iter()
        .map(|b| (b.osm_id, b.height_m))
        .collect();
    assert_eq!(heights, [(10, 12.0), (20, 7.0)]);
}

#[test]
fn truncated_and_broken_files_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cut = &SMALL_OSM[..SMALL_OSM.len() / 2];
    let xml = write_tmp(&dir, "cut.osm", cut.as_bytes());
    let err = map::read_osm(&xml).unwrap_err();
    assert!(
        matches!(&err, MapError::Malformed { path, .. } if path == &xml),
        "{err}"
    );
    assert!(
        err.to_string().contains("cut.osm") && err.to_string().contains("truncated"),
        "{err}"
    );

    let pbf_bytes = std::fs::read(monaco()).unwrap();
    let pbf = write_tmp(&dir, "cut.osm.pbf", &pbf_bytes[..pbf_bytes.len() / 2]);
    let err = map::read_osm(&pbf).unwrap_err();
    assert!(err.to_string().contains("cut.osm.pbf"), "{err}");

    let junk = write_tmp(&dir, "junk.osm.pbf", b"this is not a protobuf file at all");
    assert!(map::read_osm(&junk)
        .unwrap_err()
        .to_string()
        .contains("junk.osm.pbf"));

    let missing = dir.path().join("missing.osm");
    assert!(matches!(map::read_osm(&missing), Err(MapError::Io { .. })));

    let bad_number = SMALL_OSM.replace(r#"lat="41.8260""#, r#"lat="north""#);
    let bad = write_tmp(&dir, "bad.osm", bad_number.as_bytes());
    let err = map::read_osm(&bad).unwrap_err().to_string();
    assert!(err.contains("bad.osm") && err.contains("north"), "{err}");
}

fn agent(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aerie-agent"))
        .args(args)
        .output()
        .unwrap()
}

fn plan_at_the_casino(osm: &Path, ltl: &str, out: &Path) -> std::process::Output {
    agent(&[
        "plan",
        "--osm",
        osm.to_str().unwrap(),
        "--from",
        "43.7393,7.4279",
        "--ltl",
        ltl,
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn landmarks_and_plan_verbs_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let osm = monaco();
    let out = dir.path().join("monaco.json");
    let o = agent(&[
        "landmarks",
        "--osm",
        osm.to_str().unwrap(),
        "--center",
        "43.7393,7.4279",
        "--half-size",
        "150",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(names
        .values()
        .all(|t| t.is_object() && t["name"].is_string()));
    assert!(dir.path().join("monaco.geojson").exists());

    // Plan between names of the export (the first pair that has a plan), so the test holds
    // for whatever the extract contains.
    let usable: Vec<String> = names
        .keys()
        .filter(|k| {
            k.chars()
                .all(|c| c.is_alphanumeric() || " _'-.&@".contains(c))
        })
        .map(|k| k.replace(' ', "_"))
        .take(6)
        .collect();
    let geo = dir.path().join("plan.geojson");
    let planned = usable.windows(2).find_map(|w| {
        let ltl = format!("F ( {} & F ( {} ) )", w[0], w[1]);
        let o = plan_at_the_casino(&osm, &ltl, &geo);
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).into_owned())
    });
    let stdout = planned.expect("some pair of landmarks has a plan");
    assert!(
        stdout.contains("path_length_m:") && stdout.contains("planning_ms:"),
        "{stdout}"
    );
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geo).unwrap()).unwrap();
    let line = &g["features"][0]["geometry"];
    assert_eq!(line["type"], "LineString");
    assert!(line["coordinates"].as_array().unwrap().len() >= 2);

    let o = plan_at_the_casino(&osm, "F Casino_de_Monte_Carl", &geo);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("Casino_de_Monte_Carl") && err.contains("closest"),
        "{err}"
    );
}

#[test]
fn an_underground_station_is_a_landmark_but_no_solid_of_the_city() {
    // Mapped as Manhattan's 34th Street–Herald Square station is: a building polygon under
    // the street.
    let xml = SMALL_OSM.replace(
        r#" <way id="11">"#,
        r#" <way id="14"><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="2"/>
  <tag k="building" v="train_station"/><tag k="layer" v="-1"/><tag k="location" v="underground"/><tag k="name" v="Herald Station"/></way>
 <way id="15"><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="2"/>
  <tag k="building" v="yes"/><tag k="layer" v="-1"/><tag k="height" v="9"/></way>
 <way id="11">"#,
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write_tmp(&dir, "station.osm", xml.as_bytes());
    let city = map::load(&path, &LoadOptions::default()).unwrap();
    assert!(city.landmarks.iter().any(|l| l.name == "Herald Station"));
    let ids: Vec<i64> = city.buildings.iter().map(|b| b.osm_id).collect();
    // The station is gone; a building with a negative layer but a height (under an
    // overpass) stays.
    assert_eq!(ids, [10, 15, 20]);
}

#[test]
fn a_landmark_outside_the_planned_square_is_named_as_outside_with_the_half_size_to_hold_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan.geojson");
    // 100 m from the Fontvieille side: the casino is in the file, far outside the square.
    let o = agent(&[
        "plan",
        "--osm",
        monaco().to_str().unwrap(),
        "--from",
        "43.7310,7.4200",
        "--half-size",
        "100",
        "--ltl",
        "F ( Casino_de_Monte_Carlo )",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("Casino de Monte Carlo is in")
            && err.contains("outside the 200 m square")
            && err.contains("--half-size"),
        "{err}"
    );
    assert!(!out.exists(), "nothing is written");
    // And a name that is nowhere in the file is still unknown, with the closest names.
    let o = agent(&[
        "plan",
        "--osm",
        monaco().to_str().unwrap(),
        "--from",
        "43.7310,7.4200",
        "--ltl",
        "F ( Casino_de_Monte_Carlos )",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no landmark is called"), "{err}");
}
