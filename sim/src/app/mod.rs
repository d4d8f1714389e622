//! `aerie app`: the interactive desktop simulation (cargo feature `window`). The twin runs
//! live on its own thread (`crate::live`), stepped in real time whatever the window does; the
//! window draws its latest state each frame and sends it the pilot's orders. Three ways to
//! fly side by side, as in the thesis:
//! - language: a command box (focused at start; Enter grounds and flies, Escape hands the
//!   keys back to the drone), the reading in words, questions and refusals as choices;
//! - markers placed by hand (click the floor, drag, delete, order), flown by the same planner
//!   and executive (`agent::indoor::markers`);
//! - direct control: keys and gamepads (`crate::live::input`), and buttons.
//!
//! Modules: [`scene`] builds the room and the onboard panel's camera, [`view`] is the orbit
//! and chase camera, [`markers`] the clicks on the floor, [`panel`] the egui panels, and
//! [`sync`] the traffic with the twin (state, plans, photos, results on stdout).

mod markers;
mod panel;
mod scene;
mod sync;
mod view;

use crate::live::input::{read_pilot_input, PilotInput};
use crate::live::twin::{BuildVehicle, Telemetered};
use crate::live::{LiveConfig, LiveTwin, LiveVehicle, WallClock};
use crate::render::{LazyCamera, RenderConfig};
use crate::vehicle::OnboardCamera;
use crate::verbs::fly_mavlink::MavlinkFlyRequest;
use crate::SimVehicle;
use aerie_agent::indoor::command::CommandReader;
use aerie_agent::indoor::language::Grounder;
use aerie_agent::indoor::world::{Cell, World};
use bevy::prelude::*;
use bevy::window::{PresentMode, WindowResolution};
use bevy_egui::{EguiGlobalSettings, EguiPlugin, EguiPrimaryContextPass};
use std::sync::Mutex;

/// What flies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VehicleChoice {
    /// The digital twin, live.
    Twin,
    /// A MAVLink autopilot at this address (a real drone, or `aerie sitl`), judged from its
    /// telemetry; its local origin is the start cell's centre on the floor, as for
    /// `aerie fly --vehicle mavlink:ADDR`.
    Mavlink(String),
}

/// What `aerie app` opens.
pub struct AppOptions {
    pub world: World,
    pub vehicle: VehicleChoice,
    pub start: Cell,
    pub seed: u64,
    pub width: u32,
    pub height: u32,
    /// Run for a while, print frame figures and close (`aerie bench app`).
    pub bench: Option<BenchRun>,
    /// Print where the floor cells are on screen and the drone's state (`--trace`).
    pub trace: bool,
}

#[derive(Debug, Clone)]
pub struct BenchRun {
    /// Seconds measured, after a warm-up.
    pub seconds: f64,
    pub warmup_seconds: f64,
    /// Draw the panels (off: the scene alone, the baseline).
    pub ui: bool,
    /// A command flown during the measurement, so the twin steps a real flight.
    pub command: Option<String>,
}

/// Why no window can open here, if none can: a clear message rather than winit's panic.
pub fn display_problem() -> Option<String> {
    let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    if set("DISPLAY") || set("WAYLAND_DISPLAY") {
        return None;
    }
    Some(
        "no display: neither DISPLAY nor WAYLAND_DISPLAY is set, and `aerie app` opens a \
         window. Without one, fly headless (`aerie fly --headless ...`, `aerie bench ...`), or \
         give the app a virtual display: `xvfb-run -s \"-screen 0 1280x720x24\" aerie app`"
            .into(),
    )
}

/// The twin, shared with bevy's systems (a `Mutex` makes the channel ends `Sync`).
#[derive(Resource)]
pub(crate) struct Twin(pub Mutex<LiveTwin>);

/// The indoor command reader with the shipped grounder.
#[derive(Resource)]
pub(crate) struct Reader(pub Mutex<CommandReader>);

/// The world the app shows and flies.
#[derive(Resource, Clone)]
pub(crate) struct Room(pub World);

