//! `aerie fly --osm` as a library call: ground a command (or take a formula), choose the
//! region, build the city twin, plan among its buildings, fly the plan with the agent's
//! executive, and judge the flight from ground truth alone:
//! - the flown trajectory, read as a trace of landmark propositions (within the visit
//!   distance of a landmark the formula names), satisfies the grounded formula, by the agent's
//!   independent trace checker;
//! - no footprint the formula avoids is ever entered (the planner's reading of "avoid");
//! - the drone never touched a building, and it ended on the ground.
//!
//! Here the request and the flight in the twin; `region` prepares the mission (atoms as
//! shapes, the region, the plan), `judge` judges the flown trace, `summary` holds what a flight
//! leaves behind, `output` writes it, and `mavlink` flies the same mission over MAVLink.

mod judge;
mod mavlink;
mod output;
mod region;
mod summary;

use crate::flight::airframe::{Airframe, CAMERA_DRONE_CRUISE_M_S};
use crate::flight::camera::OnboardCamera;
use crate::render::CityCamera;
use crate::scene::city::{
    self, city_pins, CachePolicy, CityError, CityScene, CitySource, LandmarkPin,
};
use crate::vehicle::SimVehicle;
use aerie_agent::flying::executive::{Execution, Executive, ExecutiveConfig, ExecutiveError};
use aerie_agent::flying::vehicle::VehicleState;
use aerie_agent::ltl::Formula;
use aerie_agent::outdoor::map::{CityMap, Region};
use aerie_agent::outdoor::planner::streets::{StreetConfig, StreetError};
use aerie_agent::outdoor::planner::Shape;
pub(crate) use judge::{collisions_of, conclude};
pub use mavlink::{city_mavlink_config, fly_city_mavlink, MavlinkPhotos};
pub use output::{flown_geojson, write_outputs};
use region::prepare;
pub(crate) use region::{aim_point, plan_mission, vehicle_plan};
pub use region::{region_for, REGION_MARGIN_M};
use std::collections::BTreeSet;
use std::path::PathBuf;
pub use summary::{result_text, CityCollision, CityFlight, CityPhoto, CityRow, CitySummary, Visit};

/// What to fly: a command in plain language, or a formula over landmark atoms.
#[derive(Debug, Clone, PartialEq)]
pub enum CityTask {
    Command(String),
    Formula(String),
}

/// Turns a command into a formula over the landmarks of a map, or says why it cannot.
pub type GroundOutdoorFn<'a> = &'a dyn Fn(&str, &CityMap) -> Result<Formula, String>;

/// Makes the onboard camera for a built scene (the forward camera that photographs
/// landmarks), given the pins that mark the landmarks in it.
pub type CameraFn<'a> = &'a dyn Fn(&CityScene, &[LandmarkPin]) -> Box<dyn OnboardCamera>;

/// A landmark the flight is about, as the scene marks it.
#[derive(Debug, Clone, PartialEq)]
pub struct Marked {
    pub atom: String,
    pub name: String,
    pub shape: Shape,
    /// Whether the formula avoids it.
    pub avoided: bool,
    /// Its pin's tint, distinct per landmark, by which a photo shows it.
    pub tint: [u8; 3],
}

/// A photo shows its landmark when the landmark's tint covers at least this share of it (a
/// beacon's 1 m pole seen from the visit distance covers about 0.05, a tinted building far
/// more; nothing else in the city has the tints).
pub const PHOTO_MIN_TINT_SHARE: f64 = 0.005;

/// The city's onboard camera for `aerie fly --osm`: the forward camera over the scene with
/// its pins.
pub fn forward_camera(scene: &CityScene, pins: &[LandmarkPin]) -> Box<dyn OnboardCamera> {
    Box::new(CityCamera::new(
        std::sync::Arc::new(scene.clone()),
        pins.to_vec(),
        crate::render::RenderConfig::default(),
    ))
}

/// The pins of a city flight: a task pin for each landmark the formula names (in its own
/// tint), a plain marker for every other landmark of the map (see
/// [`city::pins::city_pins`]).
pub fn pins(city: &CityMap, marked: &[Marked]) -> Vec<LandmarkPin> {
    city_pins(city, &task_names(marked))
}

/// The names of the landmarks a flight is about.
pub fn task_names(marked: &[Marked]) -> BTreeSet<String> {
    marked.iter().map(|m| m.name.clone()).collect()
}

