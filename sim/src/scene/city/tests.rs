//! The city scene from hand-made maps: counts, the cache's round trip and refusals, and
//! drones that cannot fly through walls.

use super::*;
use crate::flight::controller::ControllerGains;
use crate::flight::physics::TwinPhysics;
use crate::flight::quad::QuadParams;
use aerie_agent::outdoor::map::{Building, CityMap, EnuFrame, Polygon};
use rapier3d::glamx::DVec3;

const ORIGIN: [f64; 2] = [40.7484, -73.9857];

/// A rectangle `[min_e, min_n]..[max_e, max_n]` in `[lat, lon]` around `ORIGIN`.
fn rect(frame: &EnuFrame, [e0, n0]: [f64; 2], [e1, n1]: [f64; 2]) -> Vec<[f64; 2]> {
    [[e0, n0], [e1, n0], [e1, n1], [e0, n1]]
        .map(|[e, n]| {
            let g = frame.to_wgs84([e, n, 0.0]);
            [g[0], g[1]]
        })
        .to_vec()
}

fn building(osm_id: i64, footprint: Vec<Polygon>, min_height_m: f64, height_m: f64) -> Building {
    Building {
        osm_id,
        kind: OsmKind::Way,
        name: None,
        footprint,
        height_m,
        min_height_m,
        part_of: None,
    }
}

/// A tower (x 10..30 m, y -10..10 m, 30 m tall), a block with a courtyard, a lifted part and
/// a degenerate sliver that makes no solid.
fn fixture() -> CityMap {
    let frame = EnuFrame::new(ORIGIN);
    let r = |a, b| rect(&frame, a, b);
    let sliver = vec![
        r([50.0, 50.0], [60.0, 50.0])[0],
        r([50.0, 50.0], [60.0, 50.0])[1],
    ];
    CityMap {
        frame,
        bounds_en: [[-200.0, -200.0], [200.0, 200.0]],
        landmarks: vec![],
        buildings: vec![
            building(
                1,
                vec![Polygon::simple(r([10.0, -10.0], [30.0, 10.0]))],
                0.0,
                30.0,
            ),
            building(
                2,
                vec![Polygon {
                    outer: r([-100.0, -100.0], [-40.0, -40.0]),
                    holes: vec![r([-80.0, -80.0], [-60.0, -60.0])],
                }],
                0.0,
                18.0,
            ),
            building(
                3,
                vec![Polygon::simple(r([40.0, 40.0], [45.0, 45.0]))],
                9.0,
                15.0,
            ),
            building(4, vec![Polygon::simple(sliver)], 0.0, 6.0),
        ],
        roads: vec![],
        areas: vec![],
    }
}

fn scene() -> CityScene {
    build_scene(&fixture(), &ProgressBar::hidden())
}

#[test]
fn every_building_with_an_area_is_in_the_scene_and_the_sliver_is_not() {
    let s = scene();
    let ids: Vec<i64> = s.buildings.iter().map(|b| b.osm_id).collect();
    assert_eq!(ids, [1, 2, 3]);
    // Tower 4 walls + 2 roof; courtyard 8 walls + 8 roof; lifted 4 walls + 2 roof + 2 under;
    // ground 2.
    assert_eq!(s.mesh.triangle_count(), 10 + 24 + 12 + 2);
}

#[test]
fn collider_count_equals_building_count() {
    let s = scene();
    for shape in [BuildingShape::Trimesh, BuildingShape::ConvexPrisms] {
        let colliders = building_colliders(&s, shape);
        assert_eq!(colliders.len(), s.buildings.len(), "{shape:?}");
        let mut physics = TwinPhysics::new(&[], 0);
        assert_eq!(physics.add_fixed_colliders(colliders), 3);
    }
}

/// A disarmed drone thrown east at `speed_m_s` from 5 m before the tower's west wall
/// (x = 10 m); returns the largest x its centre reached in a second.
fn throw_at_wall(shape: Option<BuildingShape>, speed_m_s: f64) -> (f64, f64) {
    let s = scene();
    let mut physics = TwinPhysics::new(&[], 0);
    if let Some(shape) = shape {
        physics.add_fixed_colliders(building_colliders(&s, shape));
    }
    let params = QuadParams::default();
    let drone = physics.add_drone(
        params,
        ControllerGains::default(),
        DVec3::new(5.0, 0.0, 12.0),
    );
    physics.set_velocity(drone, DVec3::new(speed_m_s, 0.0, 0.0));
    let mut furthest = f64::MIN;
    for _ in 0..500 {
        physics.step();
        furthest = furthest.max(physics.body_state(drone).position_m.x);
    }
    (
        furthest,
        params.half_extents_m[0].max(params.half_extents_m[1]),
    )
}

#[test]
fn a_drone_thrown_at_a_wall_at_cruise_speed_is_stopped_by_it() {
    for shape in [BuildingShape::Trimesh, BuildingShape::ConvexPrisms] {
        for speed in [10.0, 30.0] {
            let (furthest, half_extent) = throw_at_wall(Some(shape), speed);
            // The wall is at x = 10; the body may sink a little into it, never through.
            assert!(
                furthest < 10.0 - half_extent * 0.5,
                "{shape:?} at {speed} m/s reached x = {furthest:.3}"
            );
        }
    }
    // Without the city the same throw carries the drone well past the wall.
    assert!(throw_at_wall(None, 10.0).0 > 12.0);
}

