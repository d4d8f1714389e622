//! The adapter's two threads and what they share. The reader applies every frame to the
//! telemetry and files COMMAND_ACKs; the writer beats our heartbeat at 1 Hz, streams the
//! setpoint at the configured rate whatever the agent is doing (PX4 leaves offboard a second
//! after the stream stops), watches the autopilot's heartbeat, and carries out the guards'
//! landing. Both read the one clock, `Shared::now_s`: reading a clock is their job.

use super::config::MavlinkConfig;
use super::frames::PlanFrame;
use super::guards::battery_says_land;
use super::link::Link;
use super::telemetry::{Event, Telemetry};
use crate::flying::vehicle::{Failsafe, FlightMode};
use mavlink::dialects::ardupilotmega::{
    MavCmd, MavFrame, MavMessage, MavModeFlag, MavState, MavType, PositionTargetTypemask,
    COMMAND_LONG_DATA, HEARTBEAT_DATA, SET_POSITION_TARGET_LOCAL_NED_DATA,
};
use mavlink::MavHeader;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// How many setpoint send times the bench can read back.
const SEND_LOG: usize = 20_000;

/// The setpoint the writer streams: a position (local NED) and a heading, then the rest of a
/// route, taken in turn as each point is passed.
#[derive(Debug, Clone, PartialEq)]
pub struct Stream {
    pub target_ned_m: [f64; 3],
    pub yaw_ned_rad: Option<f64>,
    pub route_ned_m: VecDeque<[f64; 3]>,
    pub started_at_s: f64,
}

/// Which modes the agent expects the autopilot in; a different one, once an expected one has
/// been seen, means something else took the vehicle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModeWatch {
    pub expected: Vec<FlightMode>,
    pub seen: bool,
}

impl ModeWatch {
    pub fn expect(expected: Vec<FlightMode>) -> Self {
        Self {
            expected,
            seen: false,
        }
    }

    /// The mode that took over, if this heartbeat's mode is one.
    pub fn observe(&mut self, mode: &FlightMode) -> Option<FlightMode> {
        if self.expected.is_empty() {
            return None;
        }
        if self.expected.contains(mode) {
            self.seen = true;
            None
        } else if self.seen {
            Some(mode.clone())
        } else {
            None
        }
    }
}

#[derive(Debug, Default)]
pub struct Control {
    pub stream: Option<Stream>,
    pub watch: ModeWatch,
    /// Latched: once set, the agent's commands are refused (no blind resume).
    pub failsafes: Vec<Failsafe>,
    /// The battery guard's landing, retried by the writer until the autopilot is landing.
    pub landing_for_battery: bool,
}

#[derive(Debug, Clone, Copy)]
pub struct AckSeen {
    pub command: u32,
    pub accepted: bool,
    pub in_progress: bool,
    pub at_s: f64,
    pub result_index: usize,
}

#[derive(Debug, Default)]
pub struct Acks {
    pub seen: Vec<AckSeen>,
    pub results: Vec<String>,
}

/// Figures for `bench mavlink`: when setpoints left, and how long ACKs and telemetry took.
#[derive(Debug, Default, Clone)]
pub struct Stats {
    pub setpoint_sent_s: VecDeque<f64>,
    pub setpoints_sent: u64,
    pub ack_latency_s: Vec<f64>,
}

pub struct Shared {
    pub link: Link,
    pub config: MavlinkConfig,
    clock: Instant,
    pub stop: AtomicBool,
    sequence: AtomicU8,
    pub telemetry: Mutex<Telemetry>,
    pub control: Mutex<Control>,
    pub acks: Mutex<Acks>,
    pub ack_arrived: Condvar,
    pub stats: Mutex<Stats>,
}

