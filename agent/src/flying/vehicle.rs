//! The `Vehicle` trait: what the agent needs from anything that flies — the digital twin in
//! `aerie-sim`, or a real drone behind an adapter. It is synchronous and stepped: the agent asks
//! the vehicle to `advance` by a span of time and reads the state back, so the twin runs as
//! fast as the machine and bit-for-bit repeatably while a real adapter simply waits that long
//! on its own clock. The agent itself never reads a wall clock.

use serde::{Deserialize, Serialize};

/// The vehicle's state as it reports it (ground truth in the twin, an estimate on a real
/// drone). Positions are in the frame the plan is flown in (the room frame indoors: metres, x
/// right, y forward, z up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// Seconds since the vehicle was created (its own clock; simulated time in the twin).
    pub time_s: f64,
    pub position_m: [f64; 3],
    pub velocity_m_s: [f64; 3],
    /// Roll, pitch, yaw (Z-Y-X Tait-Bryan angles, radians).
    pub attitude_rad: [f64; 3],
    pub armed: bool,
    /// Whether the vehicle is resting on something (not flying).
    pub on_ground: bool,
}

impl VehicleState {
    pub fn speed_m_s(&self) -> f64 {
        norm(self.velocity_m_s)
    }

    pub fn distance_to(&self, p: [f64; 3]) -> f64 {
        norm(sub(p, self.position_m))
    }
}

/// What the vehicle is asked to do next; it keeps doing it until given another command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VehicleCommand {
    /// Spin the motors up at idle, ready to fly.
    Arm,
    /// Stop the motors (only sensible on the ground).
    Disarm,
    /// Climb straight up from where it stands to an altitude and hold there.
    TakeOff { altitude_m: f64 },
    /// Fly to a position and hold it.
    GoTo { position_m: [f64; 3] },
    /// Fly through the waypoints in order and hold at the last.
    FollowWaypoints { waypoints_m: Vec<[f64; 3]> },
    /// Hold the current position.
    Hold,
    /// Hold the current position and turn to face a heading (radians, counter-clockwise from
    /// the frame's x axis).
    Yaw { yaw_rad: f64 },
    /// Descend where it is and disarm on touchdown.
    Land,
}

impl VehicleCommand {
    /// Refuses coordinates that are not finite numbers: a NaN setpoint would poison the
    /// controller's state, and an infinite one would fly forever.
    pub fn check(&self) -> Result<(), VehicleError> {
        let bad = |why: String| {
            Err(VehicleError::Refused {
                command: format!("{self:?}"),
                why,
            })
        };
        let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
        match self {
            VehicleCommand::TakeOff { altitude_m } if !altitude_m.is_finite() => {
                bad(format!("altitude {altitude_m} m is not a finite number"))
            }
            VehicleCommand::GoTo { position_m } if !finite(position_m) => {
                bad(format!("position {position_m:?} m is not finite"))
            }
            VehicleCommand::Yaw { yaw_rad } if !yaw_rad.is_finite() => {
                bad(format!("heading {yaw_rad} rad is not a finite number"))
            }
            VehicleCommand::FollowWaypoints { waypoints_m } => {
                match waypoints_m.iter().position(|p| !finite(p)) {
                    Some(i) => bad(format!("waypoint {i} {:?} m is not finite", waypoints_m[i])),
                    None => Ok(()),
                }
            }
            _ => Ok(()),
        }
    }
}

/// The longest span one `advance` or hold may ask for: a day of the vehicle's time. Anything
/// longer (or infinite) is a mistake that would otherwise run forever.
pub const MAX_DURATION_S: f64 = 86_400.0;

/// A span of vehicle time, checked: finite, not negative, at most [`MAX_DURATION_S`].
pub fn check_duration(what: &str, seconds: f64) -> Result<f64, VehicleError> {
    if seconds.is_finite() && (0.0..=MAX_DURATION_S).contains(&seconds) {
        Ok(seconds)
    } else {
        Err(VehicleError::Refused {
            command: format!("{what} {seconds} s"),
            why: format!("a duration must be a number of seconds from 0 to {MAX_DURATION_S}"),
        })
    }
}

/// An RGBA8 image (sRGB), rows top to bottom, no padding.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    pub fn pixels(&self) -> impl Iterator<Item = [u8; 4]> + '_ {
        self.rgba.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]])
    }
}

/// One IMU sample, in the body frame (x forward, y left, z up). The accelerometer reads specific
/// force (what a real one reads: +9.81 m/s^2 up when hovering), not acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImuSample {
    pub time_s: f64,
    pub gyro_rad_s: [f64; 3],
    pub accel_m_s2: [f64; 3],
}

/// One reading of the downward range finder: the distance along the body's -z axis to whatever
/// is below, or `None` when nothing is within its range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RangeSample {
    pub time_s: f64,
    pub range_m: Option<f64>,
}

