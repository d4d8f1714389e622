//! The twin answering like PX4 in offboard: its modes, its COMMAND_ACKs, its arming checks and
//! its offboard rules, over a `SimVehicle`. Time is the twin's (passed in), so the rules hold
//! in simulated seconds at any `--speed`.
//!
//! - OFFBOARD engages only after more than `OFFBOARD_STREAM_S` of setpoints with no gap over
//!   `SETPOINT_GAP_S` (more than 2 Hz), the last one fresh.
//! - In OFFBOARD, no setpoint for `COM_OF_LOSS_T_S` is offboard loss: Hold (COM_OBL_RC_ACT 5),
//!   then Land after `LAND_AFTER_LOSS_HOLD_S` more of Hold (the documented delay; real PX4
//!   lands only when its link-loss failsafe says so).
//! - Arming is refused inside an obstacle, outside the world, on a flat battery, or twice.

use aerie_agent::flying::mavlink::frames::enu_yaw_from_ned;
use aerie_agent::flying::mavlink::frames::PlanFrame;
use aerie_agent::flying::mavlink::modes::px4;
use aerie_agent::flying::vehicle::Vehicle;
use aerie_agent::indoor::world::World;
use aerie_agent::outdoor::planner::streets::Footprint;
use mavlink::dialects::ardupilotmega::{
    MavCmd, MavResult, PositionTargetTypemask, COMMAND_LONG_DATA,
    SET_POSITION_TARGET_LOCAL_NED_DATA,
};

use crate::SimVehicle;

pub const OFFBOARD_STREAM_S: f64 = 1.0;
pub const SETPOINT_GAP_S: f64 = 0.5;
pub const COM_OF_LOSS_T_S: f64 = 1.0;
pub const LAND_AFTER_LOSS_HOLD_S: f64 = 2.0;
/// Home's altitude above mean sea level: what NAV_TAKEOFF's param7 is measured from.
pub const HOME_AMSL_M: f64 = 488.0;
/// PX4's force-disarm magic number.
const FORCE_DISARM: f32 = 21196.0;

/// What the twin flies in, for the autopilot's checks: the room, or a city.
#[derive(Debug, Clone)]
pub enum Site {
    Room(World),
    City {
        /// Building footprints (ENU metres of the scene).
        footprints: Vec<Footprint>,
        /// Where GLOBAL_POSITION_INT is measured from: the take-off point, `[lat, lon]`.
        home_lat_lon: [f64; 2],
    },
}

/// Outdoors the autopilot refuses a take-off above this (a common legal limit, 120 m).
pub const CITY_CEILING_M: f64 = 120.0;
/// PX4's MIS_TAKEOFF_ALT: a take-off without an altitude climbs this high outdoors.
pub const MIS_TAKEOFF_ALT_M: f64 = 2.5;

impl Site {
    fn default_takeoff_m(&self) -> f64 {
        match self {
            // PX4's MIS_TAKEOFF_ALT (2.5 m) is above most rooms: the first layer.
            Site::Room(w) => w.geometry.first_layer_altitude_m,
            Site::City { .. } => MIS_TAKEOFF_ALT_M,
        }
    }

    fn ceiling_m(&self) -> f64 {
        match self {
            Site::Room(w) => crate::model::layout::ceiling_height_m(w),
            Site::City { .. } => CITY_CEILING_M,
        }
    }

    /// Whether the drone may arm where it stands: in a free cell of the room, or outdoors
    /// outside every footprint.
    fn clear_to_arm(&self, p: [f64; 3]) -> bool {
        match self {
            Site::Room(w) => {
                let column = [p[0], p[1], w.geometry.first_layer_altitude_m];
                w.cell_at_m(column).is_some_and(|c| w.is_free(c))
            }
            Site::City { footprints, .. } => !footprints.iter().any(|f| {
                f.rings
                    .iter()
                    .any(|r| aerie_agent::geom::point_in_ring([p[0], p[1]], r))
            }),
        }
    }

    /// The latitude and longitude GLOBAL_POSITION_INT counts from.
    pub fn home_lat_lon(&self) -> Option<[f64; 2]> {
        match self {
            Site::Room(_) => None,
            Site::City { home_lat_lon, .. } => Some(*home_lat_lon),
        }
    }
}

