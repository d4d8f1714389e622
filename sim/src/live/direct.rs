//! Direct control: a pilot's sticks (keys or a gamepad) flying the drone, the thesis's
//! web-interface baseline. The sticks never drive the motors: they move a position setpoint
//! (and a heading) at bounded speeds, which the twin's own position controller then flies, so
//! letting go of the sticks holds the drone where it is, and taking over from the executive
//! starts from where the drone is, with no jump.

use aerie_agent::flying::vehicle::VehicleState;

/// Stick deflections, each from -1 to 1, in the drone's own frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stick {
    /// Forward along the drone's heading (negative: back).
    pub forward: f64,
    /// To the drone's right (negative: left).
    pub right: f64,
    /// Climb (negative: descend).
    pub up: f64,
    /// Turn counter-clockwise seen from above (negative: clockwise).
    pub yaw_left: f64,
}

impl Stick {
    pub fn is_neutral(&self) -> bool {
        self.forward == 0.0 && self.right == 0.0 && self.up == 0.0 && self.yaw_left == 0.0
    }

    /// Each axis limited to [-1, 1]; a non-finite axis (a broken device) reads as centred.
    pub fn clamped(self) -> Self {
        let c = |v: f64| {
            if v.is_finite() {
                v.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        Self {
            forward: c(self.forward),
            right: c(self.right),
            up: c(self.up),
            yaw_left: c(self.yaw_left),
        }
    }
}

/// Which keys are down. Arrows or WASD move, R/F climb and descend, Q/E turn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Keys {
    pub forward: bool,
    pub back: bool,
    pub left: bool,
    pub right: bool,
    pub up: bool,
    pub down: bool,
    pub yaw_left: bool,
    pub yaw_right: bool,
}

impl Keys {
    /// Full deflection while a key is down; opposite keys cancel.
    pub fn stick(self) -> Stick {
        let axis = |plus: bool, minus: bool| f64::from(u8::from(plus)) - f64::from(u8::from(minus));
        Stick {
            forward: axis(self.forward, self.back),
            right: axis(self.right, self.left),
            up: axis(self.up, self.down),
            yaw_left: axis(self.yaw_left, self.yaw_right),
        }
    }
}

/// A gamepad's sticks, each axis from -1 to 1 as the driver reports them (up and right
/// positive).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sticks {
    pub left_x: f64,
    pub left_y: f64,
    pub right_x: f64,
    pub right_y: f64,
}

/// Below this deflection a stick reads as centred: worn sticks rest a few percent off centre,
/// and a drone that drifts while nobody touches it is not holding.
pub const DEADZONE: f64 = 0.15;

/// An axis with the dead zone cut out and the rest rescaled, so the smallest deflection past
/// it is a small command, not a jump to 15 %.
pub fn dead_zoned(v: f64, deadzone: f64) -> f64 {
    if !v.is_finite() || v.abs() <= deadzone {
        return 0.0;
    }
    (v.signum() * (v.abs() - deadzone) / (1.0 - deadzone)).clamp(-1.0, 1.0)
}

impl Sticks {
    /// Mode 2, the common layout: left stick climbs (y) and turns (x), right stick moves
    /// forward (y) and sideways (x).
    pub fn stick(self, deadzone: f64) -> Stick {
        Stick {
            forward: dead_zoned(self.right_y, deadzone),
            right: dead_zoned(self.right_x, deadzone),
            up: dead_zoned(self.left_y, deadzone),
            yaw_left: -dead_zoned(self.left_x, deadzone),
        }
    }
}

/// How fast full stick flies, and where the setpoint may go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectConfig {
    pub horizontal_m_s: f64,
    pub vertical_m_s: f64,
    pub yaw_rad_s: f64,
    /// How far the setpoint may lead the drone: letting go stops it within about this.
    pub lead_m: f64,
    /// The lowest and highest altitude the setpoint may ask for.
    pub floor_m: f64,
    pub ceiling_m: f64,
}

impl DirectConfig {
    /// For the indoor room: walking pace, under a ceiling.
    pub fn indoor(ceiling_m: f64) -> Self {
        Self {
            horizontal_m_s: 0.6,
            vertical_m_s: 0.4,
            yaw_rad_s: 1.0,
            lead_m: 0.4,
            floor_m: 0.2,
            ceiling_m,
        }
    }

    /// Over a city: faster, up to 120 m (the usual drone ceiling).
    pub fn outdoor() -> Self {
        Self {
            horizontal_m_s: 6.0,
            vertical_m_s: 2.0,
            yaw_rad_s: 1.0,
            lead_m: 4.0,
            floor_m: 1.0,
            ceiling_m: 120.0,
        }
    }
}

/// The setpoint a pilot moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectPilot {
    pub setpoint_m: [f64; 3],
    pub yaw_rad: f64,
}

impl DirectPilot {
    /// Takes over where the drone is and as it faces: the first setpoint is the drone itself.
    pub fn take_over(state: &VehicleState) -> Self {
        Self {
            setpoint_m: state.position_m,
            yaw_rad: state.attitude_rad[2],
        }
    }

