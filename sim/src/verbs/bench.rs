//! The library side of `aerie bench`: K drones holding hover with the controller in the loop
//! and no rendering (over an open floor, or in a city's streets among its buildings), and the
//! onboard camera rendering frames offscreen. The caller times them: the agent and the twin
//! never read a clock, a bench does.

use crate::flight::controller::ControllerGains;
use crate::flight::physics::TwinPhysics;
use crate::flight::quad::QuadParams;
use crate::model::layout::{Part, Solid};
use crate::render::{RenderConfig, RenderError, Renderer, View};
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

/// Clearance kept between a benched drone and any building's bounding box.
const CITY_CLEARANCE_M: f64 = 3.0;
/// Benched drones hover at this height, below most of a city centre's roofs.
const CITY_HOVER_ALTITUDE_M: f64 = 10.0;

/// `drones` quads hovering at 10 m in the streets of `scene` (points of a grid over the
/// region kept 3 m clear of every building's bounding box), with `colliders` (one per
/// building) fixed in the world over a ground slab. Fewer drones when the streets have no
/// room for that many.
pub fn city_hover_swarm(
    scene: &crate::scene::city::CityScene,
    colliders: Vec<rapier3d::prelude::Collider>,
    drones: usize,
    seed: u64,
) -> TwinPhysics {
    let [[x0, y0], [x1, y1]] = scene.bounds_en;
    let floor = Solid {
        centre_m: [(x0 + x1) / 2.0, (y0 + y1) / 2.0, -0.05],
        half_extents_m: [(x1 - x0) / 2.0 + 1.0, (y1 - y0) / 2.0 + 1.0, 0.05],
        part: Part::Floor,
    };
    let mut physics = TwinPhysics::new(&[floor], seed);
    physics.add_fixed_colliders(colliders);
    let boxes: Vec<[f64; 4]> = scene
        .buildings
        .iter()
        .map(|b| {
            let p = &scene.mesh.positions[b.vertices.start as usize..b.vertices.end as usize];
            p.iter().fold(
                [f64::MAX, f64::MAX, f64::MIN, f64::MIN],
                |[a, b, c, d], v| {
                    let (x, y) = (f64::from(v[0]), f64::from(v[1]));
                    [a.min(x), b.min(y), c.max(x), d.max(y)]
                },
            )
        })
        .collect();
    let clear = |x: f64, y: f64| {
        let m = CITY_CLEARANCE_M;
        !boxes
            .iter()
            .any(|b| b[0] - m <= x && x <= b[2] + m && b[1] - m <= y && y <= b[3] + m)
    };
    // A fine grid, then every k-th clear point, so the drones spread over the whole region.
    let step_m = 5.0;
    let (nx, ny) = (
        ((x1 - x0) / step_m).floor() as usize,
        ((y1 - y0) / step_m).floor() as usize,
    );
    let candidates: Vec<DVec3> = (0..nx * ny)
        .map(|i| (x0 + (i % nx) as f64 * step_m, y0 + (i / nx) as f64 * step_m))
        .filter(|&(x, y)| clear(x, y))
        .map(|(x, y)| DVec3::new(x, y, CITY_HOVER_ALTITUDE_M))
        .collect();
    add_hovering(&mut physics, &candidates, drones);
    physics
}

/// `drones` of `spots` (spread over the list) as armed quads told to hold there.
fn add_hovering(physics: &mut TwinPhysics, spots: &[DVec3], drones: usize) {
    let stride = (spots.len() / drones.max(1)).max(1);
    for &at in spots.iter().step_by(stride).take(drones) {
        let id = physics.add_drone(QuadParams::default(), ControllerGains::default(), at);
        let ap = &mut physics.drone_mut(id).autopilot;
        ap.arm();
        ap.fly([at]);
    }
}

/// Gap between a wall and the body of a drone hovering beside it in [`city_wall_swarm`].
const WALL_GAP_M: f64 = 0.3;

/// The street-canyon case: `drones` quads each hovering 0.3 m from a wall of a different
/// building (the middle of its first wall, at 10 m or half the wall's height), so each sits
/// inside that building's bounding box wherever the wall is not axis-aligned and the narrow
/// phase tests it against the building's triangles every step.
pub fn city_wall_swarm(
    scene: &crate::scene::city::CityScene,
    colliders: Vec<rapier3d::prelude::Collider>,
    drones: usize,
    seed: u64,
) -> TwinPhysics {
    let mut physics = city_hover_swarm(scene, colliders, 0, seed);
    let half = QuadParams::default()
        .half_extents_m
        .into_iter()
        .fold(0.0, f64::max);
    let m = &scene.mesh;
    let spots: Vec<DVec3> = scene
        .buildings
        .iter()
        .filter_map(|b| {
            // A wall quad's first triangle: bottom a, bottom b, top b (see `prism::extrude`).
            let t = &m.indices[b.indices.start as usize..b.indices.start as usize + 3];
            let [nx, ny, nz] = m.normals[t[0] as usize].map(f64::from);
            let [a, bb, top] = [t[0], t[1], t[2]].map(|i| m.positions[i as usize].map(f64::from));
            let wall_height = top[2] - a[2];
            (nz.abs() < 0.1 && wall_height > 2.0 * half + 1.0).then(|| {
                let z = (a[2] + wall_height / 2.0).min(a[2] + CITY_HOVER_ALTITUDE_M);
                let out = half + WALL_GAP_M;
                DVec3::new(
                    (a[0] + bb[0]) / 2.0 + nx * out,
                    (a[1] + bb[1]) / 2.0 + ny * out,
                    z,
                )
            })
        })
        .collect();
    add_hovering(&mut physics, &spots, drones);
    physics
}
