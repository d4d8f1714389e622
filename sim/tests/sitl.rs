//! `aerie sitl` flown by two peers: pymavlink as a ground station (an implementation that is
//! not ours), and the agent's own `MavlinkVehicle` in room coordinates. Both bounded in time.

use aerie_agent::indoor::world::World;
use aerie_agent::mavlink::{MavlinkConfig, MavlinkVehicle};
use aerie_agent::vehicle::{FlightMode, Vehicle};
use aerie_sim::sitl::{SitlConfig, SitlThread};
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// CI runs `scripts/setup.sh` first, so a missing virtualenv is a failure, not a skip.
fn python() -> PathBuf {
    let p = repo_root().join(".venv-mavlink/bin/python");
    assert!(
        p.exists(),
        "the pymavlink virtualenv is missing ({}): run scripts/setup.sh",
        p.display()
    );
    p
}

#[test]
fn a_pymavlink_ground_station_arms_takes_off_flies_offboard_and_lands_the_twin() {
    let mut sitl = Command::new(env!("CARGO_BIN_EXE_aerie"))
        .args([
            "sitl",
            "--world",
            "indoor",
            "--mavlink",
            "udpin:127.0.0.1:0",
        ])
        .args(["--duration", "60"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("aerie sitl");
    let mut first = String::new();
    BufReader::new(sitl.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let at = first.trim().rsplit(' ').next().unwrap().to_string();
    assert!(first.contains("on udp 127.0.0.1:"), "{first}");
    let out = Command::new(python())
        .arg(repo_root().join("agent/tests/mavlink_peer/ground_station.py"))
        .args(["--connect", &format!("udpout:{at}")])
        .output()
        .expect("the ground station");
    let _ = sitl.kill();
    let _ = sitl.wait();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && said.contains("PASS"),
        "{said}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_agents_mavlink_vehicle_flies_the_twin_in_room_coordinates() {
    let world = World::demo_room();
    let twin = SitlThread::spawn(world, "udpin:127.0.0.1:0", SitlConfig::default()).unwrap();
    let at = twin.local_addr.unwrap();
    let frame = twin.frame;

    let config = MavlinkConfig {
        frame,
        ..MavlinkConfig::default()
    };
    let mut v = MavlinkVehicle::connect(&format!("udpout:{at}"), config).expect("connect");
    let start = Instant::now();
    let until = |v: &mut MavlinkVehicle, what: &str, done: &dyn Fn(&MavlinkVehicle) -> bool| {
        while !done(v) {
            v.advance(0.05).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert!(
                start.elapsed() < Duration::from_secs(40),
                "{what}: too slow"
            );
        }
    };
    until(&mut v, "first position", &|v| v.state().is_ok());
    let home = v.state().unwrap().position_m;
    assert!(
        (home[0] - frame.local_origin_in_plan_m[0]).abs() < 0.05,
        "{home:?}"
    );
    v.arm().unwrap();
    v.take_off(0.8).unwrap();
    until(&mut v, "climb", &|v| {
        (v.state().unwrap().position_m[2] - 0.8).abs() < 0.1
    });
    let goal = [home[0] + 0.5, home[1] + 0.5, 0.8];
    v.go_to(goal).unwrap();
    until(&mut v, "fly to the goal", &|v| {
        v.state().unwrap().distance_to(goal) < 0.1
    });
    assert_eq!(v.status().mode, Some(FlightMode::Offboard));
    assert!(v.status().battery.and_then(|b| b.remaining).is_some());
    v.land().unwrap();
    until(&mut v, "land", &|v| {
        let s = v.state().unwrap();
        s.on_ground && !s.armed
    });
    twin.stop().unwrap();
}
