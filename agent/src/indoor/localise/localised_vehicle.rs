//! The localisation loop around any `Vehicle` that streams its sensors: after every `advance`
//! it takes the new camera frames, range readings and IMU samples, runs the Monte Carlo
//! localiser on each frame, and sends the estimate back to the flight controller as an
//! external vision pose (MAVLink's VISION_POSITION_ESTIMATE on a real drone), which the
//! controller then flies on. The executive above sees only what the vehicle reports, so the
//! whole mission runs on the estimate; ground truth, where there is one, is for judges only.
//!
//! A localiser that diverges (its spread past its limit) makes the vehicle hold and every later
//! `advance` fail with [`VehicleError::Lost`], so the executive stops rather than flying blind.

use crate::flying::vehicle::{
    CameraFrame, Image, RangeSample, SensorReadings, SensorSuite, Vehicle, VehicleCommand,
    VehicleError, VehicleState, VisionPose,
};
use crate::indoor::localise::{Estimate, GrayImage, Localiser, LocaliserInput, Motion, Status};

/// Frames taken with the range finder reading less than this are not localised from.
pub const MIN_VIEW_HEIGHT_M: f64 = 0.15;

pub struct LocalisedVehicle<'a> {
    inner: &'a mut dyn Vehicle,
    localiser: Localiser,
    /// The last range reading seen (it may come in an earlier `advance` than its frame).
    last_range: Option<RangeSample>,
    /// Time of the previous frame, and the heading change the gyro saw since it.
    previous_frame_s: Option<f64>,
    gyro_yaw_since_frame_rad: f64,
    last_imu_s: Option<f64>,
    estimates: Vec<Estimate>,
    /// Whether the map has ever confirmed a pose: before that (a start it was not told),
    /// `Lost` only means "not yet".
    ever_localised: bool,
    lost: Option<String>,
}

impl<'a> LocalisedVehicle<'a> {
    /// Wraps `inner`, which must stream a downward camera and a range finder and take vision
    /// poses; says what it lacks otherwise.
    pub fn new(inner: &'a mut dyn Vehicle, localiser: Localiser) -> Result<Self, VehicleError> {
        let missing = inner.sensor_suite().missing_for_localisation();
        if !missing.is_empty() {
            return Err(VehicleError::NoSensor(format!(
                "{} (the localiser needs them)",
                missing.join(", ")
            )));
        }
        Ok(Self {
            inner,
            localiser,
            last_range: None,
            previous_frame_s: None,
            gyro_yaw_since_frame_rad: 0.0,
            last_imu_s: None,
            estimates: Vec::new(),
            ever_localised: false,
            lost: None,
        })
    }

    /// Every estimate so far, oldest first.
    pub fn estimates(&self) -> &[Estimate] {
        &self.estimates
    }

    pub fn into_estimates(self) -> Vec<Estimate> {
        self.estimates
    }

    fn localise(&mut self, readings: SensorReadings) -> Result<(), VehicleError> {
        let state = self.inner.state()?;
        let mut ranges = readings.range.into_iter().peekable();
        let mut imu = readings.imu.into_iter().peekable();
        for frame in readings.frames {
            // The range reading and gyro samples up to this frame belong to it.
            while let Some(r) = ranges.next_if(|r| r.time_s <= frame.time_s + 1e-9) {
                self.last_range = Some(r);
            }
            while let Some(s) = imu.next_if(|s| s.time_s <= frame.time_s + 1e-9) {
                self.integrate_gyro(s.time_s, s.gyro_rad_s[2]);
            }
            self.update(&frame, &state)?;
        }
        for r in ranges {
            self.last_range = Some(r);
        }
        for s in imu {
            self.integrate_gyro(s.time_s, s.gyro_rad_s[2]);
        }
        Ok(())
    }

    fn integrate_gyro(&mut self, time_s: f64, yaw_rate_rad_s: f64) {
        if let Some(t) = self.last_imu_s {
            self.gyro_yaw_since_frame_rad += yaw_rate_rad_s * (time_s - t).max(0.0);
        }
        self.last_imu_s = Some(time_s);
    }