    /// Moves the setpoint for `dt_s` of `stick`; returns it.
    pub fn step(&mut self, stick: Stick, state: &VehicleState, dt_s: f64, cfg: &DirectConfig) {
        let s = stick.clamped();
        // Wrapped only when it turns, so a heading held is held exactly.
        if s.yaw_left != 0.0 {
            self.yaw_rad = wrap(self.yaw_rad + s.yaw_left * cfg.yaw_rad_s * dt_s);
        }
        // The drone's frame: forward along its heading, right 90 degrees clockwise of it.
        let (sin, cos) = self.yaw_rad.sin_cos();
        let v = cfg.horizontal_m_s * dt_s;
        let [x, y, z] = &mut self.setpoint_m;
        *x += v * (s.forward * cos + s.right * sin);
        *y += v * (s.forward * sin - s.right * cos);
        *z = (*z + s.up * cfg.vertical_m_s * dt_s).clamp(cfg.floor_m, cfg.ceiling_m);
        // Never lead the drone by more than lead_m: a wall that stops the drone does not let
        // the setpoint run on behind it, to leap when the drone slides free.
        let p = state.position_m;
        let d = [
            self.setpoint_m[0] - p[0],
            self.setpoint_m[1] - p[1],
            self.setpoint_m[2] - p[2],
        ];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len > cfg.lead_m {
            let k = cfg.lead_m / len;
            self.setpoint_m = [p[0] + d[0] * k, p[1] + d[1] * k, p[2] + d[2] * k];
        }
    }
}

fn wrap(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hovering(yaw: f64) -> VehicleState {
        VehicleState {
            time_s: 0.0,
            position_m: [1.0, 1.0, 1.0],
            velocity_m_s: [0.0; 3],
            attitude_rad: [0.0, 0.0, yaw],
            armed: true,
            on_ground: false,
        }
    }

    #[test]
    fn taking_over_starts_where_the_drone_is_and_a_centred_stick_holds_there() {
        let s = hovering(0.3);
        let mut p = DirectPilot::take_over(&s);
        assert_eq!(p.setpoint_m, s.position_m);
        for _ in 0..100 {
            p.step(Stick::default(), &s, 0.02, &DirectConfig::indoor(2.0));
        }
        assert_eq!(p.setpoint_m, s.position_m);
        assert_eq!(p.yaw_rad, 0.3);
    }

    #[test]
    fn forward_is_along_the_heading_and_right_is_clockwise_of_it() {
        let cfg = DirectConfig::indoor(2.0);
        let facing_y = hovering(std::f64::consts::FRAC_PI_2);
        let mut p = DirectPilot::take_over(&facing_y);
        let fwd = Keys {
            forward: true,
            ..Keys::default()
        }
        .stick();
        p.step(fwd, &facing_y, 0.1, &cfg);
        assert!((p.setpoint_m[1] - 1.06).abs() < 1e-9 && (p.setpoint_m[0] - 1.0).abs() < 1e-9);
        let mut p = DirectPilot::take_over(&facing_y);
        p.step(
            Keys {
                right: true,
                ..Keys::default()
            }
            .stick(),
            &facing_y,
            0.1,
            &cfg,
        );
        // Facing +y, the drone's right is +x.
        assert!((p.setpoint_m[0] - 1.06).abs() < 1e-9 && (p.setpoint_m[1] - 1.0).abs() < 1e-9);
        let mut p = DirectPilot::take_over(&facing_y);
        p.step(
            Keys {
                up: true,
                ..Keys::default()
            }
            .stick(),
            &facing_y,
            0.1,
            &cfg,
        );
        assert!((p.setpoint_m[2] - 1.04).abs() < 1e-9);
        let mut p = DirectPilot::take_over(&facing_y);
        p.step(
            Keys {
                yaw_right: true,
                ..Keys::default()
            }
            .stick(),
            &facing_y,
            0.1,
            &cfg,
        );
        assert!(p.yaw_rad < std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn the_setpoint_never_runs_away_from_a_blocked_drone_or_through_the_ceiling() {
        let cfg = DirectConfig::indoor(2.0);
        let stuck = hovering(0.0);
        let mut p = DirectPilot::take_over(&stuck);
        let full = Stick {
            forward: 1.0,
            up: 1.0,
            ..Stick::default()
        };
        for _ in 0..1000 {
            p.step(full, &stuck, 0.02, &cfg);
        }
        let d: f64 = (0..3)
            .map(|i| (p.setpoint_m[i] - stuck.position_m[i]).powi(2))
            .sum();
        assert!(d.sqrt() <= cfg.lead_m + 1e-9);
        assert!(p.setpoint_m[2] <= cfg.ceiling_m);
    }

    #[test]
    fn a_resting_stick_inside_the_dead_zone_is_centred_and_beyond_it_starts_small() {
        let resting = Sticks {
            left_x: 0.1,
            left_y: -0.12,
            right_x: 0.05,
            right_y: 0.14,
        };
        assert!(resting.stick(DEADZONE).is_neutral());
        let just_past = dead_zoned(0.16, DEADZONE);
        assert!(just_past > 0.0 && just_past < 0.02);
        assert_eq!(dead_zoned(1.0, DEADZONE), 1.0);
        assert_eq!(dead_zoned(-1.0, DEADZONE), -1.0);
        assert_eq!(dead_zoned(f64::NAN, DEADZONE), 0.0);
        // Mode 2: right stick up flies forward, left stick left turns counter-clockwise.
        let s = Sticks {
            right_y: 1.0,
            left_x: -1.0,
            ..Sticks::default()
        }
        .stick(DEADZONE);
        assert_eq!((s.forward, s.yaw_left, s.up, s.right), (1.0, 1.0, 0.0, 0.0));
    }

    #[test]
    fn opposite_keys_cancel() {
        let k = Keys {
            forward: true,
            back: true,
            left: true,
            ..Keys::default()
        };
        assert_eq!(
            k.stick(),
            Stick {
                right: -1.0,
                ..Stick::default()
            }
        );
    }
}
