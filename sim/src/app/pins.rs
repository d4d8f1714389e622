//! Waypoint pins on a city's ground (the thesis's mixed-reality interface, outdoors): a left
//! click on open ground places one, a click on a pin selects it and dragging moves it, Delete
//! removes the selected one; the panel orders them and flies them (or M), planned by the
//! street planner with each pin a virtual landmark (`crate::live::city::pin_mission`). A
//! click inside a building's footprint or outside the region is refused there and then, with
//! the reason, and nothing is placed.

use super::pointing::{press_or_drag, Edit, Editing, Placed, Pointer};
use super::scene::{to_room, Handles};
use super::{City, Twin};
use crate::live::input::PilotInput;
use crate::live::Order;
use bevy::prelude::*;
use bevy_egui::egui::{self, Color32, RichText};

/// A click within this of a pin picks it up rather than placing another.
const PICK_M: f64 = 6.0;

#[derive(Resource, Debug, Default)]
pub struct Pins {
    /// ENU metres on the ground, in the order flown.
    pub list: Vec<Pin>,
    pub editing: Editing,
    entities: Vec<Entity>,
    drawn: Option<(Vec<Pin>, Option<usize>)>,
}

/// A waypoint pin: where it stands on the ground, ENU metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin(pub [f64; 2]);

impl Placed<[f64; 2]> for Pin {
    fn place(&self) -> [f64; 2] {
        self.0
    }
    fn set_place(&mut self, at: [f64; 2]) {
        self.0 = at;
    }
}

impl Pins {
    pub fn remove(&mut self, i: usize) {
        if i < self.list.len() {
            self.list.remove(i);
            self.editing = Editing::default();
        }
    }
}

/// The ground point under the cursor (the plane z = 0 of the scene), ENU metres.
fn ground_under(camera: &Camera, at: &GlobalTransform, cursor: Vec2) -> Option<[f64; 2]> {
    let ray = camera.viewport_to_world(at, cursor).ok()?;
    let origin = to_room(ray.origin);
    let dir = to_room(*ray.direction);
    if dir.z > -1e-6 {
        return None;
    }
    let t = -origin.z / dir.z;
    let p = origin + t * dir;
    Some([p.x as f64, p.y as f64])
}

pub fn mouse(pointer: Pointer, city: Res<City>, mut pins: ResMut<Pins>) {
    let pins = &mut *pins;
    pointer.release_and_delete(&mut pins.list, &mut pins.editing);
    let Some((cursor, camera, at)) = pointer.over_view() else {
        return;
    };
    let Some(p) = ground_under(camera, at, cursor) else {
        return;
    };
    let place = &city.place;
    let edit = press_or_drag(
        &pointer.buttons,
        &mut pins.list,
        &mut pins.editing,
        p,
        |q| aerie_agent::geom::dist(q.0, p) <= PICK_M,
        |q| place.check_open(q),
        Pin,
    );
    match edit {
        Edit::Placed(i) => {
            let [lat, lon] = place.lat_lon(p);
            super::state::say(&format!(
                "pin {}: at ({:.1}, {:.1}) m, {lat:.6},{lon:.6}",
                i + 1,
                p[0],
                p[1]
            ));
        }
        Edit::Refused(why) => super::state::say(&format!("pin refused: {why}")),
        Edit::Nothing => {}
    }
}

/// Redraws the pins when they change: a post over each, the selected one in white.
pub fn draw(mut commands: Commands, mut pins: ResMut<Pins>, handles: Res<Handles>) {
    let now = (pins.list.clone(), pins.editing.selected);
    if pins.drawn.as_ref() == Some(&now) {
        return;
    }
    for e in std::mem::take(&mut pins.entities) {
        commands.entity(e).despawn();
    }
    let pins = &mut *pins;
    for (i, p) in pins.list.iter().enumerate() {
        let material = if Some(i) == pins.editing.selected {
            handles.selected.clone()
        } else {
            handles.goal.clone()
        };
        let e = commands
            .spawn((
                Mesh3d(handles.cube.clone()),
                MeshMaterial3d(material),
                Transform::from_xyz(p.0[0] as f32, p.0[1] as f32, 5.0)
                    .with_scale(Vec3::new(2.0, 2.0, 10.0)),
                ChildOf(handles.entities.root),
            ))
            .id();
        pins.entities.push(e);
    }
    pins.drawn = Some(now);
}

/// M flies the pins, as the panel's button does.
pub fn fly_key(
    keys: Res<ButtonInput<KeyCode>>,
    pilot: Res<PilotInput>,
    mut pins: ResMut<Pins>,
    twin: Res<Twin>,
    city: Res<City>,
) {
    if pilot.keyboard_captured || !keys.just_pressed(KeyCode::KeyM) || pins.list.is_empty() {
        return;
    }
    fly(&mut pins, &twin, &city);
}

/// Sends the pins, in their order, as a mission (or says why not).
pub fn fly(pins: &mut Pins, twin: &Twin, city: &City) {
    let places = pins.list.iter().map(|p| p.0).collect();
    match crate::live::city::pin_mission(city.place.clone(), places) {
        Ok(mission) => {
            super::state::say(&format!("pins: flying {}", pins.list.len()));
            twin.0.lock().expect("the twin").send(Order::Fly(mission));
        }
        Err(why) => {
            super::state::say(&format!("pins refused: {why}"));
            pins.editing.refusal = Some(why);
        }
    }
}

/// The panel's part: the pins in their order, fly and clear.
pub fn section(p: &mut egui::Ui, pins: &mut Pins, twin: &Twin, city: &City) {
    p.heading("Waypoint pins");
    p.label(
        RichText::new("a click on open ground places one")
            .small()
            .weak(),
    );
    let rows: Vec<String> = pins
        .list
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let [lat, lon] = city.place.lat_lon(q.0);
            format!("{}. {lat:.5}, {lon:.5}", i + 1)
        })
        .collect();
    let edit = super::widgets::ordered_list(p, &rows, pins.editing.selected);
    if let Some((a, b)) = edit.swap {
        pins.list.swap(a, b);
        pins.editing.selected = Some(b);
    }
    if let Some(i) = edit.select {
        pins.editing.selected = Some(i);
    }
    if let Some(i) = edit.delete {
        pins.remove(i);
    }
    if let Some(why) = &pins.editing.refusal {
        p.label(RichText::new(why).color(Color32::from_rgb(230, 90, 80)));
    }
    p.horizontal(|h| {
        if h.add_enabled(!pins.list.is_empty(), egui::Button::new("Fly pins"))
            .clicked()
        {
            fly(pins, twin, city);
        }
        if h.button("Clear").clicked() {
            pins.list.clear();
            pins.editing = Editing::default();
        }
    });
}
