//! The city in bevy: the scene's mesh with its landmark pins (`pins`), cut into tiles so the
//! cameras cull what they cannot see (`tiles`) and what lies past their view range (hidden by
//! a haze first), under a sky and a low sun that lights walls as well as roofs; a drone drawn
//! large enough to see from the chase camera, and its cameras.
//! As indoors, everything hangs under one root that turns the scene's ENU frame (z up) into
//! bevy's (y up).

use super::pins::{pinned_mesh, LandmarkPin};
use super::tiles::{tiles, Tiles};
use super::CityScene;
use crate::flight::controller::BodyState;
use crate::scene::indoor::{
    room_to_bevy, spawn_drone, spawn_painted, Painter, SceneEntities, SceneOptions, Shading,
    AMBIENT_BRIGHTNESS, SUN_LUX,
};
use bevy::camera::visibility::RenderLayers;
use bevy::camera::visibility::VisibilityRange;
use bevy::camera::RenderTarget;
use bevy::light::GlobalAmbientLight;
use bevy::pbr::{DistanceFog, FogFalloff};
use bevy::prelude::*;

/// The sun, in the scene frame: low enough (35 degrees) that walls facing it are lit
/// clearly apart from those in shade.
const SUN_TOWARDS_GROUND: Vec3 = Vec3::new(0.55, 0.75, -0.7);
/// A pale, hazy blue: no pin tint is near it.
pub const SKY_SRGB: [u8; 3] = [160, 196, 232];
/// Tiles of the city mesh, metres a side: a few hundred over a city centre, each a few
/// thousand triangles.
const TILE_SIDE_M: f32 = 100.0;
/// The cameras see this far (a city centre's width)...
const FAR_M: f32 = 5000.0;
/// ...but a tile whose centre is further than this is not drawn: on a CPU renderer the
/// triangles of distant tiles, a pixel or less each, cost most of a frame over a city centre.
const VIEW_RANGE_M: f32 = 1400.0;
/// The haze that hides the view range's edge: from clear here to the sky's colour there, a
/// tile's half-diagonal short of the range, so no tile pops in visibly.
const HAZE_M: [f32; 2] = [700.0, VIEW_RANGE_M - 75.0];
/// ...and no nearer than this: the drone's own size, closer than any wall it may fly by.
const NEAR_M: f32 = 0.2;
/// The forward camera: horizontal field of view, and how far it looks down.
pub const FORWARD_HFOV_DEG: f32 = 70.0;
pub const FORWARD_PITCH_DOWN_DEG: f32 = 10.0;
/// The chase camera: behind the drone, above it, looking at it.
const CHASE_BACK_M: f32 = 14.0;
const CHASE_UP_M: f32 = 7.0;
const CHASE_VFOV_DEG: f32 = 60.0;
/// The drone is drawn this many times its size: a 0.3 m quad would be a few pixels from the
/// chase camera.
const DRONE_DRAWN_SCALE: f32 = 10.0;
/// The drone model's render layer: only the chase camera sees it, so it never blocks the
/// forward or onboard camera.
const DRONE_LAYER: usize = 1;

