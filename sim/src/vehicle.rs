//! `SimVehicle`: one drone of the twin behind the agent's `Vehicle` trait, so the executive
//! flies the twin exactly as it would a real drone. Time advances only when the agent asks, in
//! whole physics steps; photos come from an attached onboard camera.

use crate::flight::controller::{BodyState, ControllerGains};
use crate::flight::physics::{DroneId, TwinPhysics, PHYSICS_DT_S};
use crate::flight::quad::QuadParams;
use crate::scene::layout;
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::vehicle::{
    check_duration, Image, Vehicle, VehicleCommand, VehicleError, VehicleState,
};
use rapier3d::glamx::{DVec3, EulerRot};

/// Something that photographs the scene from the drone's pose (the offscreen renderer).
pub trait OnboardCamera {
    fn capture(&mut self, body: &BodyState) -> Result<Image, String>;
}

pub struct SimVehicle {
    physics: TwinPhysics,
    drone: DroneId,
    camera: Option<Box<dyn OnboardCamera>>,
    /// Physics steps owed to `advance` calls that were not whole steps.
    carry_s: f64,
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
        Self {
            physics,
            drone,
            camera: None,
            carry_s: 0.0,
        }
    }

    pub fn with_camera(mut self, camera: Box<dyn OnboardCamera>) -> Self {
        self.camera = Some(camera);
        self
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
    fn state(&self) -> Result<VehicleState, VehicleError> {
        let b = self.body_state();
        let d = self.physics.drone(self.drone);
        Ok(VehicleState {
            time_s: self.physics.time_s(),
            position_m: b.position_m.to_array(),
            velocity_m_s: b.velocity_m_s.to_array(),
            attitude_rad: roll_pitch_yaw(&b),
            armed: d.autopilot.mode() != crate::flight::autopilot::Mode::Disarmed,
            on_ground: d.on_ground(),
        })
    }

    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        cmd.check()?;
        let here = self.body_state().position_m;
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
        }
        self.state()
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
    use aerie_agent::executive::{Executive, ExecutiveConfig};
    use aerie_agent::plan::{Frame, Plan, PlanStep};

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
