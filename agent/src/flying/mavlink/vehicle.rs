//! `MavlinkVehicle`: the agent's `Vehicle` over MAVLink, for PX4 (offboard) and ArduPilot
//! (guided). Commands that the autopilot acknowledges (arm, take-off, mode, land) wait for
//! their COMMAND_ACK, with retries; positions become the setpoint the writer thread streams.
//! Any failsafe (lost link, low battery, a mode the agent did not ask for) latches: from then
//! on every command is refused (after a low battery, landing and disarming still go through),
//! and `advance` reports it, so the executive stops and says why. `emergency_stop` is always
//! sent while the link lives.

use super::camera::load_photo;
use super::config::MavlinkConfig;
use super::frames::{enu_attitude_from_ned, enu_from_ned, ned_yaw_from_enu};
use super::link::{Link, LinkError};
use super::modes::{setpoint_mode, AutopilotKind};
use super::session::{land_params, lock, read_loop, write_loop, ModeWatch, Shared, Stats, Stream};
use super::telemetry::Autopilot;
use crate::flying::vehicle::{
    check_duration, Failsafe, FlightMode, Image, LinkHealth, SensorSuite, Vehicle, VehicleCommand,
    VehicleError, VehicleState, VehicleStatus, VisionPose,
};
use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage, VISION_POSITION_ESTIMATE_DATA};
use std::collections::VecDeque;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// Why connecting failed.
#[derive(Debug, thiserror::Error)]
pub enum ConnectError {
    #[error(transparent)]
    Link(#[from] LinkError),
    #[error("bad MAVLink config: {0}")]
    Config(String),
    #[error("no autopilot answered on {address} within {timeout_s} s")]
    NoAutopilot { address: String, timeout_s: f64 },
    #[error("the autopilot on {address} cannot be flown by aerie: {why}")]
    Unsupported { address: String, why: String },
}

/// The force-disarm magic number (MAV_CMD_COMPONENT_ARM_DISARM param2) that PX4 and ArduPilot
/// honour in the air.
const FORCE_DISARM: f32 = 21196.0;

pub struct MavlinkVehicle {
    shared: Arc<Shared>,
    autopilot: Autopilot,
    threads: Vec<JoinHandle<()>>,
    photo_sequence: f32,
}

impl MavlinkVehicle {
    /// Opens `address` (`udpin:`, `udpout:`, `tcpout:`, `tcpin:`, `serial:PORT:BAUD`), starts
    /// the reading and writing threads, and waits for a multicopter autopilot's heartbeat.
    pub fn connect(address: &str, config: MavlinkConfig) -> Result<Self, ConnectError> {
        config.check().map_err(ConnectError::Config)?;
        let link = Link::open(address, Duration::from_millis(20))?;
        let shared = Arc::new(Shared::new(link, config));
        let threads = vec![
            spawn("mavlink-read", &shared, read_loop),
            spawn("mavlink-write", &shared, write_loop),
        ];
        let mut vehicle = Self {
            shared,
            // Replaced below once the autopilot is heard.
            autopilot: Autopilot {
                system_id: 0,
                component_id: 0,
                kind: AutopilotKind::Px4,
                mavtype: mavlink::dialects::ardupilotmega::MavType::MAV_TYPE_GENERIC,
                from: None,
            },
            threads,
            photo_sequence: 0.0,
        };
        let timeout_s = vehicle.shared.config.heartbeat_timeout_s;
        let deadline = vehicle.shared.now_s() + timeout_s;
        loop {
            let (chosen, refused) = {
                let t = lock(&vehicle.shared.telemetry);
                (t.autopilot, t.refused.clone())
            };
            if let Some(ap) = chosen {
                vehicle.autopilot = ap;
                return Ok(vehicle);
            }
            if vehicle.shared.now_s() > deadline {
                let address = address.to_string();
                return Err(match refused {
                    Some(why) => ConnectError::Unsupported { address, why },
                    None => ConnectError::NoAutopilot { address, timeout_s },
                });
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    pub fn autopilot(&self) -> Autopilot {
        self.autopilot
    }

    /// The local address of a UDP link.
    pub fn local_addr(&self) -> Option<std::net::SocketAddr> {
        self.shared.link.local_addr()
    }

    /// Setpoint send times and ACK latencies so far, for `bench mavlink`.
    pub fn stats(&self) -> Stats {
        lock(&self.shared.stats).clone()
    }

    /// When the latest LOCAL_POSITION_NED arrived (and so became the state), with the
    /// time_boot_ms it carried: the bench's telemetry-to-state probe.
    pub fn last_position_probe(&self) -> Option<(std::time::Instant, u32)> {
        let t = lock(&self.shared.telemetry);
        t.position_ned_m.map(|_| {
            (
                self.shared.clock_origin() + Duration::from_secs_f64(t.position_at_s),
                t.position_boot_ms,
            )
        })
    }

    /// Any COMMAND_LONG, acknowledged with retries like the adapter's own: for commands the
    /// trait has no verb for. Returns the seconds from the last send to its ACK.
    pub fn command_long(
        &self,
        name: &str,
        command: MavCmd,
        params: [f32; 7],
    ) -> Result<f64, VehicleError> {
        if let Some(e) = self.refusal() {
            return Err(e);
        }
        self.command_acked(name, command, params)?;
        Ok(lock(&self.shared.stats)
            .ack_latency_s
            .last()
            .copied()
            .unwrap_or(0.0))
    }

    /// The first latched failsafe as the error the agent gets.
    fn refusal(&self) -> Option<VehicleError> {
        let c = lock(&self.shared.control);
        c.failsafes.first().map(|f| match f {
            Failsafe::LinkLost { silent_s } => VehicleError::LinkLost {
                silent_s: *silent_s,
            },
            other => VehicleError::TakenOver(other.clone()),
        })
    }

    /// Sends a COMMAND_LONG until it is acknowledged, denied, or every try has timed out.
    fn command_acked(
        &self,
        name: &str,
        command: MavCmd,
        params: [f32; 7],
    ) -> Result<(), VehicleError> {
        let cfg = &self.shared.config;
        let id = command as u32;
        for attempt in 0..cfg.command_tries {
            if let Some(lost @ VehicleError::LinkLost { .. }) = self.refusal() {
                return Err(lost);
            }
            let sent_at = self.shared.now_s();
            self.shared
                .command_long(command, params, attempt.min(255) as u8);
            let mut deadline = sent_at + cfg.ack_timeout_s;
            let mut acks = lock(&self.shared.acks);
            loop {
                let answer = acks
                    .seen
                    .iter()
                    .rev()
                    .find(|a| a.command == id && a.at_s >= sent_at)
                    .copied();
                if let Some(a) = answer {
                    if a.in_progress {
                        // Still working on it (ArduPilot's take-off): give it another timeout.
                        deadline = a.at_s + cfg.ack_timeout_s;
                        acks.seen.retain(|s| s.at_s != a.at_s || s.command != id);
                    } else if a.accepted {
                        drop(acks);
                        lock(&self.shared.stats)
                            .ack_latency_s
                            .push(a.at_s - sent_at);
                        return Ok(());
                    } else {
                        return Err(VehicleError::Denied {
                            command: name.to_string(),
                            result: acks.results[a.result_index].clone(),
                        });
                    }
                }
                let now = self.shared.now_s();
                if now >= deadline {
                    break;
                }
                acks = self
                    .shared
                    .ack_arrived
                    .wait_timeout(acks, Duration::from_secs_f64(deadline - now))
                    .map(|(g, _)| g)
                    .unwrap_or_else(|p| p.into_inner().0);
            }
        }
        Err(VehicleError::NoAnswer {
            command: name.to_string(),
            tries: cfg.command_tries,
            timeout_s: cfg.ack_timeout_s,
        })
    }

    fn set_mode(&self, name: &str, (main, sub): (f32, f32)) -> Result<(), VehicleError> {
        // param1: MAV_MODE_FLAG_CUSTOM_MODE_ENABLED; param2/3 the autopilot's custom mode.
        self.command_acked(
            name,
            MavCmd::MAV_CMD_DO_SET_MODE,
            [1.0, main, sub, 0.0, 0.0, 0.0, 0.0],
        )
    }

    fn fenced(&self, cmd: &VehicleCommand, points: &[[f64; 3]]) -> Result<(), VehicleError> {
        if let Some(fence) = &self.shared.config.geofence {
            for p in points {
                fence.check(*p).map_err(|e| VehicleError::Refused {
                    command: format!("{cmd:?}"),
                    why: e.to_string(),
                })?;
            }
        }
        Ok(())
    }

    fn current_ned(&self) -> Result<[f64; 3], VehicleError> {
        lock(&self.shared.telemetry).position_ned_m.ok_or_else(|| {
            VehicleError::Link("no LOCAL_POSITION_NED from the autopilot yet".into())
        })
    }

    /// Points the setpoint stream somewhere (starting it if needed), then makes sure the
    /// autopilot flies it: OFFBOARD after the warm-up on PX4, GUIDED on ArduPilot.
    fn stream_to(
        &self,
        target_ned_m: [f64; 3],
        yaw_ned_rad: Option<f64>,
        route: VecDeque<[f64; 3]>,
    ) -> Result<(), VehicleError> {
        let now = self.shared.now_s();
        let started_at_s = {
            let mut c = lock(&self.shared.control);
            let started_at_s = c.stream.as_ref().map_or(now, |s| s.started_at_s);
            c.stream = Some(Stream {
                target_ned_m,
                yaw_ned_rad,
                route_ned_m: route,
                started_at_s,
            });
            started_at_s
        };
        let in_setpoint_mode = {
            let c = lock(&self.shared.control);
            c.watch.expected == [FlightMode::Offboard]
        };
        if in_setpoint_mode {
            return Ok(());
        }
        if self.autopilot.kind == AutopilotKind::Px4 {
            let wait = self.shared.config.offboard_warmup_s - (self.shared.now_s() - started_at_s);
            if wait > 0.0 {
                self.wait(wait)?;
            }
        }
        self.expecting(vec![FlightMode::Offboard], || {
            self.set_mode(
                "set mode OFFBOARD/GUIDED",
                setpoint_mode(self.autopilot.kind),
            )
        })
    }

    /// Runs a command that changes the autopilot's mode, watching for the new modes from
    /// before it is sent: the heartbeat that shows the change may arrive before the ACK. If
    /// the command fails, the old watch is back.
    fn expecting(
        &self,
        modes: Vec<FlightMode>,
        send: impl FnOnce() -> Result<(), VehicleError>,
    ) -> Result<(), VehicleError> {
        let before = std::mem::replace(
            &mut lock(&self.shared.control).watch,
            ModeWatch::expect(modes),
        );
        let result = send();
        if result.is_err() {
            let mut c = lock(&self.shared.control);
            // A failsafe that latched meanwhile cleared the watch; leave it cleared.
            if c.failsafes.is_empty() {
                c.watch = before;
            }
        }
        result
    }

    /// Waits `seconds` of wall time, reporting a failsafe as soon as one latches.
    fn wait(&self, seconds: f64) -> Result<(), VehicleError> {
        let end = self.shared.now_s() + seconds;
        loop {
            if let Some(e) = self.refusal() {
                return Err(e);
            }
            let left = end - self.shared.now_s();
            if left <= 0.0 {
                return Ok(());
            }
            std::thread::sleep(Duration::from_secs_f64(left.min(0.01)));
        }
    }

    fn arm_or_disarm(&self, arm: bool, force: bool) -> Result<(), VehicleError> {
        let name = match (arm, force) {
            (true, _) => "arm",
            (false, false) => "disarm",
            (false, true) => "emergency stop",
        };
        let param2 = if force { FORCE_DISARM } else { 0.0 };
        self.command_acked(
            name,
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [f32::from(u8::from(arm)), param2, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    }

    fn take_off_to(&mut self, altitude_m: f64, cmd: &VehicleCommand) -> Result<(), VehicleError> {
        let here = self.state()?;
        let target = [here.position_m[0], here.position_m[1], altitude_m];
        self.fenced(cmd, &[target])?;
        let target_ned = self.shared.frame().ned_from_plan(target);
        let climb_m = altitude_m - here.position_m[2];
        let param7 = match self.autopilot.kind {
            // PX4 takes the altitude above mean sea level.
            AutopilotKind::Px4 => lock(&self.shared.telemetry)
                .global
                .map_or(f32::NAN, |g| (g[2] + climb_m) as f32),
            // ArduPilot (in GUIDED, armed) takes it above home.
            AutopilotKind::ArduPilot => (-target_ned[2]) as f32,
        };
        let expected = match self.autopilot.kind {
            AutopilotKind::Px4 => vec![FlightMode::TakeOff, FlightMode::Hold],
            AutopilotKind::ArduPilot => vec![FlightMode::Offboard],
        };
        self.expecting(expected, || {
            self.command_acked(
                "take off",
                MavCmd::MAV_CMD_NAV_TAKEOFF,
                [0.0, 0.0, 0.0, f32::NAN, f32::NAN, f32::NAN, param7],
            )
        })?;
        let mut c = lock(&self.shared.control);
        // PX4: start streaming the take-off point now, so OFFBOARD can engage at once
        // afterwards (ArduPilot would fly the setpoint instead of its take-off).
        if self.autopilot.kind == AutopilotKind::Px4 {
            c.stream = Some(Stream {
                target_ned_m: target_ned,
                yaw_ned_rad: None,
                route_ned_m: VecDeque::new(),
                started_at_s: self.shared.now_s(),
            });
        }
        Ok(())
    }
}

fn spawn(name: &str, shared: &Arc<Shared>, body: fn(&Shared)) -> JoinHandle<()> {
    let shared = Arc::clone(shared);
    std::thread::Builder::new()
        .name(name.into())
        .spawn(move || body(&shared))
        .expect("spawning a thread (out of memory or threads)")
}

impl Drop for MavlinkVehicle {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Vehicle for MavlinkVehicle {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        let t = lock(&self.shared.telemetry);
        let p = t.position_ned_m.ok_or_else(|| {
            VehicleError::Link("no LOCAL_POSITION_NED from the autopilot yet".into())
        })?;
        Ok(VehicleState {
            time_s: t.position_at_s,
            position_m: self.shared.frame().plan_from_ned(p),
            velocity_m_s: enu_from_ned(t.velocity_ned_m_s),
            attitude_rad: enu_attitude_from_ned(t.attitude_ned_rad),
            armed: t.armed,
            on_ground: t.on_ground(),
        })
    }

    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        cmd.check()?;
        // After a low battery the vehicle is landing on our word, and landing or disarming
        // still fits; after a takeover the pilot (or the autopilot's failsafe) flies, and even
        // a landing would take the vehicle back from them; a lost link carries nothing.
        let stopping = matches!(cmd, VehicleCommand::Land | VehicleCommand::Disarm);
        if let Some(e) = self.refusal() {
            let only_battery = lock(&self.shared.control)
                .failsafes
                .iter()
                .all(|f| matches!(f, Failsafe::LowBattery { .. }));
            if !(stopping && only_battery) {
                return Err(e);
            }
        }
        let frame = self.shared.frame();
        match &cmd {
            VehicleCommand::Arm => {
                if self.autopilot.kind == AutopilotKind::ArduPilot {
                    self.set_mode("set mode GUIDED", setpoint_mode(AutopilotKind::ArduPilot))?;
                }
                self.arm_or_disarm(true, false)
            }
            VehicleCommand::Disarm => self.arm_or_disarm(false, false),
            VehicleCommand::TakeOff { altitude_m } => self.take_off_to(*altitude_m, &cmd),
            VehicleCommand::GoTo { position_m } => {
                self.fenced(&cmd, &[*position_m])?;
                self.stream_to(frame.ned_from_plan(*position_m), None, VecDeque::new())
            }
            VehicleCommand::FollowWaypoints { waypoints_m } => {
                self.fenced(&cmd, waypoints_m)?;
                let mut route: VecDeque<[f64; 3]> = waypoints_m
                    .iter()
                    .map(|p| frame.ned_from_plan(*p))
                    .collect();
                match route.pop_front() {
                    Some(first) => self.stream_to(first, None, route),
                    None => self.command(VehicleCommand::Hold),
                }
            }
            VehicleCommand::Hold => {
                let here = self.current_ned()?;
                self.stream_to(here, None, VecDeque::new())
            }
            VehicleCommand::Yaw { yaw_rad } => {
                let here = self.current_ned()?;
                self.stream_to(here, Some(ned_yaw_from_enu(*yaw_rad)), VecDeque::new())
            }
            VehicleCommand::Land => {
                {
                    let mut c = lock(&self.shared.control);
                    c.stream = None;
                    c.watch = ModeWatch::default();
                }
                self.command_acked("land", MavCmd::MAV_CMD_NAV_LAND, land_params())
            }
        }
    }

    /// Waits `dt_s` of wall time (a real vehicle keeps its own clock) and returns the latest
    /// state; a failsafe that latched meanwhile is the error.
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        let dt_s = check_duration("advance", dt_s)?;
        self.wait(dt_s)?;
        self.state()
    }

    /// Triggers the camera (MAV_CMD_IMAGE_START_CAPTURE) and waits for the
    /// CAMERA_IMAGE_CAPTURED that follows it; the image is read from its `file://` URI (see
    /// [`super::camera`]). The setpoint stream goes on meanwhile (its own thread), so the
    /// vehicle holds where the photo was asked for.
    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        if let Some(e) = self.refusal() {
            return Err(e);
        }
        self.photo_sequence += 1.0;
        let index = self.photo_sequence;
        // Only an answer to this trigger counts, whatever the camera's own numbering is.
        lock(&self.shared.telemetry).last_capture = None;
        self.command_acked(
            "image capture",
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 0.0, 1.0, index, f32::NAN, f32::NAN, f32::NAN],
        )?;
        let timeout_s = self.shared.config.photo_timeout_s;
        let deadline = self.shared.now_s() + timeout_s;
        loop {
            if let Some(e) = self.refusal() {
                return Err(e);
            }
            let capture = lock(&self.shared.telemetry).last_capture.clone();
            if let Some((i, result, url)) = capture {
                if result != 1 {
                    return Err(VehicleError::NoCamera(format!(
                        "the camera reported image {i} as failed (capture_result {result})"
                    )));
                }
                return load_photo(&url).map_err(|e| VehicleError::NoCamera(e.to_string()));
            }
            if self.shared.now_s() >= deadline {
                return Err(VehicleError::NoCamera(format!(
                    "the camera was triggered but reported no CAMERA_IMAGE_CAPTURED within \
                     {timeout_s} s"
                )));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn status(&self) -> VehicleStatus {
        let now = self.shared.now_s();
        let t = lock(&self.shared.telemetry);
        let c = lock(&self.shared.control);
        let counters = &self.shared.link.counters;
        VehicleStatus {
            mode: t.mode.clone(),
            battery: t.battery,
            link: LinkHealth {
                heartbeat_age_s: t.last_heartbeat_s.map(|h| now - h),
                frames_received: counters.frames.load(Ordering::Relaxed),
                garbage_bytes: counters.garbage_bytes.load(Ordering::Relaxed),
                lost: c
                    .failsafes
                    .iter()
                    .any(|f| matches!(f, Failsafe::LinkLost { .. })),
            },
            failsafes: c.failsafes.clone(),
        }
    }

    /// What it passes on: none of the sensors' raw streams (an autopilot keeps its IMU and
    /// range finder, and a companion computer films the floor), but it takes an external
    /// vision pose. A localiser on this vehicle therefore says it lacks the camera and the
    /// range finder, rather than failing later.
    fn sensor_suite(&self) -> SensorSuite {
        SensorSuite {
            external_vision: true,
            ..SensorSuite::default()
        }
    }

    /// VISION_POSITION_ESTIMATE in the autopilot's local NED frame. Roll and pitch go as 0:
    /// PX4's EKF2 and ArduPilot's EKF3 fuse an external vision pose's position and heading
    /// (EKF2_EV_CTRL, VISO_TYPE), not its tilt, which the autopilot's own IMU knows better.
    fn send_vision_pose(&mut self, pose: VisionPose) -> Result<(), VehicleError> {
        if let Some(refused) = self.refusal() {
            return Err(refused);
        }
        let finite = pose.position_m.iter().all(|v| v.is_finite()) && pose.yaw_rad.is_finite();
        if !finite || pose.time_s < 0.0 {
            return Err(VehicleError::Refused {
                command: format!("{pose:?}"),
                why: "a vision pose must be finite, at a time not before the link opened".into(),
            });
        }
        let [x, y, z] = self.shared.frame().ned_from_plan(pose.position_m);
        let message = MavMessage::VISION_POSITION_ESTIMATE(VISION_POSITION_ESTIMATE_DATA {
            usec: (pose.time_s * 1e6) as u64,
            x: x as f32,
            y: y as f32,
            z: z as f32,
            roll: 0.0,
            pitch: 0.0,
            yaw: ned_yaw_from_enu(pose.yaw_rad) as f32,
        });
        if self.shared.send(&message) {
            Ok(())
        } else {
            Err(VehicleError::Link(
                "the vision pose could not be sent".into(),
            ))
        }
    }

    fn emergency_stop(&mut self) -> Result<(), VehicleError> {
        lock(&self.shared.control).stream = None;
        self.arm_or_disarm(false, true)
    }
}