/// Builds the city into `app_world`, every camera (inactive) drawing into `target`.
pub fn build(
    app_world: &mut World,
    scene: &CityScene,
    pins: &[LandmarkPin],
    target: RenderTarget,
    opts: &SceneOptions,
    aspect: f32,
) -> SceneEntities {
    let root = app_world
        .spawn((
            Transform::from_rotation(room_to_bevy()),
            Visibility::default(),
        ))
        .id();
    let [r, g, b] = SKY_SRGB;
    let sky = Color::srgb_u8(r, g, b);
    let painter = Painter {
        shading: opts.shading,
        sun_towards_ground: SUN_TOWARDS_GROUND,
        haze: Some((sky, HAZE_M)),
    };
    // White: the vertex colours paint the city.
    let city = painter.paint(app_world, Color::WHITE, None);
    let range = VisibilityRange {
        start_margin: 0.0..0.0,
        end_margin: VIEW_RANGE_M..VIEW_RANGE_M,
        // The tiles' origin is the scene's; their boxes' centres are where they are.
        use_aabb: true,
    };
    let Tiles { tiles, oversized } = tiles(&pinned_mesh(scene, pins), TILE_SIDE_M);
    // The ground (and anything as wide) is drawn to the horizon, under the haze.
    let ranged = tiles.into_iter().map(|t| (t, true));
    for (tile, in_range_only) in ranged.chain(oversized.map(|t| (t, false))) {
        let mesh = app_world
            .resource_mut::<Assets<Mesh>>()
            .add(tile.to_bevy_mesh());
        let e = spawn_painted(app_world, (Mesh3d(mesh), ChildOf(root)), &city);
        if in_range_only {
            app_world.entity_mut(e).insert(range.clone());
        }
    }
    let unit_cube = app_world
        .resource_mut::<Assets<Mesh>>()
        .add(Cuboid::new(1.0, 1.0, 1.0));
    let drone = spawn_drone(app_world, root, &unit_cube, &painter);
    let parts: Vec<Entity> = app_world
        .get::<Children>(drone)
        .map(|c| c.iter().collect())
        .unwrap_or_default();
    for part in parts {
        app_world
            .entity_mut(part)
            .insert(RenderLayers::layer(DRONE_LAYER));
    }
    app_world.insert_resource(GlobalAmbientLight {
        brightness: AMBIENT_BRIGHTNESS,
        ..default()
    });
    app_world.spawn((
        DirectionalLight {
            illuminance: SUN_LUX,
            shadow_maps_enabled: opts.shadows && opts.shading == Shading::Pbr,
            ..default()
        },
        Transform::default().looking_to(SUN_TOWARDS_GROUND, Vec3::Y),
        ChildOf(root),
    ));
    let camera = |app_world: &mut World, order: isize, vfov: f32, layers: RenderLayers| {
        let mut e = app_world.spawn((
            Camera3d::default(),
            Camera {
                is_active: false,
                order,
                clear_color: ClearColorConfig::Custom(sky),
                ..default()
            },
            target.clone(),
            Projection::Perspective(PerspectiveProjection {
                fov: vfov,
                near: NEAR_M,
                far: FAR_M,
                ..default()
            }),
            bevy::core_pipeline::tonemapping::Tonemapping::None,
            if opts.msaa { Msaa::Sample4 } else { Msaa::Off },
            layers,
            Transform::default(),
            ChildOf(root),
        ));
        // The matte material hazes by itself; bevy's PBR takes the haze from the camera.
        if opts.shading == Shading::Pbr {
            e.insert(DistanceFog {
                color: sky,
                directional_light_color: Color::NONE,
                falloff: FogFalloff::Linear {
                    start: HAZE_M[0],
                    end: HAZE_M[1],
                },
                ..default()
            });
        }
        e.id()
    };
    // bevy's field of view is vertical; the forward camera's is given across.
    let half_h = (FORWARD_HFOV_DEG.to_radians() / 2.0).tan();
    let forward_vfov = 2.0 * (half_h / aspect).atan();
    let city_only = RenderLayers::layer(0);
    let onboard_camera = camera(app_world, 0, forward_vfov, city_only.clone());
    let forward_camera = camera(app_world, 1, forward_vfov, city_only);
    let chase_camera = camera(
        app_world,
        2,
        CHASE_VFOV_DEG.to_radians(),
        RenderLayers::from_layers(&[0, DRONE_LAYER]),
    );
    SceneEntities {
        root,
        drone,
        onboard_camera,
        forward_camera,
        chase_camera,
    }
}

/// The drone's heading (radians from east, counter-clockwise) from its attitude.
fn heading_rad(q: Quat) -> f32 {
    let nose = q * Vec3::X;
    nose.y.atan2(nose.x)
}

/// Moves the drone model and the cameras to a body pose (scene frame). The forward and
/// chase cameras follow the heading only, as a gimbal holds a camera level: a photo taken
/// while the drone leans into a turn still shows the horizon level.
pub fn place(app_world: &mut World, scene: &SceneEntities, body: &BodyState) {
    let p = Vec3::from_array(body.position_m.as_vec3().to_array());
    let q = Quat::from_array(body.attitude.as_quat().to_array());
    let pose = Transform::from_translation(p).with_rotation(q);
    *app_world.get_mut::<Transform>(scene.drone).expect("drone") =
        pose.with_scale(Vec3::splat(DRONE_DRAWN_SCALE));
    let yaw = heading_rad(q);
    let ahead = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
    let pitch = FORWARD_PITCH_DOWN_DEG.to_radians();
    let look = ahead * pitch.cos() - Vec3::Z * pitch.sin();
    *app_world
        .get_mut::<Transform>(scene.forward_camera)
        .expect("camera") = Transform::from_translation(p).looking_to(look, Vec3::Z);
    *app_world
        .get_mut::<Transform>(scene.onboard_camera)
        .expect("camera") =
        Transform::from_translation(p - Vec3::Z * 0.05).looking_to(-Vec3::Z, ahead);
    let eye = p - ahead * CHASE_BACK_M + Vec3::Z * CHASE_UP_M;
    *app_world
        .get_mut::<Transform>(scene.chase_camera)
        .expect("camera") = Transform::from_translation(eye).looking_at(p, Vec3::Z);
}
