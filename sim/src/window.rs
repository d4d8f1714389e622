//! A window showing a flight (cargo feature `window`, off in CI): the flight is flown
//! headless first — deterministic, as fast as the machine — and then replayed from its
//! ground-truth trajectory in real time, seen from the chase camera. Replaying keeps winit's
//! event loop (which must own the main thread) out of the stepped physics loop.

use crate::scene::indoor::{self, SceneOptions};
use crate::verbs::fly::TrajectoryRow;
use aerie_agent::indoor::world::World;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::window::WindowRef;

#[derive(Resource)]
struct Replay {
    rows: Vec<TrajectoryRow>,
    drone: Entity,
    chase: Entity,
    started_s: Option<f64>,
}

/// Opens a window and replays `trajectory` in it; returns when the window is closed.
pub fn replay(world: &World, trajectory: Vec<TrajectoryRow>) -> AppExit {
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: format!("aerie — {}", world.name),
            ..default()
        }),
        ..default()
    }));
    // The window draws with shadows (bevy's PBR); the plugin is added so any scene builds.
    crate::render::lambert::add_to(&mut app);
    let opts = SceneOptions {
        shadows: true,
        msaa: true,
        shading: indoor::Shading::Pbr,
    };
    let entities = indoor::build(
        app.world_mut(),
        world,
        RenderTarget::Window(WindowRef::Primary),
        &opts,
    );
    app.world_mut()
        .get_mut::<Camera>(entities.chase_camera)
        .expect("camera")
        .is_active = true;
    app.insert_resource(Replay {
        rows: trajectory,
        drone: entities.drone,
        chase: entities.chase_camera,
        started_s: None,
    });
    app.add_systems(Update, follow_trajectory);
    app.run()
}

fn follow_trajectory(time: Res<Time>, mut replay: ResMut<Replay>, mut q: Query<&mut Transform>) {
    let now = time.elapsed_secs_f64();
    let start = *replay.started_s.get_or_insert(now);
    let t = now - start;
    // The latest row at or before t (the trajectory is sampled at 100 Hz).
    let i = replay.rows.partition_point(|r| r.t <= t).saturating_sub(1);
    let Some(row) = replay.rows.get(i).copied() else {
        return;
    };
    let p = Vec3::new(row.x as f32, row.y as f32, row.z as f32);
    let q_body = Quat::from_euler(
        EulerRot::ZYX,
        row.yaw as f32,
        row.pitch as f32,
        row.roll as f32,
    );
    if let Ok(mut tf) = q.get_mut(replay.drone) {
        *tf = Transform::from_translation(p).with_rotation(q_body);
    }
    if let Ok(mut tf) = q.get_mut(replay.chase) {
        *tf = indoor::chase_camera_transform(p);
    }
}
