//! `SimVehicle`: one drone of the twin behind the agent's `Vehicle` trait, so the executive
//! flies the twin exactly as it would a real drone. Time advances only when the agent asks, in
//! whole physics steps; photos come from an attached onboard camera.

use crate::flight::airframe::Airframe;
use crate::flight::autopilot::Autopilot;
use crate::flight::camera::OnboardCamera;
use crate::flight::controller::{BodyState, ControllerGains};
use crate::flight::estimator::EstimatorConfig;
use crate::flight::physics::{Collision, DroneId, TwinPhysics, PHYSICS_DT_S};
use crate::flight::quad::QuadParams;
use crate::flight::sensors::{CameraEffects, RangeFinder, SensorNoise};
use crate::model::layout::{self, Part, Solid};
use crate::scene::city::{building_colliders, BuildingShape, CityScene};
use aerie_agent::flying::vehicle::{
    check_duration, CameraFrame, Image, SensorReadings, SensorSuite, Vehicle, VehicleCommand,
    VehicleError, VehicleState, VisionPose,
};
use aerie_agent::indoor::world::{Cell, World};
use rapier3d::glamx::{DVec3, EulerRot};

pub struct SimVehicle {
    physics: TwinPhysics,
    drone: DroneId,
    camera: Option<Box<dyn OnboardCamera>>,
    /// Physics steps owed to `advance` calls that were not whole steps.
    carry_s: f64,
    solids: Vec<Solid>,
    /// Present when the drone streams its sensors and flies on external vision.
    sensors: Option<SensorRig>,
    /// Ground truth at the start and after every `advance`: what judges read.
    truth: Vec<VehicleState>,
    /// Ground truth at each camera frame of the sensor stream, to score a localiser.
    truth_at_frames: Vec<VehicleState>,
    /// A displacement still to come: (when, by how much).
    kidnap: Option<(f64, [f64; 3])>,
    /// What each hazard (building) is, for a collision's message; collisions already
    /// reported.
    hazard_names: Vec<String>,
    collisions_reported: usize,
}

/// The sensors streamed to a localiser, and what they have read since last taken.
struct SensorRig {
    noise: SensorNoise,
    range: RangeFinder,
    effects: CameraEffects,
    next_frame_s: f64,
    next_range_s: f64,
    pending: SensorReadings,
}

impl SimVehicle {
    /// A drone resting on the floor (or on the box) below `start` in `world`, with gusts
    /// seeded by `seed`.
    pub fn new(world: &World, start: Cell, seed: u64) -> Self {
        let params = QuadParams::default();
        let mut physics = TwinPhysics::new(&layout::solids(world), seed);
        let [x, y, _] = world.cell_centre_m(start);
        let below = world
            .box_below(start)
            .map_or(0.0, |_| world.geometry.box_height_m);
        // A millimetre of air so the first contact is made by the solver, not by overlap.
        let z = below + params.half_extents_m[2] + 1e-3;
        let drone = physics.add_drone(params, ControllerGains::default(), DVec3::new(x, y, z));
        let mut vehicle = Self {
            physics,
            drone,
            camera: None,
            carry_s: 0.0,
            solids: layout::solids(world),
            sensors: None,
            truth: Vec::new(),
            truth_at_frames: Vec::new(),
            kidnap: None,
            hazard_names: Vec::new(),
            collisions_reported: 0,
        };
        vehicle.truth.push(vehicle.truth_state());
        vehicle
    }

