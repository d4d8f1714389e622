//! The filter on synthetic flights over the demo room.

use super::camera::CameraModel;
use super::flight::{figure_eight, range_reading};
use super::floor_map::{FloorMap, MapParams};
use super::gray::GrayImage;
use super::mcl::{Localiser, LocaliserInput, MclConfig, Motion, Status};
use super::synthetic::{render_floor_view, BodyPose, SyntheticOptions};
use crate::indoor::floor::floor_texture;
use crate::indoor::world::World;
use std::sync::Arc;

fn frame_at(world: &World, pose: &BodyPose, seed: u64) -> GrayImage {
    let texture = floor_texture(world, 8192);
    let options = SyntheticOptions {
        seed,
        noise_sigma: 2.0,
        ..SyntheticOptions::default()
    };
    let image = render_floor_view(&texture, &CameraModel::twin_downward(), pose, &options);
    GrayImage::from_vehicle_image(&image).unwrap()
}

#[test]
fn smoke_one_frame_localises_globally() {
    let world = World::demo_room();
    let map = Arc::new(FloorMap::build(&world, &MapParams::default()).unwrap());
    eprintln!("map features {}", map.features().len());
    let mut loc = Localiser::new(map, CameraModel::twin_downward(), MclConfig::default(), 1);
    let pose = figure_eight(&world, 1.0);
    let image = frame_at(&world, &pose, 1);
    let input = LocaliserInput {
        time_s: 0.0,
        image: &image,
        range_m: Some(range_reading(&world, &pose)),
        roll_rad: pose.roll_rad,
        pitch_rad: pose.pitch_rad,
        odometry: None::<Motion>,
    };
    let est = loc.update(&input).unwrap();
    eprintln!("{est:?} truth {pose:?}");
    assert_eq!(est.status, Status::Relocalised);
}
