//! The indoor scene in bevy, built from the same `layout::solids` the physics uses: a floor
//! with a high-texture pattern tinted by room (the localiser will need texture), walls, boxes in
//! their colours, light, a drone model and its cameras. Everything hangs under one root that
//! turns the room frame (z up) into bevy's (y up), so the rest is written in room metres.

use crate::model::layout::{self, Part};
use crate::scene::lambert::{LambertMaterial, LambertParams};
use aerie_agent::indoor::floor;
use aerie_agent::indoor::world::{colour_rgb, World};
use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::image::{Image, ImageSampler};
use bevy::light::{CascadeShadowConfigBuilder, DirectionalLightShadowMap, GlobalAmbientLight};
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages};

/// The largest texture side every WebGPU adapter takes, used when there is no adapter to ask.
const WEBGPU_MAX_TEXTURE_SIDE: u32 = 8192;
/// Entities the renderer moves or switches.
#[derive(Debug, Clone, Copy)]
pub struct SceneEntities {
    pub root: Entity,
    pub drone: Entity,
    pub onboard_camera: Entity,
    pub forward_camera: Entity,
    pub chase_camera: Entity,
}

pub struct SceneOptions {
    /// Needs `Shading::Pbr`: only bevy's PBR shader samples the shadow maps.
    pub shadows: bool,
    pub msaa: bool,
    pub shading: Shading,
}

/// How surfaces are shaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shading {
    /// Our Lambert material (`lambert`): one sun and ambient light, no shadows; several
    /// times cheaper on a CPU renderer.
    #[default]
    Matte,
    /// bevy's `StandardMaterial`, with shadows when they are on.
    Pbr,
}

/// The sun, in the room frame: from above and a little to the side.
const SUN_TOWARDS_GROUND: Vec3 = Vec3::new(0.3, 0.2, -1.0);
pub(crate) const SUN_LUX: f32 = 2500.0;
pub(crate) const AMBIENT_BRIGHTNESS: f32 = 250.0;
/// bevy's default camera exposure (EV100 9.7), which turns the lights' photometric units into
/// shader units: 1 / (1.2 * 2^9.7).
const EXPOSURE: f32 = 1.0 / 997.4;

/// The room frame (z up) in bevy's (y up).
pub(crate) fn room_to_bevy() -> Quat {
    Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)
}

/// A surface's look in whichever material the scene is built with.
#[derive(Clone)]
pub(crate) enum Paint {
    Pbr(Handle<StandardMaterial>),
    Lambert(Handle<LambertMaterial>),
}

/// Makes materials in the scene's shading; the Lambert one is lit to match PBR's brightness
/// for a matte surface.
pub(crate) struct Painter {
    pub(crate) shading: Shading,
    /// The sun's direction of travel, in the room (or scene) frame.
    pub(crate) sun_towards_ground: Vec3,
    /// Distance haze: its colour and where it starts and is complete (metres); none indoors.
    pub(crate) haze: Option<(Color, [f32; 2])>,
}

impl Painter {
    pub(crate) fn paint(
        &self,
        app_world: &mut bevy::prelude::World,
        color: Color,
        texture: Option<Handle<Image>>,
    ) -> Paint {
        if self.shading == Shading::Pbr {
            let m = StandardMaterial {
                base_color: color,
                base_color_texture: texture,
                perceptual_roughness: 0.9,
                ..default()
            };
            return Paint::Pbr(app_world.resource_mut::<Assets<StandardMaterial>>().add(m));
        }
        let towards_sun = room_to_bevy() * -self.sun_towards_ground.normalize();
        // PBR's diffuse term is albedo / pi times the light; its ambient term is albedo times
        // the brightness; both scaled by the exposure.
        let m = LambertMaterial {
            params: LambertParams {
                color: color.to_linear().to_vec4(),
                sun: towards_sun.extend(SUN_LUX * EXPOSURE / std::f32::consts::PI),
                ambient: Vec4::new(AMBIENT_BRIGHTNESS * EXPOSURE, 0.0, 0.0, 0.0),
                fog_colour: self
                    .haze
                    .map_or(Vec4::ZERO, |(c, _)| c.to_linear().to_vec4()),
                fog_range: self
                    .haze
                    .map_or(Vec4::ZERO, |(_, [a, b])| Vec4::new(a, b, 0.0, 0.0)),
            },
            texture,
        };
        Paint::Lambert(app_world.resource_mut::<Assets<LambertMaterial>>().add(m))
    }
}

pub(crate) fn spawn_painted(
    app_world: &mut bevy::prelude::World,
    bundle: impl Bundle,
    paint: &Paint,
) -> Entity {
    let mut e = app_world.spawn(bundle);
    match paint {
        Paint::Pbr(h) => e.insert(MeshMaterial3d(h.clone())),
        Paint::Lambert(h) => e.insert(MeshMaterial3d(h.clone())),
    };
    e.id()
}