    /// A drone of `airframe` resting on the ground of `scene` at `start_en` (ENU metres),
    /// among the city's buildings: touching one is a [`Collision`], recorded, and the next
    /// `advance` fails with [`VehicleError::Collision`] naming the building, ending the
    /// flight. The ground is a slab under the whole region (and a margin around it).
    pub fn in_city(scene: &CityScene, start_en: [f64; 2], airframe: &Airframe, seed: u64) -> Self {
        let [[x0, y0], [x1, y1]] = scene.bounds_en;
        let margin = 200.0;
        let ground = Solid {
            centre_m: [(x0 + x1) / 2.0, (y0 + y1) / 2.0, -0.5],
            half_extents_m: [(x1 - x0) / 2.0 + margin, (y1 - y0) / 2.0 + margin, 0.5],
            part: Part::Floor,
        };
        let solids = vec![ground];
        let mut physics = TwinPhysics::new(&solids, seed);
        physics.add_hazards(building_colliders(scene, BuildingShape::Trimesh));
        let z = airframe.params.half_extents_m[2] + 1e-3;
        let drone = physics.add_drone(
            airframe.params,
            airframe.gains,
            DVec3::new(start_en[0], start_en[1], z),
        );
        physics.drone_mut(drone).autopilot =
            Autopilot::new(airframe.waypoint_pass_m, airframe.landing_aim_m);
        let hazard_names = scene
            .buildings
            .iter()
            .map(|b| format!("building {:?} {}", b.kind, b.osm_id).to_lowercase())
            .collect();
        let mut vehicle = Self {
            physics,
            drone,
            camera: None,
            carry_s: 0.0,
            solids,
            sensors: None,
            truth: Vec::new(),
            truth_at_frames: Vec::new(),
            kidnap: None,
            hazard_names,
            collisions_reported: 0,
        };
        vehicle.truth.push(vehicle.truth_state());
        vehicle
    }

    /// Every contact with a hazard (a building) so far, from ground truth.
    pub fn collisions(&self) -> &[Collision] {
        self.physics.drone(self.drone).collisions()
    }

    /// What hazard `index` is ("building way 123").
    pub fn hazard_name(&self, index: usize) -> &str {
        self.hazard_names
            .get(index)
            .map_or("a hazard", String::as_str)
    }

    pub fn with_camera(mut self, camera: Box<dyn OnboardCamera>) -> Self {
        self.camera = Some(camera);
        self
    }

    /// Streams the IMU, the range finder and the downward camera (needs a camera). With an
    /// `estimator` the drone flies on the flight controller's own estimate, corrected by the
    /// vision poses it is sent, instead of ground truth; without one it flies on ground truth
    /// and streams the camera and range finder only (to record frames). `seed` drives the
    /// sensors' noise.
    pub fn with_sensors(
        mut self,
        noise: SensorNoise,
        estimator: Option<EstimatorConfig>,
        seed: u64,
    ) -> Self {
        if let Some(cfg) = estimator {
            self.physics.fly_on_estimate(self.drone, noise, cfg, seed);
        }
        let period = |hz: f64| if hz > 0.0 { 1.0 / hz } else { f64::INFINITY };
        self.sensors = Some(SensorRig {
            noise,
            range: RangeFinder::new(noise, seed),
            effects: CameraEffects::new(noise, seed),
            next_frame_s: period(noise.camera_hz),
            next_range_s: period(noise.range_hz),
            pending: SensorReadings::default(),
        });
        self
    }

    /// The flight controller forgets where it was put down: until a vision pose says
    /// otherwise it believes it is at the room's origin, heading along +x (global
    /// localisation). Only after `with_sensors` with an estimator.
    pub fn with_unknown_start(mut self) -> Self {
        let z = self.body_state().position_m.z;
        if let Some(nav) = self.physics.drone_mut(self.drone).navigation_mut() {
            nav.estimator.forget(DVec3::new(0.0, 0.0, z), 0.0);
        }
        self
    }

    /// Ground truth after every `advance` (and at the start), oldest first.
    pub fn truth_track(&self) -> &[VehicleState] {
        &self.truth
    }

    /// Ground truth now, as a `VehicleState`.
    pub fn truth_state(&self) -> VehicleState {
        self.state_from(&self.body_state())
    }

    /// Moves the drone instantly by `by_m` (its sensors feel nothing): the kidnapping test.
    pub fn displace(&mut self, by_m: [f64; 3]) {
        self.physics.displace(self.drone, DVec3::from_array(by_m));
    }

    /// Displaces the drone by `by_m` once its clock reaches `at_s` (see [`Self::displace`]).
    pub fn with_kidnap(mut self, at_s: f64, by_m: [f64; 3]) -> Self {
        self.kidnap = Some((at_s, by_m));
        self
    }

    /// Ground truth at each frame the sensor stream gave.
    pub fn truth_at_frames(&self) -> &[VehicleState] {
        &self.truth_at_frames
    }

