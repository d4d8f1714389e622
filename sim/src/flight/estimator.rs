//! The flight controller's own state estimate when it flies on external vision, as PX4's EKF2
//! does with VISION_POSITION_ESTIMATE: position, velocity and heading are dead-reckoned from
//! the IMU at the physics rate and pulled towards each vision pose as it arrives, fused at the
//! time its frame was taken (a short history of the estimate is kept for that). The
//! controller and autopilot then steer on this estimate, never on ground truth.
//!
//! What is simplified, and why: roll and pitch are taken from the body (a flight controller's
//! tilt estimate from gyro and accelerometer is good to a fraction of a degree, and it is the
//! position loop that vision closes); heading, position and velocity are the estimator's own.
//! The correction is an alpha-beta observer per vision pose rather than a full Kalman filter:
//! with one sensor at a fixed rate a steady-state Kalman gain is exactly such a pair.

use crate::flight::controller::{BodyState, GRAVITY_M_S2};
use aerie_agent::flying::vehicle::{ImuSample, VisionPose};
use aerie_agent::indoor::localise::rigid::wrap_angle;
use rapier3d::glamx::{DQuat, DVec3, EulerRot};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorConfig {
    /// Share of a vision pose's position innovation taken into the position.
    pub position_gain: f64,
    /// Share of the innovation, divided by the time between poses, taken into the velocity
    /// (the beta of an alpha-beta filter; `position_gain` is its alpha).
    pub velocity_gain: f64,
    /// Share of the heading innovation taken.
    pub yaw_gain: f64,
    /// An innovation this large resets the estimate to the vision pose (the first pose, a
    /// relocalisation), as EKF2 resets on a jump of its external vision.
    pub reset_distance_m: f64,
    /// How much history is kept to fuse a pose at the time of its frame.
    pub history_s: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            // Critically damped: beta = alpha^2 / (2 - alpha).
            position_gain: 0.35,
            velocity_gain: 0.075,
            yaw_gain: 0.35,
            reset_distance_m: 0.25,
            history_s: 0.5,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Past {
    time_s: f64,
    position_m: DVec3,
    yaw_rad: f64,
}

#[derive(Debug, Clone)]
pub struct Estimator {
    cfg: EstimatorConfig,
    position_m: DVec3,
    velocity_m_s: DVec3,
    yaw_rad: f64,
    /// The latest gyro reading in the body frame, for the rate loop.
    body_rate_rad_s: DVec3,
    history: VecDeque<Past>,
    poses_fused: u64,
    resets: u64,
}

/// Heading of an attitude (Z-Y-X yaw).
pub fn yaw_of(q: DQuat) -> f64 {
    q.to_euler(EulerRot::ZYX).0
}

impl Estimator {
    /// Starts from a known pose (where the drone was put down); the first vision pose corrects
    /// it or, when far, replaces it.
    pub fn new(cfg: EstimatorConfig, position_m: DVec3, yaw_rad: f64) -> Self {
        Self {
            cfg,
            position_m,
            velocity_m_s: DVec3::ZERO,
            yaw_rad,
            body_rate_rad_s: DVec3::ZERO,
            history: VecDeque::new(),
            poses_fused: 0,
            resets: 0,
        }
    }

    /// Forgets everything it knew: it believes it is at `position_m` heading `yaw_rad`, and
    /// the next vision pose will replace that (a start it was not told).
    pub fn forget(&mut self, position_m: DVec3, yaw_rad: f64) {
        *self = Self::new(self.cfg, position_m, yaw_rad);
    }

    /// The attitude the controller believes: the body's tilt under the estimator's heading.
    fn attitude(&self, truth: DQuat) -> DQuat {
        DQuat::from_rotation_z(self.yaw_rad - yaw_of(truth)) * truth
    }

    /// Dead-reckons one IMU sample `dt_s` long. `landed` pins the velocity at zero, as a flight
    /// controller's land detector does, so a drone waiting on the floor does not drift.
    pub fn predict(&mut self, imu: &ImuSample, truth_attitude: DQuat, dt_s: f64, landed: bool) {
        let q = self.attitude(truth_attitude);
        let gyro = DVec3::from_array(imu.gyro_rad_s);
        self.body_rate_rad_s = gyro;
        self.yaw_rad = wrap_angle(self.yaw_rad + (q * gyro).z * dt_s);
        if landed {
            self.velocity_m_s = DVec3::ZERO;
        } else {
            let accel = q * DVec3::from_array(imu.accel_m_s2) - DVec3::new(0.0, 0.0, GRAVITY_M_S2);
            self.velocity_m_s += accel * dt_s;
            self.position_m += self.velocity_m_s * dt_s;
        }
        self.history.push_back(Past {
            time_s: imu.time_s,
            position_m: self.position_m,
            yaw_rad: self.yaw_rad,
        });
        while self
            .history
            .front()
            .is_some_and(|p| imu.time_s - p.time_s > self.cfg.history_s)
        {
            self.history.pop_front();
        }
    }

    /// Fuses a vision pose at the time of its frame: the innovation is taken against the
    /// estimate as it was then, and the correction applied to the estimate now. `interval_s`
    /// is the time between poses.
    pub fn fuse(&mut self, pose: &VisionPose, interval_s: f64) {
        let then = self
            .history
            .iter()
            .rev()
            .find(|p| p.time_s <= pose.time_s)
            .copied()
            .unwrap_or(Past {
                time_s: pose.time_s,
                position_m: self.position_m,
                yaw_rad: self.yaw_rad,
            });
        let innovation = DVec3::from_array(pose.position_m) - then.position_m;
        let yaw_innovation = wrap_angle(pose.yaw_rad - then.yaw_rad);
        if self.poses_fused == 0 || innovation.length() > self.cfg.reset_distance_m {
            self.position_m += innovation;
            self.yaw_rad = wrap_angle(self.yaw_rad + yaw_innovation);
            if self.poses_fused > 0 {
                self.resets += 1;
            }
            // The history no longer describes this estimate.
            self.history.clear();
        } else {
            let c = self.cfg;
            self.position_m += innovation * c.position_gain;
            self.velocity_m_s += innovation * (c.velocity_gain / interval_s.clamp(0.01, 1.0));
            self.yaw_rad = wrap_angle(self.yaw_rad + yaw_innovation * c.yaw_gain);
            for p in &mut self.history {
                p.position_m += innovation * c.position_gain;
                p.yaw_rad = wrap_angle(p.yaw_rad + yaw_innovation * c.yaw_gain);
            }
        }
        self.poses_fused += 1;
    }

    /// What the controller steers on.
    pub fn body_state(&self, truth_attitude: DQuat) -> BodyState {
        let attitude = self.attitude(truth_attitude);
        BodyState {
            position_m: self.position_m,
            velocity_m_s: self.velocity_m_s,
            attitude,
            angular_velocity_rad_s: attitude * self.body_rate_rad_s,
        }
    }

    pub fn poses_fused(&self) -> u64 {
        self.poses_fused
    }

    /// How often a vision pose jumped far enough to reset the estimate.
    pub fn resets(&self) -> u64 {
        self.resets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(time_s: f64) -> ImuSample {
        ImuSample {
            time_s,
            gyro_rad_s: [0.0; 3],
            accel_m_s2: [0.0, 0.0, GRAVITY_M_S2],
        }
    }

    #[test]
    fn a_biased_accelerometer_drifts_and_vision_pulls_the_estimate_back() {
        let mut e = Estimator::new(EstimatorConfig::default(), DVec3::new(1.0, 1.0, 0.5), 0.0);
        let dt = 0.002;
        let mut t = 0.0;
        for i in 0..5000 {
            t = i as f64 * dt;
            let mut s = still(t);
            s.accel_m_s2[0] += 0.05; // a bias the estimator does not know
            e.predict(&s, DQuat::IDENTITY, dt, false);
            if i % 25 == 0 && i > 0 {
                e.fuse(
                    &VisionPose {
                        time_s: t,
                        position_m: [1.0, 1.0, 0.5],
                        yaw_rad: 0.0,
                        spread_m: 0.01,
                        yaw_spread_rad: 0.01,
                    },
                    0.05,
                );
            }
        }
        let p = e.body_state(DQuat::IDENTITY).position_m;
        assert!(
            (p - DVec3::new(1.0, 1.0, 0.5)).length() < 0.01,
            "{p} at {t}"
        );
        assert_eq!(e.resets(), 0);
    }

    #[test]
    fn a_far_vision_pose_resets_the_estimate_and_is_counted() {
        let mut e = Estimator::new(EstimatorConfig::default(), DVec3::new(0.0, 0.0, 0.5), 0.0);
        let pose = |x: f64, yaw: f64| VisionPose {
            time_s: 0.0,
            position_m: [x, 0.0, 0.5],
            yaw_rad: yaw,
            spread_m: 0.01,
            yaw_spread_rad: 0.01,
        };
        e.fuse(&pose(0.01, 0.0), 0.05);
        e.fuse(&pose(1.0, 0.5), 0.05);
        let s = e.body_state(DQuat::IDENTITY);
        assert!((s.position_m.x - 1.0).abs() < 1e-9);
        assert!((yaw_of(s.attitude) - 0.5).abs() < 1e-9);
        assert_eq!(e.resets(), 1);
    }

    #[test]
    fn on_the_ground_the_estimate_does_not_drift() {
        let mut e = Estimator::new(EstimatorConfig::default(), DVec3::ZERO, 0.0);
        for i in 0..1000 {
            let mut s = still(i as f64 * 0.002);
            s.accel_m_s2[1] += 0.2;
            e.predict(&s, DQuat::IDENTITY, 0.002, true);
        }
        assert_eq!(e.body_state(DQuat::IDENTITY).position_m, DVec3::ZERO);
    }
}
