//! Drawing the shipped Monaco extract: what a camera above a street sees, and landmark pins
//! seen in forward photos aimed at them and not in photos aimed away. Small images, so the
//! software renderer is quick.

use super::build::{GROUND, PARK, ROAD, ROOF, SQUARE, WALLS, WATER};
use super::draw::SKY_SRGB;
use super::pins::{pin_tints, tint_share, LandmarkPin, PinKind, PinShape};
use super::{build_scene, source::CitySource, CityScene};
use crate::flight::camera::OnboardCamera;
use crate::flight::controller::BodyState;
use crate::render::{CityCamera, RenderConfig, Renderer, View};
use aerie_agent::flying::vehicle::Image;
use aerie_agent::outdoor::map::{CityMap, Region};
use indicatif::ProgressBar;
use rapier3d::glamx::{DQuat, DVec3};
use std::path::Path;
use std::sync::Arc;

/// Around the Casino de Monte-Carlo, as in the agent's map tests.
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

fn small() -> RenderConfig {
    RenderConfig {
        width: 160,
        height: 120,
        ..RenderConfig::default()
    }
}

fn level(at: [f64; 3], heading_rad: f64) -> BodyState {
    BodyState {
        position_m: DVec3::from_array(at),
        velocity_m_s: DVec3::ZERO,
        attitude: DQuat::from_rotation_z(heading_rad),
        angular_velocity_rad_s: DVec3::ZERO,
    }
}

fn linear(c: u8) -> f64 {
    let s = f64::from(c) / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// Whether `pixel` is `colour` under some amount of matte light: the light scales every
/// linear channel alike, so the ratios between channels stay.
fn lit(pixel: [u8; 4], colour: [u8; 4]) -> bool {
    if pixel[..3].iter().all(|&c| c < 40) {
        return false;
    }
    let ratios: Vec<f64> = (0..3)
        .map(|k| linear(pixel[k]) / linear(colour[k]))
        .collect();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &r| (a.min(r), b.max(r)));
    hi / lo < 1.06
}

/// Shares of `rows` of the image that are sky, building walls, and ground (the ground plane,
/// roads, water, parks, squares).
fn shares(image: &Image, rows: std::ops::Range<u32>) -> (f64, f64, f64) {
    let [r, g, b] = SKY_SRGB;
    let (mut sky, mut walls, mut ground, mut n) = (0, 0, 0, 0);
    for y in rows {
        for x in 0..image.width {
            let p = image.pixel(x, y);
            n += 1;
            if p[..3]
                .iter()
                .zip([r, g, b])
                .all(|(&a, b)| a.abs_diff(b) <= 2)
            {
                sky += 1;
            } else if WALLS.iter().any(|&w| lit(p, w)) {
                walls += 1;
            } else if [GROUND, ROAD, WATER, PARK, SQUARE, ROOF]
                .iter()
                .any(|&c| lit(p, c))
            {
                ground += 1;
            }
        }
    }
    let n = f64::from(n.max(1));
    (sky as f64 / n, walls as f64 / n, ground as f64 / n)
}

