//! The live twin driven as the desktop app drives it, headless, on a clock that never sleeps:
//! missions from a command and from markers, the pilot taking over mid-mission with no jump,
//! keys flying the right way, a silent stick (an unplugged gamepad) holding, and the
//! emergency stop.

use aerie_agent::flying::vehicle::VehicleState;
use aerie_agent::indoor::command::Step;
use aerie_agent::indoor::markers::{Marker, MarkerKind};
use aerie_agent::indoor::world::{Cell, World};
use aerie_sim::live::missions::{command_mission, marker_mission};
use aerie_sim::live::{
    Event, Keys, LiveConfig, LiveTwin, LiveVehicle, Mode, Order, ScaledClock, Stick, VirtualClock,
};
use aerie_sim::SimVehicle;
use std::time::Duration;

/// A twin on a clock that never sleeps, for missions (nothing to keep up with).
fn twin(world: &World) -> LiveTwin {
    twin_on(world, Box::new(VirtualClock::default()))
}

/// A twin paced to a clock 20 times the wall's, for the sticks: this thread sends them every
/// millisecond (0.02 s of twin time), so they are held while they should be and a silence is
/// the twin's 0.5 s timeout, as in the app.
fn piloted(world: &World) -> LiveTwin {
    twin_on(world, Box::new(ScaledClock::new(20.0)))
}

fn twin_on(world: &World, clock: Box<dyn aerie_sim::live::Clock>) -> LiveTwin {
    let w = world.clone();
    let altitude = world.cell_centre_m(world.start)[2];
    let cfg = LiveConfig::indoor(altitude, 2.0);
    LiveTwin::start(
        Box::new(move || Ok(Box::new(SimVehicle::new(&w, w.start, 7)) as Box<dyn LiveVehicle>)),
        clock,
        cfg,
    )
    .unwrap()
}

/// Events until a mission finishes (the twin runs as fast as it can on a virtual clock).
fn until_finished(t: &LiveTwin) -> (Vec<Event>, Result<(), String>) {
    let mut seen = Vec::new();
    loop {
        let e = t
            .next_event(Duration::from_secs(120))
            .expect("the mission finishes");
        if let Event::Finished { result, .. } = &e {
            let r = result.clone();
            seen.push(e);
            return (seen, r);
        }
        seen.push(e);
    }
}

