//! The agent's own guards, checked before anything is sent: a geofence (the map's bounds and
//! an altitude ceiling, in the plan frame) and the battery level below which it lands.

use serde::{Deserialize, Serialize};

/// A box in the plan frame: `min_m`..`max_m` on x and y, the floor at `min_m[2]`, and
/// `ceiling_m` as the highest setpoint allowed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geofence {
    pub min_m: [f64; 3],
    pub max_m: [f64; 2],
    pub ceiling_m: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuardError {
    #[error("setpoint {point_m:?} m is outside the geofence ({why})")]
    OutsideGeofence { point_m: [f64; 3], why: String },
}

impl Geofence {
    /// The fence around a map of `size_m` whose corner is the plan's origin.
    pub fn around(size_m: [f64; 2], ceiling_m: f64) -> Self {
        Self {
            min_m: [0.0, 0.0, 0.0],
            max_m: size_m,
            ceiling_m,
        }
    }

    pub fn check(&self, p: [f64; 3]) -> Result<(), GuardError> {
        let outside = |why: String| Err(GuardError::OutsideGeofence { point_m: p, why });
        for (axis, name) in [(0, "x"), (1, "y")] {
            if p[axis] < self.min_m[axis] || p[axis] > self.max_m[axis] {
                return outside(format!(
                    "{name} {} not in {}..{}",
                    p[axis], self.min_m[axis], self.max_m[axis]
                ));
            }
        }
        if p[2] > self.ceiling_m {
            return outside(format!("above the ceiling {} m", self.ceiling_m));
        }
        if p[2] < self.min_m[2] {
            return outside(format!("below the floor {} m", self.min_m[2]));
        }
        Ok(())
    }
}

/// Whether a battery reading calls for a landing: at or below `land_below` of its charge.
pub fn battery_says_land(remaining: Option<f64>, land_below: f64) -> bool {
    remaining.is_some_and(|r| r <= land_below)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fence_refuses_each_side_and_the_ceiling() {
        let fence = Geofence::around([4.0, 3.0], 2.5);
        assert!(fence.check([1.0, 1.0, 1.0]).is_ok());
        assert!(fence.check([4.0, 3.0, 2.5]).is_ok());
        for p in [
            [-0.1, 1.0, 1.0],
            [4.1, 1.0, 1.0],
            [1.0, 3.5, 1.0],
            [1.0, 1.0, 2.6],
            [1.0, 1.0, -0.2],
        ] {
            let err = fence.check(p).unwrap_err().to_string();
            assert!(err.contains("outside the geofence"), "{p:?}: {err}");
        }
        assert!(fence
            .check([1.0, 1.0, 3.0])
            .unwrap_err()
            .to_string()
            .contains("ceiling"));
    }

    #[test]
    fn unknown_battery_never_lands() {
        assert!(!battery_says_land(None, 0.2));
        assert!(!battery_says_land(Some(0.5), 0.2));
        assert!(battery_says_land(Some(0.2), 0.2));
    }
}
