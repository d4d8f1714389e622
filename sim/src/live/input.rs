//! Keys and gamepads to the pilot's sticks and buttons, as one bevy system the desktop app
//! runs every frame (and the tests run headless on synthetic gamepad events). Arrows or WASD
//! move, R/F climb and descend, Q/E turn, T takes off, L lands. A gamepad flies mode 2 (left
//! stick: climb and turn; right stick: forward and sideways); Start arms, South (A, cross)
//! takes off, East (B, circle) lands, Select disarms. A gamepad that is unplugged is no longer
//! there to read, so its sticks read as centred and the drone holds.

use super::direct::{Keys, Stick, Sticks, DEADZONE};
use bevy::input::gamepad::{Gamepad, GamepadAxis, GamepadButton};
use bevy::input::keyboard::KeyCode;
use bevy::input::ButtonInput;
use bevy::prelude::{Query, Res, ResMut, Resource};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PilotButton {
    Arm,
    Disarm,
    TakeOff,
    Land,
}

/// What the pilot's hands say this frame.
#[derive(Resource, Debug, Default, Clone, PartialEq)]
pub struct PilotInput {
    pub stick: Stick,
    /// Buttons pressed this frame.
    pub buttons: Vec<PilotButton>,
    /// Set by the app while a text box has the keyboard: keys then type, they do not fly.
    pub keyboard_captured: bool,
    /// Gamepads connected now.
    pub gamepads: usize,
}

/// The flying keys held down.
pub fn keys_down(keys: &ButtonInput<KeyCode>) -> Keys {
    let any = |k: &[KeyCode]| keys.any_pressed(k.iter().copied());
    Keys {
        forward: any(&[KeyCode::ArrowUp, KeyCode::KeyW]),
        back: any(&[KeyCode::ArrowDown, KeyCode::KeyS]),
        left: any(&[KeyCode::ArrowLeft, KeyCode::KeyA]),
        right: any(&[KeyCode::ArrowRight, KeyCode::KeyD]),
        up: any(&[KeyCode::KeyR]),
        down: any(&[KeyCode::KeyF]),
        yaw_left: any(&[KeyCode::KeyQ]),
        yaw_right: any(&[KeyCode::KeyE]),
    }
}

pub fn gamepad_sticks(g: &Gamepad) -> Sticks {
    let axis = |a: GamepadAxis| f64::from(g.get(a).unwrap_or(0.0));
    Sticks {
        left_x: axis(GamepadAxis::LeftStickX),
        left_y: axis(GamepadAxis::LeftStickY),
        right_x: axis(GamepadAxis::RightStickX),
        right_y: axis(GamepadAxis::RightStickY),
    }
}

fn gamepad_buttons(g: &Gamepad, out: &mut Vec<PilotButton>) {
    for (button, pilot) in [
        (GamepadButton::Start, PilotButton::Arm),
        (GamepadButton::Select, PilotButton::Disarm),
        (GamepadButton::South, PilotButton::TakeOff),
        (GamepadButton::East, PilotButton::Land),
    ] {
        if g.just_pressed(button) {
            out.push(pilot);
        }
    }
}

/// The keyboard's and every gamepad's sticks added (and limited to full deflection), and the
/// buttons pressed this frame.
pub fn read_pilot_input(
    keys: Option<Res<ButtonInput<KeyCode>>>,
    gamepads: Query<&Gamepad>,
    mut input: ResMut<PilotInput>,
) {
    let mut stick = Stick::default();
    let mut buttons = Vec::new();
    let mut add = |s: Stick| {
        stick.forward += s.forward;
        stick.right += s.right;
        stick.up += s.up;
        stick.yaw_left += s.yaw_left;
    };
    if let Some(keys) = keys.filter(|_| !input.keyboard_captured) {
        add(keys_down(&keys).stick());
        if keys.just_pressed(KeyCode::KeyT) {
            buttons.push(PilotButton::TakeOff);
        }
        if keys.just_pressed(KeyCode::KeyL) {
            buttons.push(PilotButton::Land);
        }
    }
    let mut count = 0;
    for g in &gamepads {
        count += 1;
        add(gamepad_sticks(g).stick(DEADZONE));
        gamepad_buttons(g, &mut buttons);
    }
    input.stick = stick.clamped();
    input.buttons = buttons;
    input.gamepads = count;
}
