//! The twin's physics: a rapier3d world driven directly (no bevy App in the loop) with a fixed
//! 500 Hz step, z up, holding the world's solids and any number of quadrotors. Each step runs
//! every drone's autopilot, controller and motor lag, applies rotor thrust and torque, air drag
//! and a seeded gust, then steps rapier once. Nothing reads a clock or an unseeded RNG, so a
//! seed fixes the trajectory to the bit.

use crate::flight::autopilot::{Autopilot, Drive, Mode, IDLE_ROTOR_SPEED_RAD_S};
use crate::flight::controller::{BodyState, Controller, ControllerGains, GRAVITY_M_S2};
use crate::flight::estimator::{yaw_of, Estimator, EstimatorConfig};
use crate::flight::quad::{Motors, QuadParams};
use crate::flight::sensors::{Imu, SensorNoise};
use crate::flight::wind::Gust;
use crate::model::layout::Solid;
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

pub const PHYSICS_HZ: u32 = 500;
pub const PHYSICS_DT_S: f64 = 1.0 / PHYSICS_HZ as f64;

/// Index of a drone in its `TwinPhysics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct DroneId(pub usize);

pub struct Drone {
    pub params: QuadParams,
    pub autopilot: Autopilot,
    pub motors: Motors,
    controller: Controller,
    gust: Gust,
    body: RigidBodyHandle,
    collider: ColliderHandle,
    on_ground: bool,
    /// Set when the drone flies on its own estimate (external vision) instead of ground truth.
    navigation: Option<Navigation>,
    /// Contacts with hazards, each recorded when it began.
    collisions: Vec<Collision>,
    /// The hazards it touched after the last step.
    touching: Vec<usize>,
}

impl Drone {
    pub fn collisions(&self) -> &[Collision] {
        &self.collisions
    }

    pub fn on_ground(&self) -> bool {
        self.on_ground
    }

    pub fn navigation(&self) -> Option<&Navigation> {
        self.navigation.as_ref()
    }

    pub fn navigation_mut(&mut self) -> Option<&mut Navigation> {
        self.navigation.as_mut()
    }
}

/// A flight controller that estimates its own state: the IMU sampled every physics step, the
/// estimator it feeds, and the samples kept for whoever reads the sensors.
#[derive(Debug, Clone)]
pub struct Navigation {
    pub imu: Imu,
    pub estimator: Estimator,
    /// IMU samples since they were last taken.
    pub samples: Vec<aerie_agent::flying::vehicle::ImuSample>,
}

pub struct TwinPhysics {
    world: PhysicsWorld,
    drones: Vec<Drone>,
    steps: u64,
    seed: u64,
    /// Colliders a drone must never touch (the city's buildings), by handle, with their
    /// index in the order they were added.
    hazards: std::collections::HashMap<ColliderHandle, usize>,
}

/// A drone touching a hazard (a building): where and when the contact began.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Collision {
    pub time_s: f64,
    pub position_m: [f64; 3],
    /// The drone's speed just after the contact began.
    pub speed_m_s: f64,
    /// Index of the hazard, in the order [`TwinPhysics::add_hazards`] was given them.
    pub hazard: usize,
}

