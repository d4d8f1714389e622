//! `aerie sitl` flown by two peers: pymavlink as a ground station (an implementation that is
//! not ours), and the agent's own `MavlinkVehicle` in room coordinates. Both bounded in time.

use aerie_agent::flying::mavlink::modes::px4;
use aerie_agent::flying::mavlink::{MavlinkConfig, MavlinkVehicle};
use aerie_agent::flying::vehicle::{FlightMode, Vehicle, VehicleError};
use aerie_agent::indoor::world::World;
use aerie_sim::sitl::proxy::DroppingProxy;
use aerie_sim::sitl::px4::LAND_AFTER_LOSS_HOLD_S;
use aerie_sim::sitl::{SitlConfig, SitlThread};
use mavlink::dialects::ardupilotmega::{MavCmd, MavResult, COMMAND_LONG_DATA};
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
    // LOCAL_POSITION_NED at 50 Hz, as the ground station counted it over a second.
    let hz: f64 = said
        .lines()
        .find_map(|l| l.strip_prefix("TELEMETRY_HZ "))
        .and_then(|v| v.trim().parse().ok())
        .expect("the ground station's telemetry rate");
    assert!(hz >= 45.0, "telemetry at {hz} Hz");
}

#[test]
fn a_pymavlink_ground_station_flies_the_city_twin_over_monaco() {
    let monaco = repo_root().join("assets/maps/monaco.osm.pbf");
    let mut sitl = Command::new(env!("CARGO_BIN_EXE_aerie"))
        .args(["sitl", "--osm"])
        .arg(&monaco)
        .args(["--from", "43.7393,7.4279", "--half-size", "200"])
        .args([
            "--mavlink",
            "udpin:127.0.0.1:0",
            "--speed",
            "2",
            "--duration",
            "120",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .expect("aerie sitl --osm");
    let mut first = String::new();
    BufReader::new(sitl.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(
        first.contains("camera drone") && first.contains("buildings"),
        "{first}"
    );
    let at = first.trim().rsplit(' ').next().unwrap().to_string();
    // Up 10 m over the Place du Casino, 20 m north, then down.
    let out = Command::new(python())
        .arg(repo_root().join("agent/tests/mavlink_peer/ground_station.py"))
        .args(["--connect", &format!("udpout:{at}")])
        .args(["--north", "20", "--east", "0", "--up", "10"])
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
fn the_city_sitl_refuses_a_start_inside_a_building() {
    let out = Command::new(env!("CARGO_BIN_EXE_aerie"))
        .args(["sitl", "--osm"])
        .arg(repo_root().join("assets/maps/monaco.osm.pbf"))
        .args([
            "--from",
            "43.739285,7.428499",
            "--mavlink",
            "udpin:127.0.0.1:0",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("inside a building footprint"),
        "{err}"
    );
}

#[test]
fn arming_is_refused_outside_the_world() {
    let world = World::demo_room();
    let mut vehicle = aerie_sim::SimVehicle::new(&world, world.start, 0);
    // Half a metre beyond the room's x = 0 wall.
    vehicle.displace([-0.75, 0.0, 0.0]);
    let frame = aerie_agent::flying::mavlink::PlanFrame::default();
    let mut twin = aerie_sim::sitl::px4::Px4Twin::new(vehicle, world, frame);
    let arm = COMMAND_LONG_DATA {
        command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        param1: 1.0,
        ..Default::default()
    };
    assert_eq!(twin.on_command(&arm, 0.0), MavResult::MAV_RESULT_DENIED);
}

#[test]
fn a_three_second_link_cut_ends_in_hold_then_a_landing() {
    let world = World::demo_room();
    let twin = SitlThread::spawn(world, "udpin:127.0.0.1:0", SitlConfig::default()).unwrap();
    let proxy = DroppingProxy::new(twin.local_addr.unwrap()).unwrap();
    let config = MavlinkConfig {
        frame: twin.frame,
        ..MavlinkConfig::default()
    };
    let address = format!("udpout:127.0.0.1:{}", proxy.port);
    let mut v = MavlinkVehicle::connect(&address, config).expect("connect");
    let start = Instant::now();
    while v.state().is_err() {
        v.advance(0.02).unwrap();
        assert!(start.elapsed() < Duration::from_secs(10));
    }
    let home = v.state().unwrap().position_m;
    v.arm().unwrap();
    v.take_off(0.8).unwrap();
    while (v.state().unwrap().position_m[2] - 0.8).abs() > 0.1 {
        v.advance(0.02).unwrap();
        assert!(start.elapsed() < Duration::from_secs(20), "no climb");
    }
    v.go_to([home[0], home[1], 0.8]).unwrap();
    v.advance(0.5).unwrap();

    let cut_at = Instant::now();
    proxy.set_cut(true);
    let err = loop {
        if let Err(e) = v.advance(0.02) {
            break e;
        }
        assert!(
            cut_at.elapsed() < Duration::from_secs(3),
            "the cut went unnoticed"
        );
    };
    assert!(matches!(err, VehicleError::LinkLost { .. }), "{err}");
    std::thread::sleep(Duration::from_secs(3).saturating_sub(cut_at.elapsed()));
    proxy.set_cut(false);
    let landed_by = Instant::now() + Duration::from_secs(10);
    loop {
        let s = v.state().unwrap();
        if s.on_ground && !s.armed {
            break;
        }
        assert!(Instant::now() < landed_by, "no landing: {s:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
    let modes = proxy.modes_seen();
    let after = |mode: u32| {
        modes
            .iter()
            .find(|(t, m)| *t > cut_at && *m == mode)
            .map(|(t, _)| t.duration_since(cut_at).as_secs_f64())
    };
    let hold = after(px4::custom_mode(px4::MAIN_AUTO, px4::AUTO_LOITER)).expect("a hold");
    let land = after(px4::custom_mode(px4::MAIN_AUTO, px4::AUTO_LAND)).expect("a landing");
    assert!(hold <= 1.5, "held {hold:.2} s after the cut");
    let delay = land - hold;
    assert!(
        (delay - LAND_AFTER_LOSS_HOLD_S).abs() < 0.2,
        "landed {delay:.2} s after holding"
    );
    drop(v);
    twin.stop().unwrap();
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

#[test]
fn sitl_names_a_bad_address_a_port_in_use_and_a_bad_speed() {
    let taken = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let in_use = format!("udpin:{}", taken.local_addr().unwrap());
    for (args, why) in [
        (
            vec!["--mavlink", "udp:127.0.0.1:14540"],
            "bad MAVLink address",
        ),
        (vec!["--mavlink", in_use.as_str()], "port in use"),
        (vec!["--speed", "0"], "--speed 0 must be"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_aerie"))
            .arg("sitl")
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(why), "{args:?}: {err}");
    }
}

#[test]
fn the_twin_at_three_times_real_time_is_flown_by_the_same_adapter() {
    let world = World::demo_room();
    let config = SitlConfig {
        speed: 3.0,
        ..SitlConfig::default()
    };
    let twin = SitlThread::spawn(world, "udpin:127.0.0.1:0", config).unwrap();
    let config = MavlinkConfig {
        frame: twin.frame,
        ..MavlinkConfig::default()
    };
    let address = format!("udpout:{}", twin.local_addr.unwrap());
    let mut v = MavlinkVehicle::connect(&address, config).expect("connect");
    let start = Instant::now();
    while v.state().is_err() {
        v.advance(0.02).unwrap();
    }
    let home = v.state().unwrap().position_m;
    v.arm().unwrap();
    v.take_off(0.8).unwrap();
    let goal = [home[0] + 0.5, home[1], 0.8];
    while (v.state().unwrap().position_m[2] - 0.8).abs() > 0.1 {
        v.advance(0.02).unwrap();
        assert!(start.elapsed() < Duration::from_secs(15), "no climb");
    }
    v.go_to(goal).unwrap();
    while v.state().unwrap().distance_to(goal) > 0.1 {
        v.advance(0.02).unwrap();
        assert!(start.elapsed() < Duration::from_secs(20), "not at the goal");
    }
    drop(v);
    twin.stop().unwrap();
}