/// One frame of the downward camera, with the attitude the vehicle reported at exposure (a
/// localiser needs roll and pitch to put the pixels on the floor).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFrame {
    pub time_s: f64,
    pub attitude_rad: [f64; 3],
    pub image: Image,
}

/// Everything the vehicle sensed since the readings were last taken, oldest first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SensorReadings {
    pub imu: Vec<ImuSample>,
    pub range: Vec<RangeSample>,
    pub frames: Vec<CameraFrame>,
}

/// Which sensors a vehicle has, so that a localiser can say what is missing before it flies.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SensorSuite {
    /// Frames per second of the downward camera, if there is one.
    pub downward_camera_hz: Option<f64>,
    /// The size of its frames.
    pub downward_camera_size: Option<[u32; 2]>,
    pub range_finder: bool,
    /// Samples per second of the IMU, if its samples are passed on.
    pub imu_hz: Option<f64>,
    /// Whether the flight controller takes an external vision pose (MAVLink's
    /// VISION_POSITION_ESTIMATE) and flies on it.
    pub external_vision: bool,
}

impl SensorSuite {
    /// What a localiser over the downward camera needs and this vehicle lacks (empty: nothing).
    pub fn missing_for_localisation(&self) -> Vec<&'static str> {
        let mut missing = Vec::new();
        if self.downward_camera_hz.is_none() {
            missing.push("a downward camera");
        }
        if !self.range_finder {
            missing.push("a downward range finder");
        }
        if !self.external_vision {
            missing.push("a flight controller that takes an external vision pose");
        }
        missing
    }
}

/// A pose estimate from outside the flight controller (a localiser), in the plan's frame: what
/// MAVLink calls VISION_POSITION_ESTIMATE. `time_s` is when the frame it came from was taken,
/// on the vehicle's clock, so the controller can fuse it at the right moment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VisionPose {
    pub time_s: f64,
    pub position_m: [f64; 3],
    pub yaw_rad: f64,
    /// One standard deviation of the position (metres) and of the heading (radians).
    pub spread_m: f64,
    pub yaw_spread_rad: f64,
}

/// Who is flying, as the autopilot reports it. A real autopilot has many more modes; these are
/// the ones the agent tells apart (a mode it did not ask for means a pilot or a failsafe took
/// over).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum FlightMode {
    /// The agent's setpoints fly it (PX4 OFFBOARD, ArduPilot GUIDED).
    Offboard,
    /// The autopilot's own climb after a take-off command.
    TakeOff,
    /// Holding position on its own (PX4 AUTO.LOITER, ArduPilot LOITER/BRAKE).
    Hold,
    Land,
    ReturnToLaunch,
    /// A pilot's stick mode (manual, stabilised, altitude, position...).
    Pilot(String),
    /// Any other mode, by the autopilot's name for it.
    Other(String),
}

/// The battery as the autopilot reports it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Battery {
    /// Charge left, 0..=1, where the autopilot knows it.
    pub remaining: Option<f64>,
    pub voltage_v: Option<f64>,
}

/// How the link to a real vehicle is doing (the twin's is always up).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LinkHealth {
    /// Seconds since the autopilot's last heartbeat.
    pub heartbeat_age_s: Option<f64>,
    /// Frames that decoded, and bytes that were dropped as garbage (bad checksum, truncated).
    pub frames_received: u64,
    pub garbage_bytes: u64,
    /// Latched once the heartbeat has been missing too long; it stays set.
    pub lost: bool,
}

/// Something that took the vehicle away from the agent's commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Failsafe {
    /// No heartbeat for longer than the adapter allows.
    LinkLost { silent_s: f64 },
    /// The battery fell below the adapter's threshold; it was told to land.
    LowBattery { remaining: f64 },
    /// The autopilot left the mode the agent put it in (a pilot's switch, or its own
    /// failsafe).
    ModeTakenOver { mode: FlightMode },
}

/// What a vehicle reports beyond its state: who is flying, the battery, the link, and
/// whatever failsafe has fired (they latch: nothing resumes blindly).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct VehicleStatus {
    pub mode: Option<FlightMode>,
    pub battery: Option<Battery>,
    pub link: LinkHealth,
    pub failsafes: Vec<Failsafe>,
}

