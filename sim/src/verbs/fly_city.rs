//! `aerie fly --osm` as a library call: ground a command (or take a formula), choose the
//! region, build the city twin, plan among its buildings, fly the plan with the agent's
//! executive, and judge the flight from ground truth alone:
//! - the flown trajectory, read as a trace of landmark propositions (within the visit
//!   distance of a landmark the formula names), satisfies the grounded formula, by the agent's
//!   independent trace checker;
//! - no footprint the formula avoids is ever entered (the planner's reading of "avoid");
//! - the drone never touched a building, and it ended on the ground.

use crate::flight::airframe::{Airframe, CAMERA_DRONE_CRUISE_M_S};
use crate::render::CityCamera;
use crate::scene::city::{
    self, city_pins, task_tint, tint_share, CachePolicy, CityError, CityScene, CitySource,
    LandmarkPin,
};
use crate::vehicle::{OnboardCamera, SimVehicle};
use aerie_agent::flying::executive::{Execution, Executive, ExecutiveConfig, ExecutiveError, StepReport};
use aerie_agent::geom::{self, P2};
use aerie_agent::ltl::{self, trace, Formula};
use aerie_agent::outdoor::map::{CityMap, Region};
use aerie_agent::outdoor::planner::streets::{
    footprints, shape_distance, StreetConfig, StreetError, StreetPlan, StreetPlanner,
};
use aerie_agent::outdoor::planner::{NameIndex, Scene, Shape};
use aerie_agent::ltl::avoided_atoms;
use aerie_agent::flying::plan::{Frame, Plan, PlanStep};
use aerie_agent::flying::vehicle::{Image, VehicleError, VehicleState};
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::PathBuf;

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

/// Around the start and the landmarks when no region is given.
pub const REGION_MARGIN_M: f64 = 150.0;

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

#[derive(Debug, Clone, Serialize)]
pub struct CityCollision {
    pub t: f64,
    pub position_m: [f64; 3],
    pub speed_m_s: f64,
    pub what: String,
}

/// The twin's touches of a building from `since_s` on, from ground truth.
pub(crate) fn collisions_of(vehicle: &SimVehicle, since_s: f64) -> Vec<CityCollision> {
    vehicle
        .collisions()
        .iter()
        .filter(|c| c.time_s >= since_s)
        .map(|c| CityCollision {
            t: c.time_s,
            position_m: c.position_m,
            speed_m_s: c.speed_m_s,
            what: vehicle.hazard_name(c.hazard).to_string(),
        })
        .collect()
}

