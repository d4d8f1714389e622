//! The quadrotor's physical model: mass, inertia, rotor geometry and the motors. Rotor `i`
//! makes thrust `k_f w_i^2` along the body z axis and drag torque `± k_m w_i^2` about it, and
//! its speed follows the commanded speed with a first-order lag — the lag is what makes a naive
//! controller overshoot, so it is modelled rather than assumed away.
//!
//! Body frame: x forward, y left, z up (FLU). Rotors in an X: 0 front-left, 1 front-right,
//! 2 back-right, 3 back-left; 0 and 2 spin counter-clockwise (seen from above).

use rapier3d::glamx::{DMat4, DVec3, DVec4};
use serde::{Deserialize, Serialize};

/// A PiDrone-class indoor quad. Figures are of that size (0.4 kg, 0.2 m across, ~2:1
/// thrust-to-weight), not of one measured airframe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadParams {
    pub mass_kg: f64,
    /// Principal moments of inertia about body x, y, z.
    pub inertia_kg_m2: [f64; 3],
    /// Distance from the centre to each rotor axis.
    pub arm_length_m: f64,
    /// Thrust per rotor = `thrust_coeff * w^2` (N per (rad/s)^2).
    pub thrust_coeff: f64,
    /// Drag torque per rotor = `torque_coeff * w^2` (N m per (rad/s)^2).
    pub torque_coeff: f64,
    /// Motor time constant: speed reaches 63 % of a step in this long.
    pub motor_time_constant_s: f64,
    pub max_rotor_speed_rad_s: f64,
    /// Air drag force = `-linear_drag * v` (N per m/s).
    pub linear_drag_n_s_m: f64,
    /// Half extents of the collision box (body frame).
    pub half_extents_m: [f64; 3],
}

impl Default for QuadParams {
    fn default() -> Self {
        Self {
            mass_kg: 0.4,
            inertia_kg_m2: [1.6e-3, 1.6e-3, 2.9e-3],
            arm_length_m: 0.1,
            thrust_coeff: 3.2e-7,
            torque_coeff: 5.0e-9,
            motor_time_constant_s: 0.02,
            max_rotor_speed_rad_s: 2500.0,
            linear_drag_n_s_m: 0.08,
            half_extents_m: [0.1, 0.1, 0.03],
        }
    }
}

impl QuadParams {
    /// Rotor positions in the body frame (x, y).
    pub fn rotor_positions(&self) -> [(f64, f64); 4] {
        let d = self.arm_length_m / std::f64::consts::SQRT_2;
        [(d, d), (d, -d), (-d, -d), (-d, d)]
    }

    /// Spin direction of each rotor: +1 counter-clockwise, whose drag yaws the body clockwise.
    pub const SPIN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

    /// Maps rotor thrusts to (collective thrust, roll, pitch, yaw torque).
    pub fn allocation(&self) -> DMat4 {
        let p = self.rotor_positions();
        let k = self.torque_coeff / self.thrust_coeff;
        // Columns are rotors; rows are [T, tau_x, tau_y, tau_z]. A counter-clockwise rotor's
        // drag pushes the body clockwise (negative z torque).
        let col = |i: usize| DVec4::new(1.0, p[i].1, -p[i].0, -Self::SPIN[i] * k);
        DMat4::from_cols(col(0), col(1), col(2), col(3))
    }

    pub fn max_rotor_thrust_n(&self) -> f64 {
        self.thrust_coeff * self.max_rotor_speed_rad_s * self.max_rotor_speed_rad_s
    }
}

/// The four motors' speeds, lagging their commands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motors {
    pub speed_rad_s: [f64; 4],
}

impl Motors {
    /// Advances the first-order lag by `dt_s` towards `command_rad_s`. The exact discrete
    /// solution keeps it stable for any step size.
    pub fn step(&mut self, params: &QuadParams, command_rad_s: [f64; 4], dt_s: f64) {
        let a = (-dt_s / params.motor_time_constant_s).exp();
        for (w, c) in self.speed_rad_s.iter_mut().zip(command_rad_s) {
            let c = c.clamp(0.0, params.max_rotor_speed_rad_s);
            *w = c + (*w - c) * a;
        }
    }

    /// Collective thrust (body z) and torque (body frame) the rotors make now.
    pub fn wrench(&self, params: &QuadParams) -> (f64, DVec3) {
        let f = DVec4::from_array(self.speed_rad_s.map(|w| params.thrust_coeff * w * w));
        let u = params.allocation() * f;
        (u.x, DVec3::new(u.y, u.z, u.w))
    }
}

/// Inverts the allocation: rotor speed commands for a wanted thrust and torque. Rotor thrusts
/// are clamped to what the motors can make, so a saturated command loses torque, not lift.
pub fn mix(params: &QuadParams, thrust_n: f64, torque_nm: DVec3) -> [f64; 4] {
    mix_with(params, &params.allocation().inverse(), thrust_n, torque_nm)
}

/// `mix` with the allocation's inverse computed once (the controller keeps it).
pub fn mix_with(params: &QuadParams, inverse: &DMat4, thrust_n: f64, torque_nm: DVec3) -> [f64; 4] {
    let f = *inverse * DVec4::new(thrust_n, torque_nm.x, torque_nm.y, torque_nm.z);
    let max = params.max_rotor_thrust_n();
    f.to_array()
        .map(|fi| (fi.clamp(0.0, max) / params.thrust_coeff).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixing_then_spinning_gives_back_the_wrench() {
        let p = QuadParams::default();
        let torque = DVec3::new(0.01, -0.02, 0.003);
        let motors = Motors {
            speed_rad_s: mix(&p, 4.0, torque),
        };
        let (t, tau) = motors.wrench(&p);
        assert!((t - 4.0).abs() < 1e-9);
        assert!((tau - torque).length() < 1e-9);
    }

    #[test]
    fn motors_lag_their_command() {
        let p = QuadParams::default();
        let mut m = Motors::default();
        m.step(&p, [1000.0; 4], p.motor_time_constant_s);
        let w = m.speed_rad_s[0];
        assert!((w - 1000.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-6, "{w}");
    }

    #[test]
    fn a_default_quad_can_lift_itself_twice_over() {
        let p = QuadParams::default();
        let ratio = 4.0 * p.max_rotor_thrust_n() / (p.mass_kg * 9.81);
        assert!((1.8..3.0).contains(&ratio), "{ratio}");
    }
}