    fn update(&mut self, frame: &CameraFrame, state: &VehicleState) -> Result<(), VehicleError> {
        let range_m = self.last_range.and_then(|r| r.range_m);
        // On the ground, or just off it, the camera sees a few centimetres of floor: no map's
        // worth of it. The filter keeps its pose until there is a view.
        if range_m.is_some_and(|r| r < MIN_VIEW_HEIGHT_M) {
            return Ok(());
        }
        let image = GrayImage::from_vehicle_image(&frame.image).ok_or_else(|| {
            VehicleError::Localisation(format!(
                "a camera frame's pixels do not fill its {}x{} size",
                frame.image.width, frame.image.height
            ))
        })?;
        // Dead reckoning between frames, for when the frames alone cannot tell the motion:
        // the flight controller's velocity and the gyro's heading change.
        let odometry = self.previous_frame_s.map(|t| {
            let dt = (frame.time_s - t).max(0.0);
            Motion {
                dx_m: state.velocity_m_s[0] * dt,
                dy_m: state.velocity_m_s[1] * dt,
                dyaw_rad: self.gyro_yaw_since_frame_rad,
            }
        });
        self.previous_frame_s = Some(frame.time_s);
        self.gyro_yaw_since_frame_rad = 0.0;
        let input = LocaliserInput {
            time_s: frame.time_s,
            image: &image,
            range_m,
            roll_rad: frame.attitude_rad[0],
            pitch_rad: frame.attitude_rad[1],
            odometry,
        };
        let estimate = match self.localiser.update(&input) {
            Ok(estimate) => estimate,
            Err(e) => {
                // Nothing the localiser says can be trusted now: keep still, say why.
                let why = format!("at t = {:.2} s: {e}; holding", frame.time_s);
                self.inner.hold()?;
                self.lost = Some(why.clone());
                return Err(VehicleError::Localisation(why));
            }
        };
        self.estimates.push(estimate);
        match estimate.status {
            Status::Lost if !self.ever_localised => {}
            Status::Lost => {
                let why = format!(
                    "the localiser diverged at t = {:.2} s (spread {:.2} m); holding",
                    estimate.time_s, estimate.spread_m
                );
                self.inner.hold()?;
                self.lost = Some(why.clone());
                return Err(VehicleError::Lost(why));
            }
            // A pose the map did not confirm would only feed the controller its own guess.
            Status::DeadReckoning => {}
            Status::Tracking | Status::Relocalised => {
                self.ever_localised = true;
                self.inner.send_vision_pose(VisionPose {
                    time_s: estimate.time_s,
                    position_m: estimate.position_m,
                    yaw_rad: estimate.yaw_rad,
                    spread_m: estimate.spread_m,
                    yaw_spread_rad: estimate.yaw_spread_rad,
                })?;
            }
        }
        Ok(())
    }
}

