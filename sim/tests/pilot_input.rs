//! The pilot's gamepad and keys through bevy's own input plugin, headless: synthetic
//! connection, axis and button events in, sticks and buttons out; unplugged, it reads as
//! centred.

use aerie_sim::live::input::{read_pilot_input, PilotButton, PilotInput};
use bevy::input::gamepad::{
    GamepadAxis, GamepadButton, GamepadConnection, GamepadConnectionEvent,
    RawGamepadAxisChangedEvent, RawGamepadButtonChangedEvent, RawGamepadEvent,
};
use bevy::input::keyboard::KeyCode;
use bevy::input::{ButtonInput, InputPlugin};
use bevy::prelude::*;

fn app() -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, InputPlugin));
    app.init_resource::<PilotInput>();
    app.add_systems(Update, read_pilot_input);
    app
}

fn plug_in(app: &mut App) -> Entity {
    let pad = app.world_mut().spawn_empty().id();
    app.world_mut().write_message(GamepadConnectionEvent::new(
        pad,
        GamepadConnection::Connected {
            name: "synthetic pad".into(),
            vendor_id: None,
            product_id: None,
        },
    ));
    app.update();
    pad
}

/// What a gamepad backend (bevy_gilrs) sends when a stick moves.
fn axis_moved(app: &mut App, pad: Entity, axis: GamepadAxis, value: f32) {
    app.world_mut()
        .write_message(RawGamepadEvent::Axis(RawGamepadAxisChangedEvent::new(
            pad, axis, value,
        )));
}

fn pressed(app: &mut App, pad: Entity, button: GamepadButton) {
    app.world_mut()
        .write_message(RawGamepadEvent::Button(RawGamepadButtonChangedEvent::new(
            pad, button, 1.0,
        )));
}

#[test]
fn gamepad_sticks_fly_mode_two_and_its_buttons_arm_take_off_and_land() {
    let mut app = app();
    let pad = plug_in(&mut app);
    assert_eq!(app.world().resource::<PilotInput>().gamepads, 1);
    for (axis, value) in [
        (GamepadAxis::RightStickY, 1.0),
        (GamepadAxis::RightStickX, -1.0),
        (GamepadAxis::LeftStickY, 0.6),
        (GamepadAxis::LeftStickX, 0.1),
    ] {
        axis_moved(&mut app, pad, axis, value);
    }
    pressed(&mut app, pad, GamepadButton::South);
    app.update();
    let input = app.world().resource::<PilotInput>().clone();
    assert_eq!(input.stick.forward, 1.0);
    assert_eq!(input.stick.right, -1.0);
    assert!(
        input.stick.up > 0.4 && input.stick.up < 0.6,
        "{:?}",
        input.stick
    );
    // A resting left stick (0.1 across) is inside the dead zone: no turn.
    assert_eq!(input.stick.yaw_left, 0.0);
    assert_eq!(input.buttons, vec![PilotButton::TakeOff]);
    // Held, the button is not pressed again next frame.
    app.update();
    assert!(app.world().resource::<PilotInput>().buttons.is_empty());
    pressed(&mut app, pad, GamepadButton::East);
    pressed(&mut app, pad, GamepadButton::Start);
    app.update();
    let buttons = app.world().resource::<PilotInput>().buttons.clone();
    assert!(buttons.contains(&PilotButton::Land) && buttons.contains(&PilotButton::Arm));
}

#[test]
fn an_unplugged_gamepad_mid_flight_reads_as_centred_sticks() {
    let mut app = app();
    let pad = plug_in(&mut app);
    axis_moved(&mut app, pad, GamepadAxis::RightStickY, 1.0);
    app.update();
    assert_eq!(app.world().resource::<PilotInput>().stick.forward, 1.0);
    app.world_mut().write_message(GamepadConnectionEvent::new(
        pad,
        GamepadConnection::Disconnected,
    ));
    app.update();
    app.update();
    let input = app.world().resource::<PilotInput>();
    assert_eq!(input.gamepads, 0);
    assert!(input.stick.is_neutral(), "{:?}", input.stick);
}

#[test]
fn keys_fly_unless_a_text_box_has_the_keyboard() {
    let mut app = app();
    app.world_mut()
        .resource_mut::<ButtonInput<KeyCode>>()
        .press(KeyCode::KeyW);
    app.world_mut()
        .resource_mut::<ButtonInput<KeyCode>>()
        .press(KeyCode::KeyE);
    // InputPlugin clears just_pressed in PreUpdate, but pressed stays.
    app.update();
    let s = app.world().resource::<PilotInput>().stick;
    assert_eq!((s.forward, s.yaw_left), (1.0, -1.0));
    app.world_mut()
        .resource_mut::<PilotInput>()
        .keyboard_captured = true;
    app.update();
    assert!(app.world().resource::<PilotInput>().stick.is_neutral());
}
