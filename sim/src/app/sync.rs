//! Traffic with the live twin each frame: its latest state onto the drone model, its events
//! into the panels (the plan as a 3D path, photos, notes), each flight's `result:` line on
//! stdout (as `aerie fly` prints it), and the pilot's sticks and buttons back to it. Also the
//! bench: frames counted over a fixed span while a command flies.

use super::scene::Handles;
use super::state::{say, Ui};
use super::{BenchRun, Twin};
use crate::flight::controller::BodyState;
use crate::live::input::{PilotButton, PilotInput};
use crate::live::{Event, Mode, Order};
use bevy::prelude::*;
use rapier3d::glamx::{DQuat, DVec3, EulerRot as DEulerRot};
use std::time::Instant;

/// The entities drawing the current plan's path.
#[derive(Resource, Default)]
pub struct Route {
    pub entities: Vec<Entity>,
    pub route_m: Vec<[f64; 3]>,
}

pub fn pull_twin(world: &mut World) {
    let (live, events) = {
        let twin = world.resource::<Twin>().0.lock().expect("the twin");
        (twin.live(), twin.events())
    };
    let handles = world.resource::<Handles>().clone();
    let s = &live.truth;
    let [roll, pitch, yaw] = s.attitude_rad;
    let body = BodyState {
        position_m: DVec3::from_array(s.position_m),
        velocity_m_s: DVec3::from_array(s.velocity_m_s),
        attitude: DQuat::from_euler(DEulerRot::ZYX, yaw, pitch, roll),
        angular_velocity_rad_s: DVec3::ZERO,
    };
    (handles.place)(world, &handles.entities, &body);
    for event in events {
        match event {
            Event::Planned { route_m, .. } => draw_route(world, &handles, route_m),
            Event::Photo { image, at_m } => {
                let handle = world
                    .resource_mut::<Assets<Image>>()
                    .add(super::widgets::to_bevy_image(&image));
                let mut ui = world.resource_mut::<Ui>();
                ui.photos.push((handle, at_m));
                ui.log(format!("photo at {at_m:.2?} m"));
            }
            Event::Finished { what, result } => {
                let line = match &result {
                    Ok(()) => "result: success".to_string(),
                    Err(why) => format!("result: failure: {why}"),
                };
                say(&format!("flight: {what}"));
                say(&line);
                let mut ui = world.resource_mut::<Ui>();
                ui.log(format!("{what}: {line}"));
                ui.last_result = Some(line);
            }
            Event::Note(text) => {
                eprintln!("note: {text}");
                world.resource_mut::<Ui>().log(text);
            }
        }
    }
    let mut ui = world.resource_mut::<Ui>();
    // From Enter to the drone moving: the first frame of the mission with the drone on its way.
    if let Some(at) = ui.submitted_at {
        if live.mode == Mode::Mission && live.truth.speed_m_s() > 0.02 {
            let ms = at.elapsed().as_secs_f64() * 1e3;
            say(&format!("moving: {ms:.0} ms after the command"));
            ui.latencies_ms.push(ms);
            ui.submitted_at = None;
        }
    }
    ui.live = Some(live);
}

fn draw_route(world: &mut World, handles: &Handles, route_m: Vec<[f64; 3]>) {
    let old = std::mem::take(&mut world.resource_mut::<Route>().entities);
    for e in old {
        world.despawn(e);
    }
    let mut entities = Vec::new();
    let v = |p: [f64; 3]| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    let (line, corner) = (0.015 * handles.scale, 0.04 * handles.scale);
    for pair in route_m.windows(2) {
        let (a, b) = (v(pair[0]), v(pair[1]));
        let len = a.distance(b);
        if len < 1e-3 {
            continue;
        }
        let rotation = Quat::from_rotation_arc(Vec3::X, (b - a) / len);
        entities.push(
            world
                .spawn((
                    Mesh3d(handles.cube.clone()),
                    MeshMaterial3d(handles.route.clone()),
                    Transform::from_translation((a + b) / 2.0)
                        .with_rotation(rotation)
                        .with_scale(Vec3::new(len, line, line)),
                    ChildOf(handles.entities.root),
                ))
                .id(),
        );
    }
    for p in route_m.iter().skip(1) {
        entities.push(
            world
                .spawn((
                    Mesh3d(handles.cube.clone()),
                    MeshMaterial3d(handles.route.clone()),
                    Transform::from_translation(v(*p)).with_scale(Vec3::splat(corner)),
                    ChildOf(handles.entities.root),
                ))
                .id(),
        );
    }
    let mut route = world.resource_mut::<Route>();
    route.entities = entities;
    route.route_m = route_m;
}

