//! What the left mouse button does to an ordered list of places in the view (the room's
//! markers, the city's pins): a press on one selects it and starts a drag, a press elsewhere
//! places a new one where the place allows it (or says why not), a drag moves the selected
//! one where allowed, and Delete removes the selected one.

use super::scene::Handles;
use super::view::ViewRect;
use crate::live::input::PilotInput;
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::input::EguiWantsInput;

/// What the mouse systems read: the buttons and keys, where the cursor is, the main camera.
#[derive(SystemParam)]
pub struct Pointer<'w, 's> {
    pub buttons: Res<'w, ButtonInput<MouseButton>>,
    keys: Res<'w, ButtonInput<KeyCode>>,
    pilot: Res<'w, PilotInput>,
    window: Single<'w, 's, &'static Window, With<PrimaryWindow>>,
    rect: Res<'w, ViewRect>,
    cameras: Query<'w, 's, (&'static Camera, &'static GlobalTransform)>,
    handles: Res<'w, Handles>,
    egui_wants: Option<Res<'w, EguiWantsInput>>,
}

impl Pointer<'_, '_> {
    /// Ends a drag on release, and deletes the selected item on Delete.
    pub fn release_and_delete<T>(&self, list: &mut Vec<T>, editing: &mut Editing) {
        release_and_delete(
            &self.buttons,
            &self.keys,
            self.pilot.keyboard_captured,
            list,
            editing,
        );
    }

    /// The cursor and the main camera, when the cursor is over the 3D view and not over a
    /// dialog (a click there is the dialog's).
    pub fn over_view(&self) -> Option<(Vec2, &Camera, &GlobalTransform)> {
        let cursor = self
            .window
            .cursor_position()
            .filter(|c| self.rect.contains(*c))?;
        if self
            .egui_wants
            .as_ref()
            .is_some_and(|w| w.is_pointer_over_area())
        {
            return None;
        }
        let (camera, at) = self.cameras.get(self.handles.entities.chase_camera).ok()?;
        Some((cursor, camera, at))
    }
}

/// Which item is selected or dragged, and why the last press placed nothing.
#[derive(Debug, Default)]
pub struct Editing {
    pub selected: Option<usize>,
    pub dragging: Option<usize>,
    pub refusal: Option<String>,
}

/// What a press did that the caller should say.
pub enum Edit {
    Nothing,
    Placed(usize),
    Refused(String),
}

/// The item's place, and making one at a place.
pub trait Placed<P> {
    fn place(&self) -> P;
    fn set_place(&mut self, at: P);
}

/// Delete removes the selected item (unless a text box has the keys); a released button ends
/// a drag.
fn release_and_delete<T>(
    buttons: &ButtonInput<MouseButton>,
    keys: &ButtonInput<KeyCode>,
    keyboard_captured: bool,
    list: &mut Vec<T>,
    editing: &mut Editing,
) {
    if buttons.just_released(MouseButton::Left) {
        editing.dragging = None;
    }
    if !keyboard_captured && keys.any_just_pressed([KeyCode::Delete, KeyCode::Backspace]) {
        if let Some(i) = editing.selected.filter(|&i| i < list.len()) {
            list.remove(i);
            editing.selected = None;
            editing.dragging = None;
        }
    }
}

/// The left button at `at` (a place under the cursor): select or drag an item `hits` says is
/// there, or place `make(at)` where `allowed`, or move the dragged one.
pub fn press_or_drag<P: Copy + PartialEq, T: Placed<P>>(
    buttons: &ButtonInput<MouseButton>,
    list: &mut Vec<T>,
    editing: &mut Editing,
    at: P,
    hits: impl Fn(&T) -> bool,
    allowed: impl Fn(P) -> Result<(), String>,
    make: impl FnOnce(P) -> T,
) -> Edit {
    if buttons.just_pressed(MouseButton::Left) {
        if let Some(i) = list.iter().position(hits) {
            editing.selected = Some(i);
            editing.dragging = Some(i);
            editing.refusal = None;
            return Edit::Nothing;
        }
        return match allowed(at) {
            Ok(()) => {
                list.push(make(at));
                let i = list.len() - 1;
                editing.selected = Some(i);
                editing.dragging = Some(i);
                editing.refusal = None;
                Edit::Placed(i)
            }
            Err(why) => {
                editing.refusal = Some(format!("not placed: {why}"));
                Edit::Refused(why)
            }
        };
    }
    let dragged = editing
        .dragging
        .filter(|_| buttons.pressed(MouseButton::Left));
    if let Some(item) = dragged.and_then(|i| list.get_mut(i)) {
        if item.place() != at {
            match allowed(at) {
                Ok(()) => {
                    item.set_place(at);
                    editing.refusal = None;
                }
                Err(why) => editing.refusal = Some(format!("cannot move it there: {why}")),
            }
        }
    }
    Edit::Nothing
}
