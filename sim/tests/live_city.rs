//! The live twin over a city, driven as the desktop app drives it, headless on a clock that
//! never sleeps: a grounded formula and waypoint pins flown from wherever the drone is,
//! planned by the street planner and judged from ground truth (the trace of landmark visits,
//! the avoided footprints, the buildings touched, the touchdown), and pins refused where
//! they cannot be.

use aerie_agent::ltl;
use aerie_agent::outdoor::map::Region;
use aerie_agent::outdoor::planner::streets::StreetConfig;
use aerie_sim::flight::airframe::Airframe;
use aerie_sim::live::city::{formula_mission, pin_mission, CityPlace};
use aerie_sim::live::{Event, LiveConfig, LiveTwin, LiveVehicle, Order, VirtualClock};
use aerie_sim::scene::city::CachePolicy;
use aerie_sim::SimVehicle;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

/// The casino square of Monte Carlo, open ground (the demo's planning start).
const FROM: [f64; 2] = [43.7393, 7.4279];

fn monaco() -> Arc<CityPlace> {
    static PLACE: OnceLock<Arc<CityPlace>> = OnceLock::new();
    PLACE
        .get_or_init(|| {
            let osm = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/maps/monaco.osm.pbf");
            let place = CityPlace::load(
                osm.as_ref(),
                FROM,
                Some(Region::square(FROM, 250.0)),
                StreetConfig::default(),
                &CachePolicy::Off,
                &indicatif::ProgressBar::hidden(),
            )
            .expect("the Monaco region loads");
            Arc::new(place)
        })
        .clone()
}

fn twin(place: &Arc<CityPlace>) -> LiveTwin {
    let p = place.clone();
    LiveTwin::start(
        Box::new(move || {
            let v = SimVehicle::in_city(&p.scene, p.start_en, &Airframe::camera_drone(), 3);
            Ok(Box::new(v) as Box<dyn LiveVehicle>)
        }),
        Box::new(VirtualClock::default()),
        LiveConfig::outdoor(place.street.cruise_alt_m),
    )
    .unwrap()
}

/// The route announced and the result of the next mission.
fn flown(t: &LiveTwin) -> (Vec<[f64; 3]>, Result<(), String>) {
    let mut route = Vec::new();
    loop {
        match t.next_event(Duration::from_secs(300)).expect("it finishes") {
            Event::Planned { route_m, .. } => route = route_m,
            Event::Finished { result, .. } => return (route, result),
            _ => {}
        }
    }
}

#[test]
fn a_formula_is_flown_over_the_city_and_judged_from_ground_truth() {
    let place = monaco();
    let t = twin(&place);
    let formula = ltl::parse("F ( Café_de_Paris )").unwrap();
    t.send(Order::Fly(formula_mission(
        place.clone(),
        "go to the cafe de paris".into(),
        formula,
        false,
    )));
    let (route, result) = flown(&t);
    assert_eq!(result, Ok(()), "route {route:.1?}");
    assert!(route.len() >= 2, "{route:?}");
    let end = t.live().truth;
    assert!(end.on_ground, "{end:?}");
    let start = place.start_en;
    let moved =
        ((end.position_m[0] - start[0]).powi(2) + (end.position_m[1] - start[1]).powi(2)).sqrt();
    assert!(moved > 10.0, "it landed {moved:.1} m from the start");
}

#[test]
fn pins_are_flown_in_order_as_virtual_landmarks_and_refused_inside_a_building() {
    let place = monaco();
    let [e, n] = place.start_en;
    // Two open points near the start: the first of a ring around it that the place accepts.
    let open: Vec<[f64; 2]> = (0..16)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 16.0;
            [e + 45.0 * a.cos(), n + 45.0 * a.sin()]
        })
        .filter(|p| place.check_open(*p).is_ok())
        .collect();
    assert!(
        open.len() >= 2,
        "open ground around the casino square: {open:?}"
    );
    let pins = vec![open[0], open[open.len() / 2]];

    // A pin inside a building is refused, naming it, and nothing is flown: the first
    // footprint near the start whose vertex mean lies inside it.
    let centroid = |r: &Vec<[f64; 2]>| {
        let s = r
            .iter()
            .fold([0.0, 0.0], |acc, p| [acc[0] + p[0], acc[1] + p[1]]);
        [s[0] / r.len() as f64, s[1] / r.len() as f64]
    };
    let inside = place
        .footprints
        .iter()
        .flat_map(|f| f.rings.iter())
        .map(|r| (centroid(r), r))
        .find(|(c, r)| {
            aerie_agent::geom::point_in_ring(*c, r) && aerie_agent::geom::dist(*c, [e, n]) < 150.0
        })
        .map(|(c, _)| c)
        .expect("a building near the casino square");
    let err = pin_mission(place.clone(), vec![pins[0], inside])
        .err()
        .unwrap();
    assert!(
        err.starts_with("pin 2:") && err.contains("footprint"),
        "{err}"
    );
    let outside = [e + 10_000.0, n];
    let err = pin_mission(place.clone(), vec![outside]).err().unwrap();
    assert!(err.contains("outside the region"), "{err}");
    assert!(pin_mission(place.clone(), Vec::new()).is_err());

    let t = twin(&place);
    t.send(Order::Fly(
        pin_mission(place.clone(), pins.clone()).unwrap(),
    ));
    let (route, result) = flown(&t);
    assert_eq!(result, Ok(()), "route {route:.1?}");
    // The route passes by each pin in order, within the visit distance.
    let visit = place.street.visit_distance_m;
    let near = |p: [f64; 2]| {
        route
            .iter()
            .position(|q| ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt() <= visit)
    };
    let (a, b) = (near(pins[0]), near(pins[1]));
    assert!(
        matches!((a, b), (Some(a), Some(b)) if a <= b),
        "{a:?} {b:?} {route:.1?}"
    );
}