#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The vehicle answered a command with a refusal (MAVLink: a COMMAND_ACK other than
    /// accepted).
    #[error("command {command} denied by the vehicle: {result}")]
    Denied { command: String, result: String },
    /// The vehicle never acknowledged a command.
    #[error("command {command} not acknowledged after {tries} tries ({timeout_s} s each)")]
    NoAnswer {
        command: String,
        tries: u32,
        timeout_s: f64,
    },
    /// The link went silent; the agent stops commanding and does not resume on its own.
    #[error("lost the link to the vehicle: no heartbeat for {silent_s:.1} s")]
    LinkLost { silent_s: f64 },
    /// A failsafe took the vehicle from the agent (a pilot, low battery, the autopilot's own).
    #[error("the vehicle is no longer the agent's to command: {0:?}")]
    TakenOver(Failsafe),
    #[error("the vehicle is not armed")]
    NotArmed,
    #[error("the vehicle has no camera: {0}")]
    NoCamera(String),
    #[error("command {command} refused: {why}")]
    Refused { command: String, why: String },
    #[error("the vehicle link failed: {0}")]
    Link(String),
    #[error("the vehicle has no {0}")]
    NoSensor(String),
    /// The localiser no longer knows where the vehicle is; it was told to hold.
    #[error("lost: {0}")]
    Lost(String),
    /// The vehicle hit something it must never touch (a building); the flight is over.
    #[error("collision: {0}")]
    Collision(String),
    /// The localiser could not use what the vehicle sensed (a frame of the wrong size).
    #[error("localisation failed: {0}")]
    Localisation(String),
}

/// Anything the executive can fly. Two required methods move it (`command`, `advance`), one
/// reads it (`state`), one photographs (`capture_photo`); the verbs are defaults on top.
pub trait Vehicle {
    fn state(&self) -> Result<VehicleState, VehicleError>;

    /// Replaces the current command.
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError>;

    /// Lets `dt_s` seconds of the vehicle's time pass (the twin steps its physics; a real
    /// drone's adapter waits) and returns the state at the end.
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError>;

    /// A photo from the downward camera, taken now.
    fn capture_photo(&mut self) -> Result<Image, VehicleError>;

    /// The sensors whose readings `take_sensor_readings` passes on (none by default).
    fn sensor_suite(&self) -> SensorSuite {
        SensorSuite::default()
    }

    /// The readings since the last call, oldest first. A vehicle without sensors says so.
    fn take_sensor_readings(&mut self) -> Result<SensorReadings, VehicleError> {
        Err(VehicleError::NoSensor("sensor stream".into()))
    }

    /// Gives the flight controller an external pose estimate to fly on.
    fn send_vision_pose(&mut self, _pose: VisionPose) -> Result<(), VehicleError> {
        Err(VehicleError::NoSensor(
            "flight controller input for an external vision pose".into(),
        ))
    }

    /// Mode, battery, link and failsafes. The twin has none of these to report.
    fn status(&self) -> VehicleStatus {
        VehicleStatus::default()
    }

    /// Stops the motors now, flying or not: a real adapter forces the disarm that an autopilot
    /// refuses in the air. The twin's disarm already stops its motors wherever it is.
    fn emergency_stop(&mut self) -> Result<(), VehicleError> {
        self.command(VehicleCommand::Disarm)
    }

    fn arm(&mut self) -> Result<(), VehicleError> {
        self.command(VehicleCommand::Arm)
    }
    fn take_off(&mut self, altitude_m: f64) -> Result<(), VehicleError> {
        self.command(VehicleCommand::TakeOff { altitude_m })
    }
    fn go_to(&mut self, position_m: [f64; 3]) -> Result<(), VehicleError> {
        self.command(VehicleCommand::GoTo { position_m })
    }
    fn follow_waypoints(&mut self, waypoints_m: Vec<[f64; 3]>) -> Result<(), VehicleError> {
        self.command(VehicleCommand::FollowWaypoints { waypoints_m })
    }
    fn hold(&mut self) -> Result<(), VehicleError> {
        self.command(VehicleCommand::Hold)
    }
    fn land(&mut self) -> Result<(), VehicleError> {
        self.command(VehicleCommand::Land)
    }
    fn yaw_to(&mut self, yaw_rad: f64) -> Result<(), VehicleError> {
        self.command(VehicleCommand::Yaw { yaw_rad })
    }
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_negative_and_absurd_durations_are_refused() {
        for s in [f64::INFINITY, f64::NAN, -1.0, 1e9] {
            let err = check_duration("advance", s).unwrap_err().to_string();
            assert!(err.contains("a duration must be"), "{s}: {err}");
        }
        assert_eq!(check_duration("advance", 0.01).unwrap(), 0.01);
    }

    #[test]
    fn non_finite_setpoints_are_refused() {
        let nan = VehicleCommand::GoTo {
            position_m: [0.0, f64::NAN, 1.0],
        };
        assert!(nan.check().unwrap_err().to_string().contains("not finite"));
        let inf = VehicleCommand::FollowWaypoints {
            waypoints_m: vec![[0.0; 3], [f64::INFINITY, 0.0, 0.0]],
        };
        assert!(inf.check().unwrap_err().to_string().contains("waypoint 1"));
        assert!(VehicleCommand::TakeOff { altitude_m: 1.0 }.check().is_ok());
    }
}
