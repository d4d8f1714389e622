//! Autopilot flight modes: PX4's custom_mode (main mode << 16 | sub mode << 24) and ArduPilot
//! Copter's mode numbers, read into the agent's `FlightMode`, and the modes the agent asks for.

use crate::flying::vehicle::FlightMode;
use serde::{Deserialize, Serialize};

/// Which autopilot answered, from its heartbeat; the two differ in modes and in take-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AutopilotKind {
    Px4,
    ArduPilot,
}

pub mod px4 {
    pub const MAIN_MANUAL: u32 = 1;
    pub const MAIN_ALTCTL: u32 = 2;
    pub const MAIN_POSCTL: u32 = 3;
    pub const MAIN_AUTO: u32 = 4;
    pub const MAIN_ACRO: u32 = 5;
    pub const MAIN_OFFBOARD: u32 = 6;
    pub const MAIN_STABILIZED: u32 = 7;
    pub const AUTO_TAKEOFF: u32 = 2;
    pub const AUTO_LOITER: u32 = 3;
    pub const AUTO_MISSION: u32 = 4;
    pub const AUTO_RTL: u32 = 5;
    pub const AUTO_LAND: u32 = 6;

    pub fn custom_mode(main: u32, sub: u32) -> u32 {
        (main << 16) | (sub << 24)
    }

    pub fn split(custom_mode: u32) -> (u32, u32) {
        ((custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF)
    }
}

pub mod ardupilot {
    pub const STABILIZE: u32 = 0;
    pub const ALT_HOLD: u32 = 2;
    pub const AUTO: u32 = 3;
    pub const GUIDED: u32 = 4;
    pub const LOITER: u32 = 5;
    pub const RTL: u32 = 6;
    pub const LAND: u32 = 9;
    pub const POSHOLD: u32 = 16;
    pub const BRAKE: u32 = 17;
}

/// The mode a heartbeat's custom_mode names.
pub fn flight_mode(kind: AutopilotKind, custom_mode: u32) -> FlightMode {
    match kind {
        AutopilotKind::Px4 => {
            use px4::{
                AUTO_LAND, AUTO_LOITER, AUTO_MISSION, AUTO_RTL, AUTO_TAKEOFF, MAIN_ACRO,
                MAIN_ALTCTL, MAIN_AUTO, MAIN_MANUAL, MAIN_OFFBOARD, MAIN_POSCTL, MAIN_STABILIZED,
            };
            match px4::split(custom_mode) {
                (MAIN_OFFBOARD, _) => FlightMode::Offboard,
                (MAIN_AUTO, AUTO_TAKEOFF) => FlightMode::TakeOff,
                (MAIN_AUTO, AUTO_LOITER) => FlightMode::Hold,
                (MAIN_AUTO, AUTO_LAND) => FlightMode::Land,
                (MAIN_AUTO, AUTO_RTL) => FlightMode::ReturnToLaunch,
                (MAIN_AUTO, AUTO_MISSION) => FlightMode::Other("mission".into()),
                (MAIN_MANUAL, _) => FlightMode::Pilot("manual".into()),
                (MAIN_ALTCTL, _) => FlightMode::Pilot("altitude".into()),
                (MAIN_POSCTL, _) => FlightMode::Pilot("position".into()),
                (MAIN_ACRO, _) => FlightMode::Pilot("acro".into()),
                (MAIN_STABILIZED, _) => FlightMode::Pilot("stabilized".into()),
                (main, sub) => FlightMode::Other(format!("px4 {main}.{sub}")),
            }
        }
        AutopilotKind::ArduPilot => {
            use ardupilot::*;
            match custom_mode {
                GUIDED => FlightMode::Offboard,
                LOITER | BRAKE => FlightMode::Hold,
                LAND => FlightMode::Land,
                RTL => FlightMode::ReturnToLaunch,
                AUTO => FlightMode::Other("auto".into()),
                STABILIZE => FlightMode::Pilot("stabilize".into()),
                ALT_HOLD => FlightMode::Pilot("alt_hold".into()),
                POSHOLD => FlightMode::Pilot("poshold".into()),
                other => FlightMode::Other(format!("ardupilot {other}")),
            }
        }
    }
}

/// The custom mode (DO_SET_MODE's param2, param3) that hands flying to our setpoints.
pub fn setpoint_mode(kind: AutopilotKind) -> (f32, f32) {
    match kind {
        AutopilotKind::Px4 => (px4::MAIN_OFFBOARD as f32, 0.0),
        AutopilotKind::ArduPilot => (ardupilot::GUIDED as f32, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn px4_modes_decode_as_stack_md_says() {
        // OFFBOARD is main 6; AUTO.LOITER is main 4, sub 3; AUTO.LAND main 4, sub 6.
        assert_eq!(px4::custom_mode(6, 0), 6 << 16);
        assert_eq!(
            flight_mode(AutopilotKind::Px4, 6 << 16),
            FlightMode::Offboard
        );
        assert_eq!(
            flight_mode(AutopilotKind::Px4, (4 << 16) | (3 << 24)),
            FlightMode::Hold
        );
        assert_eq!(
            flight_mode(AutopilotKind::Px4, (4 << 16) | (6 << 24)),
            FlightMode::Land
        );
        assert!(matches!(
            flight_mode(AutopilotKind::Px4, 3 << 16),
            FlightMode::Pilot(_)
        ));
    }

    #[test]
    fn ardupilot_guided_is_where_setpoints_fly() {
        assert_eq!(
            flight_mode(AutopilotKind::ArduPilot, 4),
            FlightMode::Offboard
        );
        assert_eq!(setpoint_mode(AutopilotKind::ArduPilot), (4.0, 0.0));
    }
}
