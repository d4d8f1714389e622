//! The city as the live twin flies it: one region of an OSM extract built once (its map, its
//! 3D scene, its buildings' footprints), and missions planned in it from wherever the drone
//! is when they start, by the same street planner, executive and judge as `aerie fly --osm`:
//! - a grounded formula (the desktop app grounds the command itself first, to show the
//!   reading and ask when it is ambiguous);
//! - waypoint pins placed by hand, flown as virtual landmarks: each pin becomes a point
//!   landmark of the region's map for that mission, so the planner, the trace judge and the
//!   visit distance treat it exactly as a named place.

use super::twin::{Flying, Mission};
use crate::flight::airframe::CAMERA_DRONE_CRUISE_M_S;
use crate::scene::city::{self, city_pins, CachePolicy, CityError, CityScene, CitySource};
use crate::verbs::fly::Truth;
use crate::verbs::fly_city::{
    conclude, plan_mission, vehicle_plan, CityFlyError, CityFlyRequest, CityTask, Flown,
};
use aerie_agent::flying::executive::{Executive, ExecutiveConfig};
use aerie_agent::geom::{self, P2};
use aerie_agent::ltl::{self, Formula};
use aerie_agent::outdoor::map::{CityMap, Geometry, Landmark, OsmKind, Region};
use aerie_agent::outdoor::planner::streets::{footprints, Footprint, StreetConfig, StreetPlanner};
use aerie_agent::outdoor::planner::Scene;
use aerie_agent::text::atom_name;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The region's half side when none is given: a few blocks each way of the take-off point.
pub const DEFAULT_HALF_SIZE_M: f64 = 400.0;

/// A pin this close to the region's edge is refused: the street grid needs room around it.
const EDGE_MARGIN_M: f64 = 10.0;

/// One region of a city, ready to draw, to fly in and to plan over.
pub struct CityPlace {
    pub osm: PathBuf,
    pub region: Region,
    /// The region's map (its ENU frame is the scene's).
    pub city: CityMap,
    pub scene: Arc<CityScene>,
    pub footprints: Vec<Footprint>,
    pub street: StreetConfig,
    /// The street grid over the region's landmarks, built once: each mission over them
    /// plans on a copy (one with waypoint pins builds its own).
    planner: StreetPlanner,
    /// Where the drone stands at the start, ENU metres.
    pub start_en: P2,
}

impl CityPlace {
    /// Reads `osm`, builds (or takes from the cache) the scene of `region` (default: a square
    /// of [`DEFAULT_HALF_SIZE_M`] around `from`), and checks that `from` is open ground.
    pub fn load(
        osm: &Path,
        from: [f64; 2],
        region: Option<Region>,
        street: StreetConfig,
        cache: &CachePolicy,
        progress: &indicatif::ProgressBar,
    ) -> Result<Self, CityFlyError> {
        let region = region.unwrap_or_else(|| Region::square(from, DEFAULT_HALF_SIZE_M));
        let source = CitySource::read(osm)?;
        let city_map = source.city_map(Some(region))?;
        let (scene, _) = city::load_or_build(osm, Some(region), cache, progress)?;
        if scene.origin_lat_lon != city_map.frame.origin_lat_lon {
            return Err(CityFlyError::City(CityError::BadCache {
                path: osm.to_path_buf(),
                why: "the scene and the map disagree on the region's origin".into(),
            }));
        }
        let footprints = footprints(&city_map);
        let planner = StreetPlanner::new(Scene::from_city(&city_map), &footprints, street)?;
        let place = Self {
            osm: osm.to_path_buf(),
            region,
            planner,
            footprints,
            start_en: city_map.frame.to_en(from),
            city: city_map,
            scene: Arc::new(scene),
            street,
        };
        place
            .check_open(place.start_en)
            .map_err(|why| CityFlyError::Grounding {
                command: format!("--from {},{}", from[0], from[1]),
                why,
            })?;
        Ok(place)
    }

    /// `[lat, lon]` of an ENU point.
    pub fn lat_lon(&self, en: P2) -> [f64; 2] {
        let [lat, lon, _] = self.city.frame.to_wgs84([en[0], en[1], 0.0]);
        [lat, lon]
    }

    /// Whether a pin (or the take-off point) may go at `en`: inside the region, clear of its
    /// edge, and not inside a building's footprint.
    pub fn check_open(&self, en: P2) -> Result<(), String> {
        let [[x0, y0], [x1, y1]] = self.city.bounds_en;
        let m = EDGE_MARGIN_M;
        if en[0] < x0 + m || en[0] > x1 - m || en[1] < y0 + m || en[1] > y1 - m {
            return Err(format!(
                "({:.0}, {:.0}) m is outside the region (east {x0:.0}..{x1:.0}, north \
                 {y0:.0}..{y1:.0} m, less {m:.0} m at the edge)",
                en[0], en[1]
            ));
        }
        if let Some(b) = self
            .footprints
            .iter()
            .position(|f| f.rings.iter().any(|r| geom::point_in_ring(en, r)))
        {
            let what = self.city.buildings[b]
                .name
                .clone()
                .unwrap_or_else(|| format!("building {}", self.city.buildings[b].osm_id));
            return Err(format!(
                "({:.0}, {:.0}) m is inside the footprint of {what}; put it in a street or a \
                 square",
                en[0], en[1]
            ));
        }
        Ok(())
    }

    /// Every landmark of the region as a plain pin (no task tints): what the app draws and
    /// the onboard camera sees.
    pub fn plain_pins(&self) -> Vec<city::LandmarkPin> {
        city_pins(&self.city, &Default::default())
    }