    fn state_from(&self, b: &BodyState) -> VehicleState {
        let d = self.physics.drone(self.drone);
        VehicleState {
            time_s: self.physics.time_s(),
            position_m: b.position_m.to_array(),
            velocity_m_s: b.velocity_m_s.to_array(),
            attitude_rad: roll_pitch_yaw(b),
            armed: d.autopilot.mode() != crate::flight::autopilot::Mode::Disarmed,
            on_ground: d.on_ground(),
        }
    }

    /// Reads the sensors that are due after a physics step.
    fn sense(&mut self) -> Result<(), VehicleError> {
        let Some(rig) = &mut self.sensors else {
            return Ok(());
        };
        let now = self.physics.time_s();
        let truth = self.physics.body_state(self.drone);
        if now + 1e-9 >= rig.next_range_s {
            let reading = rig.range.read(&truth, &self.solids, now);
            rig.pending.range.push(reading);
            rig.next_range_s += 1.0 / rig.noise.range_hz;
        }
        if now + 1e-9 >= rig.next_frame_s {
            rig.next_frame_s += 1.0 / rig.noise.camera_hz;
            let camera = self.camera.as_mut().ok_or_else(|| {
                VehicleError::NoCamera("the sensor stream needs a renderer".into())
            })?;
            let clean = camera.capture(&truth).map_err(VehicleError::NoCamera)?;
            let image = rig.effects.apply(&clean);
            let believed = self.physics.believed_state(self.drone);
            self.truth_at_frames.push(self.state_from(&truth));
            let rig = self.sensors.as_mut().expect("checked above");
            rig.pending.frames.push(CameraFrame {
                time_s: now,
                attitude_rad: roll_pitch_yaw(&believed),
                image,
            });
        }
        Ok(())
    }

    pub fn physics(&self) -> &TwinPhysics {
        &self.physics
    }

    pub fn physics_mut(&mut self) -> &mut TwinPhysics {
        &mut self.physics
    }

    pub fn drone_id(&self) -> DroneId {
        self.drone
    }

    /// Ground truth: the rigid body's state.
    pub fn body_state(&self) -> BodyState {
        self.physics.body_state(self.drone)
    }
}

/// Roll, pitch, yaw of a body (Z-Y-X), in radians.
pub fn roll_pitch_yaw(body: &BodyState) -> [f64; 3] {
    let (yaw, pitch, roll) = body.attitude.to_euler(EulerRot::ZYX);
    [roll, pitch, yaw]
}