pub fn send_pilot(pilot: Res<PilotInput>, twin: Res<Twin>) {
    let twin = twin.0.lock().expect("the twin");
    twin.send(Order::Stick(pilot.stick));
    for b in &pilot.buttons {
        twin.send(match b {
            PilotButton::Arm => Order::Arm,
            PilotButton::Disarm => Order::Disarm,
            PilotButton::TakeOff => Order::TakeOff,
            PilotButton::Land => Order::Land,
        });
    }
}

/// `aerie bench app`'s run: frames over a fixed span after a warm-up, then close.
#[derive(Resource)]
pub struct Bench {
    pub run: BenchRun,
    started: Option<Instant>,
    measuring: Option<(Instant, u64)>,
    frames: u64,
}

impl Bench {
    pub fn new(run: BenchRun) -> Self {
        Self {
            run,
            started: None,
            measuring: None,
            frames: 0,
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub fn bench_frames(
    bench: Option<ResMut<Bench>>,
    twin: Res<Twin>,
    room: Option<Res<super::Room>>,
    reader: Option<Res<super::Reader>>,
    city: Option<Res<super::City>>,
    mut ui: ResMut<Ui>,
    window: Single<&Window>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(mut bench) = bench else { return };
    bench.frames += 1;
    let now = Instant::now();
    let started = *bench.started.get_or_insert(now);
    if bench.frames == 1 {
        if let Some(command) = bench.run.command.clone() {
            let place = super::panel::PlaceRef::of(&room, &reader, &city);
            super::panel::submit(&command, place, &twin, &mut ui);
        }
    }
    let elapsed = now.duration_since(started).as_secs_f64();
    if bench.measuring.is_none() && elapsed >= bench.run.warmup_seconds {
        bench.measuring = Some((now, bench.frames));
    }
    let Some((from, f0)) = bench.measuring else {
        return;
    };
    let span = now.duration_since(from).as_secs_f64();
    if span < bench.run.seconds {
        return;
    }
    let fps = (bench.frames - f0) as f64 / span;
    let live = twin.0.lock().expect("the twin").live();
    say(&format!(
        "bench app: {}x{} ui {}: {} frames in {span:.2} s = {fps:.1} frames/s; twin real-time factor {:.3}, {} slips; mode {:?}",
        window.physical_width(),
        window.physical_height(),
        if bench.run.ui { "on" } else { "off" },
        bench.frames - f0,
        live.real_time_factor.unwrap_or(0.0),
        live.slips,
        live.mode,
    ));
    exit.write(AppExit::Success);
}

/// `--trace`: "ready" once the window has drawn, where each floor cell of the first layer is
/// on screen (over a city: points of a grid on the ground, each open or not for a pin), and
/// the drone's true state four times a second, on stdout (for tests and scripts that drive
/// the window from outside).
#[derive(Resource, Default)]
pub struct Trace {
    on: bool,
    frames: u64,
    last_s: f64,
}

impl Trace {
    pub fn new(on: bool) -> Self {
        Self {
            on,
            ..Self::default()
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub fn trace(
    mut trace: ResMut<Trace>,
    ui: Res<Ui>,
    time: Res<Time>,
    room: Option<Res<super::Room>>,
    city: Option<Res<super::City>>,
    handles: Res<Handles>,
    view: Res<super::view::ViewRect>,
    cameras: Query<(&Camera, &GlobalTransform)>,
) {
    trace.frames += 1;
    if trace.frames == 30 {
        say("ready");
        let camera = cameras.get(handles.entities.chase_camera).ok();
        if let (true, Some((camera, at)), Some(city)) = (trace.on, camera, &city) {
            super::outdoor::trace_ground(&city.place, camera, at, &view);
        }
        if let (true, Some((camera, at)), Some(room)) = (trace.on, camera, &room) {
            let w = &room.0;
            let cells = (-1..=w.size.y).flat_map(|y| (-1..=w.size.x).map(move |x| (x, y)));
            for (x, y) in cells {
                let cell = aerie_agent::indoor::world::Cell::new(x, y, 0);
                let p = w.cell_centre_m(cell);
                if let Ok(v) = camera.world_to_viewport(at, super::scene::to_bevy(p)) {
                    say(&format!("cell {cell} at pixel ({:.0}, {:.0})", v.x, v.y));
                }
            }
        }
    }
    let now = time.elapsed_secs_f64();
    if trace.on && now - trace.last_s >= 0.25 {
        trace.last_s = now;
        if let Some(live) = &ui.live {
            let s = &live.truth;
            let [x, y, z] = s.position_m;
            say(&format!(
                "state: t {:.2} at {x:.3} {y:.3} {z:.3} yaw {:.3} armed {} mode {:?}",
                s.time_s, s.attitude_rad[2], s.armed, live.mode
            ));
        }
    }
}
