//! Before the flight: the formula's atoms as landmark shapes, the region of the map the flight
//! is planned over (the request's, or the square around the start and the named landmarks),
//! the mission planned over it, and the plan as the vehicle flies it.

use super::{task_names, CityFlyError, CityFlyRequest, CityTask, GroundOutdoorFn, Marked};
use crate::scene::city::{task_tint, CitySource};
use aerie_agent::flying::plan::{Frame, Plan, PlanStep};
use aerie_agent::geom::{self, P2};
use aerie_agent::ltl::avoided_atoms;
use aerie_agent::ltl::{self, Formula};
use aerie_agent::outdoor::map::{CityMap, Region};
use aerie_agent::outdoor::planner::streets::{footprints, StreetError, StreetPlan, StreetPlanner};
use aerie_agent::outdoor::planner::{NameIndex, Scene, Shape};
use std::collections::BTreeSet;

/// Around the start and the landmarks when no region is given.
pub const REGION_MARGIN_M: f64 = 150.0;

/// Each atom of a formula with the landmarks it names: (name, shape).
pub(super) type NamedShapes = [(String, Vec<(String, Shape)>)];
pub(super) type AtomShapes = Vec<(String, Vec<(String, Shape)>)>;

/// The landmarks each atom names on `map`, by the planner's name index.
pub(super) fn atom_shapes(map: &CityMap, formula: &Formula) -> Result<AtomShapes, CityFlyError> {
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

pub(super) fn shape_points(shape: &Shape) -> Vec<P2> {
    match shape {
        Shape::Point(p) => vec![*p],
        Shape::Line(pts) => pts.clone(),
        Shape::Area(rings) => rings.iter().flatten().copied().collect(),
    }
}

/// What a city mission is before anything flies: the grounded formula, the region, its map
/// and the street plan.
pub(crate) struct CityMission {
    pub(super) command: Option<String>,
    pub(super) formula: Formula,
    pub(super) region: Region,
    pub(crate) city: CityMap,
    pub(crate) planner: StreetPlanner,
    pub(crate) plan: StreetPlan,
    pub(super) avoided: BTreeSet<String>,
    pub(super) named: AtomShapes,
    pub(super) marked: Vec<Marked>,
    pub(super) start_en: P2,
}

/// Grounds (over the whole file, so a landmark outside a given region is named as outside
/// rather than as unknown), chooses the region and plans among its buildings.
pub(super) fn prepare(
    req: &CityFlyRequest,
    source: &CitySource,
    ground: GroundOutdoorFn<'_>,
) -> Result<CityMission, CityFlyError> {
    let (formula, command, region) = prepare_region(req, source, ground)?;
    let city = source.city_map(Some(region))?;
    plan_mission(req, city, formula, command, region, None)
}

/// The task's formula (grounded over the whole file), its command, and the region.
pub(super) fn prepare_region(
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

/// The region: the request's, with every named landmark inside it; or the square around the
/// start and the named landmarks plus a margin.
pub(super) fn choose_region(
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
