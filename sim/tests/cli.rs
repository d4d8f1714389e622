//! `aerie fly` never writes over its input: a world file where an output would go is refused
//! before the drone flies, and the file is left as it was.

use std::process::Command;

#[test]
fn fly_refuses_an_out_folder_whose_output_would_replace_the_world_file() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("summary.json");
    let ron = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/worlds/indoor.ron"
    ))
    .unwrap();
    std::fs::write(&world, &ron).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aerie"))
        .args(["fly", "go to the blue room", "--headless", "--world"])
        .arg(&world)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("it is the input") && err.contains("summary.json"),
        "{err}"
    );
    assert!(
        !String::from_utf8_lossy(&o.stdout).contains("result:"),
        "it flew"
    );
    assert_eq!(std::fs::read(&world).unwrap(), ron);
    assert!(!dir.path().join("trajectory.csv").exists());
}

/// A floor map that is not one, or is of another world, is named in the result and the drone
/// never leaves the floor.
#[test]
fn fly_on_a_corrupt_or_foreign_floor_map_names_it_and_never_takes_off() {
    let dir = tempfile::tempdir().unwrap();
    let corrupt = dir.path().join("corrupt.flm");
    std::fs::write(&corrupt, b"not a floor map").unwrap();
    let world = aerie_agent::indoor::world::World::large_room();
    let foreign = dir.path().join("foreign.flm");
    let map = aerie_agent::indoor::localise::FloorMap::build(&world, &Default::default()).unwrap();
    map.save(&foreign, &aerie_agent::io::Outputs::default())
        .unwrap();
    for (map, says) in [(&corrupt, "is corrupt"), (&foreign, "another world")] {
        let out = dir.path().join("out");
        let o = Command::new(env!("CARGO_BIN_EXE_aerie"))
            .args([
                "fly",
                "go to the blue room",
                "--headless",
                "--localiser",
                "mcl",
            ])
            .arg("--floor-map")
            .arg(map)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(!o.status.success());
        assert!(
            stdout.contains("result: failure:") && stdout.contains(says),
            "{stdout}"
        );
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert!(summary["max_altitude_m"].as_f64().unwrap() < 0.1, "it flew");
    }
}

/// Over MAVLink the autopilot localises itself and its camera takes the photos: the twin's
/// localiser, kidnap, unknown start and shadows are refused by name, as are a vehicle that is
/// neither and a connection string the link cannot parse, before anything connects.
#[test]
fn fly_over_mavlink_refuses_twin_only_flags_and_a_bad_vehicle_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let mavlink = "mavlink:udpout:127.0.0.1:9";
    for (args, says) in [
        (
            vec!["--vehicle", mavlink, "--localiser", "mcl"],
            "--localiser mcl is for the twin only",
        ),
        (
            vec![
                "--vehicle",
                mavlink,
                "--localiser",
                "mcl",
                "--kidnap",
                "1,0.5,0",
            ],
            "is for the twin only",
        ),
        (
            vec![
                "--vehicle",
                mavlink,
                "--localiser",
                "mcl",
                "--unknown-start",
            ],
            "is for the twin only",
        ),
        (
            vec!["--vehicle", mavlink, "--shadows"],
            "--shadows is for the twin only",
        ),
        (vec!["--vehicle", "drone"], "give `twin` or `mavlink:ADDR`"),
        (
            vec!["--vehicle", "mavlink:udp:127.0.0.1:9"],
            "--vehicle \"mavlink:udp:127.0.0.1:9\"",
        ),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_aerie"))
            .args(["fly", "go to the blue room", "--headless"])
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{args:?}: {err}");
        assert!(
            !String::from_utf8_lossy(&o.stdout).contains("result:"),
            "it flew"
        );
    }
}

/// `aerie app` without a display says so and points at the headless tools (a build without
/// the window says how to build it); bad arguments are named; nothing opens or flies.
#[test]
fn app_without_a_display_or_with_bad_arguments_says_why_and_opens_nothing() {
    let app = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_aerie"))
            .arg("app")
            .args(args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!String::from_utf8_lossy(&o.stdout).contains("result:"));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = app(&[]);
    if cfg!(feature = "window") {
        assert!(
            err.contains("no display") && err.contains("--headless"),
            "{err}"
        );
    } else {
        assert!(err.contains("--features window"), "{err}");
    }
    assert!(app(&["--size", "big"]).contains("WIDTHxHEIGHT"));
    assert!(app(&["--vehicle", "kite"]).contains("expected `twin` or `mavlink:ADDR`"));
    assert!(app(&["--world", "/no/such/world.ron"]).contains("world.ron"));
    let monaco = "../assets/maps/monaco.osm.pbf";
    assert!(app(&["--osm", monaco]).contains("--osm needs --from"));
    assert!(app(&["--osm", monaco, "--osm", monaco]).contains("one extract at a time"));
    assert!(app(&["--from", "43.7347,7.4222"]).contains("give it with --osm"));
    let far = app(&[
        "--osm",
        monaco,
        "--from",
        "43.7347,7.4222",
        "--half-size",
        "9000",
    ]);
    assert!(far.contains("--half-size 9000"), "{far}");
    let bad = app(&["--scenario", "../scenarios/invalid/unknown-field.ron"]);
    assert!(bad.contains("unknown-field.ron"), "{bad}");
    let both = app(&[
        "--scenario",
        "../scenarios/indoor/room-green.ron",
        "--osm",
        monaco,
    ]);
    assert!(both.contains("cannot be used with"), "{both}");
    let fast = app(&["--speed", "0"]);
    assert!(fast.contains("--speed 0"), "{fast}");
}
