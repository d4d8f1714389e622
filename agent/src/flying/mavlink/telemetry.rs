//! What the autopilot has told us, kept as the latest of each message. The reading thread
//! applies frames here; the agent's thread reads a copy. Times are seconds on the adapter's
//! clock (since it connected), passed in by the reader.

use super::modes::{flight_mode, AutopilotKind};
use crate::flying::vehicle::{Battery, FlightMode};
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavLandedState, MavMessage, MavModeFlag, MavType,
};
use std::net::SocketAddr;

/// The autopilot this adapter talks to: the first flight controller that sent a heartbeat
/// (or the one named in the config). Everything else on the link is ignored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Autopilot {
    pub system_id: u8,
    pub component_id: u8,
    pub kind: AutopilotKind,
    pub mavtype: MavType,
    pub from: Option<SocketAddr>,
}

/// Multicopters only: the adapter's setpoints and take-off assume a vehicle that hovers.
pub fn is_multicopter(t: MavType) -> bool {
    matches!(
        t,
        MavType::MAV_TYPE_QUADROTOR
            | MavType::MAV_TYPE_HEXAROTOR
            | MavType::MAV_TYPE_OCTOROTOR
            | MavType::MAV_TYPE_TRICOPTER
            | MavType::MAV_TYPE_COAXIAL
            | MavType::MAV_TYPE_HELICOPTER
            | MavType::MAV_TYPE_DODECAROTOR
    )
}

#[derive(Debug, Clone, Default)]
pub struct Telemetry {
    pub autopilot: Option<Autopilot>,
    /// A flight controller that is not ours to fly (not a multicopter, or an autopilot we do
    /// not speak), remembered so that connecting can say why it gave up.
    pub refused: Option<String>,
    pub last_heartbeat_s: Option<f64>,
    pub custom_mode: u32,
    pub armed: bool,
    pub mode: Option<FlightMode>,
    /// LOCAL_POSITION_NED, and when it arrived.
    pub position_ned_m: Option<[f64; 3]>,
    pub velocity_ned_m_s: [f64; 3],
    pub position_at_s: f64,
    /// The autopilot's time_boot_ms of that position (the bench's latency probe).
    pub position_boot_ms: u32,
    pub attitude_ned_rad: [f64; 3],
    /// GLOBAL_POSITION_INT: latitude, longitude (degrees), altitude above mean sea level and
    /// above home (metres).
    pub global: Option<[f64; 4]>,
    pub battery: Option<Battery>,
    pub landed: Option<MavLandedState>,
    /// Frames from systems other than our autopilot, ignored.
    pub foreign_frames: u64,
    /// The latest CAMERA_IMAGE_CAPTURED: image index, capture_result (1: success), file_url.
    pub last_capture: Option<(i32, i8, String)>,
}

/// What a frame meant beyond the telemetry it updated.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    None,
    Ack {
        command: u32,
        result: String,
        accepted: bool,
        in_progress: bool,
    },
}

