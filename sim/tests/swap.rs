//! The real-drone swap, end to end: `aerie sitl` stands in for the drone on loopback UDP and
//! `aerie fly --vehicle mavlink:...` flies the README's indoor demo command through it, as two
//! processes, the way a real drone would be flown. The flight must succeed, its photo must
//! show the asked box by its pixels, and it must end within 10 cm of the same command flown in
//! the twin alone. Every child is killed at its deadline or when the test fails.

use aerie_agent::flying::vehicle::Image;
use aerie_agent::indoor::world::World;
use aerie_sim::render::photo::dominant_box;
use aerie_sim::verbs::fly::PHOTO_MIN_SHARE;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The command `scripts/demo.sh` flies and the README shows.
const DEMO: &str = "take a photo of the blue box, then go to the green room";
/// The twin runs this many times faster than real time behind `aerie sitl`.
const SPEED: &str = "2";
const FLIGHT_DEADLINE: Duration = Duration::from_secs(180);

/// A child process that is killed when dropped (a failed assertion, a timeout).
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Runs `aerie fly` to its end or its deadline; returns its stdout.
fn fly(args: &[&str]) -> String {
    let mut child = Killed(
        Command::new(env!("CARGO_BIN_EXE_aerie"))
            .arg("fly")
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("aerie fly"),
    );
    let began = Instant::now();
    while child.0.try_wait().expect("aerie fly's status").is_none() {
        assert!(
            began.elapsed() < FLIGHT_DEADLINE,
            "aerie fly {args:?} ran past {FLIGHT_DEADLINE:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let mut said = String::new();
    child
        .0
        .stdout
        .take()
        .expect("piped")
        .read_to_string(&mut said)
        .unwrap();
    said
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

fn final_position(s: &serde_json::Value) -> [f64; 3] {
    let p = s["final_position_m"].as_array().expect("final_position_m");
    std::array::from_fn(|i| p[i].as_f64().expect("a number"))
}

fn load_png(path: &Path) -> Image {
    let rgba = image::open(path).expect("the photo").to_rgba8();
    Image {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
    }
}

#[test]
fn the_demo_command_flown_over_mavlink_through_aerie_sitl_matches_the_twin_flight() {
    let _one = crate::one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let mut sitl = Killed(
        Command::new(env!("CARGO_BIN_EXE_aerie"))
            .args([
                "sitl",
                "--world",
                "indoor",
                "--mavlink",
                "udpin:127.0.0.1:0",
            ])
            .args(["--speed", SPEED, "--seed", "0", "--duration", "600"])
            .arg("--photos")
            .arg(dir.path().join("photos"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("aerie sitl"),
    );
    let mut first = String::new();
    BufReader::new(sitl.0.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let at = first.trim().rsplit(' ').next().unwrap().to_string();
    assert!(first.contains("on udp 127.0.0.1:"), "{first}");
    // The sitl reports each photo on stderr: how long it took from trigger to file.
    let stderr = BufReader::new(sitl.0.stderr.take().unwrap());
    let photo_lines = std::thread::spawn(move || {
        stderr
            .lines()
            .map_while(Result::ok)
            .filter(|l| l.contains(": photo "))
            .collect::<Vec<_>>()
    });

    let mavlink_out = dir.path().join("mavlink");
    let vehicle = format!("mavlink:udpout:{at}");
    let began = Instant::now();
    let said = fly(&[
        "--vehicle",
        &vehicle,
        DEMO,
        "--headless",
        "--seed",
        "0",
        "--out",
        mavlink_out.to_str().unwrap(),
    ]);
    let mavlink_wall_s = began.elapsed().as_secs_f64();
    drop(sitl);
    assert_eq!(
        said.lines().last(),
        Some("result: success"),
        "over MAVLink:\n{said}"
    );
    let over_mavlink = summary(&mavlink_out);
    assert_eq!(over_mavlink["truth"], "telemetry");

    // The photo came from the sitl's camera through its file:// URI; judged here by its
    // pixels again, not by the summary's word.
    let world = World::demo_room();
    let photo = load_png(&mavlink_out.join("photo-0.png"));
    let shows = dominant_box(&world, &photo, PHOTO_MIN_SHARE).map(|(i, _)| &world.boxes[i].colour);
    assert_eq!(shows.map(String::as_str), Some("blue"));

    let twin_out = dir.path().join("twin");
    let began = Instant::now();
    let said = fly(&[
        DEMO,
        "--headless",
        "--seed",
        "0",
        "--out",
        twin_out.to_str().unwrap(),
    ]);
    let twin_wall_s = began.elapsed().as_secs_f64();
    assert_eq!(
        said.lines().last(),
        Some("result: success"),
        "twin:\n{said}"
    );
    let in_twin = summary(&twin_out);
    assert_eq!(in_twin["truth"], "twin");
    // The same outputs either way: trajectory, summary, map and the photo.
    let files = |dir: &Path| {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    assert_eq!(files(&mavlink_out), files(&twin_out));
    assert!(files(&twin_out).contains(&"map.png".to_string()));

    let (a, b) = (final_position(&over_mavlink), final_position(&in_twin));
    let apart_m = (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();

    // The sitl says how long the photo took and the longest gap in its telemetry meanwhile:
    // the capture renders off its MAVLink loop, so telemetry keeps flowing. (The trajectory
    // has no rows then: the executive waits for the photo instead of ticking.)
    let photos = photo_lines.join().unwrap();
    println!(
        "swap: over MAVLink {a:.3?}, twin {b:.3?}: {:.1} cm apart; flights took \
         {mavlink_wall_s:.1} s (MAVLink, sitl at {SPEED}x) and {twin_wall_s:.1} s (twin); {}",
        apart_m * 100.0,
        photos.join("; ")
    );
    assert!(
        apart_m < 0.10,
        "ended {:.1} cm from the twin flight",
        apart_m * 100.0
    );
    assert_eq!(photos.len(), 1, "{photos:?}");
    let gap_ms: f64 = photos[0]
        .split("longest telemetry gap meanwhile ")
        .nth(1)
        .and_then(|r| r.split(" ms").next()?.parse().ok())
        .unwrap_or_else(|| panic!("no telemetry gap in {:?}", photos[0]));
    // A third of the 1.5 s after which the agent declares the link lost.
    assert!(
        gap_ms < 500.0,
        "telemetry stalled {gap_ms} ms for the photo"
    );
}

/// The same swap outdoors: `aerie sitl --osm` over Monaco, with the formula's landmarks
/// marked, stands in for the drone, and `aerie fly --osm ... --vehicle mavlink:` flies a
/// formula through it. Judged from telemetry, it must succeed, each photo (taken by the sitl,
/// fetched from its file:// URI) must show its landmark's pin by its pixels, and it must end
/// within 2 m of the twin flight of the same formula.
#[test]
fn a_city_flight_over_mavlink_through_aerie_sitl_matches_the_twin_flight() {
    let _one = crate::one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let monaco = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/maps/monaco.osm.pbf");
    let from = "43.7393,7.4279";
    let formula = "F ( Casino_de_Monte_Carlo & F ( Café_de_Paris ) )";
    let mut sitl = Killed(
        Command::new(env!("CARGO_BIN_EXE_aerie"))
            .args([
                "sitl",
                "--osm",
                monaco,
                "--from",
                from,
                "--half-size",
                "300",
                "--mark",
                "Casino_de_Monte_Carlo",
                "--mark",
                "Café_de_Paris",
            ])
            .arg("--photos")
            .arg(dir.path().join("sitl-photos"))
            .args([
                "--mavlink",
                "udpin:127.0.0.1:0",
                "--speed",
                "4",
                "--duration",
                "900",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("aerie sitl --osm"),
    );
    let mut first = String::new();
    BufReader::new(sitl.0.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let at = first.trim().rsplit(' ').next().unwrap().to_string();
    let vehicle = format!("mavlink:udpout:{at}");
    let (mavlink_out, twin_out) = (dir.path().join("mavlink"), dir.path().join("twin"));
    let common = [
        "--osm",
        monaco,
        "--from",
        from,
        "--ltl",
        formula,
        "--headless",
    ];
    let said = fly(&[
        &common[..],
        &[
            "--vehicle",
            &vehicle,
            "--out",
            mavlink_out.to_str().unwrap(),
        ],
    ]
    .concat());
    drop(sitl);
    assert_eq!(
        said.lines().last(),
        Some("result: success"),
        "over MAVLink:\n{said}"
    );
    let said = fly(&[&common[..], &["--out", twin_out.to_str().unwrap()]].concat());
    assert_eq!(
        said.lines().last(),
        Some("result: success"),
        "in the twin:\n{said}"
    );
    let (m, t) = (summary(&mavlink_out), summary(&twin_out));
    assert_eq!(
        (m["truth"].as_str(), t["truth"].as_str()),
        (Some("telemetry"), Some("twin"))
    );
    let last = |dir: &Path| -> [f64; 2] {
        let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
        let row: Vec<f64> = text
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        // t,lat,lon,alt_m,x_m,y_m,...
        [row[4], row[5]]
    };
    // Both photos came over MAVLink, each showing its landmark's pin.
    let photos = m["photos"].as_array().expect("photos");
    assert_eq!(photos.len(), 2, "{photos:?}");
    for (i, p) in photos.iter().enumerate() {
        assert_eq!(p["shows_landmark"], true, "{p}");
        assert!(mavlink_out.join(format!("photo-{i}.png")).exists());
    }
    let (a, b) = (last(&mavlink_out), last(&twin_out));
    let apart = (a[0] - b[0]).hypot(a[1] - b[1]);
    println!("city swap: ended {apart:.2} m from the twin flight");
    assert!(apart < 2.0, "ended {apart:.2} m apart: {a:?} vs {b:?}");
}