impl TwinPhysics {
    /// A world holding `solids` (fixed) and no drones yet; `seed` drives the gusts.
    pub fn new(solids: &[Solid], seed: u64) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -GRAVITY_M_S2 as f32);
        world.integration_parameters.dt = PHYSICS_DT_S as f32;
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        for s in solids {
            let [hx, hy, hz] = s.half_extents_m.map(|v| v as f32);
            let [x, y, z] = s.centre_m.map(|v| v as f32);
            let collider = ColliderBuilder::cuboid(hx, hy, hz)
                .translation(Vector::new(x, y, z))
                .friction(0.8)
                .build();
            world.insert_collider(collider, Some(ground));
        }
        Self {
            world,
            drones: Vec::new(),
            steps: 0,
            seed,
            hazards: Default::default(),
        }
    }

    /// As [`Self::add_fixed_colliders`], and every contact a drone makes with one of them
    /// is recorded as a [`Collision`] (see [`Drone::collisions`]).
    pub fn add_hazards(&mut self, colliders: impl IntoIterator<Item = Collider>) -> usize {
        let body = self.world.insert_body(RigidBodyBuilder::fixed());
        for c in colliders {
            let handle = self.world.insert_collider(c, Some(body));
            let index = self.hazards.len();
            self.hazards.insert(handle, index);
        }
        self.hazards.len()
    }

    /// Adds `colliders` (the city's buildings) fixed on one new body, beside the solids:
    /// rapier keeps a fixed body's colliders in one static tree, so thousands cost the broad
    /// phase little. Returns how many were added.
    pub fn add_fixed_colliders(&mut self, colliders: impl IntoIterator<Item = Collider>) -> usize {
        let body = self.world.insert_body(RigidBodyBuilder::fixed());
        colliders
            .into_iter()
            .map(|c| self.world.insert_collider(c, Some(body)))
            .count()
    }

    /// Puts a disarmed drone at rest with its centre at `position_m`.
    pub fn add_drone(
        &mut self,
        params: QuadParams,
        gains: ControllerGains,
        position_m: DVec3,
    ) -> DroneId {
        let id = DroneId(self.drones.len());
        let [ix, iy, iz] = params.inertia_kg_m2.map(|v| v as f32);
        let body = RigidBodyBuilder::dynamic()
            .translation(position_m.as_vec3())
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                params.mass_kg as f32,
                Vector::new(ix, iy, iz),
            ))
            .can_sleep(false)
            .ccd_enabled(true)
            .build();
        let [hx, hy, hz] = params.half_extents_m.map(|v| v as f32);
        // Mass comes from the body alone, so the collider is massless.
        let collider = ColliderBuilder::cuboid(hx, hy, hz)
            .density(0.0)
            .friction(0.8)
            .build();
        let (body, collider) = self.world.insert(body, collider);
        self.drones.push(Drone {
            params,
            autopilot: Autopilot::default(),
            motors: Motors::default(),
            controller: Controller::new(params, gains),
            gust: Gust::new(self.seed, id.0 as u64),
            body,
            collider,
            on_ground: true,
            navigation: None,
            collisions: Vec::new(),
            touching: Vec::new(),
        });
        id
    }

    /// Makes a drone fly on its own estimate (IMU dead reckoning corrected by vision poses,
    /// see `estimator`) from now on, starting from where it truly is.
    pub fn fly_on_estimate(
        &mut self,
        id: DroneId,
        noise: SensorNoise,
        cfg: EstimatorConfig,
        seed: u64,
    ) {
        let truth = self.body_state(id);
        let estimator = Estimator::new(cfg, truth.position_m, yaw_of(truth.attitude));
        self.drones[id.0].navigation = Some(Navigation {
            imu: Imu::new(noise, seed ^ id.0 as u64),
            estimator,
            samples: Vec::new(),
        });
    }

    /// What the drone's controller believes: its estimate when it has one, else ground truth.
    pub fn believed_state(&self, id: DroneId) -> BodyState {
        let truth = self.body_state(id);
        match &self.drones[id.0].navigation {
            Some(n) => n.estimator.body_state(truth.attitude),
            None => truth,
        }
    }

    /// Moves a drone instantly, keeping its velocity: nothing on board feels it (the
    /// kidnapping scenarios).
    pub fn displace(&mut self, id: DroneId, by_m: DVec3) {
        let body = &mut self.world.bodies[self.drones[id.0].body];
        let to = body.translation().as_dvec3() + by_m;
        body.set_translation(to.as_vec3(), true);
    }

    pub fn drone(&self, id: DroneId) -> &Drone {
        &self.drones[id.0]
    }

    pub fn drone_mut(&mut self, id: DroneId) -> &mut Drone {
        &mut self.drones[id.0]
    }

    pub fn drone_count(&self) -> usize {
        self.drones.len()
    }

    /// Simulated seconds since the world was made.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * PHYSICS_DT_S
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Ground-truth body state of a drone.
    pub fn body_state(&self, id: DroneId) -> BodyState {
        let b = &self.world.bodies[self.drones[id.0].body];
        let q = b.rotation();
        BodyState {
            position_m: b.translation().as_dvec3(),
            velocity_m_s: b.linvel().as_dvec3(),
            attitude: DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64),
            angular_velocity_rad_s: b.angvel().as_dvec3(),
        }
    }

    /// Sets a drone's velocity: the collision tests throw drones at walls with it.
    pub fn set_velocity(&mut self, id: DroneId, velocity_m_s: DVec3) {
        self.world.bodies[self.drones[id.0].body].set_linvel(velocity_m_s.as_vec3(), true);
    }

    /// One fixed physics step for every drone.
    pub fn step(&mut self) {
        let dt = PHYSICS_DT_S;
        let now_s = self.time_s();
        for d in &mut self.drones {
            let body = &mut self.world.bodies[d.body];
            let q = body.rotation();
            let state = BodyState {
                position_m: body.translation().as_dvec3(),
                velocity_m_s: body.linvel().as_dvec3(),
                attitude: DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64),
                angular_velocity_rad_s: body.angvel().as_dvec3(),
            };
            // The controller and autopilot steer on what the drone believes.
            let believed = match &mut d.navigation {
                Some(nav) => {
                    let sample = nav.imu.sample(&state, now_s, dt);
                    // The land detector: resting on something with the motors not lifting.
                    // Contact alone is not enough, as a drone taking off keeps its contact
                    // for the first centimetres.
                    let flying = matches!(d.autopilot.mode(), Mode::Flying | Mode::Landing);
                    nav.estimator
                        .predict(&sample, state.attitude, dt, d.on_ground && !flying);
                    nav.samples.push(sample);
                    nav.estimator.body_state(state.attitude)
                }
                None => state,
            };
            let command = match d.autopilot.drive(believed.position_m, d.on_ground) {
                Drive::Off => {
                    d.controller.reset();
                    [0.0; 4]
                }
                Drive::Idle => {
                    d.controller.reset();
                    [IDLE_ROTOR_SPEED_RAD_S; 4]
                }
                Drive::Steer(sp) => d.controller.update(&believed, &sp, dt),
            };
            d.motors.step(&d.params, command, dt);
            let (thrust, torque_body) = d.motors.wrench(&d.params);
            let force = state.attitude * DVec3::new(0.0, 0.0, thrust)
                - state.velocity_m_s * d.params.linear_drag_n_s_m
                + d.gust.step(dt);
            let torque = state.attitude * torque_body;
            body.reset_forces(false);
            body.reset_torques(false);
            body.add_force(force.as_vec3(), true);
            body.add_torque(torque.as_vec3(), true);
        }
        self.world.step();
        self.steps += 1;
        let time_s = self.time_s();
        for d in &mut self.drones {
            d.on_ground = self
                .world
                .narrow_phase
                .contact_pairs_with(d.collider)
                .any(|p| supports_from_below(p, d.collider));
            if self.hazards.is_empty() {
                continue;
            }
            let touching: Vec<usize> = self
                .world
                .narrow_phase
                .contact_pairs_with(d.collider)
                .filter(|p| p.has_any_active_contact())
                .filter_map(|p| {
                    let other = if p.collider1 == d.collider {
                        p.collider2
                    } else {
                        p.collider1
                    };
                    self.hazards.get(&other).copied()
                })
                .collect();
            let body = &self.world.bodies[d.body];
            for &h in &touching {
                if !d.touching.contains(&h) {
                    d.collisions.push(Collision {
                        time_s,
                        position_m: body.translation().as_dvec3().to_array(),
                        speed_m_s: body.linvel().as_dvec3().length(),
                        hazard: h,
                    });
                }
            }
            d.touching = touching;
        }
    }
}

/// Whether a contact holds the drone up (its normal is mostly vertical), as a floor or a box
/// top does, rather than a wall it leans on.
fn supports_from_below(pair: &ContactPair, drone: ColliderHandle) -> bool {
    // Manifold normals point from collider1 to collider2.
    let up_from_drone = if pair.collider1 == drone { -1.0 } else { 1.0 };
    pair.has_any_active_contact()
        && pair
            .manifolds
            .iter()
            .any(|m| !m.points.is_empty() && m.data.normal.z * up_from_drone > 0.7)
}