pub struct Px4Twin {
    pub vehicle: SimVehicle,
    pub frame: PlanFrame,
    pub site: Site,
    pub custom_mode: u32,
    pub battery: f64,
    /// Charge lost per armed second of simulated time.
    pub battery_drain_per_s: f64,
    /// Setpoint arrival times (twin seconds), the latest last; a few seconds' worth.
    setpoint_times: Vec<f64>,
    /// The target the twin flies in OFFBOARD (plan frame), and the one last handed to it.
    setpoint_m: Option<[f64; 3]>,
    flying_to_m: Option<[f64; 3]>,
    /// The heading the setpoints ask for (ENU, counter-clockwise from east), if any.
    setpoint_yaw_rad: Option<f64>,
    hold_since_loss_s: Option<f64>,
    taking_off_to_m: Option<f64>,
    pub setpoints_received: u64,
}

impl Px4Twin {
    pub fn new(vehicle: SimVehicle, world: World, frame: PlanFrame) -> Self {
        Self::at(vehicle, Site::Room(world), frame)
    }

    pub fn at(vehicle: SimVehicle, site: Site, frame: PlanFrame) -> Self {
        Self {
            vehicle,
            frame,
            site,
            custom_mode: px4::custom_mode(px4::MAIN_AUTO, px4::AUTO_LOITER),
            battery: 1.0,
            battery_drain_per_s: 1.0 / 900.0,
            setpoint_times: Vec::new(),
            setpoint_m: None,
            flying_to_m: None,
            setpoint_yaw_rad: None,
            hold_since_loss_s: None,
            taking_off_to_m: None,
            setpoints_received: 0,
        }
    }

    fn set_mode(&mut self, main: u32, sub: u32) {
        self.custom_mode = px4::custom_mode(main, sub);
    }

    pub fn in_offboard(&self) -> bool {
        px4::split(self.custom_mode).0 == px4::MAIN_OFFBOARD
    }

    fn armed(&self) -> bool {
        self.vehicle.state().is_ok_and(|s| s.armed)
    }

    /// Whether the setpoint stream would let OFFBOARD engage now.
    pub fn streaming(&self, now_s: f64) -> bool {
        let Some(&last) = self.setpoint_times.last() else {
            return false;
        };
        if now_s - last > SETPOINT_GAP_S {
            return false;
        }
        let mut start = last;
        for &t in self.setpoint_times.iter().rev().skip(1) {
            if start - t > SETPOINT_GAP_S {
                break;
            }
            start = t;
        }
        last - start > OFFBOARD_STREAM_S
    }

    pub fn on_setpoint(&mut self, sp: &SET_POSITION_TARGET_LOCAL_NED_DATA, now_s: f64) {
        self.setpoints_received += 1;
        self.setpoint_times.push(now_s);
        if self.setpoint_times.len() > 400 {
            self.setpoint_times.drain(..200);
        }
        let ned = [sp.x as f64, sp.y as f64, sp.z as f64];
        if ned.iter().all(|v| v.is_finite()) {
            self.setpoint_m = Some(self.frame.plan_from_ned(ned));
        }
        // A heading too, unless the mask says to ignore it (as PX4 reads the type mask).
        let yaw_ignored = sp
            .type_mask
            .contains(PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE);
        if !yaw_ignored && sp.yaw.is_finite() {
            self.setpoint_yaw_rad = Some(enu_yaw_from_ned(f64::from(sp.yaw)));
        }
    }