/// Builds the scene into `app_world`, both cameras (inactive) drawing into `target`.
pub fn build(
    app_world: &mut bevy::prelude::World,
    world: &World,
    target: RenderTarget,
    opts: &SceneOptions,
) -> SceneEntities {
    let max_side = crate::gpu::adapter().map_or(WEBGPU_MAX_TEXTURE_SIDE, |a| a.max_texture_side);
    let floor_texture = floor_texture(world, max_side);
    let floor_image = app_world.resource_mut::<Assets<Image>>().add(floor_texture);
    let root = app_world
        .spawn((
            Transform::from_rotation(room_to_bevy()),
            Visibility::default(),
        ))
        .id();
    let unit_cube = app_world
        .resource_mut::<Assets<Mesh>>()
        .add(Cuboid::new(1.0, 1.0, 1.0));
    let painter = Painter {
        shading: opts.shading,
        sun_towards_ground: SUN_TOWARDS_GROUND,
        haze: None,
    };
    let wall = painter.paint(app_world, Color::srgb(0.82, 0.82, 0.8), None);
    let obstacle = painter.paint(app_world, Color::srgb(0.3, 0.3, 0.3), None);
    let floor = painter.paint(app_world, Color::WHITE, Some(floor_image));
    let floor_mesh = app_world
        .resource_mut::<Assets<Mesh>>()
        .add(floor_quad(world));
    spawn_painted(app_world, (Mesh3d(floor_mesh), ChildOf(root)), &floor);
    for s in layout::solids(world) {
        let mat = match s.part {
            // The floor is drawn as one textured quad; the ceiling is left out so the chase
            // camera can look in from above.
            Part::Floor | Part::Ceiling => continue,
            Part::Wall => wall.clone(),
            Part::Obstacle => obstacle.clone(),
            Part::Box { index } => {
                let [r, g, b] = colour_rgb(&world.boxes[index].colour).unwrap_or([0.5; 3]);
                painter.paint(app_world, Color::linear_rgb(r, g, b), None)
            }
        };
        let size = s.half_extents_m.map(|h| (2.0 * h) as f32);
        let [x, y, z] = s.centre_m.map(|v| v as f32);
        spawn_painted(
            app_world,
            (
                Mesh3d(unit_cube.clone()),
                Transform::from_xyz(x, y, z).with_scale(Vec3::from_array(size)),
                ChildOf(root),
            ),
            &mat,
        );
    }
    let drone = spawn_drone(app_world, root, &unit_cube, &painter);
    app_world.insert_resource(GlobalAmbientLight {
        brightness: AMBIENT_BRIGHTNESS,
        ..default()
    });
    // A room is a few metres across: one shadow cascade over all of it, at 1024 texels (2-5
    // mm each), costs a quarter of bevy's outdoor default (four cascades of 2048) to draw.
    let s = world.geometry.cell_side_m as f32;
    let room_extent_m = Vec3::new(
        world.size.x as f32 * s,
        world.size.y as f32 * s,
        world.geometry.first_layer_altitude_m as f32
            + world.size.z as f32 * world.geometry.layer_height_m as f32,
    )
    .length();
    app_world.insert_resource(DirectionalLightShadowMap { size: 1024 });
    app_world.spawn((
        DirectionalLight {
            illuminance: SUN_LUX,
            shadow_maps_enabled: opts.shadows,
            ..default()
        },
        CascadeShadowConfigBuilder {
            num_cascades: 1,
            minimum_distance: 0.02,
            maximum_distance: room_extent_m + 3.0,
            ..default()
        }
        .build(),
        Transform::default().looking_to(SUN_TOWARDS_GROUND, Vec3::Y),
        ChildOf(root),
    ));
    let camera = |app_world: &mut bevy::prelude::World, order: isize, fov: f32| {
        app_world
            .spawn((
                Camera3d::default(),
                Camera {
                    is_active: false,
                    order,
                    ..default()
                },
                target.clone(),
                Projection::Perspective(PerspectiveProjection {
                    fov,
                    near: 0.02,
                    ..default()
                }),
                // A photo should show the colours as they are, not a film look.
                bevy::core_pipeline::tonemapping::Tonemapping::None,
                if opts.msaa { Msaa::Sample4 } else { Msaa::Off },
                Transform::default(),
                ChildOf(root),
            ))
            .id()
    };
    let onboard_camera = camera(app_world, 0, 70f32.to_radians());
    let forward_camera = camera(app_world, 1, 70f32.to_radians());
    let chase_camera = camera(app_world, 2, 60f32.to_radians());
    SceneEntities {
        root,
        drone,
        onboard_camera,
        forward_camera,
        chase_camera,
    }
}

/// Where the chase camera looks from: above and behind a drone at `p` (room frame), steep
/// enough to see over the near wall with the ceiling left out.
pub fn chase_camera_transform(p: Vec3) -> Transform {
    Transform::from_translation(p + Vec3::new(0.0, -0.5, 2.0)).looking_at(p, Vec3::Y)
}

/// The onboard camera sits this far below the body centre.
const CAMERA_BELOW_M: f32 = 0.04;

