//! `MavlinkVehicle` flown against an independent MAVLink peer: a PX4-like autopilot emulator
//! written on pymavlink (`mavlink_peer/px4_emulator.py`, run from the `.venv-mavlink/` that
//! `scripts/setup.sh` makes), on loopback UDP, with the faults a real link has. Each test is
//! bounded: the emulator exits by itself, and every wait has a deadline.

use aerie_agent::flying::mavlink::{ConnectError, Geofence, MavlinkConfig, MavlinkVehicle};
use aerie_agent::flying::vehicle::{Failsafe, FlightMode, Vehicle, VehicleError, VehicleState};
use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// One emulator at a time: the machine has two cores and the tests measure rates.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner())
}

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The virtualenv's Python. CI runs `scripts/setup.sh` first, so a missing one is a failure.
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("AERIE_MAVLINK_PYTHON") {
        return p.into();
    }
    let p = repo_root().join(".venv-mavlink/bin/python");
    assert!(
        p.exists(),
        "the pymavlink virtualenv is missing ({}): run scripts/setup.sh",
        p.display()
    );
    p
}

struct Peer {
    child: Child,
    port: u16,
}

impl Peer {
    fn start(args: &[&str]) -> Self {
        let script = repo_root().join("agent/tests/mavlink_peer/px4_emulator.py");
        let mut child = Command::new(python())
            .arg(script)
            .args(["--max-s", "40"])
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("starting the pymavlink emulator");
        let stdout = child.stdout.take().expect("piped stdout");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut lines = BufReader::new(stdout).lines();
            if let Some(Ok(line)) = lines.next() {
                let _ = tx.send(line);
            }
            // Drain the rest so the emulator never blocks on a full pipe.
            for _ in lines {}
        });
        let line = rx
            .recv_timeout(Duration::from_secs(20))
            .expect("the emulator did not say which port it listens on within 20 s");
        let port = line
            .strip_prefix("PORT ")
            .and_then(|p| p.trim().parse().ok())
            .unwrap_or_else(|| panic!("unexpected first line from the emulator: {line:?}"));
        Self { child, port }
    }

    fn address(&self) -> String {
        format!("udpout:127.0.0.1:{}", self.port)
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn config() -> MavlinkConfig {
    MavlinkConfig {
        heartbeat_timeout_s: 5.0,
        geofence: Some(Geofence {
            min_m: [-5.0, -5.0, 0.0],
            max_m: [5.0, 5.0],
            ceiling_m: 3.0,
        }),
        ..MavlinkConfig::default()
    }
}

/// Advances until `done` holds, or fails after `limit_s`.
fn until(
    v: &mut MavlinkVehicle,
    limit_s: f64,
    what: &str,
    done: impl Fn(&VehicleState) -> bool,
) -> VehicleState {
    let start = Instant::now();
    loop {
        let s = v.advance(0.05).unwrap_or_else(|e| panic!("{what}: {e}"));
        if done(&s) {
            return s;
        }
        assert!(
            start.elapsed().as_secs_f64() < limit_s,
            "{what}: not within {limit_s} s; last state {s:?}, status {:?}",
            v.status()
        );
    }
}

/// Arms, climbs to 1.5 m and flies into offboard at (1, 1, 1.5).
fn take_off_and_go(v: &mut MavlinkVehicle) {
    until(v, 5.0, "first position", |_| true);
    v.arm().expect("arm");
    v.take_off(1.5).expect("take off");
    until(v, 10.0, "climb to 1.5 m", |s| {
        (s.position_m[2] - 1.5).abs() < 0.1
    });
    v.go_to([1.0, 1.0, 1.5]).expect("go to");
    until(v, 10.0, "reach (1, 1, 1.5)", |s| {
        s.distance_to([1.0, 1.0, 1.5]) < 0.1
    });
    assert_eq!(v.status().mode, Some(FlightMode::Offboard));
}

#[test]
fn flies_the_emulator_through_arm_take_off_offboard_and_land() {
    let _one = serial();
    let peer = Peer::start(&[]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    take_off_and_go(&mut v);
    // East in the plan is +y in NED: the emulator's own frame agrees after the swap.
    let s = v.state().unwrap();
    assert!(s.armed && !s.on_ground);
    let status = v.status();
    assert!(status.battery.and_then(|b| b.remaining).is_some());
    assert!(status.link.frames_received > 50);
    assert!(status.failsafes.is_empty(), "{status:?}");
    v.land().expect("land");
    until(&mut v, 10.0, "land and disarm", |s| s.on_ground && !s.armed);

    let stats = v.stats();
    let sent = &stats.setpoint_sent_s;
    let span = sent.back().unwrap() - sent.front().unwrap();
    let rate = (sent.len() - 1) as f64 / span;
    assert!(rate >= 20.0, "setpoints at {rate:.1} Hz");
}

#[test]
fn no_heartbeat_names_the_address() {
    let _one = serial();
    let silent = UdpSocket::bind("127.0.0.1:0").unwrap();
    let address = format!("udpout:{}", silent.local_addr().unwrap());
    let cfg = MavlinkConfig {
        heartbeat_timeout_s: 0.5,
        ..config()
    };
    let err = MavlinkVehicle::connect(&address, cfg).err().unwrap();
    assert!(matches!(err, ConnectError::NoAutopilot { .. }), "{err}");
    assert!(
        err.to_string()
            .contains(&format!("no autopilot answered on {address}")),
        "{err}"
    );
    let bad = MavlinkVehicle::connect("udp:nowhere", config())
        .err()
        .unwrap();
    assert!(bad.to_string().contains("bad MAVLink address"), "{bad}");
}

#[test]
fn a_denied_arm_is_a_named_error() {
    let _one = serial();
    let peer = Peer::start(&["--deny", "arm"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    let err = v.arm().unwrap_err();
    assert!(matches!(err, VehicleError::Denied { .. }), "{err}");
    assert!(err.to_string().contains("MAV_RESULT_DENIED"), "{err}");
}

#[test]
fn a_missing_take_off_ack_times_out_after_its_tries() {
    let _one = serial();
    let peer = Peer::start(&["--no-ack", "takeoff"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    until(&mut v, 5.0, "first position", |_| true);
    v.arm().expect("arm");
    let start = Instant::now();
    let err = v.take_off(1.5).unwrap_err();
    assert!(
        matches!(err, VehicleError::NoAnswer { tries: 3, .. }),
        "{err}"
    );
    assert!(
        start.elapsed() < Duration::from_secs(3),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn garbage_and_truncated_frames_are_counted_and_the_flight_goes_on() {
    let _one = serial();
    let peer = Peer::start(&["--garbage"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    take_off_and_go(&mut v);
    let link = v.status().link;
    assert!(link.garbage_bytes > 100, "{link:?}");
}

#[test]
fn a_second_system_on_the_link_is_ignored() {
    let _one = serial();
    let peer = Peer::start(&["--second-system"]);
    let cfg = MavlinkConfig {
        target_system: Some(1),
        ..config()
    };
    let mut v = MavlinkVehicle::connect(&peer.address(), cfg).expect("connect");
    assert_eq!(v.autopilot().system_id, 1);
    // System 2 denies every arm and claims to be at (50, 50, 10); neither reaches us.
    take_off_and_go(&mut v);
    assert!(v.state().unwrap().distance_to([1.0, 1.0, 1.5]) < 0.2);
}

#[test]
fn a_pilot_taking_over_stops_the_setpoints_and_is_reported() {
    let _one = serial();
    let peer = Peer::start(&["--pilot-after-s", "3.0"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    take_off_and_go(&mut v);
    let start = Instant::now();
    let err = loop {
        match v.advance(0.05) {
            Ok(_) => assert!(start.elapsed() < Duration::from_secs(5), "no takeover seen"),
            Err(e) => break e,
        }
    };
    match &err {
        VehicleError::TakenOver(Failsafe::ModeTakenOver { mode }) => {
            assert_eq!(*mode, FlightMode::Pilot("position".into()))
        }
        other => panic!("expected a takeover, got {other}"),
    }
    let sent = v.stats().setpoints_sent;
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(
        v.stats().setpoints_sent,
        sent,
        "setpoints went on after the pilot took over"
    );
    assert!(
        v.go_to([0.0, 0.0, 1.0]).is_err(),
        "a command was taken after the takeover"
    );
    // Not even a landing: the pilot flies now (the executive's land-after-failure included).
    assert!(v.land().is_err(), "a landing was sent over the pilot");
}

#[test]
fn setpoints_outside_the_geofence_are_refused_before_sending() {
    let _one = serial();
    let peer = Peer::start(&[]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    take_off_and_go(&mut v);
    for bad in [[6.0, 0.0, 1.0], [0.0, -5.5, 1.0], [0.0, 0.0, 3.5]] {
        let err = v.go_to(bad).unwrap_err();
        assert!(err.to_string().contains("outside the geofence"), "{err}");
    }
    assert!(v.take_off(4.0).unwrap_err().to_string().contains("ceiling"));
    // The stream still flies the last good setpoint.
    std::thread::sleep(Duration::from_millis(500));
    assert!(v.state().unwrap().distance_to([1.0, 1.0, 1.5]) < 0.1);
}

#[test]
fn low_battery_lands_and_is_reported() {
    let _one = serial();
    let peer = Peer::start(&["--battery", "0.35", "--battery-drain", "0.02"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    until(&mut v, 5.0, "first position", |_| true);
    v.arm().expect("arm");
    v.take_off(1.5).expect("take off");
    let start = Instant::now();
    let err = loop {
        match v.advance(0.05) {
            Ok(_) => assert!(
                start.elapsed() < Duration::from_secs(15),
                "no battery failsafe"
            ),
            Err(e) => break e,
        }
    };
    assert!(
        matches!(err, VehicleError::TakenOver(Failsafe::LowBattery { .. })),
        "{err}"
    );
    let deadline = Instant::now() + Duration::from_secs(10);
    while v.status().mode != Some(FlightMode::Land) {
        assert!(
            Instant::now() < deadline,
            "never told to land: {:?}",
            v.status()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn the_camera_trigger_is_acknowledged() {
    let _one = serial();
    // An image that is not a file on this machine (here over HTTP): a named error after the
    // ACK, not a guess.
    let peer = Peer::start(&["--photo-url", "http://10.0.0.2/DCIM/0001.jpg"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    until(&mut v, 5.0, "first position", |_| true);
    let err = v.capture_photo().unwrap_err();
    assert!(err.to_string().contains("not a file:// URI"), "{err}");
    drop((v, peer));

    // Where CAMERA_IMAGE_CAPTURED names a file on this machine (`aerie sitl`), it is the photo.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("photo.png");
    image::RgbaImage::from_pixel(4, 3, image::Rgba([10, 20, 30, 255]))
        .save(&path)
        .unwrap();
    let url = format!("file://{}", path.display());
    let peer = Peer::start(&["--photo-url", &url]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    let photo = v.capture_photo().expect("photo");
    assert_eq!((photo.width, photo.height), (4, 3));
    assert_eq!(photo.pixel(1, 1), [10, 20, 30, 255]);
}

/// A UDP relay between the adapter and the emulator that can drop everything for a while.
struct DroppingProxy {
    port: u16,
    cut: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl DroppingProxy {
    fn new(to_port: u16) -> Self {
        let front = UdpSocket::bind("127.0.0.1:0").unwrap();
        let back = UdpSocket::bind("127.0.0.1:0").unwrap();
        back.connect(("127.0.0.1", to_port)).unwrap();
        for s in [&front, &back] {
            s.set_read_timeout(Some(Duration::from_millis(2))).unwrap();
        }
        let port = front.local_addr().unwrap().port();
        let cut = Arc::new(AtomicBool::new(false));
        let stop = Arc::new(AtomicBool::new(false));
        let (c, s) = (cut.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let mut adapter = None;
            let mut buf = [0u8; 2048];
            while !s.load(Ordering::Relaxed) {
                if let Ok((n, from)) = front.recv_from(&mut buf) {
                    adapter = Some(from);
                    if !c.load(Ordering::Relaxed) {
                        let _ = back.send(&buf[..n]);
                    }
                }
                if let Ok(n) = back.recv(&mut buf) {
                    if let (false, Some(to)) = (c.load(Ordering::Relaxed), adapter) {
                        let _ = front.send_to(&buf[..n], to);
                    }
                }
            }
        });
        Self {
            port,
            cut,
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for DroppingProxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[test]
fn a_three_second_link_cut_is_reported_and_the_vehicle_holds_then_lands() {
    let _one = serial();
    let peer = Peer::start(&[]);
    let proxy = DroppingProxy::new(peer.port);
    let address = format!("udpout:127.0.0.1:{}", proxy.port);
    let mut v = MavlinkVehicle::connect(&address, config()).expect("connect");
    take_off_and_go(&mut v);
    let sent_before = v.stats().setpoints_sent;

    proxy.cut.store(true, Ordering::Relaxed);
    let cut_at = Instant::now();
    let err = loop {
        match v.advance(0.05) {
            Ok(_) => assert!(
                cut_at.elapsed() < Duration::from_secs(3),
                "the cut went unnoticed"
            ),
            Err(e) => break e,
        }
    };
    let noticed_s = cut_at.elapsed().as_secs_f64();
    assert!(matches!(err, VehicleError::LinkLost { .. }), "{err}");
    // The last heartbeat came up to 1 s before the cut: reported 1.5 s after it at most.
    assert!(noticed_s < 1.8, "lost link reported after {noticed_s:.2} s");
    let sent_at_loss = v.stats().setpoints_sent;
    assert!(sent_at_loss > sent_before);
    std::thread::sleep(Duration::from_secs_f64((3.0 - noticed_s).max(0.0)));
    proxy.cut.store(false, Ordering::Relaxed);

    // Telemetry flows again: the emulator held after 1 s without setpoints, then landed.
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let s = v.state().unwrap();
        if s.on_ground && !s.armed {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "did not land: {s:?} {:?}",
            v.status()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    // No blind resume: no setpoint after the loss, and commands stay refused.
    assert_eq!(v.stats().setpoints_sent, sent_at_loss);
    assert!(matches!(
        v.go_to([0.0, 0.0, 1.0]),
        Err(VehicleError::LinkLost { .. })
    ));
    assert!(v.status().link.lost);
}

#[test]
fn an_autopilot_that_is_not_a_multicopter_is_refused_by_name() {
    let _one = serial();
    // MAV_TYPE_FIXED_WING = 1.
    let peer = Peer::start(&["--mav-type", "1"]);
    let cfg = MavlinkConfig {
        heartbeat_timeout_s: 2.0,
        ..config()
    };
    let err = MavlinkVehicle::connect(&peer.address(), cfg).err().unwrap();
    assert!(matches!(err, ConnectError::Unsupported { .. }), "{err}");
    assert!(err.to_string().contains("not a multicopter"), "{err}");
}

#[test]
fn an_autopilot_that_refuses_offboard_is_a_named_error() {
    let _one = serial();
    let peer = Peer::start(&["--deny", "mode"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    until(&mut v, 5.0, "first position", |_| true);
    v.arm().expect("arm");
    v.take_off(1.5).expect("take off");
    let err = v.go_to([1.0, 1.0, 1.5]).unwrap_err();
    assert!(matches!(err, VehicleError::Denied { .. }), "{err}");
    assert!(err.to_string().contains("OFFBOARD"), "{err}");
}

#[test]
fn flies_an_ardupilot_copter_in_guided() {
    let _one = serial();
    let peer = Peer::start(&["--ardupilot"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    assert_eq!(
        v.autopilot().kind,
        aerie_agent::flying::mavlink::AutopilotKind::ArduPilot
    );
    // GUIDED before arming, take-off above home, then setpoints in GUIDED.
    take_off_and_go(&mut v);
    v.land().expect("land");
    until(&mut v, 10.0, "land and disarm", |s| s.on_ground && !s.armed);
}

#[test]
fn an_ardupilot_pilot_switching_to_poshold_is_a_takeover() {
    let _one = serial();
    let peer = Peer::start(&["--ardupilot", "--pilot-after-s", "4.0"]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    take_off_and_go(&mut v);
    let start = Instant::now();
    let err = loop {
        match v.advance(0.05) {
            Ok(_) => assert!(start.elapsed() < Duration::from_secs(5), "no takeover seen"),
            Err(e) => break e,
        }
    };
    assert!(
        matches!(
            &err,
            VehicleError::TakenOver(Failsafe::ModeTakenOver { mode: FlightMode::Pilot(m) }) if m == "poshold"
        ),
        "{err}"
    );
}

#[test]
fn a_route_is_flown_point_by_point_from_the_setpoint_thread() {
    let _one = serial();
    let peer = Peer::start(&[]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    take_off_and_go(&mut v);
    let route = vec![[2.0, 1.0, 1.5], [2.0, 2.0, 1.5], [1.0, 2.0, 1.0]];
    v.follow_waypoints(route.clone()).expect("route");
    let mut passed = 0;
    let start = Instant::now();
    while passed < route.len() {
        let s = v.advance(0.02).expect("flying the route");
        if s.distance_to(route[passed]) < 0.2 {
            passed += 1;
        }
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "passed {passed} of the route: {s:?}"
        );
    }
    // A point outside the fence anywhere in the route refuses the whole route.
    let err = v
        .follow_waypoints(vec![[1.0, 1.0, 1.0], [9.0, 1.0, 1.0]])
        .unwrap_err();
    assert!(err.to_string().contains("outside the geofence"), "{err}");
}

/// A MAVLink autopilot takes the localiser's pose (VISION_POSITION_ESTIMATE) but streams none
/// of the sensors the localiser reads: the localisation loop is refused naming what is
/// missing, and a vision pose is sent without error.
#[test]
fn the_adapter_says_what_a_localiser_lacks_and_sends_vision_poses() {
    let _one = serial();
    let peer = Peer::start(&[]);
    let mut v = MavlinkVehicle::connect(&peer.address(), config()).expect("connect");
    let missing = v.sensor_suite().missing_for_localisation();
    assert_eq!(missing, ["a downward camera", "a downward range finder"]);
    let pose = aerie_agent::flying::vehicle::VisionPose {
        time_s: 1.0,
        position_m: [0.5, 0.25, 0.5],
        yaw_rad: 0.1,
        spread_m: 0.01,
        yaw_spread_rad: 0.01,
    };
    v.send_vision_pose(pose).expect("a vision pose is sent");
    let nan = aerie_agent::flying::vehicle::VisionPose {
        yaw_rad: f64::NAN,
        ..pose
    };
    assert!(v.send_vision_pose(nan).is_err());
}