    /// The answer to one COMMAND_LONG.
    pub fn on_command(&mut self, c: &COMMAND_LONG_DATA, now_s: f64) -> MavResult {
        match c.command {
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM if c.param1 >= 0.5 => self.arm(),
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                let flying = self.vehicle.state().is_ok_and(|s| !s.on_ground);
                if flying && c.param2 != FORCE_DISARM {
                    return MavResult::MAV_RESULT_DENIED;
                }
                accepted(
                    self.vehicle
                        .command(aerie_agent::flying::vehicle::VehicleCommand::Disarm),
                )
            }
            MavCmd::MAV_CMD_NAV_TAKEOFF => {
                if !self.armed() {
                    return MavResult::MAV_RESULT_DENIED;
                }
                let altitude_m = if c.param7.is_finite() {
                    c.param7 as f64 - HOME_AMSL_M + self.frame.local_origin_in_plan_m[2]
                } else {
                    self.site.default_takeoff_m()
                };
                let ceiling = self.site.ceiling_m();
                if !(0.2..=ceiling).contains(&altitude_m) {
                    return MavResult::MAV_RESULT_DENIED;
                }
                self.set_mode(px4::MAIN_AUTO, px4::AUTO_TAKEOFF);
                self.taking_off_to_m = Some(altitude_m);
                self.flying_to_m = None;
                accepted(self.vehicle.take_off(altitude_m))
            }
            MavCmd::MAV_CMD_NAV_LAND => {
                self.set_mode(px4::MAIN_AUTO, px4::AUTO_LAND);
                self.flying_to_m = None;
                accepted(self.vehicle.land())
            }
            MavCmd::MAV_CMD_DO_SET_MODE => {
                let (main, sub) = (c.param2 as u32, c.param3 as u32);
                match (main, sub) {
                    (px4::MAIN_OFFBOARD, _) => {
                        if !self.streaming(now_s) {
                            return MavResult::MAV_RESULT_TEMPORARILY_REJECTED;
                        }
                        self.set_mode(px4::MAIN_OFFBOARD, 0);
                        self.hold_since_loss_s = None;
                        MavResult::MAV_RESULT_ACCEPTED
                    }
                    (px4::MAIN_AUTO, px4::AUTO_LOITER) => {
                        self.set_mode(main, sub);
                        self.flying_to_m = None;
                        accepted(self.vehicle.hold())
                    }
                    (px4::MAIN_AUTO, px4::AUTO_LAND) => {
                        self.set_mode(main, sub);
                        accepted(self.vehicle.land())
                    }
                    _ => MavResult::MAV_RESULT_UNSUPPORTED,
                }
            }
            _ => MavResult::MAV_RESULT_UNSUPPORTED,
        }
    }

    fn arm(&mut self) -> MavResult {
        let Ok(s) = self.vehicle.state() else {
            return MavResult::MAV_RESULT_FAILED;
        };
        let clear = self.site.clear_to_arm(s.position_m);
        if s.armed || !clear || self.battery < 0.1 {
            return MavResult::MAV_RESULT_DENIED;
        }
        accepted(self.vehicle.arm())
    }

    /// The autopilot's own decisions after the commands of this tick: fly the setpoint,
    /// notice offboard loss, finish a take-off, drain the battery.
    pub fn tick(&mut self, dt_s: f64, now_s: f64) {
        let state = self.vehicle.state().ok();
        if self.in_offboard() {
            let fresh = self
                .setpoint_times
                .last()
                .is_some_and(|t| now_s - t <= COM_OF_LOSS_T_S);
            if !fresh {
                self.set_mode(px4::MAIN_AUTO, px4::AUTO_LOITER);
                self.hold_since_loss_s = Some(now_s);
                self.flying_to_m = None;
                let _ = self.vehicle.hold();
            } else if let Some(target) = self.setpoint_m {
                let moved = self
                    .flying_to_m
                    .is_none_or(|f| f.iter().zip(target).any(|(a, b)| (a - b).abs() > 1e-3));
                if moved {
                    self.flying_to_m = Some(target);
                    let _ = self.vehicle.go_to(target);
                }
                if let Some(yaw) = self.setpoint_yaw_rad {
                    // The heading alone: the position setpoint stays the route's.
                    let id = self.vehicle.drone_id();
                    self.vehicle
                        .physics_mut()
                        .drone_mut(id)
                        .autopilot
                        .set_yaw(yaw);
                }
            }
        } else if let Some(since) = self.hold_since_loss_s {
            if px4::split(self.custom_mode) == (px4::MAIN_AUTO, px4::AUTO_LOITER)
                && now_s - since > LAND_AFTER_LOSS_HOLD_S
            {
                self.set_mode(px4::MAIN_AUTO, px4::AUTO_LAND);
                self.hold_since_loss_s = None;
                let _ = self.vehicle.land();
            }
        }
        if let (Some(alt), Some(s)) = (self.taking_off_to_m, state) {
            if px4::split(self.custom_mode) == (px4::MAIN_AUTO, px4::AUTO_TAKEOFF)
                && (s.position_m[2] - alt).abs() < 0.05
            {
                self.set_mode(px4::MAIN_AUTO, px4::AUTO_LOITER);
                self.taking_off_to_m = None;
            }
        }
        if state.is_some_and(|s| s.armed) {
            self.battery = (self.battery - self.battery_drain_per_s * dt_s).max(0.0);
        }
    }
}

fn accepted(r: Result<(), aerie_agent::flying::vehicle::VehicleError>) -> MavResult {
    match r {
        Ok(()) => MavResult::MAV_RESULT_ACCEPTED,
        Err(_) => MavResult::MAV_RESULT_DENIED,
    }
}