/// A poisoned lock means a thread of ours panicked; the data is still the latest we had.
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    pub fn new(link: Link, config: MavlinkConfig) -> Self {
        Self {
            link,
            config,
            clock: Instant::now(),
            stop: AtomicBool::new(false),
            sequence: AtomicU8::new(0),
            telemetry: Mutex::new(Telemetry::default()),
            control: Mutex::new(Control::default()),
            acks: Mutex::new(Acks::default()),
            ack_arrived: Condvar::new(),
            stats: Mutex::new(Stats::default()),
        }
    }

    /// The instant `now_s` counts from.
    pub fn clock_origin(&self) -> Instant {
        self.clock
    }

    pub fn now_s(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    pub fn frame(&self) -> PlanFrame {
        self.config.frame
    }

    /// Sends one message from us; a send error is left to the heartbeat watch to report (a
    /// link that cannot send soon stops hearing answers too).
    pub fn send(&self, message: &MavMessage) -> bool {
        let header = MavHeader {
            system_id: self.config.system_id as u32,
            component_id: self.config.component_id,
            sequence: self.sequence.fetch_add(1, Ordering::Relaxed),
        };
        self.link.send(header, message).is_ok()
    }

    pub fn command_long(&self, command: MavCmd, params: [f32; 7], confirmation: u8) -> bool {
        let (target_system, target_component) = {
            let t = lock(&self.telemetry);
            t.autopilot
                .map(|a| (a.system_id, a.component_id))
                .unwrap_or((1, 1))
        };
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            param5: params[4],
            param6: params[5],
            param7: params[6],
            command,
            target_system,
            target_component,
            confirmation,
        }))
    }

    pub fn latch(&self, control: &mut Control, failsafe: Failsafe) {
        let same_kind =
            |f: &Failsafe| std::mem::discriminant(f) == std::mem::discriminant(&failsafe);
        if !control.failsafes.iter().any(same_kind) {
            control.failsafes.push(failsafe);
        }
        // The agent's setpoints stop with any failsafe: the autopilot's own failsafe (or the
        // pilot) flies now, and a stream that came back with the link would resume blindly.
        control.stream = None;
        control.watch = ModeWatch::default();
    }
}

/// The reading thread: until told to stop.
pub fn read_loop(shared: &Shared) {
    while !shared.stop.load(Ordering::Relaxed) {
        for frame in shared.link.recv() {
            let now = shared.now_s();
            let system_id = u8::try_from(frame.header.system_id).unwrap_or(0);
            let (event, mode, battery, chosen_from) = {
                let mut t = lock(&shared.telemetry);
                let had = t.autopilot.is_some();
                let event = t.apply(
                    system_id,
                    frame.header.component_id,
                    frame.from,
                    &frame.message,
                    now,
                    shared.config.target_system,
                );
                let chosen_from = (!had).then(|| t.autopilot.and_then(|a| a.from)).flatten();
                let is_heartbeat = matches!(frame.message, MavMessage::HEARTBEAT(_))
                    && t.last_heartbeat_s == Some(now);
                let mode = if is_heartbeat { t.mode.clone() } else { None };
                let battery = matches!(frame.message, MavMessage::SYS_STATUS(_))
                    .then(|| t.battery.and_then(|b| b.remaining))
                    .flatten();
                (event, mode, battery, chosen_from)
            };
            if let Some(from) = chosen_from {
                if shared.link.peer().is_none() {
                    shared.link.pin_peer(from);
                }
            }
            if let Some(mode) = mode {
                let mut c = lock(&shared.control);
                if let Some(taken) = c.watch.observe(&mode) {
                    shared.latch(&mut c, Failsafe::ModeTakenOver { mode: taken });
                }
                if c.landing_for_battery && mode == FlightMode::Land {
                    c.landing_for_battery = false;
                }
            }
            if let Some(remaining) = battery {
                if battery_says_land(Some(remaining), shared.config.land_below_battery) {
                    let mut c = lock(&shared.control);
                    let fresh = !c
                        .failsafes
                        .iter()
                        .any(|f| matches!(f, Failsafe::LowBattery { .. }));
                    if fresh {
                        shared.latch(&mut c, Failsafe::LowBattery { remaining });
                        c.landing_for_battery = true;
                    }
                }
            }
            if let Event::Ack {
                command,
                result,
                accepted,
                in_progress,
            } = event
            {
                let mut acks = lock(&shared.acks);
                acks.results.push(result);
                let result_index = acks.results.len() - 1;
                acks.seen.push(AckSeen {
                    command,
                    accepted,
                    in_progress,
                    at_s: now,
                    result_index,
                });
                // Keep the list short: the waiters only look at the recent ones.
                if acks.seen.len() > 64 {
                    acks.seen.drain(..32);
                }
                shared.ack_arrived.notify_all();
            }
        }
    }
}

