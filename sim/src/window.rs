//! A window showing a flight (cargo feature `window`, off in CI): the flight is flown
//! headless first — deterministic, as fast as the machine — and then replayed from its
//! ground-truth trajectory in real time, seen from the chase camera. Replaying keeps winit's
//! event loop (which must own the main thread) out of the stepped physics loop. The room
//! (`replay`) and a city with its landmark pins (`replay_city`) are replayed alike: each
//! scene's own builder and camera placement, the same window.

use crate::flight::controller::BodyState;
use crate::scene::city::{self, CityScene, LandmarkPin};
use crate::scene::indoor::{self, SceneEntities, SceneOptions};
use crate::verbs::fly::TrajectoryRow;
use aerie_agent::indoor::world::World;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::window::WindowRef;
use rapier3d::glamx::{DQuat, DVec3, EulerRot as DEulerRot};

/// Puts the drone and the cameras at a pose: `indoor::place` or `city::draw::place`.
type Place = fn(&mut bevy::prelude::World, &SceneEntities, &BodyState);

#[derive(Resource)]
struct Replay {
    rows: Vec<TrajectoryRow>,
    entities: SceneEntities,
    place: Place,
    started_s: Option<f64>,
}

/// Opens a window and replays `trajectory` in the room; returns when the window is closed.
pub fn replay(world: &World, trajectory: Vec<TrajectoryRow>) -> AppExit {
    replay_scene(
        format!("aerie — {}", world.name),
        |app_world, target, opts| indoor::build(app_world, world, target, opts),
        indoor::place,
        trajectory,
    )
}

/// Opens a window and replays `trajectory` (scene metres) over `scene` with `pins` marked;
/// returns when the window is closed.
pub fn replay_city(
    scene: &CityScene,
    pins: &[LandmarkPin],
    title: &str,
    trajectory: Vec<TrajectoryRow>,
) -> AppExit {
    replay_scene(
        format!("aerie — {title}"),
        // The window's aspect is not known before it opens; 4:3 sets the forward camera's
        // field of view, which the window does not show.
        |app_world, target, opts| {
            city::draw::build(app_world, scene, pins, target, opts, 4.0 / 3.0)
        },
        city::draw::place,
        trajectory,
    )
}

fn replay_scene(
    title: String,
    build: impl FnOnce(&mut bevy::prelude::World, RenderTarget, &SceneOptions) -> SceneEntities,
    place: Place,
    trajectory: Vec<TrajectoryRow>,
) -> AppExit {
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window { title, ..default() }),
        ..default()
    }));
    // The window draws with shadows (bevy's PBR); the plugin is added so any scene builds.
    crate::scene::lambert::add_to(&mut app);
    let opts = SceneOptions {
        shadows: true,
        msaa: true,
        shading: indoor::Shading::Pbr,
    };
    let entities = build(
        app.world_mut(),
        RenderTarget::Window(WindowRef::Primary),
        &opts,
    );
    app.world_mut()
        .get_mut::<Camera>(entities.chase_camera)
        .expect("camera")
        .is_active = true;
    app.insert_resource(Replay {
        rows: trajectory,
        entities,
        place,
        started_s: None,
    });
    app.add_systems(Update, follow_trajectory);
    app.run()
}

fn follow_trajectory(app_world: &mut bevy::prelude::World) {
    let now = app_world.resource::<Time>().elapsed_secs_f64();
    let mut replay = app_world.resource_mut::<Replay>();
    let start = *replay.started_s.get_or_insert(now);
    let t = now - start;
    // The latest row at or before t (the trajectory is sampled at 100 Hz).
    let i = replay.rows.partition_point(|r| r.t <= t).saturating_sub(1);
    let Some(row) = replay.rows.get(i).copied() else {
        return;
    };
    let body = BodyState {
        position_m: DVec3::new(row.x, row.y, row.z),
        velocity_m_s: DVec3::ZERO,
        attitude: DQuat::from_euler(DEulerRot::ZYX, row.yaw, row.pitch, row.roll),
        angular_velocity_rad_s: DVec3::ZERO,
    };
    let (entities, place) = (replay.entities, replay.place);
    place(app_world, &entities, &body);
}
