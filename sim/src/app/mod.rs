//! `aerie app`: the interactive desktop simulation (cargo feature `window`). The twin runs
//! live on its own thread (`crate::live`), stepped in real time whatever the window does; the
//! window draws its latest state each frame and sends it the pilot's orders. Three ways to
//! fly side by side, as in the thesis:
//! - language: a command box (focused at start; Enter grounds and flies, Escape hands the
//!   keys back to the drone), the reading in words, questions and refusals as choices;
//! - markers placed by hand (click the floor, drag, delete, order), flown by the same planner
//!   and executive (`agent::indoor::markers`); over a city, waypoint pins on the ground,
//!   flown by the street planner as virtual landmarks (`crate::live::city`);
//! - direct control: keys and gamepads (`crate::live::input`), and buttons.
//!
//! Both worlds: the indoor room, or one region of an OSM city (`--osm`), whose commands are
//! grounded by the outdoor language side with each expression's candidates shown.
//!
//! Modules: [`scene`] builds the room or the city and the onboard panel's camera, [`view`] is
//! the orbit and chase camera, [`markers`] the clicks on the room's floor, [`pins`] those on
//! the city's ground, [`panel`] the egui panels ([`outdoor`] its city parts), and [`sync`] the
//! traffic with the twin (state, plans, photos, results on stdout).

mod markers;
mod outdoor;
mod panel;
mod pins;
mod pointing;
mod scene;
mod state;
mod sync;
mod view;
mod widgets;

use crate::flight::airframe::Airframe;
use crate::flight::camera::OnboardCamera;
use crate::live::city::CityPlace;
use crate::live::input::{read_pilot_input, PilotInput};
use crate::live::twin::{BuildVehicle, Telemetered};
use crate::live::{Clock, LiveConfig, LiveTwin, LiveVehicle, ScaledClock, WallClock};
use crate::render::{LazyCamera, RenderConfig};
use crate::verbs::fly_mavlink::MavlinkFlyRequest;
use crate::SimVehicle;
use aerie_agent::indoor::command::CommandReader;
use aerie_agent::indoor::language::Grounder;
use aerie_agent::indoor::world::{Cell, World};
use bevy::prelude::*;
use bevy::window::{PresentMode, WindowResolution};
use bevy_egui::{EguiGlobalSettings, EguiPlugin, EguiPrimaryContextPass};
use std::sync::{Arc, Mutex};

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

/// Where the app flies.
pub enum PlaceChoice {
    /// An indoor room, from a start cell.
    Room { world: Box<World>, start: Cell },
    /// One region of an OSM city, built (`CityPlace::load`), from its take-off point.
    City(Arc<CityPlace>),
}

