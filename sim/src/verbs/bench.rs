//! The library side of `aerie bench`: K drones holding hover with the controller in the loop
//! and no rendering, and the onboard camera rendering frames offscreen. The caller times
//! them: the agent and the twin never read a clock, a bench does.

use crate::flight::controller::ControllerGains;
use crate::flight::physics::TwinPhysics;
use crate::flight::quad::QuadParams;
use crate::render::{RenderConfig, RenderError, Renderer, View};
use crate::scene::layout::{Part, Solid};
use aerie_agent::indoor::world::World;
use rapier3d::glamx::DVec3;

/// Spacing between hovering drones: far enough apart that they never touch.
const SPACING_M: f64 = 1.0;
const HOVER_ALTITUDE_M: f64 = 1.0;

/// `drones` quads on a square grid over an open floor, armed and told to hover at 1 m.
pub fn hover_swarm(drones: usize, seed: u64) -> TwinPhysics {
    let side = (drones as f64).sqrt().ceil() as usize;
    let extent = side as f64 * SPACING_M;
    let floor = Solid {
        centre_m: [extent / 2.0, extent / 2.0, -0.05],
        half_extents_m: [extent / 2.0 + 1.0, extent / 2.0 + 1.0, 0.05],
        part: Part::Floor,
    };
    let mut physics = TwinPhysics::new(&[floor], seed);
    let params = QuadParams::default();
    for i in 0..drones {
        let (x, y) = ((i % side) as f64, (i / side) as f64);
        let at = DVec3::new(
            (x + 0.5) * SPACING_M,
            (y + 0.5) * SPACING_M,
            HOVER_ALTITUDE_M,
        );
        let id = physics.add_drone(params, ControllerGains::default(), at);
        let ap = &mut physics.drone_mut(id).autopilot;
        ap.arm();
        ap.fly([at]);
    }
    physics
}

/// Steps the swarm `steps` times; returns the largest distance any drone ended from its
/// hover point (so a bench that "runs fast" by falling over shows it).
pub fn run_hover(physics: &mut TwinPhysics, steps: u64) -> f64 {
    let targets: Vec<DVec3> = (0..physics.drone_count())
        .map(|i| {
            physics
                .body_state(crate::flight::physics::DroneId(i))
                .position_m
        })
        .collect();
    for _ in 0..steps {
        physics.step();
    }
    targets
        .iter()
        .enumerate()
        .map(|(i, t)| {
            physics
                .body_state(crate::flight::physics::DroneId(i))
                .position_m
                .distance(*t)
        })
        .fold(0.0, f64::max)
}

/// A renderer over `world` with the drone hovering above its start cell, warmed up (the
/// first frames compile pipelines), ready for `render_frames`.
pub fn warm_renderer(world: &World, cfg: RenderConfig) -> Result<Renderer, RenderError> {
    let mut r = Renderer::new(world, cfg)?;
    let [x, y, z] = world.cell_centre_m(world.start);
    let body = crate::flight::controller::BodyState {
        position_m: DVec3::new(x, y, z),
        velocity_m_s: DVec3::ZERO,
        attitude: rapier3d::glamx::DQuat::IDENTITY,
        angular_velocity_rad_s: DVec3::ZERO,
    };
    r.set_pose(&body);
    r.capture(View::Onboard)?;
    Ok(r)
}