impl Vehicle for LocalisedVehicle<'_> {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        self.inner.state()
    }

    /// Once lost, only commands that bring the vehicle down or keep it still are passed on.
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        if let Some(why) = &self.lost {
            let safe = matches!(
                cmd,
                VehicleCommand::Hold | VehicleCommand::Land | VehicleCommand::Disarm
            );
            if !safe {
                return Err(VehicleError::Lost(why.clone()));
            }
        }
        self.inner.command(cmd)
    }

    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        if let Some(why) = &self.lost {
            return Err(VehicleError::Lost(why.clone()));
        }
        self.inner.advance(dt_s)?;
        let readings = self.inner.take_sensor_readings()?;
        self.localise(readings)?;
        self.inner.state()
    }

    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        self.inner.capture_photo()
    }

    fn sensor_suite(&self) -> SensorSuite {
        self.inner.sensor_suite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::localise::synthetic::{
        render_view, BodyPose, SyntheticOptions, SyntheticScene,
    };
    use crate::indoor::localise::{CameraModel, FloorMap, MapParams, MclConfig};
    use crate::indoor::world::World;
    use std::sync::{Arc, OnceLock};

    /// A vehicle that flies in a straight line at a constant velocity and films the demo
    /// room's floor (the CPU's synthetic view); it takes vision poses and keeps the last.
    struct Glider {
        world_scene: &'static SyntheticScene,
        state: VehicleState,
        frame_size: (u32, u32),
        /// Frames drawn plain grey from this time on (a floor the camera cannot read).
        blind_from_s: f64,
        next_frame_s: f64,
        pending: SensorReadings,
        last_pose: Option<VisionPose>,
        holding: bool,
    }

    fn scene() -> &'static SyntheticScene {
        static SCENE: OnceLock<SyntheticScene> = OnceLock::new();
        SCENE.get_or_init(|| SyntheticScene::new(&World::demo_room()))
    }

    fn map() -> Arc<FloorMap> {
        static MAP: OnceLock<Arc<FloorMap>> = OnceLock::new();
        MAP.get_or_init(|| {
            Arc::new(FloorMap::build(&World::demo_room(), &MapParams::default()).unwrap())
        })
        .clone()
    }

    impl Glider {
        fn new(frame_size: (u32, u32), blind_from_s: f64) -> Self {
            Self {
                world_scene: scene(),
                state: VehicleState {
                    time_s: 0.0,
                    position_m: [0.5, 0.6, 0.5],
                    velocity_m_s: [0.2, 0.05, 0.0],
                    attitude_rad: [0.0; 3],
                    armed: true,
                    on_ground: false,
                },
                frame_size,
                blind_from_s,
                next_frame_s: 0.05,
                pending: SensorReadings::default(),
                last_pose: None,
                holding: false,
            }
        }
    }

    impl Vehicle for Glider {
        fn state(&self) -> Result<VehicleState, VehicleError> {
            Ok(self.state)
        }
        fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
            if cmd == VehicleCommand::Hold {
                self.holding = true;
                self.state.velocity_m_s = [0.0; 3];
            }
            Ok(())
        }
        fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
            let s = &mut self.state;
            s.time_s += dt_s;
            for (p, v) in s.position_m.iter_mut().zip(s.velocity_m_s) {
                *p += v * dt_s;
            }
            if s.time_s + 1e-9 >= self.next_frame_s {
                self.next_frame_s += 0.05;
                let camera = CameraModel::twin_downward();
                let pose = BodyPose {
                    position_m: s.position_m,
                    roll_rad: 0.0,
                    pitch_rad: 0.0,
                    yaw_rad: 0.0,
                };
                let mut image = render_view(
                    self.world_scene,
                    &camera,
                    &pose,
                    &SyntheticOptions::default(),
                );
                if s.time_s >= self.blind_from_s {
                    image.rgba.iter_mut().for_each(|v| *v = 128);
                }
                if self.frame_size != (image.width, image.height) {
                    image = Image {
                        width: self.frame_size.0,
                        height: self.frame_size.1,
                        rgba: vec![128; (self.frame_size.0 * self.frame_size.1 * 4) as usize],
                    };
                }
                self.pending.range.push(RangeSample {
                    time_s: s.time_s,
                    range_m: Some(s.position_m[2]),
                });
                self.pending.frames.push(CameraFrame {
                    time_s: s.time_s,
                    attitude_rad: [0.0; 3],
                    image,
                });
            }
            Ok(self.state)
        }
        fn capture_photo(&mut self) -> Result<Image, VehicleError> {
            Err(VehicleError::NoCamera("a glider".into()))
        }
        fn sensor_suite(&self) -> SensorSuite {
            SensorSuite {
                downward_camera_hz: Some(20.0),
                downward_camera_size: Some([320, 240]),
                range_finder: true,
                imu_hz: None,
                external_vision: true,
            }
        }
        fn take_sensor_readings(&mut self) -> Result<SensorReadings, VehicleError> {
            Ok(std::mem::take(&mut self.pending))
        }
        fn send_vision_pose(&mut self, pose: VisionPose) -> Result<(), VehicleError> {
            self.last_pose = Some(pose);
            Ok(())
        }
    }

    fn localiser_with(config: MclConfig) -> Localiser {
        let mut l = Localiser::new(map(), CameraModel::twin_downward(), config, 3);
        l.start_at(0.5, 0.6, 0.0, 0.02);
        l
    }

    fn localiser() -> Localiser {
        localiser_with(MclConfig::default())
    }

    #[test]
    fn the_loop_sends_the_vehicle_poses_near_where_it_truly_is() {
        let mut glider = Glider::new((320, 240), f64::INFINITY);
        let mut v = LocalisedVehicle::new(&mut glider, localiser()).unwrap();
        for _ in 0..200 {
            v.advance(0.01).unwrap();
        }
        assert_eq!(v.estimates().len(), 40);
        drop(v);
        let pose = glider.last_pose.expect("poses were sent");
        let truth = glider.state.position_m;
        let error = (pose.position_m[0] - truth[0]).hypot(pose.position_m[1] - truth[1]);
        assert!(error < 0.03, "{error} m from the truth");
    }

    #[test]
    fn frames_of_the_wrong_size_stop_the_loop_and_hold_the_vehicle() {
        let mut glider = Glider::new((160, 120), f64::INFINITY);
        let mut v = LocalisedVehicle::new(&mut glider, localiser()).unwrap();
        let err = (0..10)
            .find_map(|_| v.advance(0.01).err())
            .expect("the wrong size was noticed")
            .to_string();
        assert!(
            err.contains("localisation failed") && err.contains("160"),
            "{err}"
        );
        // Once stopped it stays stopped, and refuses to be flown anywhere.
        assert!(v.advance(0.01).is_err());
        assert!(v.go_to([1.0, 1.0, 0.5]).is_err());
        drop(v);
        assert!(glider.holding);
    }

    #[test]
    fn a_localiser_that_can_no_longer_see_diverges_and_the_vehicle_holds_lost() {
        // Dead reckoning grows the spread by a few millimetres a frame; a tight limit makes
        // the divergence come within seconds.
        let config = MclConfig {
            lost_spread_m: 0.03,
            ..MclConfig::default()
        };
        let mut glider = Glider::new((320, 240), 0.5);
        let mut v = LocalisedVehicle::new(&mut glider, localiser_with(config)).unwrap();
        let err = (0..3000)
            .find_map(|_| v.advance(0.01).err())
            .expect("the localiser diverged")
            .to_string();
        assert!(err.starts_with("lost:"), "{err}");
        drop(v);
        assert!(glider.holding);
    }

    #[test]
    fn a_vehicle_without_the_sensors_is_refused_naming_what_it_lacks() {
        struct Bare;
        impl Vehicle for Bare {
            fn state(&self) -> Result<VehicleState, VehicleError> {
                Err(VehicleError::Link("bare".into()))
            }
            fn command(&mut self, _: VehicleCommand) -> Result<(), VehicleError> {
                Ok(())
            }
            fn advance(&mut self, _: f64) -> Result<VehicleState, VehicleError> {
                self.state()
            }
            fn capture_photo(&mut self) -> Result<Image, VehicleError> {
                Err(VehicleError::NoCamera("bare".into()))
            }
        }
        let err = LocalisedVehicle::new(&mut Bare, localiser())
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("a downward camera") && err.contains("range finder"),
            "{err}"
        );
    }
}
