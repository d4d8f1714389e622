//! `fly_steps_mavlink` (what `aerie fly --vehicle mavlink:ADDR` calls) against the pymavlink
//! autopilot emulator, an implementation of PX4's side that is not ours, with a fault each: a
//! link that goes dead, a pilot who flips the mode switch, a command the autopilot denies. The
//! flight must stop commanding at once and its result must name what happened; the emulator
//! counts what it still received after the fault. Each run is bounded by the emulator's
//! `--max-s` and the executive's own timeouts.

use aerie_agent::indoor::command::Step;
use aerie_agent::indoor::world::World;
use aerie_sim::verbs::fly::Flight;
use aerie_sim::verbs::fly_mavlink::{fly_steps_mavlink, MavlinkFlyRequest};
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::Receiver;
use std::time::Duration;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The pymavlink emulator, killed when dropped; its stdout lines arrive on `lines`.
struct Emulator {
    child: Child,
    lines: Receiver<String>,
    port: u16,
}

impl Emulator {
    fn start(args: &[&str]) -> Self {
        let python = repo_root().join(".venv-mavlink/bin/python");
        // CI runs scripts/setup.sh first: a missing virtualenv is a failure, not a skip.
        assert!(
            python.exists(),
            "run scripts/setup.sh: {}",
            python.display()
        );
        let mut child = Command::new(python)
            .arg(repo_root().join("agent/tests/mavlink_peer/px4_emulator.py"))
            .args(["--max-s", "40"])
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("the pymavlink emulator");
        let stdout = child.stdout.take().expect("piped");
        let (tx, lines) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        let first = lines
            .recv_timeout(Duration::from_secs(20))
            .expect("the emulator's port within 20 s");
        let port = first
            .strip_prefix("PORT ")
            .and_then(|p| p.trim().parse().ok())
            .unwrap_or_else(|| panic!("unexpected first line {first:?}"));
        Self { child, lines, port }
    }

    /// Closes its stdin (it stops) and returns its AFTER_FAULT line's fields.
    fn after_fault(mut self) -> AfterFault {
        drop(self.child.stdin.take());
        loop {
            let line = self
                .lines
                .recv_timeout(Duration::from_secs(10))
                .expect("the emulator's AFTER_FAULT line");
            if let Some(rest) = line.strip_prefix("AFTER_FAULT ") {
                let f: Vec<&str> = rest.split(' ').collect();
                return AfterFault {
                    fault: f[0].to_string(),
                    setpoints: f[2].parse().unwrap(),
                    last_setpoint_s: f[4].parse().unwrap(),
                    commands: f[6].to_string(),
                };
            }
        }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// What the emulator received after its fault.
#[derive(Debug)]
struct AfterFault {
    fault: String,
    setpoints: usize,
    /// Seconds from the fault to the last setpoint (-1: none).
    last_setpoint_s: f64,
    /// The COMMAND_LONGs' ids, or "none".
    commands: String,
}

/// Flies "go to the green room" (read as its one step; grounding is not what is tested) from
/// the indoor room's start against the emulator.
fn fly_against(emulator: &Emulator) -> Flight {
    let world = World::demo_room();
    let req = MavlinkFlyRequest::new(
        world.clone(),
        world.start,
        "go to the green room".into(),
        0,
        format!("udpout:127.0.0.1:{}", emulator.port),
    );
    fly_steps_mavlink(&req, &|_, _| Ok(vec![Step::Room("green".into())]))
}

fn failure(flight: &Flight) -> String {
    flight
        .summary
        .result
        .clone()
        .expect_err("the fault must fail the flight")
}

#[test]
fn a_link_that_goes_dead_mid_flight_stops_the_agent_and_is_named() {
    let _one = crate::one_at_a_time();
    let emulator = Emulator::start(&["--silent-after-s", "0.5"]);
    let flight = fly_against(&emulator);
    let why = failure(&flight);
    assert!(why.starts_with("link lost: no heartbeat for"), "{why}");
    assert!(flight
        .summary
        .result_line()
        .starts_with("result: failure: link lost"));
    let after = emulator.after_fault();
    assert_eq!(after.fault, "silence");
    // The stream runs until the link is declared lost (1.5 s without a heartbeat, and the
    // last one came at most a beat before the silence), then stops; no command follows.
    assert!(
        after.setpoints > 0,
        "it was streaming when the link died: {after:?}"
    );
    assert!(after.last_setpoint_s < 1.5 + 0.3, "{after:?}");
    assert_eq!(after.commands, "none", "{after:?}");
    assert!(
        !flight.trajectory.is_empty(),
        "the telemetry up to the loss is kept"
    );
}

#[test]
fn a_pilot_who_takes_over_stops_the_agent_at_once_and_is_named() {
    let _one = crate::one_at_a_time();
    let emulator = Emulator::start(&["--pilot-after-s", "0.5"]);
    let flight = fly_against(&emulator);
    let why = failure(&flight);
    assert!(
        why.starts_with("taken over by the pilot (mode position)"),
        "{why}"
    );
    let after = emulator.after_fault();
    assert_eq!(after.fault, "pilot");
    // The switch is announced by a heartbeat at once; a setpoint or two may be on the wire.
    assert!(after.last_setpoint_s < 0.2, "{after:?}");
    assert_eq!(after.commands, "none", "{after:?}");
}

#[test]
fn a_denied_offboard_request_stops_the_agent_and_is_named() {
    let _one = crate::one_at_a_time();
    let emulator = Emulator::start(&["--deny", "mode"]);
    let flight = fly_against(&emulator);
    let why = failure(&flight);
    assert!(
        why.starts_with(
            "refused: command set mode OFFBOARD/GUIDED denied by the vehicle: MAV_RESULT_DENIED"
        ),
        "{why}"
    );
    let after = emulator.after_fault();
    assert_eq!(after.fault, "denial");
    // Nothing more: no landing asked for, no retry; the take-off point's stream ends with
    // the flight.
    assert_eq!(after.commands, "none", "{after:?}");
    assert!(after.last_setpoint_s < 0.2, "{after:?}");
}
