//! The localisation loop around any `Vehicle` that streams its sensors: after every `advance`
//! it takes the new camera frames, range readings and IMU samples, runs the Monte Carlo
//! localiser on each frame, and sends the estimate back to the flight controller as an
//! external vision pose (MAVLink's VISION_POSITION_ESTIMATE on a real drone), which the
//! controller then flies on. The executive above sees only what the vehicle reports, so the
//! whole mission runs on the estimate; ground truth, where there is one, is for judges only.
//!
//! A localiser that diverges (its spread past its limit) makes the vehicle hold and every later
//! `advance` fail with [`VehicleError::Lost`], so the executive stops rather than flying blind.

use crate::localise::{Estimate, GrayImage, Localiser, LocaliserInput, Motion, Status};
use crate::vehicle::{
    CameraFrame, Image, RangeSample, SensorReadings, SensorSuite, Vehicle, VehicleCommand,
    VehicleError, VehicleState, VisionPose,
};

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
        let estimate = self
            .localiser
            .update(&input)
            .map_err(|e| VehicleError::Localisation(e.to_string()))?;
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
