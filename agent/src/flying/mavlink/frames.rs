//! The one place where the plan's frame meets the autopilot's. The agent flies in a local ENU
//! frame (x east/right, y north/forward, z up; FLU body); MAVLink's LOCAL_POSITION_NED and
//! SET_POSITION_TARGET_LOCAL_NED are NED (x north, y east, z down; FRD body). The plan frame's
//! origin may sit anywhere in the autopilot's local frame (indoors the room's corner, while the
//! autopilot's origin is where its estimator started): `PlanFrame` holds that offset.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Where the autopilot's local origin lies in the plan frame (ENU metres). The axes are
/// assumed aligned (plan y is north); an indoor room is laid out that way before flying.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFrame {
    pub local_origin_in_plan_m: [f64; 3],
}

impl PlanFrame {
    /// A plan-frame position as the autopilot's local NED.
    pub fn ned_from_plan(&self, p_plan: [f64; 3]) -> [f64; 3] {
        let o = self.local_origin_in_plan_m;
        ned_from_enu([p_plan[0] - o[0], p_plan[1] - o[1], p_plan[2] - o[2]])
    }

    /// The autopilot's local NED position in the plan frame.
    pub fn plan_from_ned(&self, p_ned: [f64; 3]) -> [f64; 3] {
        let e = enu_from_ned(p_ned);
        let o = self.local_origin_in_plan_m;
        [e[0] + o[0], e[1] + o[1], e[2] + o[2]]
    }
}

/// The axis swap both ways is its own inverse up to the sign of z: (n, e, d) <-> (e, n, -u).
pub fn ned_from_enu(v: [f64; 3]) -> [f64; 3] {
    [v[1], v[0], -v[2]]
}

pub fn enu_from_ned(v: [f64; 3]) -> [f64; 3] {
    [v[1], v[0], -v[2]]
}

/// A heading in the plan frame (counter-clockwise from east) as MAVLink's yaw (clockwise
/// from north), in -pi..pi.
pub fn ned_yaw_from_enu(yaw_enu_rad: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - yaw_enu_rad)
}

pub fn enu_yaw_from_ned(yaw_ned_rad: f64) -> f64 {
    wrap_pi(FRAC_PI_2 - yaw_ned_rad)
}

/// ATTITUDE's roll, pitch, yaw (FRD body in NED) as the plan's (FLU body in ENU): roll keeps
/// its sign (both bodies' x point forward), pitch flips (y left vs y right), yaw as above.
pub fn enu_attitude_from_ned(roll_pitch_yaw_ned_rad: [f64; 3]) -> [f64; 3] {
    let [roll, pitch, yaw] = roll_pitch_yaw_ned_rad;
    [roll, -pitch, enu_yaw_from_ned(yaw)]
}

pub fn wrap_pi(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    // rem_euclid maps +pi to -pi; keep either, but never leave the range by rounding.
    if w < -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn north_east_up_land_on_the_right_ned_axes() {
        // 1 m east, 2 m north, 3 m up is 2 north, 1 east, 3 up (d = -3).
        assert!(close(ned_from_enu([1.0, 2.0, 3.0]), [2.0, 1.0, -3.0]));
        assert!(close(enu_from_ned([2.0, 1.0, -3.0]), [1.0, 2.0, 3.0]));
    }

    #[test]
    fn plan_frame_round_trips_through_its_offset() {
        let frame = PlanFrame {
            local_origin_in_plan_m: [0.75, 0.25, 0.0],
        };
        // The autopilot's origin is at the plan's (0.75, 0.25, 0).
        assert!(close(
            frame.ned_from_plan([0.75, 0.25, 0.0]),
            [0.0, 0.0, 0.0]
        ));
        for p in [[1.0, 2.0, 0.5], [-3.0, 0.1, 2.0]] {
            assert!(close(frame.plan_from_ned(frame.ned_from_plan(p)), p));
        }
        // One metre up in the plan is one metre up (negative down) in NED.
        assert!(close(
            frame.ned_from_plan([0.75, 0.25, 1.0]),
            [0.0, 0.0, -1.0]
        ));
    }

    #[test]
    fn headings_turn_the_right_way() {
        // Facing north: ENU yaw pi/2, NED yaw 0. Facing east: ENU 0, NED pi/2.
        assert!(ned_yaw_from_enu(FRAC_PI_2).abs() < 1e-12);
        assert!((ned_yaw_from_enu(0.0) - FRAC_PI_2).abs() < 1e-12);
        // Facing west: ENU pi, NED -pi/2 (270 degrees clockwise from north).
        assert!((ned_yaw_from_enu(PI) + FRAC_PI_2).abs() < 1e-12);
        for y in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            assert!((enu_yaw_from_ned(ned_yaw_from_enu(y)) - y).abs() < 1e-12);
        }
    }

    #[test]
    fn nose_up_in_frd_is_nose_up_in_flu() {
        // FRD pitch is positive nose up about the right wing; FLU's y points left, so the same
        // motion is a negative rotation about it.
        let a = enu_attitude_from_ned([0.1, 0.2, 0.0]);
        assert!((a[0] - 0.1).abs() < 1e-12 && (a[1] + 0.2).abs() < 1e-12);
        assert!((a[2] - FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn wrap_stays_in_range() {
        for a in [-10.0, -PI, 0.0, PI, 7.0] {
            let w = wrap_pi(a);
            assert!((-PI..=PI).contains(&w), "{a} -> {w}");
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-9
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-9
            );
        }
    }
}
