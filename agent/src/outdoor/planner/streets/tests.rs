use super::*;
use crate::ltl;
use crate::ltl::trace;
use crate::outdoor::planner::SceneLandmark;

fn square(c: P2, half: f64) -> Vec<P2> {
    vec![
        [c[0] - half, c[1] - half],
        [c[0] + half, c[1] - half],
        [c[0] + half, c[1] + half],
        [c[0] - half, c[1] + half],
    ]
}

fn tower(ring: Vec<P2>, height_m: f64) -> Footprint {
    Footprint {
        rings: vec![ring],
        min_height_m: 0.0,
        height_m,
    }
}

fn landmark(name: &str, shape: Shape) -> SceneLandmark {
    SceneLandmark {
        name: name.into(),
        alias: None,
        shape,
    }
}

/// Points along the waypoints every half metre.
fn flown(waypoints: &[P2]) -> Vec<P2> {
    let mut out = vec![waypoints[0]];
    for w in waypoints.windows(2) {
        let n = (geom::dist(w[0], w[1]) / 0.5).ceil().max(1.0) as usize;
        out.extend((1..=n).map(|k| {
            let t = k as f64 / n as f64;
            [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ]
        }));
    }
    out
}

fn clearance(p: P2, buildings: &[Footprint]) -> f64 {
    buildings
        .iter()
        .flat_map(|b| &b.rings)
        .map(|r| {
            if geom::point_in_ring(p, r) {
                0.0
            } else {
                ring_distance(p, r)
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// A wall of tall buildings across the map at y = 0 with one 12 m gap at x = 40, a café
/// beyond it and a bank beside the direct line.
fn walled_town() -> (Scene, Vec<Footprint>) {
    let mut buildings = Vec::new();
    for x0 in [-100.0, -60.0, -20.0, 20.0, 46.0, 86.0] {
        let x1 = if x0 == 20.0 { 34.0 } else { x0 + 40.0 };
        buildings.push(tower(
            vec![[x0, -10.0], [x1, -10.0], [x1, 10.0], [x0, 10.0]],
            60.0,
        ));
    }
    let scene = Scene {
        bounds: [[-100.0, -100.0], [126.0, 100.0]],
        landmarks: vec![
            landmark("cafe", Shape::Point([0.0, 60.0])),
            landmark("bank", Shape::Area(vec![square([15.0, 40.0], 5.0)])),
        ],
    };
    (scene, buildings)
}

fn atoms_trace(p: &StreetPlanner, formula: &Formula, path: &[P2]) -> Vec<trace::Step> {
    let atoms: Vec<String> = formula.atoms().into_iter().collect();
    let grounded = p.planner.ground(&atoms).unwrap();
    path.iter()
        .map(|&q| p.atoms_at(q, &atoms, &grounded))
        .collect()
}

#[test]
fn the_path_goes_through_the_gap_and_keeps_its_clearance_from_every_wall() {
    let (scene, buildings) = walled_town();
    let cfg = StreetConfig::default();
    let mut p = StreetPlanner::new(scene, &buildings, cfg).unwrap();
    let f = ltl::parse("F ( cafe )").unwrap();
    let plan = p.plan(&f, [0.0, -60.0]).unwrap();
    let path = flown(&plan.plan.waypoints_en);
    let worst = path
        .iter()
        .map(|&q| clearance(q, &buildings))
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst >= cfg.clearance_m - 1e-6,
        "came within {worst:.2} m of a wall"
    );
    // The only way north is the gap between x = 34 and x = 46.
    let crossing = path
        .windows(2)
        .find(|w| w[0][1] < 0.0 && w[1][1] >= 0.0)
        .expect("the path crosses the wall's line");
    assert!((34.0..46.0).contains(&crossing[1][0]), "{crossing:?}");
    assert!(trace::satisfies(&f, &atoms_trace(&p, &f, &path)));
    // Shortened: a handful of corners, not one per grid square.
    assert!(
        plan.plan.waypoints_en.len() < 10,
        "{}",
        plan.plan.waypoints_en.len()
    );
    let (atom, _, at) = plan.visits()[0].clone();
    assert_eq!(atom, "cafe");
    let d = geom::dist(plan.plan.waypoints_en[at], [0.0, 60.0]);
    assert!(
        d <= cfg.visit_distance_m,
        "the photo spot is {d:.1} m from the cafe"
    );
}

#[test]
fn going_to_a_place_but_avoiding_another_never_comes_near_the_avoided_one() {
    let (scene, buildings) = walled_town();
    let mut p = StreetPlanner::new(scene, &buildings, StreetConfig::default()).unwrap();
    let f = ltl::parse("F ( cafe & ~ bank )").unwrap();
    let plan = p.plan(&f, [40.0, -60.0]).unwrap();
    let path = flown(&plan.plan.waypoints_en);
    let bank = Shape::Area(vec![square([15.0, 40.0], 5.0)]);
    let nearest = path
        .iter()
        .map(|&q| shape_distance(q, &bank))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest > StreetConfig::default().visit_distance_m,
        "{nearest:.1} m"
    );
    let trace = atoms_trace(&p, &f, &path);
    assert!(trace.iter().any(|s| s.contains("cafe")));
}

#[test]
fn a_sequence_is_flown_in_order() {
    let (scene, buildings) = walled_town();
    let mut p = StreetPlanner::new(scene, &buildings, StreetConfig::default()).unwrap();
    let f = ltl::parse("F ( bank & F ( cafe ) )").unwrap();
    let plan = p.plan(&f, [-80.0, -60.0]).unwrap();
    let path = flown(&plan.plan.waypoints_en);
    assert!(trace::satisfies(&f, &atoms_trace(&p, &f, &path)));
    let order: Vec<String> = plan.visits().into_iter().map(|v| v.0).collect();
    assert_eq!(order, ["bank", "cafe"]);
}

#[test]
fn low_buildings_are_flown_over_but_never_landed_on() {
    // A low block (10 m, under the 30 m cruise layer) covers the café's surroundings.
    let buildings = vec![tower(square([0.0, 50.0], 30.0), 10.0)];
    let scene = Scene {
        bounds: [[-100.0, -100.0], [100.0, 100.0]],
        landmarks: vec![landmark("cafe", Shape::Point([0.0, 50.0]))],
    };
    let mut p = StreetPlanner::new(scene, &buildings, StreetConfig::default()).unwrap();
    let plan = p
        .plan(&ltl::parse("F cafe").unwrap(), [0.0, -50.0])
        .unwrap();
    let end = *plan.plan.waypoints_en.last().unwrap();
    assert!(!buildings[0].contains(end), "ends over the roof at {end:?}");
    // The visit (and photo) happens over the roof, within the visit distance, before it
    // moves off to land.
    let (_, _, at) = plan.visits()[0].clone();
    let spot = plan.plan.waypoints_en[at];
    assert!(buildings[0].contains(spot), "{spot:?}");
    assert!(geom::dist(spot, [0.0, 50.0]) <= StreetConfig::default().visit_distance_m);
    assert!(at < plan.plan.waypoints_en.len() - 1);
}

#[test]
fn a_start_inside_a_building_is_named() {
    let (scene, buildings) = walled_town();
    let mut p = StreetPlanner::new(scene, &buildings, StreetConfig::default()).unwrap();
    let err = p
        .plan(&ltl::parse("F cafe").unwrap(), [0.0, 0.0])
        .unwrap_err();
    assert!(matches!(err, StreetError::StartBlocked { .. }), "{err}");
    let err = p
        .plan(&ltl::parse("F cafe").unwrap(), [500.0, 0.0])
        .unwrap_err();
    assert!(matches!(err, StreetError::StartOutside { .. }), "{err}");
}

#[test]
fn a_landmark_walled_in_by_tall_buildings_is_unreachable_and_named() {
    // A courtyard closed on all sides, 100 m across, its café in the middle: further than the
    // visit distance from any street.
    let ring = |h: f64| square([0.0, 0.0], h);
    let buildings = vec![Footprint {
        rings: vec![ring(60.0)],
        min_height_m: 0.0,
        height_m: 80.0,
    }];
    let scene = Scene {
        bounds: [[-150.0, -150.0], [150.0, 150.0]],
        landmarks: vec![landmark("cafe", Shape::Point([0.0, 0.0]))],
    };
    let mut p = StreetPlanner::new(scene, &buildings, StreetConfig::default()).unwrap();
    let err = p
        .plan(&ltl::parse("F cafe").unwrap(), [0.0, -120.0])
        .unwrap_err();
    let text = err.to_string();
    assert!(text.contains("cafe"), "{text}");
}