/// Moves the drone model and the cameras to a body pose (room frame).
pub fn place(
    app_world: &mut bevy::prelude::World,
    scene: &SceneEntities,
    body: &crate::flight::controller::BodyState,
) {
    // bevy and rapier each link their own build of glam; cross over through arrays.
    let p = Vec3::from_array(body.position_m.as_vec3().to_array());
    let q = Quat::from_array(body.attitude.as_quat().to_array());
    let pose = Transform::from_translation(p).with_rotation(q);
    *app_world.get_mut::<Transform>(scene.drone).expect("drone") = pose;
    let mount = Transform::from_xyz(0.0, 0.0, -CAMERA_BELOW_M).looking_to(-Vec3::Z, Vec3::X);
    *app_world
        .get_mut::<Transform>(scene.onboard_camera)
        .expect("camera") = pose.mul_transform(mount);
    let nose = Transform::from_xyz(0.1, 0.0, 0.0).looking_to(Vec3::X, Vec3::Z);
    *app_world
        .get_mut::<Transform>(scene.forward_camera)
        .expect("camera") = pose.mul_transform(nose);
    *app_world
        .get_mut::<Transform>(scene.chase_camera)
        .expect("camera") = chase_camera_transform(p);
}

pub(crate) fn spawn_drone(
    app_world: &mut bevy::prelude::World,
    root: Entity,
    cube: &Handle<Mesh>,
    painter: &Painter,
) -> Entity {
    let dark = painter.paint(app_world, Color::srgb(0.1, 0.1, 0.12), None);
    let rotor = painter.paint(app_world, Color::srgb(0.6, 0.6, 0.65), None);
    let drone = app_world
        .spawn((Transform::default(), Visibility::default(), ChildOf(root)))
        .id();
    let body = (Vec3::ZERO, Vec3::new(0.08, 0.05, 0.03), dark.clone());
    let mut parts = vec![body];
    for (x, y) in crate::flight::quad::QuadParams::default().rotor_positions() {
        let p = Vec3::new(x as f32, y as f32, 0.0);
        parts.push((p * 0.5, Vec3::new(0.1, 0.012, 0.01), dark.clone()));
        parts.push((
            p + Vec3::Z * 0.015,
            Vec3::new(0.07, 0.07, 0.004),
            rotor.clone(),
        ));
    }
    for (i, (centre, size, mat)) in parts.into_iter().enumerate() {
        // Arms point from the centre to each rotor.
        let turn = if i % 2 == 1 {
            centre.y.atan2(centre.x)
        } else {
            0.0
        };
        spawn_painted(
            app_world,
            (
                Mesh3d(cube.clone()),
                Transform::from_translation(centre)
                    .with_rotation(Quat::from_rotation_z(turn))
                    .with_scale(size),
                ChildOf(drone),
            ),
            &mat,
        );
    }
    drone
}

/// One quad over the whole grid, textured so that image row 0 lies along the far (+y) edge.
fn floor_quad(world: &World) -> Mesh {
    let s = world.geometry.cell_side_m as f32;
    let (w, d) = (world.size.x as f32 * s, world.size.y as f32 * s);
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD,
    )
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_POSITION,
        vec![[0.0, 0.0, 0.0], [w, 0.0, 0.0], [w, d, 0.0], [0.0, d, 0.0]],
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, vec![[0.0, 0.0, 1.0]; 4])
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_UV_0,
        vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
    )
    .with_inserted_indices(Indices::U32(vec![0, 1, 2, 0, 2, 3]))
}

/// Texels along a floor of `length_m` (the agent's `floor_texels`, kept here for the scene's
/// callers).
pub fn floor_texels(length_m: f64, max_side: u32) -> u32 {
    floor::floor_texels(length_m, max_side)
}

/// The floor pattern (`aerie_agent::indoor::floor`, which the localiser's map is built from
/// too) as a bevy image, sampled nearest so the camera sees the texels the map holds.
pub fn floor_texture(world: &World, max_side: u32) -> Image {
    let texture = floor::floor_texture(world, max_side);
    let mut image = Image::new(
        Extent3d {
            width: texture.width,
            height: texture.height,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        texture.rgba,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.sampler = ImageSampler::nearest();
    image
}

/// An image the cameras render into and the renderer copies back from.
pub fn render_target(width: u32, height: u32) -> Image {
    let mut target = Image::new_uninit(
        Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    target.texture_descriptor.usage |=
        TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC | TextureUsages::TEXTURE_BINDING;
    target
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_floor_wider_than_the_largest_texture_gets_fewer_texels_not_a_panic() {
        assert_eq!(floor_texels(2.0, 8192), 512);
        // 1000 cells of 0.5 m at 256 texels/m would be 128000 texels, past any adapter.
        assert_eq!(floor_texels(500.0, 8192), 8192);
        // Past u32 entirely, and a floor too small for one texel.
        assert_eq!(floor_texels(1e12, 16384), 16384);
        assert_eq!(floor_texels(1e-6, 8192), 1);
    }

    #[test]
    fn the_floor_texture_fits_the_side_it_is_given() {
        let world = World::large_room();
        let image = floor_texture(&world, 64);
        let size = image.texture_descriptor.size;
        assert_eq!((size.width, size.height), (64, 64));
        assert_eq!(image.data.as_ref().map(Vec::len), Some(64 * 64 * 4));
    }
}
