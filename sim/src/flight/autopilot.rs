//! The drone's on-board mode logic, between the `Vehicle` commands and the controller: armed on
//! the ground, flying to a target or along waypoints, landing. It decides the setpoint each
//! physics step; the controller decides the motors.

use crate::flight::controller::Setpoint;
use rapier3d::glamx::DVec3;
use std::collections::VecDeque;

/// Rotor speed while armed on the ground: visibly spinning, far from lifting off.
pub const IDLE_ROTOR_SPEED_RAD_S: f64 = 300.0;
/// A waypoint that is not the last counts as passed within this distance.
pub const WAYPOINT_PASS_M: f64 = 0.1;
/// Landing aims this far below wherever the drone is, so it descends steadily (at about the
/// position gain times this) until something stops it: the indoor quad's default.
pub const LANDING_AIM_BELOW_M: f64 = 0.2;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Disarmed,
    /// Armed and on the ground, rotors idling.
    Idle,
    Flying,
    Landing,
}

/// What the motors should do this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    Off,
    Idle,
    Steer(Setpoint),
}

#[derive(Debug, Clone)]
pub struct Autopilot {
    mode: Mode,
    /// The current target followed by any later waypoints.
    route: VecDeque<DVec3>,
    yaw_rad: f64,
    /// A waypoint before the last counts as passed within this distance.
    pass_m: f64,
    /// Landing aims this far below the drone (see [`LANDING_AIM_BELOW_M`]).
    landing_aim_m: f64,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self::new(WAYPOINT_PASS_M, LANDING_AIM_BELOW_M)
    }
}

impl Autopilot {
    /// An autopilot that counts a waypoint before the last as passed within `pass_m` (an
    /// outdoor drone at speed passes wider than the room's 10 cm) and lands aiming
    /// `landing_aim_m` below itself (a 30 m descent is not a 50 cm one).
    pub fn new(pass_m: f64, landing_aim_m: f64) -> Self {
        Self {
            mode: Mode::Disarmed,
            route: VecDeque::new(),
            yaw_rad: 0.0,
            pass_m,
            landing_aim_m,
        }
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn arm(&mut self) {
        if self.mode == Mode::Disarmed {
            self.mode = Mode::Idle;
        }
    }

    pub fn disarm(&mut self) {
        self.mode = Mode::Disarmed;
        self.route.clear();
    }

    /// Flies the route (from wherever the drone is) and holds at its end.
    pub fn fly(&mut self, route: impl IntoIterator<Item = DVec3>) {
        self.route = route.into_iter().collect();
        if !self.route.is_empty() && self.mode != Mode::Disarmed {
            self.mode = Mode::Flying;
        }
    }

    /// Holds where the drone is now (or stays on the ground).
    pub fn hold(&mut self, position_m: DVec3) {
        if matches!(self.mode, Mode::Flying | Mode::Landing) {
            self.mode = Mode::Flying;
            self.route = VecDeque::from([position_m]);
        }
    }

    /// The heading every later setpoint asks for (radians, counter-clockwise from +x).
    pub fn set_yaw(&mut self, yaw_rad: f64) {
        self.yaw_rad = yaw_rad;
    }

    pub fn land(&mut self, position_m: DVec3) {
        if matches!(self.mode, Mode::Flying | Mode::Landing) {
            self.mode = Mode::Landing;
            self.route = VecDeque::from([position_m]);
        }
    }

    /// The drive for this step, given where the drone is and whether it rests on something.
    pub fn drive(&mut self, position_m: DVec3, on_ground: bool) -> Drive {
        match self.mode {
            Mode::Disarmed => Drive::Off,
            Mode::Idle => Drive::Idle,
            Mode::Landing if on_ground => {
                self.disarm();
                Drive::Off
            }
            Mode::Landing => {
                let above = self.route[0];
                Drive::Steer(Setpoint {
                    position_m: DVec3::new(above.x, above.y, position_m.z - self.landing_aim_m),
                    yaw_rad: self.yaw_rad,
                })
            }
            Mode::Flying => {
                while self.route.len() > 1 && self.route[0].distance(position_m) < self.pass_m {
                    self.route.pop_front();
                }
                Drive::Steer(Setpoint {
                    position_m: self.route[0],
                    yaw_rad: self.yaw_rad,
                })
            }
        }
    }
}
