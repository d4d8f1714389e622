//! The main view: an orbit camera around a point of the room or the city (right-drag turns, middle-drag
//! or shift + right-drag pans, the wheel zooms), or the chase view behind the drone (C, or
//! the panel's switch). Our own ~80 lines rather than bevy_panorbit_camera: the camera lives in
//! the room frame under the scene's root, and the mouse must leave the egui panels alone.

use crate::live::input::PilotInput;
use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll, MouseScrollUnit};
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::egui;
use bevy_egui::input::EguiWantsInput;

#[derive(Resource, Debug, Clone)]
pub struct Orbit {
    /// The point looked at, room frame (metres, z up).
    pub target: Vec3,
    /// Around the vertical, from +x (radians).
    pub yaw: f32,
    /// Above the horizontal (radians).
    pub pitch: f32,
    pub distance: f32,
    /// The chase view instead of the orbit.
    pub chase: bool,
    /// How near and far the wheel may take it.
    pub zoom_m: [f32; 2],
}

impl Orbit {
    /// Over the middle of the room, from its near side, far enough back to see all of it.
    pub fn over(world: &aerie_agent::indoor::world::World) -> Self {
        let s = world.geometry.cell_side_m as f32;
        let (x, y) = (world.size.x as f32 * s, world.size.y as f32 * s);
        Self {
            target: Vec3::new(x / 2.0, y / 2.0, 0.3),
            yaw: -std::f32::consts::FRAC_PI_2,
            pitch: 1.2,
            distance: 1.3 * x.max(y) + 1.0,
            chase: false,
            zoom_m: [0.5, 500.0],
        }
    }

    /// Over the take-off point of a city region, from the south, high enough to see the
    /// blocks around it; the wheel reaches out to the whole region.
    pub fn over_city(place: &crate::live::city::CityPlace) -> Self {
        let [e, n] = place.start_en;
        let side = 2.0 * place.region.half_size_m as f32;
        Self {
            target: Vec3::new(e as f32, n as f32, 0.0),
            yaw: -std::f32::consts::FRAC_PI_2,
            pitch: 0.9,
            distance: (0.35 * side).clamp(80.0, 400.0),
            chase: false,
            zoom_m: [10.0, 2.0 * side],
        }
    }

    /// The camera's pose in the room frame.
    pub fn transform(&self) -> Transform {
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        let eye = self.target + self.distance * Vec3::new(cp * cy, cp * sy, sp);
        Transform::from_translation(eye).looking_at(self.target, Vec3::Z)
    }
}

/// The part of the window the 3D view shows, not under a panel (egui points), set by the
/// panels each frame; the mouse only steers the view and places markers there.
#[derive(Resource, Default, Debug, Clone, Copy)]
pub struct ViewRect(pub Option<egui::Rect>);

impl ViewRect {
    pub fn contains(&self, cursor: Vec2) -> bool {
        self.0
            .is_some_and(|r| r.contains(egui::pos2(cursor.x, cursor.y)))
    }
}

/// The main camera draws only the view's rectangle (the panels cover the rest).
pub fn fit_viewport(
    rect: Res<ViewRect>,
    window: Single<&Window, With<PrimaryWindow>>,
    handles: Res<super::scene::Handles>,
    mut cameras: Query<&mut Camera>,
) {
    let Some(r) = rect.0 else { return };
    let scale = window.scale_factor();
    let size = window.physical_size();
    let x0 = ((r.min.x * scale).round().max(0.0) as u32).min(size.x.saturating_sub(1));
    let y0 = ((r.min.y * scale).round().max(0.0) as u32).min(size.y.saturating_sub(1));
    let x1 = ((r.max.x * scale).round() as u32).clamp(x0 + 1, size.x.max(x0 + 1));
    let y1 = ((r.max.y * scale).round() as u32).clamp(y0 + 1, size.y.max(y0 + 1));
    let viewport = bevy::camera::Viewport {
        physical_position: UVec2::new(x0, y0),
        physical_size: UVec2::new(x1 - x0, y1 - y0),
        ..default()
    };
    if let Ok(mut camera) = cameras.get_mut(handles.entities.chase_camera) {
        let same = camera.viewport.as_ref().is_some_and(|v| {
            v.physical_position == viewport.physical_position
                && v.physical_size == viewport.physical_size
        });
        if !same {
            camera.viewport = Some(viewport);
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub fn orbit_controls(
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    pilot: Res<PilotInput>,
    window: Single<&Window, With<PrimaryWindow>>,
    rect: Res<ViewRect>,
    egui_wants: Option<Res<EguiWantsInput>>,
    mut orbit: ResMut<Orbit>,
) {
    if !pilot.keyboard_captured && keys.just_pressed(KeyCode::KeyC) {
        orbit.chase = !orbit.chase;
    }
    let over_view = window.cursor_position().is_some_and(|c| rect.contains(c));
    let over_dialog = egui_wants.is_some_and(|w| w.is_pointer_over_area());
    if !over_view || over_dialog {
        return;
    }
    let d = motion.delta;
    let shift = keys.any_pressed([KeyCode::ShiftLeft, KeyCode::ShiftRight]);
    let pan =
        buttons.pressed(MouseButton::Middle) || (shift && buttons.pressed(MouseButton::Right));
    if pan {
        let t = orbit.transform();
        let k = orbit.distance * 0.002;
        let right = t.right().as_vec3();
        let ahead = Vec3::new(-orbit.yaw.cos(), -orbit.yaw.sin(), 0.0);
        orbit.target += (-right * d.x + ahead * d.y) * k;
    } else if buttons.pressed(MouseButton::Right) {
        orbit.yaw -= d.x * 0.01;
        orbit.pitch = (orbit.pitch + d.y * 0.01).clamp(0.1, 1.55);
    }
    let lines = match scroll.unit {
        MouseScrollUnit::Line => scroll.delta.y,
        MouseScrollUnit::Pixel => scroll.delta.y / 40.0,
    };
    if lines != 0.0 {
        let [near, far] = orbit.zoom_m;
        orbit.distance = (orbit.distance * (1.0 - 0.1 * lines)).clamp(near, far);
    }
}

/// The orbit's pose onto the main camera, after the drone (and the chase pose) were placed.
pub fn place_cameras(
    orbit: Res<Orbit>,
    handles: Res<super::scene::Handles>,
    mut transforms: Query<&mut Transform>,
) {
    if orbit.chase {
        return;
    }
    if let Ok(mut t) = transforms.get_mut(handles.entities.chase_camera) {
        *t = orbit.transform();
    }
}