/// The writing thread: heartbeat, setpoints, the heartbeat watch and the battery landing.
pub fn write_loop(shared: &Shared) {
    let period = 1.0 / shared.config.setpoint_rate_hz;
    let mut next = shared.now_s();
    let mut next_heartbeat = next;
    let mut next_land_try = next;
    while !shared.stop.load(Ordering::Relaxed) {
        let now = shared.now_s();
        if now >= next_heartbeat {
            shared.send(&our_heartbeat());
            next_heartbeat += 1.0;
            if next_heartbeat < now {
                next_heartbeat = now + 1.0;
            }
        }
        let (silent_s, position_ned) = {
            let t = lock(&shared.telemetry);
            (t.last_heartbeat_s.map(|h| now - h), t.position_ned_m)
        };
        let mut c = lock(&shared.control);
        if let Some(silent_s) = silent_s {
            if silent_s > shared.config.link_lost_after_s
                && !c
                    .failsafes
                    .iter()
                    .any(|f| matches!(f, Failsafe::LinkLost { .. }))
            {
                shared.latch(&mut c, Failsafe::LinkLost { silent_s });
            }
        }
        if c.landing_for_battery && now >= next_land_try {
            shared.command_long(MavCmd::MAV_CMD_NAV_LAND, land_params(), 0);
            next_land_try = now + 1.0;
        }
        if let Some(stream) = c.stream.as_mut() {
            if let (Some(p), Some(next_point)) = (position_ned, stream.route_ned_m.front()) {
                let d = crate::flying::vehicle::norm(crate::flying::vehicle::sub(
                    stream.target_ned_m,
                    p,
                ));
                if d < shared.config.waypoint_pass_m {
                    stream.target_ned_m = *next_point;
                    stream.route_ned_m.pop_front();
                }
            }
            let message = setpoint_message(stream);
            drop(c);
            shared.send(&message);
            let mut s = lock(&shared.stats);
            s.setpoints_sent += 1;
            s.setpoint_sent_s.push_back(shared.now_s());
            if s.setpoint_sent_s.len() > SEND_LOG {
                s.setpoint_sent_s.pop_front();
            }
        } else {
            drop(c);
        }
        next += period;
        let now = shared.now_s();
        if next < now - period {
            // We fell behind (a stalled machine): start the cadence again rather than burst.
            next = now + period;
        }
        if next > now {
            std::thread::sleep(Duration::from_secs_f64(next - now));
        }
    }
}

fn our_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
        autopilot: mavlink::dialects::ardupilotmega::MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// NAV_LAND where the vehicle is: NaN for "current" position and yaw.
pub fn land_params() -> [f32; 7] {
    [0.0, 0.0, 0.0, f32::NAN, f32::NAN, f32::NAN, f32::NAN]
}

fn setpoint_message(stream: &Stream) -> MavMessage {
    // Position only (velocity, acceleration and yaw rate ignored), plus yaw when one is set.
    let mut mask = PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VX_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VY_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VZ_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AX_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AY_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AZ_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
    if stream.yaw_ned_rad.is_none() {
        mask |= PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE;
    }
    let [x, y, z] = stream.target_ned_m;
    MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms: 0,
        x: x as f32,
        y: y as f32,
        z: z as f32,
        yaw: stream.yaw_ned_rad.unwrap_or(0.0) as f32,
        type_mask: mask,
        target_system: 0,
        target_component: 0,
        coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mode_change_counts_only_after_the_expected_mode_was_seen() {
        let mut watch = ModeWatch::expect(vec![FlightMode::Offboard]);
        // The heartbeat before the switch still shows the old mode: not a takeover.
        assert_eq!(watch.observe(&FlightMode::Hold), None);
        assert_eq!(watch.observe(&FlightMode::Offboard), None);
        let pilot = FlightMode::Pilot("position".into());
        assert_eq!(watch.observe(&pilot), Some(pilot));
        assert_eq!(ModeWatch::default().observe(&FlightMode::Land), None);
    }

    #[test]
    fn position_only_setpoints_carry_px4s_mask() {
        let stream = Stream {
            target_ned_m: [1.0, 2.0, -1.0],
            yaw_ned_rad: None,
            route_ned_m: VecDeque::new(),
            started_at_s: 0.0,
        };
        let MavMessage::SET_POSITION_TARGET_LOCAL_NED(sp) = setpoint_message(&stream) else {
            panic!("not a setpoint");
        };
        // STACK.md: position only = 0b110111111000.
        assert_eq!(sp.type_mask.bits(), 0b1101_1111_1000);
        assert_eq!((sp.x, sp.y, sp.z), (1.0, 2.0, -1.0));
    }
}