/// What `aerie app` opens.
pub struct AppOptions {
    pub place: PlaceChoice,
    pub vehicle: VehicleChoice,
    pub seed: u64,
    /// A command waiting in the command box at the start (a scenario's).
    pub command: Option<String>,
    /// Twin seconds per wall second (1: real time), for demonstrations and tests.
    pub speed: f64,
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

/// The room the app shows and flies (indoors only).
#[derive(Resource, Clone)]
pub(crate) struct Room(pub World);

/// The city region the app shows and flies (outdoors only), with its language side: the
/// models and the region's landmark index, built once.
#[derive(Resource)]
pub(crate) struct City {
    pub place: Arc<CityPlace>,
    pub reader: Mutex<outdoor::CityReader>,
    /// Each landmark's name and where to label it (ENU metres).
    pub labels: Vec<(String, [f64; 2])>,
    /// The landmarks by name, for formulas typed as they are.
    pub names: aerie_agent::outdoor::planner::NameIndex,
}

/// Opens the window and runs until it is closed (or the bench ends).
pub fn run(opts: AppOptions) -> Result<(), String> {
    if let Some(problem) = display_problem() {
        return Err(problem);
    }
    let clock: Box<dyn Clock> = if opts.speed == 1.0 {
        Box::new(WallClock::new())
    } else {
        Box::new(ScaledClock::new(opts.speed))
    };
    let seed = opts.seed;
    let (build, config, title): (BuildVehicle, LiveConfig, String) = match &opts.place {
        PlaceChoice::Room { world, start } => {
            if !world.is_free(*start) {
                return Err(format!(
                    "the start cell {start} is not free in {}",
                    world.name
                ));
            }
            let altitude = world.cell_centre_m(*start)[2];
            let ceiling = crate::model::layout::ceiling_height_m(world);
            (
                room_vehicle((**world).clone(), *start, seed, &opts.vehicle),
                LiveConfig::indoor(altitude, ceiling),
                world.name.clone(),
            )
        }
        PlaceChoice::City(place) => (
            city_vehicle(place.clone(), seed, &opts.vehicle),
            LiveConfig::outdoor(place.street.cruise_alt_m),
            format!(
                "{} (\u{a9} OpenStreetMap contributors)",
                place
                    .osm
                    .file_name()
                    .map_or("city".into(), |f| f.to_string_lossy())
            ),
        ),
    };
    let twin = LiveTwin::start(build, clock, config)?;

    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: match &opts.vehicle {
                VehicleChoice::Twin => format!("aerie — {title} (twin)"),
                VehicleChoice::Mavlink(a) => format!("aerie — {title} (mavlink:{a})"),
            },
            resolution: WindowResolution::new(opts.width, opts.height),
            // Frames as fast as they come: the bench measures them, and the twin is paced
            // on its own thread anyway.
            present_mode: PresentMode::AutoNoVsync,
            ..default()
        }),
        ..default()
    }));
    crate::scene::lambert::add_to(&mut app);
    app.add_plugins(EguiPlugin::default());
    // The room has several cameras; the egui context goes on the main view's, by hand.
    app.world_mut()
        .resource_mut::<EguiGlobalSettings>()
        .auto_create_primary_context = false;
    match opts.place {
        PlaceChoice::Room { world, .. } => {
            let grounder =
                Grounder::builtin().map_err(|e| format!("cannot load the grounder: {e}"))?;
            scene::build_room(app.world_mut(), &world);
            app.insert_resource(Reader(Mutex::new(CommandReader::new(grounder))))
                .insert_resource(view::Orbit::over(&world))
                .insert_resource(Room(*world));
        }
        PlaceChoice::City(place) => {
            let reader = outdoor::CityReader::load(&place)?;
            scene::build_city(app.world_mut(), &place);
            let (labels, names) = outdoor::landmarks(&place);
            app.insert_resource(view::Orbit::over_city(&place))
                .insert_resource(City {
                    labels,
                    names,
                    place,
                    reader: Mutex::new(reader),
                });
        }
    }
    app.insert_resource(Twin(Mutex::new(twin)))
        .insert_resource(ClearColor(Color::srgb(0.16, 0.17, 0.2)))
        .init_resource::<PilotInput>()
        .insert_resource(state::Ui::with_command(opts.command.unwrap_or_default()))
        .init_resource::<markers::Markers>()
        .init_resource::<pins::Pins>()
        .init_resource::<sync::Route>()
        .init_resource::<view::ViewRect>()
        .insert_resource(sync::Trace::new(opts.trace));
    if let Some(bench) = opts.bench {
        app.insert_resource(sync::Bench::new(bench));
    }
    let ui_on = |b: Option<Res<sync::Bench>>| b.is_none_or(|b| b.run.ui);
    let indoors = resource_exists::<Room>;
    let outdoors = resource_exists::<City>;
    app.add_systems(
        Update,
        (
            sync::pull_twin,
            (panel::capture_keyboard, read_pilot_input, sync::send_pilot).chain(),
            view::orbit_controls,
            view::place_cameras.after(sync::pull_twin),
            view::fit_viewport,
            scene::pace_onboard,
            (markers::mouse, markers::draw, markers::fly_key).run_if(indoors),
            (pins::mouse, pins::draw, pins::fly_key).run_if(outdoors),
            sync::bench_frames,
            sync::trace.after(view::place_cameras),
        ),
    )
    .add_systems(
        EguiPrimaryContextPass,
        (
            panel::panels.run_if(ui_on),
            panel::labels.run_if(ui_on).run_if(indoors),
            outdoor::labels.run_if(ui_on).run_if(outdoors),
        ),
    );
    match app.run() {
        AppExit::Success => Ok(()),
        AppExit::Error(code) => Err(format!("the app stopped with code {code}")),
    }
}

/// The vehicle that flies the room: the twin with its photo camera, or a MAVLink autopilot.
fn room_vehicle(world: World, start: Cell, seed: u64, choice: &VehicleChoice) -> BuildVehicle {
    match choice.clone() {
        VehicleChoice::Mavlink(address) => Box::new(move || {
            let req =
                MavlinkFlyRequest::new(world.clone(), start, String::new(), seed, address.clone());
            let v = Telemetered::connect(&address, req.config)?;
            Ok(Box::new(v) as Box<dyn LiveVehicle>)
        }),
        VehicleChoice::Twin => Box::new(move || {
            // The photo camera renders offscreen on the twin's thread, as `aerie fly` does.
            let mut camera = LazyCamera::new(world.clone(), RenderConfig::default());
            // Its renderer starts on the first photo; started here, before the twin keeps
            // time, so that the first photo of a flight does not stall it.
            let v = SimVehicle::new(&world, start, seed);
            camera
                .capture(&v.body_state())
                .map_err(|e| format!("the photo camera: {e}"))?;
            let v = v.with_camera(Box::new(camera));
            Ok(Box::new(v) as Box<dyn LiveVehicle>)
        }),
    }
}

/// The vehicle that flies the city: the camera drone among the buildings (every one a
/// collider) with its forward camera, or a MAVLink autopilot whose local origin is the
/// take-off point and whose geofence is the region up to the city ceiling, as for
/// `aerie fly --osm --vehicle mavlink:ADDR`.
fn city_vehicle(place: Arc<CityPlace>, seed: u64, choice: &VehicleChoice) -> BuildVehicle {
    match choice.clone() {
        VehicleChoice::Mavlink(address) => Box::new(move || {
            let config = crate::verbs::fly_city::city_mavlink_config(&place.city, place.start_en);
            let v = Telemetered::connect(&address, config)?;
            Ok(Box::new(v) as Box<dyn LiveVehicle>)
        }),
        VehicleChoice::Twin => Box::new(move || {
            let mut camera = crate::render::CityCamera::new(
                place.scene.clone(),
                place.plain_pins(),
                RenderConfig::default(),
            );
            let v = SimVehicle::in_city(
                &place.scene,
                place.start_en,
                &Airframe::camera_drone(),
                seed,
            );
            camera
                .capture(&v.body_state())
                .map_err(|e| format!("the photo camera: {e}"))?;
            Ok(Box::new(v.with_camera(Box::new(camera))) as Box<dyn LiveVehicle>)
        }),
    }
}