#[test]
fn the_cache_round_trips_and_refuses_another_key_or_damage() {
    let s = scene();
    let key = CacheKey {
        content_hash: 7,
        region: Some(Region::square(ORIGIN, 200.0)),
        builder_version: BUILDER_VERSION,
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("city").join(key.file_name());
    cache::write(&path, &s, &key, &Outputs::default()).unwrap();
    assert_eq!(cache::read(&path, &key).unwrap(), s);
    let other_region = CacheKey {
        region: None,
        ..key
    };
    assert_ne!(other_region.file_name(), key.file_name());
    let err = cache::read(&path, &other_region).unwrap_err();
    assert!(err.to_string().contains("another extract, region"), "{err}");
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 1;
    std::fs::write(&path, &bytes).unwrap();
    let err = cache::read(&path, &key).unwrap_err();
    assert!(err.to_string().contains("checksum"), "{err}");
    std::fs::write(&path, &bytes[..10]).unwrap();
    assert!(cache::read(&path, &key).is_err());
    std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
    let err = cache::read(&path, &key).unwrap_err();
    assert!(err.to_string().contains("truncated"), "{err}");
    // A file of the hand-written format before it (version 1 in the same place) is refused.
    let mut old = b"AERIECTY".to_vec();
    old.extend_from_slice(&1u32.to_le_bytes());
    old.extend_from_slice(&[0; 40]);
    std::fs::write(&path, &old).unwrap();
    let err = cache::read(&path, &key).unwrap_err();
    assert!(err.to_string().contains("format version 1"), "{err}");
}

#[test]
fn two_threads_writing_one_city_key_both_succeed_and_it_loads() {
    let s = scene();
    let key = CacheKey {
        content_hash: 9,
        region: None,
        builder_version: BUILDER_VERSION,
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("city").join(key.file_name());
    std::thread::scope(|scope| {
        let writers: Vec<_> = (0..2)
            .map(|_| scope.spawn(|| cache::write(&path, &s, &key, &Outputs::default())))
            .collect();
        for w in writers {
            w.join().unwrap().unwrap();
        }
    });
    assert_eq!(cache::read(&path, &key).unwrap(), s);
}

const TINY_EXTRACT: &str = r#"<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6">
  <node id="1" lat="40.7480" lon="-73.9860"/>
  <node id="2" lat="40.7480" lon="-73.9850"/>
  <node id="3" lat="40.7488" lon="-73.9850"/>
  <node id="4" lat="40.7488" lon="-73.9860"/>
  <way id="10">
    <nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/>
    <tag k="building" v="yes"/><tag k="height" v="100"/>
  </way>
</osm>
"#;

#[test]
fn built_once_then_loaded_from_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let extract = dir.path().join("tiny.osm");
    std::fs::write(&extract, TINY_EXTRACT).unwrap();
    let policy = CachePolicy::Use(dir.path().join("cache"));
    let bar = ProgressBar::hidden();
    let region = Some(Region::square(ORIGIN, 150.0));
    let (built, how) = load_or_build(&extract, region, &policy, &bar).unwrap();
    assert_eq!((how, built.buildings.len()), (Provenance::Built, 1));
    assert_eq!(built.buildings[0].height_m, 100.0);
    let (cached, how) = load_or_build(&extract, region, &policy, &bar).unwrap();
    assert_eq!((how, &cached), (Provenance::Cached, &built));
    // Another region of the same file is another scene.
    let (_, how) = load_or_build(&extract, None, &policy, &bar).unwrap();
    assert_eq!(how, Provenance::Built);
}

#[test]
fn a_region_outside_the_file_is_refused_with_the_files_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let extract = dir.path().join("tiny.osm");
    std::fs::write(&extract, TINY_EXTRACT).unwrap();
    let far = Some(Region::square([41.8268, -71.4025], 300.0));
    let err = load_or_build(&extract, far, &CachePolicy::Off, &ProgressBar::hidden()).unwrap_err();
    assert!(matches!(err, CityError::RegionOutsideFile { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("40.74800..40.74880") && text.contains("-73.98600..-73.98500"),
        "{text}"
    );
}

#[test]
fn the_scene_is_in_enu_metres_x_east_y_north_z_up() {
    let s = scene();
    let tower = &s.buildings[0];
    let points = &s.mesh.positions[tower.vertices.start as usize..tower.vertices.end as usize];
    for p in points {
        assert!((9.99..=30.01).contains(&p[0]), "east {p:?}");
        assert!((-10.01..=10.01).contains(&p[1]), "north {p:?}");
        assert!((0.0..=30.0).contains(&p[2]), "up {p:?}");
    }
    assert!(points.iter().any(|p| p[2] == 30.0));
    assert_eq!(s.origin_lat_lon, ORIGIN);
}