    /// The names waypoint pins take for a mission: "waypoint N", or "aerie waypoint N" where
    /// the map has a landmark of that name already.
    fn waypoint_name(&self, i: usize) -> String {
        let plain = format!("waypoint {i}");
        let taken = self
            .city
            .landmarks
            .iter()
            .any(|l| atom_name(&l.name) == atom_name(&plain));
        if taken {
            format!("aerie waypoint {i}")
        } else {
            plain
        }
    }
}

/// A mission flying a grounded formula over the place's landmarks; with `photograph` (a
/// vehicle with a camera) it turns to each landmark it visits and photographs it, as
/// `aerie fly --osm` does.
pub fn formula_mission(
    place: Arc<CityPlace>,
    what: String,
    formula: Formula,
    photograph: bool,
) -> Mission {
    Mission {
        what: what.clone(),
        fly: Box::new(move |vehicle| fly(&place, &what, formula, Vec::new(), photograph, vehicle)),
    }
}

/// A mission through waypoint pins (ENU metres), in order: the formula `F (p1 & F (p2 & ...))`
/// over the pins as point landmarks. Refused (nothing flies) when a pin is not open ground.
pub fn pin_mission(place: Arc<CityPlace>, pins: Vec<P2>) -> Result<Mission, String> {
    if pins.is_empty() {
        return Err("no pins to fly".into());
    }
    for (i, p) in pins.iter().enumerate() {
        place
            .check_open(*p)
            .map_err(|why| format!("pin {}: {why}", i + 1))?;
    }
    let landmarks: Vec<Landmark> = pins
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let name = place.waypoint_name(i + 1);
            Landmark {
                tags: BTreeMap::from([
                    ("name".to_string(), name.clone()),
                    ("aerie".to_string(), "waypoint".to_string()),
                ]),
                name,
                kind: OsmKind::Node,
                osm_id: -(i as i64 + 1),
                geometry: Geometry::Point(place.lat_lon(*p)),
            }
        })
        .collect();
    let atoms: Vec<String> = landmarks.iter().map(|l| l.name.replace(' ', "_")).collect();
    let text = sequence_text(&atoms);
    let formula = ltl::parse(&text).map_err(|e| format!("{text}: {e}"))?;
    let what = match pins.len() {
        1 => "1 pin".to_string(),
        n => format!("{n} pins"),
    };
    Ok(Mission {
        what: what.clone(),
        fly: Box::new(move |vehicle| fly(&place, &what, formula, landmarks, false, vehicle)),
    })
}

/// `F ( a & F ( b & F ( c ) ) )`, the corpus's sequence, in its spacing.
fn sequence_text(atoms: &[String]) -> String {
    match atoms {
        [] => String::new(),
        [last] => format!("F ( {last} )"),
        [first, rest @ ..] => format!("F ( {first} & {} )", sequence_text(rest)),
    }
}

/// Plans from where the drone is, flies it, and judges it from the track (ground truth, or
/// the telemetry over MAVLink).
fn fly(
    place: &CityPlace,
    what: &str,
    formula: Formula,
    waypoints: Vec<Landmark>,
    photograph: bool,
    vehicle: &mut Flying<'_>,
) -> Result<(), String> {
    let now = vehicle.truth_state();
    let planner = waypoints.is_empty().then(|| place.planner.clone());
    let mut city = place.city.clone();
    city.landmarks.extend(waypoints);
    let req = CityFlyRequest {
        osm: place.osm.clone(),
        region: Some(place.region),
        from: place.lat_lon([now.position_m[0], now.position_m[1]]),
        task: CityTask::Formula(formula.to_string()),
        street: place.street,
        seed: 0,
        cache: CachePolicy::Off,
        progress: false,
    };
    let mission = plan_mission(
        &req,
        city,
        formula,
        Some(what.to_string()),
        place.region,
        planner,
    )
    .map_err(|e| e.to_string())?;
    let (plan, photo_targets) = vehicle_plan(
        &mission.planner,
        &mission.plan,
        place.street.cruise_alt_m,
        photograph,
    );
    vehicle.announce(&plan);
    let executive = Executive::new(ExecutiveConfig::outdoor(CAMERA_DRONE_CRUISE_M_S))
        .with_origin(mission.city.frame);
    let outcome = executive.execute(&plan, place.street.cruise_alt_m, vehicle, &mut |_| {});
    let (name, truth) = vehicle.truth();
    let flown = Flown {
        truth: match truth {
            Truth::Twin => "twin",
            Truth::Telemetry => "telemetry",
        },
        vehicle: name,
        states: vehicle.track().to_vec(),
        collisions: vehicle.collisions_since(now.time_s),
        outcome,
        photo_targets,
        photographing: photograph,
        // The app's camera draws every landmark as a plain pin, without the task's tints the
        // judge would look for: photos are kept and shown, not judged.
        judge_pins: false,
        buildings: place.scene.buildings.len(),
        physics_steps: 0,
    };
    conclude(&req, mission, flown).summary.result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sequence_of_pins_is_the_corpus_sequence() {
        let atoms = ["a", "b", "c"].map(String::from);
        assert_eq!(sequence_text(&atoms), "F ( a & F ( b & F ( c ) ) )");
        assert_eq!(sequence_text(&atoms[..1]), "F ( a )");
        let parsed = ltl::parse(&sequence_text(&atoms)).expect("parses");
        assert_eq!(parsed.atoms().len(), 3);
    }
}
