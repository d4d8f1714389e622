//! How the adapter talks to an autopilot: timings, identities, frame and guards.

use super::frames::PlanFrame;
use super::guards::Geofence;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MavlinkConfig {
    /// How long `connect` waits for the autopilot's first heartbeat.
    pub heartbeat_timeout_s: f64,
    /// No heartbeat for this long is a lost link (reported at once, latched).
    pub link_lost_after_s: f64,
    /// Each try of a command waits this long for its COMMAND_ACK...
    pub ack_timeout_s: f64,
    /// ...and a command is sent this many times before it counts as unanswered.
    pub command_tries: u32,
    /// Setpoints per second while streaming (PX4 needs more than 2; 20 or more keeps it
    /// smooth).
    pub setpoint_rate_hz: f64,
    /// Setpoints are streamed this long before asking for OFFBOARD (PX4 wants more than 1 s).
    pub offboard_warmup_s: f64,
    /// A waypoint of a route counts as passed within this distance.
    pub waypoint_pass_m: f64,
    /// How long a photo may take from the trigger to CAMERA_IMAGE_CAPTURED (a camera that
    /// starts its renderer or wakes up on the first photo needs seconds).
    pub photo_timeout_s: f64,
    /// At or below this fraction of charge the vehicle is told to land.
    pub land_below_battery: f64,
    /// Setpoints outside are refused before they are sent. None: no fence (not for flight).
    pub geofence: Option<Geofence>,
    pub frame: PlanFrame,
    /// Only this system may be flown (None: the first multicopter autopilot that beats).
    pub target_system: Option<u8>,
    /// Our own identity on the link: an onboard computer (191) by default.
    pub system_id: u8,
    pub component_id: u8,
}

impl Default for MavlinkConfig {
    fn default() -> Self {
        Self {
            heartbeat_timeout_s: 5.0,
            link_lost_after_s: 1.5,
            ack_timeout_s: 0.5,
            command_tries: 3,
            setpoint_rate_hz: 30.0,
            offboard_warmup_s: 1.2,
            waypoint_pass_m: 0.15,
            photo_timeout_s: 20.0,
            land_below_battery: 0.2,
            geofence: None,
            frame: PlanFrame::default(),
            target_system: None,
            system_id: 245,
            component_id: 191,
        }
    }
}

impl MavlinkConfig {
    /// Refuses settings that would break the link's promises (too slow a stream, no tries).
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("heartbeat_timeout_s", self.heartbeat_timeout_s),
            ("link_lost_after_s", self.link_lost_after_s),
            ("ack_timeout_s", self.ack_timeout_s),
            ("waypoint_pass_m", self.waypoint_pass_m),
            ("photo_timeout_s", self.photo_timeout_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, not {v}"));
            }
        }
        if !(self.setpoint_rate_hz.is_finite() && (2.5..=250.0).contains(&self.setpoint_rate_hz)) {
            return Err(format!(
                "setpoint_rate_hz {} must be from 2.5 (PX4's > 2 Hz) to 250",
                self.setpoint_rate_hz
            ));
        }
        if !(self.offboard_warmup_s.is_finite() && self.offboard_warmup_s > 1.0) {
            return Err(format!(
                "offboard_warmup_s {} must exceed PX4's 1 s",
                self.offboard_warmup_s
            ));
        }
        if self.command_tries == 0 {
            return Err("command_tries must be at least 1".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_config_file_names_only_known_fields() {
        let ok: MavlinkConfig = ron::from_str(
            "(setpoint_rate_hz: 25.0, geofence: Some((min_m: (0.0, 0.0, 0.0), max_m: (4.0, 4.0), ceiling_m: 2.0)), frame: (local_origin_in_plan_m: (0.25, 0.25, 0.0)))",
        )
        .unwrap();
        assert_eq!(ok.setpoint_rate_hz, 25.0);
        assert_eq!(
            ok.link_lost_after_s, 1.5,
            "unnamed fields keep their defaults"
        );
        assert!(ok.check().is_ok());
        let err = ron::from_str::<MavlinkConfig>("(setpoint_hz: 25.0)")
            .unwrap_err()
            .to_string();
        assert!(err.contains("setpoint_hz"), "{err}");
    }

    #[test]
    fn a_stream_too_slow_for_px4_is_refused() {
        for bad in [
            MavlinkConfig {
                setpoint_rate_hz: 2.0,
                ..MavlinkConfig::default()
            },
            MavlinkConfig {
                offboard_warmup_s: 1.0,
                ..MavlinkConfig::default()
            },
            MavlinkConfig {
                command_tries: 0,
                ..MavlinkConfig::default()
            },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
    }
}