pub struct CityFlyRequest {
    pub osm: PathBuf,
    /// `None`: the start and every landmark the formula names, plus [`REGION_MARGIN_M`].
    pub region: Option<Region>,
    /// `[lat, lon]`.
    pub from: [f64; 2],
    pub task: CityTask,
    pub street: StreetConfig,
    pub seed: u64,
    pub cache: CachePolicy,
    /// Shows a progress bar while the scene is built (not when it comes from the cache).
    pub progress: bool,
}

/// Bad input: nothing was flown.
#[derive(Debug, thiserror::Error)]
pub enum CityFlyError {
    #[error(transparent)]
    City(#[from] CityError),
    #[error("cannot ground {command:?}: {why}")]
    Grounding { command: String, why: String },
    #[error("the formula {text:?} does not parse: {why}")]
    Formula { text: String, why: String },
    #[error(
        "{} outside the region (center {center:?}, half-size {half_size_m} m); \
         --half-size {needed_m:.0} would hold it",
        .names.join(", ")
    )]
    OutsideRegion {
        names: Vec<String>,
        center: [f64; 2],
        half_size_m: f64,
        needed_m: f64,
    },
    #[error(transparent)]
    Unknown(#[from] aerie_agent::outdoor::planner::UnknownLandmark),
    #[error(
        "the start {from:?} is inside a building footprint (or walled in); nothing was flown. \
         The nearest open ground is {nearest:.6?}, {distance_m:.0} m away: --from {},{}",
        nearest[0], nearest[1]
    )]
    StartInBuilding {
        from: [f64; 2],
        nearest: [f64; 2],
        distance_m: f64,
    },
    #[error(transparent)]
    Plan(#[from] StreetError),
}

/// What flew and what it recorded, for [`conclude`].
pub(crate) struct Flown {
    /// `"twin"` (ground truth) or `"telemetry"` (a MAVLink vehicle's own reports).
    pub(crate) truth: &'static str,
    pub(crate) vehicle: String,
    pub(crate) states: Vec<VehicleState>,
    pub(crate) collisions: Vec<CityCollision>,
    pub(crate) outcome: Result<Execution, ExecutiveError>,
    pub(crate) photo_targets: Vec<(String, String)>,
    pub(crate) photographing: bool,
    /// Whether each photo must show its landmark's pin.
    pub(crate) judge_pins: bool,
    pub(crate) buildings: usize,
    pub(crate) physics_steps: u64,
}

/// Grounds, plans and flies `req` in the city twin. Bad input is an error and nothing flies;
/// a flight that fails is a `CityFlight` whose summary says why.
pub fn fly_city(
    req: &CityFlyRequest,
    ground: GroundOutdoorFn<'_>,
    camera: Option<CameraFn<'_>>,
) -> Result<CityFlight, CityFlyError> {
    let source = CitySource::read(&req.osm)?;
    let m = prepare(req, &source, ground)?;
    let bar = if req.progress {
        indicatif::ProgressBar::new(0).with_style(
            indicatif::ProgressStyle::with_template(
                "building the city {bar:40} {pos}/{len} buildings",
            )
            .expect("a valid template"),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    let (scene, _) = city::load_or_build(&req.osm, Some(m.region), &req.cache, &bar)?;
    let pins = pins(&m.city, &m.marked);
    let camera = camera.map(|make| make(&scene, &pins));
    let photographing = camera.is_some();
    let (vehicle_plan, photo_targets) =
        vehicle_plan(&m.planner, &m.plan, req.street.cruise_alt_m, photographing);
    let mut vehicle = SimVehicle::in_city(&scene, m.start_en, &Airframe::camera_drone(), req.seed);
    if let Some(c) = camera {
        vehicle = vehicle.with_camera(c);
    }
    let executive =
        Executive::new(ExecutiveConfig::outdoor(CAMERA_DRONE_CRUISE_M_S)).with_origin(m.city.frame);
    let outcome = executive.execute(
        &vehicle_plan,
        req.street.cruise_alt_m,
        &mut vehicle,
        &mut |_| {},
    );
    let collisions = collisions_of(&vehicle, f64::NEG_INFINITY);
    let flown = Flown {
        truth: "twin",
        vehicle: "twin".into(),
        states: vehicle.truth_track().to_vec(),
        collisions,
        outcome,
        photo_targets,
        photographing,
        judge_pins: true,
        buildings: scene.buildings.len(),
        physics_steps: vehicle.physics().steps(),
    };
    let mut flight = conclude(req, m, flown);
    flight.scene = Some(scene);
    flight.pins = pins;
    Ok(flight)
}
