//! The flight controller: a cascade of position (P + I) -> velocity (P) -> attitude (geometric,
//! on SO(3)) -> body rate (P) loops, run at the physics rate, ending in rotor speed commands
//! through the mixer. Each loop is a few times faster than the one outside it, and the outer
//! speed is capped, so a one-cell move settles without swinging into the next cell.

use crate::flight::quad::{mix_with, QuadParams};
use rapier3d::glamx::{DMat3, DMat4, DQuat, DVec3};
use serde::{Deserialize, Serialize};

pub const GRAVITY_M_S2: f64 = 9.81;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerGains {
    /// Position error -> velocity setpoint (1/s).
    pub position_p: f64,
    /// Integral of position error -> velocity setpoint (1/s^2); trims steady drag and gusts.
    pub position_i: f64,
    /// Velocity error -> acceleration (1/s).
    pub velocity_p: f64,
    /// Attitude error -> body rate setpoint (1/s).
    pub attitude_p: [f64; 3],
    /// Body rate error -> angular acceleration (1/s).
    pub rate_p: [f64; 3],
    pub max_horizontal_speed_m_s: f64,
    pub max_vertical_speed_m_s: f64,
    pub max_tilt_rad: f64,
}

impl Default for ControllerGains {
    fn default() -> Self {
        Self {
            position_p: 1.6,
            position_i: 0.4,
            velocity_p: 4.0,
            attitude_p: [10.0, 10.0, 4.0],
            rate_p: [40.0, 40.0, 15.0],
            max_horizontal_speed_m_s: 0.6,
            max_vertical_speed_m_s: 0.5,
            max_tilt_rad: 0.35,
        }
    }
}

/// What the controller is steering towards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    pub position_m: DVec3,
    pub yaw_rad: f64,
}

/// The body state the controller sees (ground truth in the twin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    pub position_m: DVec3,
    pub velocity_m_s: DVec3,
    /// World from body.
    pub attitude: DQuat,
    /// Angular velocity in the world frame (rapier's convention).
    pub angular_velocity_rad_s: DVec3,
}

#[derive(Debug, Clone)]
pub struct Controller {
    params: QuadParams,
    gains: ControllerGains,
    integral: DVec3,
    /// The mixer's matrix, inverted once rather than every step.
    mixer: DMat4,
}

impl Controller {
    pub fn new(params: QuadParams, gains: ControllerGains) -> Self {
        Self {
            params,
            gains,
            integral: DVec3::ZERO,
            mixer: params.allocation().inverse(),
        }
    }

    /// Forgets the integral (on arming, so a rest on the floor does not wind it up).
    pub fn reset(&mut self) {
        self.integral = DVec3::ZERO;
    }

    /// Rotor speed commands for one control step of `dt_s`.
    pub fn update(&mut self, state: &BodyState, sp: &Setpoint, dt_s: f64) -> [f64; 4] {
        let g = &self.gains;
        let p = &self.params;
        let error = sp.position_m - state.position_m;
        // Integrate only near the setpoint: far away the error is the trajectory, not a bias.
        if error.length() < 0.15 {
            self.integral = (self.integral + error * dt_s).clamp_length_max(0.5);
        }
        let v_sp = error * g.position_p + self.integral * g.position_i;
        let horizontal =
            DVec3::new(v_sp.x, v_sp.y, 0.0).clamp_length_max(g.max_horizontal_speed_m_s);
        let vertical = v_sp
            .z
            .clamp(-g.max_vertical_speed_m_s, g.max_vertical_speed_m_s);
        let v_sp = DVec3::new(horizontal.x, horizontal.y, vertical);
        let mut acc = (v_sp - state.velocity_m_s) * g.velocity_p;
        // Cancel the drag the model knows about; the integral takes what it does not.
        acc += state.velocity_m_s * (p.linear_drag_n_s_m / p.mass_kg);
        // Limit tilt: the horizontal acceleration may not exceed g tan(max tilt).
        let max_horizontal = (GRAVITY_M_S2 + acc.z).max(0.0) * g.max_tilt_rad.tan();
        let h = DVec3::new(acc.x, acc.y, 0.0).clamp_length_max(max_horizontal);
        let force = DVec3::new(h.x, h.y, acc.z + GRAVITY_M_S2) * p.mass_kg;

        let r = DMat3::from_quat(state.attitude);
        let b3 = force.try_normalize().unwrap_or(DVec3::Z);
        let thrust = force.dot(r.z_axis).max(0.0);
        let heading = DVec3::new(sp.yaw_rad.cos(), sp.yaw_rad.sin(), 0.0);
        let b2 = b3.cross(heading).normalize();
        let r_des = DMat3::from_cols(b2.cross(b3), b2, b3);

        // Geometric attitude error e_R = vee(R_d^T R - R^T R_d) / 2, in the body frame.
        let m = r_des.transpose() * r - r.transpose() * r_des;
        let e_r = DVec3::new(m.y_axis.z, m.z_axis.x, m.x_axis.y) * 0.5;
        let rate_sp = -DVec3::from_array(g.attitude_p) * e_r;
        let omega = r.transpose() * state.angular_velocity_rad_s;
        let inertia = DVec3::from_array(p.inertia_kg_m2);
        let ang_acc = DVec3::from_array(g.rate_p) * (rate_sp - omega);
        // Gyroscopic term omega x J omega: small at these rates but free to cancel.
        let torque = inertia * ang_acc + omega.cross(inertia * omega);
        mix_with(p, &self.mixer, thrust, torque)
    }
}