/// Opens the window and runs until it is closed (or the bench ends).
pub fn run(opts: AppOptions) -> Result<(), String> {
    if let Some(problem) = display_problem() {
        return Err(problem);
    }
    let grounder = Grounder::builtin().map_err(|e| format!("cannot load the grounder: {e}"))?;
    let world = opts.world.clone();
    if !world.is_free(opts.start) {
        return Err(format!(
            "the start cell {} is not free in {}",
            opts.start, world.name
        ));
    }
    let altitude = world.cell_centre_m(opts.start)[2];
    let ceiling = crate::scene::layout::ceiling_height_m(&world);
    let (w, start, seed) = (world.clone(), opts.start, opts.seed);
    let build: BuildVehicle = match opts.vehicle.clone() {
        VehicleChoice::Mavlink(address) => Box::new(move || {
            let req =
                MavlinkFlyRequest::new(w.clone(), start, String::new(), seed, address.clone());
            let v = Telemetered::connect(&address, req.config)?;
            Ok(Box::new(v) as Box<dyn LiveVehicle>)
        }),
        VehicleChoice::Twin => Box::new(move || {
            // The photo camera renders offscreen on the twin's thread, as `aerie fly` does.
            let mut camera = LazyCamera::new(w.clone(), RenderConfig::default());
            // Its renderer starts on the first photo; started here, before the twin keeps
            // time, so that the first photo of a flight does not stall it.
            let v = SimVehicle::new(&w, start, seed);
            camera
                .capture(&v.body_state())
                .map_err(|e| format!("the photo camera: {e}"))?;
            let v = v.with_camera(Box::new(camera));
            Ok(Box::new(v) as Box<dyn LiveVehicle>)
        }),
    };
    let twin = LiveTwin::start(
        build,
        Box::new(WallClock::new()),
        LiveConfig::indoor(altitude, ceiling),
    )?;

    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: match &opts.vehicle {
                VehicleChoice::Twin => format!("aerie — {} (twin)", world.name),
                VehicleChoice::Mavlink(a) => format!("aerie — {} (mavlink:{a})", world.name),
            },
            resolution: WindowResolution::new(opts.width, opts.height),
            // Frames as fast as they come: the bench measures them, and the twin is paced
            // on its own thread anyway.
            present_mode: PresentMode::AutoNoVsync,
            ..default()
        }),
        ..default()
    }));
    crate::render::lambert::add_to(&mut app);
    app.add_plugins(EguiPlugin::default());
    // The room has several cameras; the egui context goes on the main view's, by hand.
    app.world_mut()
        .resource_mut::<EguiGlobalSettings>()
        .auto_create_primary_context = false;
    scene::build(app.world_mut(), &world);
    app.insert_resource(Twin(Mutex::new(twin)))
        .insert_resource(Reader(Mutex::new(CommandReader::new(grounder))))
        .insert_resource(view::Orbit::over(&world))
        .insert_resource(Room(world))
        .insert_resource(ClearColor(Color::srgb(0.16, 0.17, 0.2)))
        .init_resource::<PilotInput>()
        .init_resource::<panel::Ui>()
        .init_resource::<markers::Markers>()
        .init_resource::<sync::Route>()
        .init_resource::<view::ViewRect>()
        .insert_resource(sync::Trace::new(opts.trace));
    if let Some(bench) = opts.bench {
        app.insert_resource(sync::Bench::new(bench));
    }
    let ui_on = |b: Option<Res<sync::Bench>>| b.is_none_or(|b| b.run.ui);
    app.add_systems(
        Update,
        (
            sync::pull_twin,
            (panel::capture_keyboard, read_pilot_input, sync::send_pilot).chain(),
            view::orbit_controls,
            view::place_cameras.after(sync::pull_twin),
            view::fit_viewport,
            markers::mouse,
            markers::draw,
            markers::fly_key,
            sync::bench_frames,
            sync::trace.after(view::place_cameras),
        ),
    )
    .add_systems(
        EguiPrimaryContextPass,
        (panel::panels.run_if(ui_on), panel::labels.run_if(ui_on)),
    );
    match app.run() {
        AppExit::Success => Ok(()),
        AppExit::Error(code) => Err(format!("the app stopped with code {code}")),
    }
}