#[derive(Debug, Clone, Serialize)]
pub struct Visit {
    pub atom: String,
    pub landmark: String,
    /// When the trajectory first came within the visit distance.
    pub t: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct CityPhoto {
    pub atom: String,
    pub landmark: String,
    pub position_m: [f64; 3],
    pub heading_deg: f64,
    /// The share of the photo in the landmark's tint, from its pixels.
    pub tint_share: f64,
    pub shows_landmark: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct CitySummary {
    pub osm: PathBuf,
    pub command: Option<String>,
    /// What the judge read: `"twin"` (the twin's ground truth) or `"telemetry"`.
    pub truth: &'static str,
    /// `"twin"` or `"mavlink:ADDR"`.
    pub vehicle: String,
    /// The grounded formula.
    pub formula: String,
    /// What the planner read ("avoid" as "never on the way").
    pub planned_formula: String,
    pub region_center: [f64; 2],
    pub region_half_size_m: f64,
    pub start_lat_lon: [f64; 2],
    pub street: StreetConfig,
    pub buildings: usize,
    pub planned_length_m: f64,
    /// The plan's waypoints, `[lat, lon, alt_m]`.
    pub planned_waypoints: Vec<[f64; 3]>,
    pub steps: Vec<StepReport>,
    pub photos: Vec<CityPhoto>,
    /// Judged on the flown trajectory (ground truth), by the agent's trace checker.
    pub formula_satisfied: bool,
    pub collisions: Vec<CityCollision>,
    pub landmarks_visited: Vec<Visit>,
    /// Footprints the formula avoids that the trajectory entered.
    pub avoided_entered: Vec<String>,
    pub distance_m: f64,
    pub flight_time_s: f64,
    pub max_altitude_m: f64,
    pub physics_steps: u64,
    #[serde(serialize_with = "crate::verbs::fly_city::result_text")]
    pub result: Result<(), String>,
}

pub fn result_text<S: serde::Serializer>(r: &Result<(), String>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&match r {
        Ok(()) => "success".to_string(),
        Err(why) => format!("failure: {why}"),
    })
}

impl CitySummary {
    pub fn result_line(&self) -> String {
        match &self.result {
            Ok(()) => "result: success".into(),
            Err(why) => format!("result: failure: {why}"),
        }
    }
}

/// One row of ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CityRow {
    pub t: f64,
    pub lat: f64,
    pub lon: f64,
    pub alt_m: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

pub struct CityFlight {
    pub summary: CitySummary,
    pub trajectory: Vec<CityRow>,
    pub photos: Vec<Image>,
    /// The map of the region (for `map.png` and `flown.geojson`).
    pub city: CityMap,
    pub plan: StreetPlan,
    pub marked: Vec<Marked>,
    /// The city twin it flew in (`None` over MAVLink), and the pins drawn in it.
    pub scene: Option<CityScene>,
    pub pins: Vec<LandmarkPin>,
}

/// Each atom of a formula with the landmarks it names: (name, shape).
type NamedShapes = [(String, Vec<(String, Shape)>)];
type AtomShapes = Vec<(String, Vec<(String, Shape)>)>;

/// The landmarks each atom names on `map`, by the planner's name index.
fn atom_shapes(map: &CityMap, formula: &Formula) -> Result<AtomShapes, CityFlyError> {
    let scene = Scene::from_city(map);
    let names = NameIndex::new(&scene);
    formula
        .atoms()
        .into_iter()
        .map(|atom| {
            let found = names.resolve(&atom)?;
            let shapes = found
                .iter()
                .map(|&i| {
                    (
                        scene.landmarks[i].name.clone(),
                        scene.landmarks[i].shape.clone(),
                    )
                })
                .collect();
            Ok((atom, shapes))
        })
        .collect()
}

fn shape_points(shape: &Shape) -> Vec<P2> {
    match shape {
        Shape::Point(p) => vec![*p],
        Shape::Line(pts) => pts.clone(),
        Shape::Area(rings) => rings.iter().flatten().copied().collect(),
    }
}

/// What a city mission is before anything flies: the grounded formula, the region, its map
/// and the street plan.
pub(crate) struct CityMission {
    command: Option<String>,
    formula: Formula,
    region: Region,
    pub(crate) city: CityMap,
    pub(crate) planner: StreetPlanner,
    pub(crate) plan: StreetPlan,
    avoided: BTreeSet<String>,
    named: AtomShapes,
    marked: Vec<Marked>,
    start_en: P2,
}

/// Grounds (over the whole file, so a landmark outside a given region is named as outside
/// rather than as unknown), chooses the region and plans among its buildings.
fn prepare(
    req: &CityFlyRequest,
    source: &CitySource,
    ground: GroundOutdoorFn<'_>,
) -> Result<CityMission, CityFlyError> {
    let (formula, command, region) = prepare_region(req, source, ground)?;
    let city = source.city_map(Some(region))?;
    plan_mission(req, city, formula, command, region, None)
}

/// The task's formula (grounded over the whole file), its command, and the region.
fn prepare_region(
    req: &CityFlyRequest,
    source: &CitySource,
    ground: GroundOutdoorFn<'_>,
) -> Result<(Formula, Option<String>, Region), CityFlyError> {
    let whole = source.city_map(None)?;
    let (formula, command) = match &req.task {
        CityTask::Command(c) => (
            ground(c, &whole).map_err(|why| CityFlyError::Grounding {
                command: c.clone(),
                why,
            })?,
            Some(c.clone()),
        ),
        CityTask::Formula(f) => (
            ltl::parse(f).map_err(|e| CityFlyError::Formula {
                text: f.clone(),
                why: e.to_string(),
            })?,
            None,
        ),
    };
    let region = choose_region(req, &whole, &atom_shapes(&whole, &formula)?)?;
    Ok((formula, command, region))
}

/// Plans a grounded formula over the map of a region already built, from `req.from`: the
/// second half of [`prepare`], and all of it for the desktop app, which builds its region
/// once and plans each mission in it from wherever the drone is (with the street grid of
/// `city` built once too, as `planner`, when it has one).
pub(crate) fn plan_mission(
    req: &CityFlyRequest,
    city: CityMap,
    formula: Formula,
    command: Option<String>,
    region: Region,
    planner: Option<StreetPlanner>,
) -> Result<CityMission, CityFlyError> {
    let start_en = city.frame.to_en(req.from);
    let mut planner = match planner {
        Some(p) => p,
        None => StreetPlanner::new(Scene::from_city(&city), &footprints(&city), req.street)?,
    };
    let plan = planner.plan(&formula, start_en).map_err(|e| match e {
        StreetError::StartBlocked {
            nearest,
            distance_m,
            ..
        } => {
            let [lat, lon, _] = city.frame.to_wgs84([nearest[0], nearest[1], 0.0]);
            CityFlyError::StartInBuilding {
                from: req.from,
                nearest: [(lat * 1e6).round() / 1e6, (lon * 1e6).round() / 1e6],
                distance_m,
            }
        }
        other => other.into(),
    })?;
    let avoided = avoided_atoms(&plan.plan.planned);
    let named = atom_shapes(&city, &formula)?;
    let mut marked: Vec<Marked> = named
        .iter()
        .flat_map(|(atom, shapes)| {
            shapes.iter().map(|(name, shape)| Marked {
                atom: atom.clone(),
                name: name.clone(),
                shape: shape.clone(),
                avoided: avoided.contains(atom),
                tint: [0; 3],
            })
        })
        .collect();
    let task = task_names(&marked);
    for m in marked.iter_mut() {
        m.tint = task_tint(&task, &m.name).expect("a marked landmark is in the task");
    }
    Ok(CityMission {
        command,
        formula,
        region,
        city,
        planner,
        plan,
        avoided,
        named,
        marked,
        start_en,
    })
}

/// The region `req` would fly in: its own, or (with none given) the square around the start
/// and the landmarks its task names plus [`REGION_MARGIN_M`], grounding a command over the
/// whole extract first. For the desktop app, which builds one region before anything flies.
pub fn region_for(
    req: &CityFlyRequest,
    ground: GroundOutdoorFn<'_>,
) -> Result<Region, CityFlyError> {
    Ok(prepare_region(req, &CitySource::read(&req.osm)?, ground)?.2)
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

/// As [`fly_city`], flown over MAVLink at `address` (a real drone, or `aerie sitl --osm` on
/// the same extract and take-off point): the autopilot's local origin is the take-off point,
/// the geofence the region up to [`crate::sitl::px4::CITY_CEILING_M`], and the judge reads
/// the telemetry (`truth: "telemetry"`; a collision is not observable that way, so none is
/// counted). Photos go the MAVLink way (MAV_CMD_IMAGE_START_CAPTURE, the image fetched from
/// its URI), judged by their pins or kept, as `photos` says.
pub fn fly_city_mavlink(
    req: &CityFlyRequest,
    ground: GroundOutdoorFn<'_>,
    address: &str,
    photos: MavlinkPhotos,
) -> Result<CityFlight, CityFlyError> {
    use aerie_agent::flying::mavlink::MavlinkVehicle;
    let source = CitySource::read(&req.osm)?;
    let m = prepare(req, &source, ground)?;
    let photographing = photos != MavlinkPhotos::None;
    let (vehicle_plan, photo_targets) =
        vehicle_plan(&m.planner, &m.plan, req.street.cruise_alt_m, photographing);
    let config = city_mavlink_config(&m.city, m.start_en);
    let mut states: Vec<VehicleState> = Vec::new();
    let outcome = (|| -> Result<Execution, ExecutiveError> {
        let mut vehicle = MavlinkVehicle::connect(address, config)
            .map_err(|e| ExecutiveError::Vehicle(VehicleError::Link(e.to_string())))?;
        let first = crate::verbs::fly_mavlink::first_state(&mut vehicle)
            .map_err(ExecutiveError::Vehicle)?;
        states.push(first);
        let executive = Executive::new(ExecutiveConfig::outdoor(CAMERA_DRONE_CRUISE_M_S))
            .with_origin(m.city.frame);
        let mut record = |s: &VehicleState| {
            if states.last().is_none_or(|l| l.time_s != s.time_s) {
                states.push(*s);
            }
        };
        executive.execute(
            &vehicle_plan,
            req.street.cruise_alt_m,
            &mut vehicle,
            &mut record,
        )
    })();
    let buildings = m.city.buildings.len();
    let flown = Flown {
        truth: "telemetry",
        vehicle: format!("mavlink:{address}"),
        states,
        collisions: Vec::new(),
        outcome,
        photo_targets,
        photographing,
        judge_pins: photos == MavlinkPhotos::Judged,
        buildings,
        physics_steps: 0,
    };
    Ok(conclude(req, m, flown))
}

/// A MAVLink autopilot over a city: its local origin is the take-off point `start_en`, its
/// geofence the region up to [`crate::sitl::px4::CITY_CEILING_M`], and waypoints are passed as
/// the camera drone passes them.
pub fn city_mavlink_config(city: &CityMap, start_en: P2) -> aerie_agent::flying::mavlink::MavlinkConfig {
    use aerie_agent::flying::mavlink::{Geofence, MavlinkConfig, PlanFrame};
    let [lo, hi] = city.bounds_en;
    MavlinkConfig {
        frame: PlanFrame {
            local_origin_in_plan_m: [start_en[0], start_en[1], 0.0],
        },
        geofence: Some(Geofence {
            min_m: [lo[0], lo[1], 0.0],
            max_m: hi,
            ceiling_m: crate::sitl::px4::CITY_CEILING_M,
        }),
        waypoint_pass_m: Airframe::camera_drone().waypoint_pass_m,
        ..MavlinkConfig::default()
    }
}

/// What a city flight over MAVLink does about photos.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MavlinkPhotos {
    /// Photograph each landmark and judge each photo by its landmark's pin: for `aerie sitl
    /// --osm --mark ...`, which draws the task's pins in the same tints.
    Judged,
    /// Photograph and keep them, unjudged: a real drone's photos show no pins.
    Kept,
    None,
}

/// Judges a flight from what it recorded and fills the summary.
pub(crate) fn conclude(req: &CityFlyRequest, m: CityMission, flown: Flown) -> CityFlight {
    let CityMission {
        command,
        formula,
        region,
        city,
        plan,
        avoided,
        named,
        marked,
        ..
    } = m;
    let truth = flown.states;
    let trajectory: Vec<CityRow> = truth.iter().map(|s| row(&city, s)).collect();
    let (execution, flight_error) = match flown.outcome {
        Ok(e) => (Some(e), None),
        Err(ExecutiveError::Vehicle(VehicleError::Collision(why))) => {
            (None, Some(format!("collision: {why}")))
        }
        Err(ExecutiveError::Vehicle(e)) => (None, Some(aerie_agent::flying::executive::stop_reason(&e))),
        Err(e) => (None, Some(e.to_string())),
    };
    let judged = judge(
        &formula,
        &named,
        &avoided,
        &truth,
        req.street.visit_distance_m,
    );
    let mut summary = CitySummary {
        osm: req.osm.clone(),
        command,
        truth: flown.truth,
        vehicle: flown.vehicle,
        formula: formula.to_string(),
        planned_formula: plan.plan.planned.to_string(),
        region_center: region.center,
        region_half_size_m: region.half_size_m,
        start_lat_lon: req.from,
        street: req.street,
        buildings: flown.buildings,
        planned_length_m: plan.plan.length_m,
        planned_waypoints: plan
            .plan
            .waypoints_en
            .iter()
            .map(|p| {
                let [lat, lon, _] = city.frame.to_wgs84([p[0], p[1], 0.0]);
                [lat, lon, req.street.cruise_alt_m]
            })
            .collect(),
        steps: execution
            .as_ref()
            .map(|e| e.steps.clone())
            .unwrap_or_default(),
        photos: Vec::new(),
        formula_satisfied: judged.satisfied,
        collisions: flown.collisions,
        landmarks_visited: judged.visits,
        avoided_entered: judged.avoided_entered,
        distance_m: truth
            .windows(2)
            .map(|w| {
                let [a, b] = [w[0].position_m, w[1].position_m];
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
            })
            .sum(),
        flight_time_s: match (truth.first(), truth.last()) {
            (Some(a), Some(b)) => b.time_s - a.time_s,
            _ => 0.0,
        },
        max_altitude_m: truth.iter().map(|s| s.position_m[2]).fold(0.0, f64::max),
        physics_steps: flown.physics_steps,
        result: Ok(()),
    };
    let mut photos = Vec::new();
    if let Some(e) = &execution {
        for (p, (atom, landmark)) in e.photos.iter().zip(&flown.photo_targets) {
            let at = truth_at(&truth, p.state.time_s);
            let tint = marked.iter().find(|m| &m.name == landmark).map(|m| m.tint);
            let share = tint.map_or(0.0, |t| tint_share(&p.image, t));
            summary.photos.push(CityPhoto {
                atom: atom.clone(),
                landmark: landmark.clone(),
                position_m: at.position_m,
                heading_deg: at.attitude_rad[2].to_degrees(),
                tint_share: share,
                shows_landmark: share >= PHOTO_MIN_TINT_SHARE,
            });
            photos.push(p.image.clone());
        }
    }
    summary.result = verdict(
        &summary,
        execution.as_ref(),
        flight_error,
        flown.photographing,
        flown.judge_pins,
        flown.photo_targets.len(),
    );
    CityFlight {
        summary,
        trajectory,
        photos,
        city,
        plan,
        marked,
        scene: None,
        pins: Vec::new(),
    }
}

/// The region: the request's, with every named landmark inside it; or the square around the
/// start and the named landmarks plus a margin.
fn choose_region(
    req: &CityFlyRequest,
    whole: &CityMap,
    named: &NamedShapes,
) -> Result<Region, CityFlyError> {
    let start = whole.frame.to_en(req.from);
    let points: Vec<P2> = std::iter::once(start)
        .chain(
            named
                .iter()
                .flat_map(|(_, shapes)| shapes.iter().flat_map(|(_, s)| shape_points(s))),
        )
        .collect();
    match req.region {
        Some(r) => {
            let c = whole.frame.to_en(r.center);
            let outside: Vec<String> = named
                .iter()
                .flat_map(|(_, shapes)| shapes)
                .filter(|(_, s)| {
                    shape_points(s).iter().any(|p| {
                        (p[0] - c[0]).abs() > r.half_size_m || (p[1] - c[1]).abs() > r.half_size_m
                    })
                })
                .map(|(name, _)| name.clone())
                .collect();
            if outside.is_empty() {
                return Ok(r);
            }
            let needed_m = points
                .iter()
                .map(|p| (p[0] - c[0]).abs().max((p[1] - c[1]).abs()))
                .fold(0.0, f64::max)
                + 20.0;
            Err(CityFlyError::OutsideRegion {
                names: outside,
                center: r.center,
                half_size_m: r.half_size_m,
                needed_m: needed_m.ceil(),
            })
        }
        None => {
            let [lo, hi] = geom::bbox(points).expect("the start is a point");
            let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
            let half = (hi[0] - lo[0]).max(hi[1] - lo[1]) / 2.0 + REGION_MARGIN_M;
            let [lat, lon, _] = whole.frame.to_wgs84([centre[0], centre[1], 0.0]);
            Ok(Region::square([lat, lon], half))
        }
    }
}

/// The plan the vehicle flies: up at the start, then each corner at the cruise altitude;
/// at each landmark's visit, with a camera, it turns to face the landmark and photographs
/// it. Returns the plan and, for each photo, the atom and landmark it is of.
pub(crate) fn vehicle_plan(
    planner: &StreetPlanner,
    plan: &StreetPlan,
    cruise_alt_m: f64,
    photographing: bool,
) -> (Plan, Vec<(String, String)>) {
    let visits = plan.visits();
    let mut steps = Vec::new();
    let mut targets = Vec::new();
    for (i, p) in plan.plan.waypoints_en.iter().enumerate().skip(1) {
        steps.push(PlanStep::GoTo {
            position: [p[0], p[1], cruise_alt_m],
        });
        for (atom, landmark, _) in visits.iter().filter(|v| v.2 == i) {
            let l = &planner.planner.scene.landmarks[*landmark];
            let aim = aim_point(&l.shape);
            let heading = (aim[1] - p[1]).atan2(aim[0] - p[0]).to_degrees();
            if photographing {
                steps.push(PlanStep::Face {
                    heading_deg: heading,
                });
                steps.push(PlanStep::TakePhoto);
                targets.push((atom.clone(), l.name.clone()));
            }
        }
    }
    (
        Plan {
            frame: Frame::LocalEnu,
            steps,
        },
        targets,
    )
}

/// Where to aim the camera at a landmark: a point itself; an area's centroid (the mean of its
/// vertices). Not the nearest part: the forward camera looks 10 to 38 degrees down at most,
/// so from the cruise altitude the ground of a footprint within about 40 m is under its view,
/// and what stands at the nearest edge is often another building.
pub(crate) fn aim_point(shape: &Shape) -> P2 {
    let pts = shape_points(shape);
    let n = pts.len().max(1) as f64;
    [
        pts.iter().map(|q| q[0]).sum::<f64>() / n,
        pts.iter().map(|q| q[1]).sum::<f64>() / n,
    ]
}

struct Judged {
    satisfied: bool,
    visits: Vec<Visit>,
    avoided_entered: Vec<String>,
}

/// The ground-truth verdict on the formula: the trajectory read as a trace of the atoms whose
/// landmarks it is within the visit distance of (consecutive equal steps merged: the
/// formulas the language side writes have no `X`, so the trace checker reads them the same
/// without the stutter), and the avoided footprints entered.
fn judge(
    formula: &Formula,
    named: &NamedShapes,
    avoided: &BTreeSet<String>,
    truth: &[VehicleState],
    visit_m: f64,
) -> Judged {
    let mut trace: Vec<trace::Step> = Vec::new();
    let mut visits: Vec<Visit> = Vec::new();
    let mut avoided_entered: Vec<String> = Vec::new();
    for s in truth {
        let p = [s.position_m[0], s.position_m[1]];
        let mut step = trace::Step::new();
        for (atom, shapes) in named {
            if let Some((name, _)) = shapes
                .iter()
                .find(|(_, sh)| shape_distance(p, sh) <= visit_m)
            {
                step.insert(atom.clone());
                if !avoided.contains(atom) && !visits.iter().any(|v| &v.atom == atom) {
                    visits.push(Visit {
                        atom: atom.clone(),
                        landmark: name.clone(),
                        t: s.time_s,
                    });
                }
            }
            if avoided.contains(atom) {
                for (name, sh) in shapes {
                    let inside = match sh {
                        Shape::Area(_) => shape_distance(p, sh) == 0.0,
                        // A point or a line has no footprint: passing over it is entering.
                        _ => shape_distance(p, sh) <= 2.5,
                    };
                    if inside && !avoided_entered.contains(name) {
                        avoided_entered.push(name.clone());
                    }
                }
            }
        }
        if trace.last() != Some(&step) {
            trace.push(step);
        }
    }
    let satisfied = !trace.is_empty() && trace::satisfies(formula, &trace);
    Judged {
        satisfied,
        visits,
        avoided_entered,
    }
}

fn verdict(
    s: &CitySummary,
    execution: Option<&Execution>,
    flight_error: Option<String>,
    photographing: bool,
    judge_pins: bool,
    photos_planned: usize,
) -> Result<(), String> {
    if let Some(c) = s.collisions.first() {
        return Err(format!(
            "collision with {} at {:.1?} m ({:.1} m/s, t = {:.2} s)",
            c.what, c.position_m, c.speed_m_s, c.t
        ));
    }
    if let Some(why) = flight_error {
        return Err(why);
    }
    let e = execution.expect("a flight without an error has an execution");
    if let Some(f) = &e.failure {
        return Err(format!(
            "{} {:?} at t = {:.2} s, at {:.1?}",
            f.what, f.status, f.ended_s, f.position_m
        ));
    }
    if !s.avoided_entered.is_empty() {
        return Err(format!(
            "entered {}, which the command avoids",
            s.avoided_entered.join(", ")
        ));
    }
    if !s.formula_satisfied {
        return Err(format!(
            "the flown trajectory does not satisfy {}",
            s.formula
        ));
    }
    if !e.final_state.on_ground {
        return Err(format!(
            "did not touch down: still in the air at {:.1?}",
            e.final_state.position_m
        ));
    }
    if photographing && s.photos.len() != photos_planned {
        return Err(format!(
            "took {} photo(s), the plan has {photos_planned}",
            s.photos.len()
        ));
    }
    let unseen = s.photos.iter().enumerate().find(|(_, p)| !p.shows_landmark);
    if let (true, Some((i, p))) = (judge_pins, unseen) {
        return Err(format!(
            "photo {i} does not show {} (its tint covers {:.4} of it, under {PHOTO_MIN_TINT_SHARE})",
            p.landmark, p.tint_share
        ));
    }
    Ok(())
}

fn truth_at(truth: &[VehicleState], time_s: f64) -> VehicleState {
    let after = truth.partition_point(|s| s.time_s <= time_s + 1e-9);
    truth[after.saturating_sub(1)]
}

fn row(city: &CityMap, s: &VehicleState) -> CityRow {
    let [x, y, z] = s.position_m;
    let [lat, lon, _] = city.frame.to_wgs84([x, y, 0.0]);
    let [roll, pitch, yaw] = s.attitude_rad;
    CityRow {
        t: s.time_s,
        lat,
        lon,
        alt_m: z,
        x_m: x,
        y_m: y,
        z_m: z,
        roll,
        pitch,
        yaw,
    }
}

/// `flown.geojson`: the flown LineString, the planned one and the landmarks the formula
/// names, in `[lon, lat]` as GeoJSON wants.
pub fn flown_geojson(flight: &CityFlight) -> serde_json::Value {
    let city = &flight.city;
    let line = |pts: Vec<[f64; 2]>| serde_json::json!({"type": "LineString", "coordinates": pts});
    let flown: Vec<[f64; 2]> = flight
        .trajectory
        .iter()
        .step_by(10)
        .map(|r| [r.lon, r.lat])
        .collect();
    let planned: Vec<[f64; 2]> = flight
        .summary
        .planned_waypoints
        .iter()
        .map(|w| [w[1], w[0]])
        .collect();
    let mut features = vec![
        serde_json::json!({"type": "Feature", "geometry": line(flown),
            "properties": {"role": "flown", "result": flight.summary.result_line()}}),
        serde_json::json!({"type": "Feature", "geometry": line(planned),
            "properties": {"role": "planned", "formula": flight.summary.formula}}),
    ];
    for m in &flight.marked {
        if let Some(l) = city.landmarks.iter().find(|l| l.name == m.name) {
            let mut f = aerie_agent::outdoor::map::export::landmark_feature(l);
            f["properties"]["role"] = serde_json::json!(if m.avoided { "avoided" } else { "goal" });
            f["properties"]["atom"] = serde_json::json!(m.atom);
            features.push(f);
        }
    }
    serde_json::json!({"type": "FeatureCollection", "features": features,
        "attribution": aerie_agent::outdoor::picture::ATTRIBUTION})
}