#[test]
fn a_camera_above_a_street_sees_buildings_ground_and_sky() {
    let (map, scene) = monaco();
    // The widest road near the centre, flown along at 25 m.
    let road = map
        .roads
        .iter()
        .filter(|r| {
            let p = map.frame.to_en(r.line[r.line.len() / 2]);
            p[0].hypot(p[1]) < 120.0 && r.line.len() >= 2
        })
        .max_by(|a, b| a.width_m.total_cmp(&b.width_m))
        .expect("a road near the casino");
    let (a, b) = (
        map.frame.to_en(road.line[0]),
        map.frame.to_en(road.line[road.line.len() - 1]),
    );
    let mid = map.frame.to_en(road.line[road.line.len() / 2]);
    let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
    let mut r = Renderer::city(&scene, &[], small()).unwrap();
    r.set_pose(&level([mid[0], mid[1], 25.0], heading));
    for view in [View::Forward, View::Chase] {
        let image = r.capture(view).unwrap();
        let h = image.height;
        let (sky_top, _, _) = shares(&image, 0..h / 4);
        let (sky_bottom, _, ground_bottom) = shares(&image, 3 * h / 4..h);
        let (_, walls, _) = shares(&image, 0..h);
        assert!(sky_top > 0.3, "{view:?}: sky is {sky_top} of the top rows");
        assert_eq!(sky_bottom, 0.0, "{view:?}: sky below the horizon");
        assert!(walls > 0.05, "{view:?}: walls are {walls} of the image");
        assert!(
            ground_bottom > 0.2,
            "{view:?}: ground is {ground_bottom} of the bottom rows"
        );
        // The drone (near-black; nothing in the city is that dark) is in the middle of the
        // chase view and nowhere in the forward photo.
        let (w, h) = (image.width, image.height);
        let dark = |xs: std::ops::Range<u32>, ys: std::ops::Range<u32>| {
            ys.flat_map(|y| xs.clone().map(move |x| (x, y)))
                .filter(|&(x, y)| image.pixel(x, y)[..3].iter().all(|&c| c < 40))
                .count()
        };
        let middle = dark(w / 2 - 20..w / 2 + 20, h / 2 - 20..h / 2 + 20);
        match view {
            View::Chase => assert!(middle >= 10, "the drone covers {middle} pixels"),
            _ => assert_eq!(dark(0..w, 0..h), 0, "the drone is in the forward photo"),
        }
    }
}

/// A forward photo from 70 m off `target`, 40 m up, facing it (or facing away).
fn photo(camera: &mut CityCamera, target: [f64; 2], from_bearing_rad: f64, facing: bool) -> Image {
    let (distance_m, altitude_m) = (70.0, 40.0);
    let at = [
        target[0] + distance_m * from_bearing_rad.cos(),
        target[1] + distance_m * from_bearing_rad.sin(),
        altitude_m,
    ];
    let towards = from_bearing_rad + std::f64::consts::PI;
    let heading = if facing { towards } else { from_bearing_rad };
    camera.capture(&level(at, heading)).unwrap()
}

#[test]
fn a_pinned_landmark_shows_in_a_photo_aimed_at_it_and_not_in_one_aimed_away() {
    let (map, scene) = monaco();
    let landmark = |name: &str| {
        map.landmarks
            .iter()
            .find(|l| l.name == name)
            .unwrap_or_else(|| panic!("{name} is in the extract"))
    };
    let tints = pin_tints(2);
    let pins: Vec<LandmarkPin> = ["Casino de Monte Carlo", "Sun Tower"]
        .iter()
        .zip(&tints)
        .map(|(name, &tint)| LandmarkPin {
            name: name.to_string(),
            shape: PinShape::from_geometry(&landmark(name).geometry, &map.frame),
            tint,
            kind: PinKind::Task,
        })
        .collect();
    let mut camera = CityCamera::new(Arc::new(scene), pins.clone(), small());
    // Measured at 160x120 from 70 m: the casino's beacon 0.0027 of the photo from every side
    // (about 50 pixels), the Sun Tower's walls 0.31 to 0.41; none of either facing away.
    let least = [0.001, 0.1];
    for ((pin, &tint), least) in pins.iter().zip(&tints).zip(least) {
        let target = match &pin.shape {
            PinShape::Point(p) => *p,
            PinShape::Area(rings) => {
                let ring = &rings[0];
                let n = ring.len() as f64;
                ring.iter()
                    .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n])
            }
        };
        for bearing_deg in [0.0f64, 180.0] {
            let b = bearing_deg.to_radians();
            let at = tint_share(&photo(&mut camera, target, b, true), tint);
            let away = tint_share(&photo(&mut camera, target, b, false), tint);
            assert!(at > least, "{} from {bearing_deg}: {at}", pin.name);
            assert!(away < 2e-4, "{} behind the camera: {away}", pin.name);
        }
    }
}