impl Vehicle for SimVehicle {
    /// What the flight controller reports: ground truth, or its own estimate when it flies on
    /// external vision (as a real drone reports its EKF's estimate).
    fn state(&self) -> Result<VehicleState, VehicleError> {
        Ok(self.state_from(&self.physics.believed_state(self.drone)))
    }

    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        cmd.check()?;
        let here = self.physics.believed_state(self.drone).position_m;
        let armed = self.state()?.armed;
        let needs_arm = !matches!(cmd, VehicleCommand::Arm | VehicleCommand::Disarm);
        if needs_arm && !armed {
            return Err(VehicleError::NotArmed);
        }
        let ap = &mut self.physics.drone_mut(self.drone).autopilot;
        match cmd {
            VehicleCommand::Arm => ap.arm(),
            VehicleCommand::Disarm => ap.disarm(),
            VehicleCommand::TakeOff { altitude_m } => {
                ap.fly([DVec3::new(here.x, here.y, altitude_m)])
            }
            VehicleCommand::GoTo { position_m } => ap.fly([DVec3::from_array(position_m)]),
            VehicleCommand::FollowWaypoints { waypoints_m } => {
                ap.fly(waypoints_m.into_iter().map(DVec3::from_array))
            }
            VehicleCommand::Hold => ap.hold(here),
            VehicleCommand::Yaw { yaw_rad } => {
                ap.hold(here);
                ap.set_yaw(yaw_rad);
            }
            VehicleCommand::Land => ap.land(here),
        }
        Ok(())
    }

    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        self.carry_s += check_duration("advance", dt_s)?;
        // Half a step of slack so 0.01 s is 5 steps, not 4 and a rounding error.
        while self.carry_s >= PHYSICS_DT_S * 0.5 {
            self.physics.step();
            self.carry_s -= PHYSICS_DT_S;
            if let Some((at, by)) = self.kidnap {
                if self.physics.time_s() >= at {
                    self.displace(by);
                    self.kidnap = None;
                }
            }
            self.sense()?;
        }
        self.truth.push(self.truth_state());
        if let Some(c) = self.collisions().get(self.collisions_reported).copied() {
            self.collisions_reported = self.collisions().len();
            return Err(VehicleError::Collision(format!(
                "hit {} at {:.1?} m, {:.1} m/s, t = {:.2} s",
                self.hazard_name(c.hazard),
                c.position_m,
                c.speed_m_s,
                c.time_s
            )));
        }
        self.state()
    }

    fn sensor_suite(&self) -> SensorSuite {
        match &self.sensors {
            Some(rig) => {
                let navigates = self.physics.drone(self.drone).navigation().is_some();
                SensorSuite {
                    downward_camera_hz: Some(rig.noise.camera_hz),
                    downward_camera_size: self.camera.as_ref().map(|c| c.size()),
                    range_finder: true,
                    imu_hz: navigates.then_some(f64::from(crate::flight::physics::PHYSICS_HZ)),
                    external_vision: navigates,
                }
            }
            None => SensorSuite::default(),
        }
    }

    fn take_sensor_readings(&mut self) -> Result<SensorReadings, VehicleError> {
        let Some(rig) = &mut self.sensors else {
            return Err(VehicleError::NoSensor(
                "sensor stream: this twin was built without one (SimVehicle::with_sensors)".into(),
            ));
        };
        let mut readings = std::mem::take(&mut rig.pending);
        if let Some(nav) = self.physics.drone_mut(self.drone).navigation_mut() {
            readings.imu = std::mem::take(&mut nav.samples);
        }
        Ok(readings)
    }

    fn send_vision_pose(&mut self, pose: VisionPose) -> Result<(), VehicleError> {
        let interval = match &self.sensors {
            Some(rig) if self.physics.drone(self.drone).navigation().is_some() => {
                1.0 / rig.noise.camera_hz
            }
            _ => {
                return Err(VehicleError::NoSensor(
                    "flight controller input for vision: this twin flies on ground truth".into(),
                ))
            }
        };
        let finite = pose.position_m.iter().all(|v| v.is_finite()) && pose.yaw_rad.is_finite();
        if !finite {
            return Err(VehicleError::Refused {
                command: format!("{pose:?}"),
                why: "a vision pose must be finite".into(),
            });
        }
        if let Some(nav) = self.physics.drone_mut(self.drone).navigation_mut() {
            nav.estimator.fuse(&pose, interval);
        }
        Ok(())
    }

    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        let body = self.body_state();
        match &mut self.camera {
            Some(c) => c.capture(&body).map_err(VehicleError::NoCamera),
            None => Err(VehicleError::NoCamera(
                "this twin was built without a renderer".into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerie_agent::flying::executive::{Executive, ExecutiveConfig};
    use aerie_agent::flying::plan::{Frame, Plan, PlanStep};

    #[test]
    fn advance_by_an_infinite_or_negative_time_is_refused() {
        let world = World::demo_room();
        let mut v = SimVehicle::new(&world, world.start, 1);
        for dt in [f64::INFINITY, f64::NAN, -0.5] {
            let err = v.advance(dt).unwrap_err().to_string();
            assert!(err.contains("a duration must be"), "{dt}: {err}");
        }
        // Nothing was stepped by the refused calls.
        assert_eq!(v.state().unwrap().time_s, 0.0);
    }

    #[test]
    fn a_plan_holding_forever_is_refused_not_flown_forever() {
        let world = World::demo_room();
        let mut v = SimVehicle::new(&world, world.start, 1);
        let plan = Plan {
            frame: Frame::Room,
            steps: vec![PlanStep::Hold {
                seconds: f64::INFINITY,
            }],
        };
        let err = Executive::new(ExecutiveConfig::default())
            .execute(&plan, 0.5, &mut v, &mut |_| {})
            .unwrap_err()
            .to_string();
        assert!(err.contains("hold inf s"), "{err}");
    }

    #[test]
    fn a_nan_setpoint_is_refused() {
        let world = World::demo_room();
        let mut v = SimVehicle::new(&world, world.start, 1);
        v.arm().unwrap();
        assert!(v.go_to([f64::NAN, 0.0, 1.0]).is_err());
    }
}
