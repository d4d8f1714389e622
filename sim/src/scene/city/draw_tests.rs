//! Drawing the shipped Monaco extract: what a camera above a street sees, and landmark pins
//! seen (and not seen) in forward photos.

use super::pins::{pin_tints, tint_share, LandmarkPin, PinShape};
use super::{source::CitySource, build_scene, CityScene};
use crate::flight::controller::BodyState;
use crate::render::{RenderConfig, Renderer, View};
use aerie_agent::outdoor::map::{CityMap, Region};
use indicatif::ProgressBar;
use rapier3d::glamx::{DQuat, DVec3};
use std::path::Path;

/// The Casino de Monte-Carlo, as in the agent's map tests.
const CASINO_SQUARE: [f64; 2] = [43.7393, 7.4279];

fn monaco() -> (CityMap, CityScene) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/maps/monaco.osm.pbf");
    let map = CitySource::read(&path)
        .unwrap()
        .city_map(Some(Region::square(CASINO_SQUARE, 250.0)))
        .unwrap();
    let scene = build_scene(&map, &ProgressBar::hidden());
    (map, scene)
}

fn pose(x: f64, y: f64, z: f64, yaw_deg: f64) -> BodyState {
    BodyState {
        position_m: DVec3::new(x, y, z),
        velocity_m_s: DVec3::ZERO,
        attitude: DQuat::from_rotation_z(yaw_deg.to_radians()),
        angular_velocity_rad_s: DVec3::ZERO,
    }
}

#[test]
fn explore() {
    let (map, scene) = monaco();
    for l in &map.landmarks {
        let en: Vec<[f64; 2]> = l.geometry.vertices().map(|p| map.frame.to_en(p)).collect();
        let c = en.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / en.len() as f64, a[1] + p[1] / en.len() as f64]);
        let kind = match &l.geometry { aerie_agent::outdoor::map::Geometry::Point(_) => "point", aerie_agent::outdoor::map::Geometry::Line(_) => "line", _ => "area" };
        println!("{} {kind} {:.0},{:.0} {:?}", l.name, c[0], c[1], l.tags.get("tourism").or(l.tags.get("amenity")));
    }
    let pins: Vec<LandmarkPin> = map.landmarks.iter().filter(|l| l.name.contains("Casino")).zip(pin_tints(12)).map(|(l, tint)| LandmarkPin { name: l.name.clone(), shape: PinShape::from_geometry(&l.geometry, &map.frame), tint }).collect();
    println!("{pins:?}");
    let cfg = RenderConfig { width: 320, height: 240, ..RenderConfig::default() };
    let mut r = Renderer::city(&scene, &pins, cfg).unwrap();
    for (i, (x, y, z, yaw)) in [(0.0, 0.0, 30.0, 0.0), (0.0, 0.0, 30.0, 90.0), (0.0, 0.0, 30.0, 180.0), (0.0, 0.0, 30.0, 270.0), (0.0, -100.0, 60.0, 90.0)].into_iter().enumerate() {
        r.set_pose(&pose(x, y, z, yaw));
        for v in [View::Forward, View::Chase] {
            let img = r.capture(v).unwrap();
            crate::render::photo::save_png(&img, Path::new(&format!("/tmp/cityshots/{i}-{v:?}.png"))).unwrap();
        }
    }
}