impl Telemetry {
    /// Takes one frame in; `target_system` restricts which autopilot may be chosen.
    pub fn apply(
        &mut self,
        system_id: u8,
        component_id: u8,
        from: Option<SocketAddr>,
        message: &MavMessage,
        now_s: f64,
        target_system: Option<u8>,
    ) -> Event {
        if self.autopilot.is_none() {
            if let MavMessage::HEARTBEAT(hb) = message {
                self.choose(system_id, component_id, from, hb, target_system);
            }
        }
        let Some(ap) = self.autopilot else {
            self.foreign_frames += 1;
            return Event::None;
        };
        if system_id != ap.system_id {
            self.foreign_frames += 1;
            return Event::None;
        }
        match message {
            MavMessage::HEARTBEAT(hb) => {
                // Other components of the same system (a camera, a gimbal) beat too; only the
                // autopilot's heartbeat says the link to the flight controller is alive.
                if component_id != ap.component_id {
                    return Event::None;
                }
                self.last_heartbeat_s = Some(now_s);
                self.custom_mode = hb.custom_mode;
                self.armed = hb
                    .base_mode
                    .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
                self.mode = Some(flight_mode(ap.kind, hb.custom_mode));
            }
            MavMessage::LOCAL_POSITION_NED(p) => {
                self.position_ned_m = Some([p.x as f64, p.y as f64, p.z as f64]);
                self.velocity_ned_m_s = [p.vx as f64, p.vy as f64, p.vz as f64];
                self.position_at_s = now_s;
                self.position_boot_ms = p.time_boot_ms;
            }
            MavMessage::ATTITUDE(a) => {
                self.attitude_ned_rad = [a.roll as f64, a.pitch as f64, a.yaw as f64];
            }
            MavMessage::GLOBAL_POSITION_INT(g) => {
                self.global = Some([
                    g.lat as f64 * 1e-7,
                    g.lon as f64 * 1e-7,
                    g.alt as f64 * 1e-3,
                    g.relative_alt as f64 * 1e-3,
                ]);
            }
            MavMessage::SYS_STATUS(s) => {
                self.battery = Some(Battery {
                    // -1 and u16::MAX mean "not known" in SYS_STATUS.
                    remaining: (s.battery_remaining >= 0)
                        .then(|| s.battery_remaining as f64 / 100.0),
                    voltage_v: (s.voltage_battery != u16::MAX)
                        .then(|| s.voltage_battery as f64 / 1000.0),
                });
            }
            MavMessage::EXTENDED_SYS_STATE(e) => self.landed = Some(e.landed_state),
            MavMessage::CAMERA_IMAGE_CAPTURED(c) => {
                self.last_capture = Some((
                    c.image_index,
                    c.capture_result.bits(),
                    c.file_url.to_str().unwrap_or("").to_string(),
                ));
            }
            MavMessage::COMMAND_ACK(ack) => {
                use mavlink::dialects::ardupilotmega::MavResult;
                return Event::Ack {
                    command: ack.command as u32,
                    result: format!("{:?}", ack.result),
                    accepted: ack.result == MavResult::MAV_RESULT_ACCEPTED,
                    in_progress: ack.result == MavResult::MAV_RESULT_IN_PROGRESS,
                };
            }
            _ => {}
        }
        Event::None
    }

    fn choose(
        &mut self,
        system_id: u8,
        component_id: u8,
        from: Option<SocketAddr>,
        hb: &mavlink::dialects::ardupilotmega::HEARTBEAT_DATA,
        target_system: Option<u8>,
    ) {
        if hb.autopilot == MavAutopilot::MAV_AUTOPILOT_INVALID
            || hb.mavtype == MavType::MAV_TYPE_GCS
            || target_system.is_some_and(|t| t != system_id)
        {
            return;
        }
        let kind = match hb.autopilot {
            MavAutopilot::MAV_AUTOPILOT_PX4 => AutopilotKind::Px4,
            MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA => AutopilotKind::ArduPilot,
            other => {
                self.refused = Some(format!(
                    "system {system_id} is a {other:?} autopilot; aerie speaks PX4 and ArduPilot"
                ));
                return;
            }
        };
        if !is_multicopter(hb.mavtype) {
            self.refused = Some(format!(
                "system {system_id} is a {:?}, not a multicopter",
                hb.mavtype
            ));
            return;
        }
        self.autopilot = Some(Autopilot {
            system_id,
            component_id,
            kind,
            mavtype: hb.mavtype,
            from,
        });
    }

    /// The landed state if the autopilot sends one, else a guess from being disarmed.
    pub fn on_ground(&self) -> bool {
        match self.landed {
            Some(MavLandedState::MAV_LANDED_STATE_ON_GROUND) => true,
            Some(MavLandedState::MAV_LANDED_STATE_UNDEFINED) | None => !self.armed,
            Some(_) => false,
        }
    }
}
