//! Airframes: a quad's physics and the gains and limits its flight controller flies it with.
//! Both use the same controller, mixer and autopilot design; only the figures differ.

use crate::flight::controller::ControllerGains;
use crate::flight::quad::QuadParams;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airframe {
    pub params: QuadParams,
    pub gains: ControllerGains,
    /// A waypoint before the last of a route counts as passed within this distance.
    pub waypoint_pass_m: f64,
    /// Landing aims this far below the drone: the descent rate is about the position gain
    /// times it.
    pub landing_aim_m: f64,
}

impl Airframe {
    /// The PiDrone-class indoor quad (0.4 kg, 0.2 m across, 0.6 m/s): the room's drone.
    pub fn indoor() -> Self {
        Self {
            params: QuadParams::default(),
            gains: ControllerGains::default(),
            waypoint_pass_m: crate::flight::autopilot::WAYPOINT_PASS_M,
            landing_aim_m: crate::flight::autopilot::LANDING_AIM_BELOW_M,
        }
    }

    /// An outdoor camera drone of the 350 mm class (1.4 kg, about 3:1 thrust-to-weight):
    /// - cruise and maximum horizontal speed 8 m/s, climb and descent 3 m/s;
    /// - maximum tilt 30 degrees;
    /// - collision box 0.36 x 0.36 x 0.12 m; with its props it spans 0.7 m, which is the
    ///   radius ([`aerie_agent::outdoor::planner::streets::DRONE_RADIUS_M`], 0.35 m) the
    ///   street planner keeps from walls, plus its safety margin.
    ///
    /// Slower motors (35 ms) and four times the indoor quad's arm make slower inner loops:
    /// the attitude and rate gains are lower than indoors so the rate loop stays below the
    /// motors' bandwidth.
    pub fn camera_drone() -> Self {
        Self {
            params: QuadParams {
                mass_kg: 1.4,
                inertia_kg_m2: [0.012, 0.012, 0.022],
                arm_length_m: 0.175,
                thrust_coeff: 8.5e-6,
                torque_coeff: 1.4e-7,
                motor_time_constant_s: 0.035,
                max_rotor_speed_rad_s: 1100.0,
                linear_drag_n_s_m: 0.25,
                half_extents_m: [0.18, 0.18, 0.06],
            },
            gains: ControllerGains {
                position_p: 1.0,
                position_i: 0.2,
                velocity_p: 2.5,
                attitude_p: [6.0, 6.0, 3.0],
                rate_p: [20.0, 20.0, 8.0],
                max_horizontal_speed_m_s: CAMERA_DRONE_CRUISE_M_S,
                max_vertical_speed_m_s: 3.0,
                max_tilt_rad: 30f64.to_radians(),
            },
            waypoint_pass_m: 1.5,
            // 1.5 m/s down at position gain 1.
            landing_aim_m: 1.5,
        }
    }
}

/// The camera drone's cruise speed, which is also its maximum horizontal speed.
pub const CAMERA_DRONE_CRUISE_M_S: f64 = 8.0;
