//! The outdoor twin: a drone that meets a building is stopped, the contact is a collision
//! that ends the flight; `fly_city` flies Monaco and judges it from ground truth; bad input
//! is refused by name with nothing flown.

use aerie_agent::flying::executive::{Executive, ExecutiveConfig, ExecutiveError};
use aerie_agent::flying::plan::{Frame, Plan, PlanStep};
use aerie_agent::flying::vehicle::VehicleError;
use aerie_agent::outdoor::map::{Building, CityMap, EnuFrame, OsmKind, Polygon, Region};
use aerie_agent::outdoor::planner::streets::StreetConfig;
use aerie_sim::flight::airframe::{Airframe, CAMERA_DRONE_CRUISE_M_S};
use aerie_sim::scene::city::{build_scene, CachePolicy};
use aerie_sim::verbs::fly_city::{fly_city, CityFlyError, CityFlyRequest, CityTask};
use aerie_sim::SimVehicle;
use std::path::PathBuf;

fn monaco() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/maps/monaco.osm.pbf"
    ))
}

/// One 30 m tower, x 10..30 m, y -10..10 m.
fn one_tower() -> CityMap {
    let frame = EnuFrame::new([43.7393, 7.4279]);
    let outer = [[10.0, -10.0], [30.0, -10.0], [30.0, 10.0], [10.0, 10.0]]
        .map(|[e, n]| {
            let g = frame.to_wgs84([e, n, 0.0]);
            [g[0], g[1]]
        })
        .to_vec();
    CityMap {
        frame,
        bounds_en: [[-100.0, -100.0], [100.0, 100.0]],
        landmarks: vec![],
        buildings: vec![Building {
            osm_id: 7,
            kind: OsmKind::Way,
            name: None,
            footprint: vec![Polygon::simple(outer)],
            height_m: 30.0,
            min_height_m: 0.0,
            part_of: None,
        }],
        roads: vec![],
        areas: vec![],
    }
}

#[test]
fn a_drone_sent_through_a_building_collides_stops_and_the_flight_ends() {
    let scene = build_scene(&one_tower(), &indicatif::ProgressBar::hidden());
    let mut v = SimVehicle::in_city(&scene, [-20.0, 0.0], &Airframe::camera_drone(), 3);
    // A plan the street planner would never make: at full cruise speed through the tower.
    let plan = Plan {
        frame: Frame::LocalEnu,
        steps: vec![PlanStep::GoTo {
            position: [80.0, 0.0, 10.0],
        }],
    };
    let (mut furthest, mut fastest) = (f64::MIN, 0.0f64);
    let err = Executive::new(ExecutiveConfig::outdoor(CAMERA_DRONE_CRUISE_M_S))
        .execute(&plan, 10.0, &mut v, &mut |s| {
            furthest = furthest.max(s.position_m[0]);
            fastest = fastest.max(s.speed_m_s());
        })
        .unwrap_err();
    assert!(
        matches!(&err, ExecutiveError::Vehicle(VehicleError::Collision(why)) if why.contains("building way 7")),
        "{err}"
    );
    assert_eq!(v.collisions().len(), 1, "{:?}", v.collisions());
    assert!(fastest > 5.0, "it flew at {fastest:.1} m/s at most");
    // The wall at x = 10 held: the drone (0.18 m half-width) never got into the tower.
    assert!(furthest < 10.0, "reached x = {furthest:.2}");
}

#[test]
fn thrown_at_a_wall_far_faster_than_it_flies_the_drone_does_not_tunnel() {
    let scene = build_scene(&one_tower(), &indicatif::ProgressBar::hidden());
    let mut v = SimVehicle::in_city(&scene, [0.0, 0.0], &Airframe::camera_drone(), 3);
    let id = v.drone_id();
    v.physics_mut()
        .displace(id, rapier3d::glamx::DVec3::new(0.0, 0.0, 5.0));
    // 60 m/s: 12 cm per physics step, under a wall's thickness? A trimesh wall has none.
    v.physics_mut()
        .set_velocity(id, rapier3d::glamx::DVec3::new(60.0, 0.0, 0.0));
    for _ in 0..500 {
        v.physics_mut().step();
    }
    let x = v.body_state().position_m.x;
    assert!(x < 10.0, "went through the wall to x = {x:.2}");
    assert!(!v.collisions().is_empty());
}

fn request(task: CityTask, from: [f64; 2]) -> CityFlyRequest {
    CityFlyRequest {
        osm: monaco(),
        region: None,
        from,
        task,
        street: StreetConfig::default(),
        seed: 1,
        cache: CachePolicy::Off,
        progress: false,
    }
}

fn no_language(_: &str, _: &CityMap) -> Result<aerie_agent::ltl::Formula, String> {
    Err("these tests pass formulas".into())
}

#[test]
fn monaco_casino_then_cafe_is_flown_and_judged_from_ground_truth() {
    let req = request(
        CityTask::Formula("F ( Casino_de_Monte_Carlo & F ( Café_de_Paris ) )".into()),
        [43.7393, 7.4279],
    );
    let f = fly_city(&req, &no_language, None).unwrap();
    let s = &f.summary;
    assert_eq!(s.result, Ok(()), "{}", s.result_line());
    assert!(s.formula_satisfied && s.collisions.is_empty());
    let order: Vec<&str> = s
        .landmarks_visited
        .iter()
        .map(|v| v.landmark.as_str())
        .collect();
    assert_eq!(order, ["Casino de Monte Carlo", "Café de Paris"]);
    let last = f.trajectory.last().unwrap();
    assert!(last.z_m < 0.2, "ended at {:.2} m", last.z_m);
    assert!(s.max_altitude_m > s.street.cruise_alt_m - 1.0);
    // The trajectory is metres of the scene's frame, and its lat/lon agree with them.
    assert!((last.lat - 43.739).abs() < 0.01 && (last.lon - 7.428).abs() < 0.01);
}

#[test]
fn a_landmark_outside_the_region_is_named_with_the_half_size_that_would_hold_it() {
    let mut req = request(
        CityTask::Formula("F ( Casino_de_Monte_Carlo )".into()),
        [43.7393, 7.4279],
    );
    req.region = Some(Region::square([43.7310, 7.4200], 100.0));
    let err = fly_city(&req, &no_language, None).err().expect("refused");
    match &err {
        CityFlyError::OutsideRegion {
            names, needed_m, ..
        } => {
            assert_eq!(names, &["Casino de Monte Carlo"]);
            assert!(*needed_m > 100.0);
            assert!(err.to_string().contains("--half-size"), "{err}");
        }
        other => panic!("{other}"),
    }
}

#[test]
fn a_start_inside_a_building_is_refused_with_the_nearest_open_ground() {
    // Inside a building footprint across the square from the casino.
    let req = request(
        CityTask::Formula("F ( Café_de_Paris )".into()),
        [43.739285, 7.428499],
    );
    let err = fly_city(&req, &no_language, None).err().expect("refused");
    assert!(
        matches!(err, CityFlyError::StartInBuilding { distance_m, .. } if distance_m > 0.0),
        "{err}"
    );
}

#[test]
fn an_unknown_landmark_is_refused_naming_the_closest() {
    let req = request(
        CityTask::Formula("F ( Casino_de_Monte_Carlos )".into()),
        [43.7393, 7.4279],
    );
    let err = fly_city(&req, &no_language, None)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        err.contains("Casino_de_Monte_Carlos") && err.to_lowercase().contains("casino"),
        "{err}"
    );
}
