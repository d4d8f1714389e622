//! The room or the city in the window: the same scene builders as the offscreen renderer and
//! the replay, matte-shaded (lavapipe draws it several times faster than PBR with shadows),
//! the main view through the chase camera (moved by `view`), and the forward camera drawing
//! into an image for the onboard panel.

use crate::flight::controller::BodyState;
use crate::live::city::CityPlace;
use crate::scene::indoor::{self, SceneEntities, SceneOptions, Shading};
use aerie_agent::indoor::world::World;
use bevy::camera::{ImageRenderTarget, RenderTarget};
use bevy::prelude::*;
use bevy::window::WindowRef;
use bevy_egui::PrimaryEguiContext;

/// The onboard panel's size, in pixels.
pub const ONBOARD_SIZE: [u32; 2] = [320, 240];
/// The onboard panel is redrawn this often: a second render of the scene each frame would
/// halve the window's frame rate on a CPU renderer, for a preview the eye reads at 10 Hz.
pub const ONBOARD_HZ: f64 = 10.0;

/// What the other systems draw with.
#[derive(Resource, Clone)]
pub struct Handles {
    pub entities: SceneEntities,
    pub onboard: Handle<Image>,
    pub cube: Handle<Mesh>,
    pub route: Handle<StandardMaterial>,
    pub goal: Handle<StandardMaterial>,
    pub photo: Handle<StandardMaterial>,
    pub selected: Handle<StandardMaterial>,
    /// Metres a marker, a route's line or a label's lift is drawn at, per metre indoors: a
    /// city is seen from hundreds of metres away.
    pub scale: f32,
    /// Moves the drone model and its cameras to a pose (the room's or the city's way).
    pub place: fn(&mut bevy::prelude::World, &SceneEntities, &BodyState),
}

const OPTIONS: SceneOptions = SceneOptions {
    shadows: false,
    msaa: false,
    shading: Shading::Matte,
};

pub fn build_room(app_world: &mut bevy::prelude::World, world: &World) {
    let entities = indoor::build(
        app_world,
        world,
        RenderTarget::Window(WindowRef::Primary),
        &OPTIONS,
    );
    finish(app_world, entities, 1.0, indoor::place);
}

/// The city: every landmark of the region pinned plainly (the task's tints are the photo
/// judge's, and the app does not judge photos).
pub fn build_city(app_world: &mut bevy::prelude::World, place: &CityPlace) {
    let [w, h] = ONBOARD_SIZE;
    let entities = crate::scene::city::draw::build(
        app_world,
        &place.scene,
        &place.plain_pins(),
        RenderTarget::Window(WindowRef::Primary),
        &OPTIONS,
        w as f32 / h as f32,
    );
    finish(app_world, entities, 30.0, crate::scene::city::draw::place);
}

fn finish(
    app_world: &mut bevy::prelude::World,
    entities: SceneEntities,
    scale: f32,
    place: fn(&mut bevy::prelude::World, &SceneEntities, &BodyState),
) {
    let main = entities.chase_camera;
    app_world
        .get_mut::<Camera>(main)
        .expect("the chase camera")
        .is_active = true;
    // The panels draw through a camera of their own over the whole window, so that the room's
    // camera can draw only the part the panels leave (`panel::panels` sets its viewport): on a
    // CPU renderer the pixels under the panels would cost as much as the ones seen.
    // Without multisampling: a camera's default, 4 samples, would copy the 3D view into a
    // multisampled window-sized texture, draw the panels there and resolve it back, every
    // frame; on a CPU renderer that cost as much as the room.
    app_world.spawn((
        Camera2d,
        Camera {
            order: 10,
            clear_color: ClearColorConfig::None,
            ..default()
        },
        Msaa::Off,
        RenderTarget::Window(WindowRef::Primary),
        PrimaryEguiContext,
    ));
    let [w, h] = ONBOARD_SIZE;
    let onboard = app_world
        .resource_mut::<Assets<Image>>()
        .add(indoor::render_target(w, h));
    let forward = entities.forward_camera;
    let mut camera = app_world
        .get_mut::<Camera>(forward)
        .expect("the forward camera");
    camera.is_active = true;
    // Drawn before the main view, into its own image.
    camera.order = -1;
    app_world
        .entity_mut(forward)
        .insert(RenderTarget::Image(ImageRenderTarget::from(
            onboard.clone(),
        )));
    let cube = app_world
        .resource_mut::<Assets<Mesh>>()
        .add(Cuboid::new(1.0, 1.0, 1.0));
    let mut materials = app_world.resource_mut::<Assets<StandardMaterial>>();
    let mut flat = |c: Color| {
        materials.add(StandardMaterial {
            base_color: c,
            unlit: true,
            ..default()
        })
    };
    let handles = Handles {
        entities,
        onboard,
        cube,
        route: flat(Color::srgb(1.0, 0.85, 0.1)),
        goal: flat(Color::srgb(0.1, 0.8, 0.9)),
        photo: flat(Color::srgb(0.9, 0.2, 0.8)),
        selected: flat(Color::WHITE),
        scale,
        place,
    };
    app_world.insert_resource(handles);
}

/// Turns the onboard panel's camera on for one frame every 1 / [`ONBOARD_HZ`] s (the image
/// keeps its last picture in between).
pub fn pace_onboard(
    time: Res<Time<Real>>,
    handles: Res<Handles>,
    mut last: Local<Option<f64>>,
    mut cameras: Query<&mut Camera>,
) {
    let now = time.elapsed_secs_f64();
    let due = last.is_none_or(|t| now - t >= 1.0 / ONBOARD_HZ);
    if due {
        *last = Some(now);
    }
    if let Ok(mut camera) = cameras.get_mut(handles.entities.forward_camera) {
        if camera.is_active != due {
            camera.is_active = due;
        }
    }
}

/// A room-frame point in bevy's world (the scene's root turns z-up into y-up).
pub fn to_bevy(p: [f64; 3]) -> Vec3 {
    crate::scene::indoor::room_to_bevy() * Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// A bevy-world point in the room frame.
pub fn to_room(p: Vec3) -> Vec3 {
    crate::scene::indoor::room_to_bevy().inverse() * p
}