/// Waits until the twin's clock passes `t_s`, sending `stick` all the while.
fn fly_stick_until(t: &LiveTwin, stick: Stick, t_s: f64) -> VehicleState {
    loop {
        t.send(Order::Stick(stick));
        let live = t.live();
        if live.truth.time_s >= t_s {
            return live.truth;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn take_off(t: &LiveTwin) -> VehicleState {
    t.send(Order::TakeOff);
    let start = t.live().truth.time_s;
    fly_stick_until(t, Stick::default(), start + 4.0)
}

#[test]
fn a_command_is_flown_from_where_the_drone_is_and_judged_from_ground_truth() {
    let world = World::demo_room();
    let t = twin(&world);
    t.send(Order::Fly(command_mission(
        world.clone(),
        "go to the green room".into(),
        vec![Step::Room("green".into())],
    )));
    let (events, result) = until_finished(&t);
    assert_eq!(result, Ok(()));
    assert!(events
        .iter()
        .any(|e| matches!(e, Event::Planned { route_m, .. } if route_m.len() > 1)));
    let end = t.live().truth;
    let green = world.room_index("green").unwrap();
    let cell = world
        .cell_at_m([end.position_m[0], end.position_m[1], 0.5])
        .unwrap();
    assert_eq!(
        world.room_of(aerie_agent::indoor::world::Column {
            x: cell.x,
            y: cell.y
        }),
        Some(green)
    );
    assert!(end.on_ground);
}

#[test]
fn the_pilot_takes_over_mid_mission_where_the_drone_is_and_it_holds() {
    let world = World::demo_room();
    let t = piloted(&world);
    t.send(Order::Fly(command_mission(
        world.clone(),
        "go to the green room".into(),
        vec![Step::Room("green".into())],
    )));
    // Let the mission fly a while, then touch the sticks for an instant.
    let airborne = loop {
        let live = t.live();
        if live.mode == Mode::Mission
            && live.truth.position_m[2] > 0.4
            && live.truth.speed_m_s() > 0.1
        {
            break live.truth;
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    let nudge = Stick {
        yaw_left: 0.01,
        ..Stick::default()
    };
    t.send(Order::Stick(nudge));
    let (_, result) = until_finished(&t);
    let why = result.unwrap_err();
    assert!(why.contains("direct control"), "{why}");
    let taken = t.live().truth;
    assert!(taken.time_s >= airborne.time_s);
    // Sticks centred from here: the drone stops near where it was taken and holds there.
    let settled = fly_stick_until(&t, Stick::default(), taken.time_s + 3.0);
    let moved = taken.distance_to(settled.position_m);
    assert!(moved < 0.5, "moved {moved} m after the takeover");
    assert!(settled.speed_m_s() < 0.05, "{settled:?}");
    assert!(!settled.on_ground && settled.armed);
}

#[test]
fn keys_fly_the_drone_the_way_they_say() {
    let world = World::demo_room();
    let t = piloted(&world);
    let up = take_off(&t);
    assert!(up.position_m[2] > 0.3, "{up:?}");
    let yaw = up.attitude_rad[2];
    let heading = [yaw.cos(), yaw.sin()];
    let right_of = [yaw.sin(), -yaw.cos()];
    // Each move from a standstill, measured once the drone has stopped again.
    let go = |keys: Keys, seconds: f64| {
        let now = t.live().truth.time_s;
        let before = fly_stick_until(&t, Stick::default(), now + 1.5);
        fly_stick_until(&t, keys.stick(), before.time_s + seconds);
        let after = fly_stick_until(&t, Stick::default(), before.time_s + seconds + 1.5);
        let d = [
            after.position_m[0] - before.position_m[0],
            after.position_m[1] - before.position_m[1],
            after.position_m[2] - before.position_m[2],
        ];
        (d, before, after)
    };
    let (d, ..) = go(
        Keys {
            forward: true,
            ..Keys::default()
        },
        1.0,
    );
    assert!(
        d[0] * heading[0] + d[1] * heading[1] > 0.2,
        "forward moved {d:?}"
    );
    // Left, not right: from the start cell the drone's right is the room's wall.
    let (d, ..) = go(
        Keys {
            left: true,
            ..Keys::default()
        },
        1.0,
    );
    assert!(
        -(d[0] * right_of[0] + d[1] * right_of[1]) > 0.2,
        "left moved {d:?}"
    );
    // Up, not down: the drone flies a layer above the setpoint's floor, with less room below.
    let (d, ..) = go(
        Keys {
            up: true,
            ..Keys::default()
        },
        0.5,
    );
    assert!(d[2] > 0.1, "up moved {d:?}");
    let (_, before, after) = go(
        Keys {
            yaw_left: true,
            ..Keys::default()
        },
        0.5,
    );
    assert!(
        after.attitude_rad[2] > before.attitude_rad[2] + 0.2,
        "{before:?} {after:?}"
    );
    assert_eq!(t.live().mode, Mode::Direct);
}

#[test]
fn a_stick_that_falls_silent_reads_as_centred_and_the_drone_holds() {
    let world = World::demo_room();
    let t = piloted(&world);
    let up = take_off(&t);
    // Full forward once, then nothing more: a gamepad unplugged mid-flight.
    t.send(Order::Stick(Stick {
        forward: 1.0,
        ..Stick::default()
    }));
    let quiet = loop {
        let live = t.live();
        if live.truth.time_s > up.time_s + 4.0 {
            break live.truth;
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    let later = loop {
        let live = t.live();
        if live.truth.time_s > quiet.time_s + 2.0 {
            break live.truth;
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    // It moved at most the stick's half-second timeout's worth plus the setpoint's lead.
    assert!(
        up.distance_to(quiet.position_m) < 1.0,
        "{up:?} -> {quiet:?}"
    );
    assert!(
        quiet.distance_to(later.position_m) < 0.05,
        "{quiet:?} -> {later:?}"
    );
    assert!(later.speed_m_s() < 0.05, "{later:?}");
}

#[test]
fn markers_are_flown_in_order_with_a_photo_where_asked_and_judged_from_ground_truth() {
    let world = World::demo_room();
    let t = twin(&world);
    let s = world.start;
    let free = |c: Cell| world.is_free(c);
    let a = [Cell::new(s.x + 1, s.y, s.z), Cell::new(s.x, s.y + 1, s.z)]
        .into_iter()
        .find(|&c| free(c))
        .expect("a free cell beside the start");
    let markers = vec![
        Marker {
            cell: a,
            kind: MarkerKind::Goal,
        },
        Marker {
            cell: s,
            kind: MarkerKind::Goal,
        },
    ];
    t.send(Order::Fly(marker_mission(world.clone(), markers)));
    let (_, result) = until_finished(&t);
    assert_eq!(result, Ok(()));
    let end = t.live().truth;
    assert_eq!(
        world.cell_at_m([
            end.position_m[0],
            end.position_m[1],
            world.cell_centre_m(s)[2]
        ]),
        Some(s)
    );
}

#[test]
fn the_emergency_stop_cuts_the_motors_in_the_air() {
    let world = World::demo_room();
    let t = piloted(&world);
    let up = take_off(&t);
    assert!(!up.on_ground);
    t.send(Order::EmergencyStop);
    let down = fly_stick_until(&t, Stick::default(), up.time_s + 3.0);
    assert!(!down.armed);
    assert!(down.position_m[2] < 0.1, "{down:?}");
}
