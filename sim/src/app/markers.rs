//! Markers placed by hand on the room's floor grid (the thesis's mixed-reality interface with
//! a mouse): a left click on a free cell places one (a goal, or a photo to take there), a
//! click on a marker selects it and dragging moves it, Delete removes the selected one; the
//! panel orders them and flies them (or M). A click on a blocked cell or outside the room is
//! refused there and then, with the reason, and nothing is placed.

use super::pointing::{press_or_drag, Edit, Editing, Placed, Pointer};
use super::scene::{to_room, Handles};
use super::Room;
use crate::live::input::PilotInput;
use aerie_agent::indoor::markers::{check_cell, Marker, MarkerKind};
use aerie_agent::indoor::world::{Cell, World};
use bevy::prelude::*;

#[derive(Resource, Debug)]
pub struct Markers {
    pub list: Vec<Marker>,
    /// What a new marker is.
    pub kind: MarkerKind,
    pub editing: Editing,
    entities: Vec<Entity>,
    drawn: Option<(Vec<Marker>, Option<usize>)>,
}

impl Default for Markers {
    fn default() -> Self {
        Self {
            list: Vec::new(),
            kind: MarkerKind::Goal,
            editing: Editing::default(),
            entities: Vec::new(),
            drawn: None,
        }
    }
}

impl Markers {
    pub fn remove(&mut self, i: usize) {
        if i < self.list.len() {
            self.list.remove(i);
            self.editing = Editing::default();
        }
    }
}

impl Placed<Cell> for Marker {
    fn place(&self) -> Cell {
        self.cell
    }
    fn set_place(&mut self, at: Cell) {
        self.cell = at;
    }
}

/// The floor-grid cell under the cursor, at the first layer (where markers are placed).
fn cell_under(camera: &Camera, at: &GlobalTransform, cursor: Vec2, world: &World) -> Option<Cell> {
    let ray = camera.viewport_to_world(at, cursor).ok()?;
    let origin = to_room(ray.origin);
    let dir = to_room(*ray.direction);
    let g = world.geometry;
    let h = g.first_layer_altitude_m as f32;
    if dir.z.abs() < 1e-6 {
        return None;
    }
    let t = (h - origin.z) / dir.z;
    if t <= 0.0 {
        return None;
    }
    let p = origin + t * dir;
    let side = g.cell_side_m as f32;
    Some(Cell::new(
        (p.x / side).floor() as i32,
        (p.y / side).floor() as i32,
        0,
    ))
}

pub fn mouse(pointer: Pointer, room: Res<Room>, mut markers: ResMut<Markers>) {
    let markers = &mut *markers;
    pointer.release_and_delete(&mut markers.list, &mut markers.editing);
    let Some((cursor, camera, at)) = pointer.over_view() else {
        return;
    };
    let world = &room.0;
    let Some(cell) = cell_under(camera, at, cursor, world) else {
        return;
    };
    let kind = markers.kind;
    let edit = press_or_drag(
        &pointer.buttons,
        &mut markers.list,
        &mut markers.editing,
        cell,
        |m| m.cell == cell,
        |c| check_cell(world, c).map_err(|e| e.to_string()),
        |cell| Marker { cell, kind },
    );
    match edit {
        Edit::Placed(i) => super::state::say(&format!("marker {}: {kind:?} at {cell}", i + 1)),
        Edit::Refused(why) => super::state::say(&format!("marker refused: {why}")),
        Edit::Nothing => {}
    }
}

/// Redraws the markers when they change: a cube over each cell, selected in white.
pub fn draw(
    mut commands: Commands,
    mut markers: ResMut<Markers>,
    handles: Res<Handles>,
    room: Res<Room>,
) {
    let now = (markers.list.clone(), markers.editing.selected);
    if markers.drawn.as_ref() == Some(&now) {
        return;
    }
    for e in std::mem::take(&mut markers.entities) {
        commands.entity(e).despawn();
    }
    let world = &room.0;
    let markers = &mut *markers;
    for (i, m) in markers.list.iter().enumerate() {
        let [x, y, z] = world.cell_centre_m(m.cell).map(|v| v as f32);
        let material = if Some(i) == markers.editing.selected {
            handles.selected.clone()
        } else if m.kind == MarkerKind::Photo {
            handles.photo.clone()
        } else {
            handles.goal.clone()
        };
        let e = commands
            .spawn((
                Mesh3d(handles.cube.clone()),
                MeshMaterial3d(material),
                Transform::from_xyz(x, y, z).with_scale(Vec3::splat(0.16)),
                ChildOf(handles.entities.root),
            ))
            .id();
        markers.entities.push(e);
    }
    markers.drawn = Some(now);
}

/// M flies the markers, as the panel's button does.
pub fn fly_key(
    keys: Res<ButtonInput<KeyCode>>,
    pilot: Res<PilotInput>,
    markers: Res<Markers>,
    twin: Res<super::Twin>,
    room: Res<Room>,
) {
    if pilot.keyboard_captured || !keys.just_pressed(KeyCode::KeyM) || markers.list.is_empty() {
        return;
    }
    fly(&markers, &twin, &room);
}

/// Sends the markers, in their order, as a mission.
pub fn fly(markers: &Markers, twin: &super::Twin, room: &Room) {
    super::state::say(&format!("markers: flying {}", markers.list.len()));
    let mission = crate::live::missions::marker_mission(room.0.clone(), markers.list.clone());
    twin.0
        .lock()
        .expect("the twin")
        .send(crate::live::Order::Fly(mission));
}
