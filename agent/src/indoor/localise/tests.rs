//! The filter on short synthetic flights over the demo room, frames from `synthetic`.

use super::camera::CameraModel;
use super::flight::{figure_eight, range_reading};
use super::floor_map::{FloorMap, MapParams};
use super::gray::GrayImage;
use super::mcl::{Estimate, LocaliseError, Localiser, LocaliserInput, MclConfig, Motion, Status};
use super::rigid::wrap_angle;
use super::synthetic::{render_view, BodyPose, SyntheticOptions, SyntheticScene};
use crate::indoor::world::{Column, Rect, World};
use std::sync::Arc;

struct Flight {
    world: World,
    scene: SyntheticScene,
    map: Arc<FloorMap>,
    look: SyntheticOptions,
}

impl Flight {
    fn over(world: World) -> Self {
        let scene = SyntheticScene::new(&world);
        let map = Arc::new(FloorMap::build(&world, &MapParams::default()).unwrap());
        Self {
            world,
            scene,
            map,
            // What the twin's camera would see: nearest sampling, darker, a little noise.
            look: SyntheticOptions {
                noise_sigma: 2.0,
                ..SyntheticOptions::default()
            },
        }
    }

    fn frame(&self, pose: &BodyPose, seed: u64) -> GrayImage {
        let options = SyntheticOptions { seed, ..self.look };
        let image = render_view(&self.scene, &CameraModel::twin_downward(), pose, &options);
        GrayImage::from_vehicle_image(&image).unwrap()
    }

    fn localiser(&self, config: MclConfig) -> Localiser {
        Localiser::new(
            Arc::clone(&self.map),
            CameraModel::twin_downward(),
            config,
            11,
        )
    }

    /// Flies `poses`; `odometry(i)` is what the vehicle reports moving into pose `i`.
    fn fly(
        &self,
        localiser: &mut Localiser,
        poses: &[BodyPose],
        odometry: impl Fn(usize) -> Option<Motion>,
    ) -> Vec<Estimate> {
        poses
            .iter()
            .enumerate()
            .map(|(i, pose)| {
                let image = self.frame(pose, i as u64);
                let input = LocaliserInput {
                    time_s: i as f64 / 30.0,
                    image: &image,
                    range_m: Some(range_reading(&self.world, pose)),
                    roll_rad: pose.roll_rad,
                    pitch_rad: pose.pitch_rad,
                    odometry: odometry(i),
                };
                localiser.update(&input).unwrap()
            })
            .collect()
    }
}

fn error(estimate: &Estimate, truth: &BodyPose) -> (f64, f64) {
    let p = estimate.position_m;
    let t = truth.position_m;
    (
        (p[0] - t[0]).hypot(p[1] - t[1]),
        wrap_angle(estimate.yaw_rad - truth.yaw_rad)
            .abs()
            .to_degrees(),
    )
}

fn figure_eight_poses(world: &World, frames: usize, rate_hz: f64) -> Vec<BodyPose> {
    (0..frames)
        .map(|i| figure_eight(world, i as f64 / rate_hz))
        .collect()
}

/// The true motion from pose `i - 1` to `i`, scaled (a dead-reckoning error).
fn true_motion(poses: &[BodyPose], i: usize, scale: f64) -> Option<Motion> {
    let (a, b) = (poses.get(i.checked_sub(1)?)?, poses.get(i)?);
    Some(Motion {
        dx_m: scale * (b.position_m[0] - a.position_m[0]),
        dy_m: scale * (b.position_m[1] - a.position_m[1]),
        dyaw_rad: scale * wrap_angle(b.yaw_rad - a.yaw_rad),
    })
}

#[test]
fn from_a_known_start_a_flight_stays_within_3_cm_and_2_degrees() {
    let flight = Flight::over(World::demo_room());
    let poses = figure_eight_poses(&flight.world, 40, 10.0);
    let mut localiser = flight.localiser(MclConfig::default());
    let start = poses[0];
    localiser.start_at(
        start.position_m[0],
        start.position_m[1],
        start.yaw_rad,
        0.02,
    );
    let estimates = flight.fly(&mut localiser, &poses, |_| None);
    for (e, truth) in estimates.iter().zip(&poses) {
        let (d, dyaw) = error(e, truth);
        assert!(d < 0.03 && dyaw < 2.0, "{d} m {dyaw} deg at {:?}", e);
        assert_eq!(e.status, Status::Tracking);
        assert!((e.position_m[2] - truth.position_m[2]).abs() < 0.005);
    }
    // Visual odometry moved the cloud between frames.
    assert!(estimates[1..]
        .iter()
        .all(|e| e.motion == super::mcl::MotionSource::Visual));
}

#[test]
fn from_an_unknown_start_the_first_frame_finds_the_drone() {
    let flight = Flight::over(World::demo_room());
    let poses = figure_eight_poses(&flight.world, 12, 10.0);
    let mut localiser = flight.localiser(MclConfig::default());
    localiser.start_unknown();
    let estimates = flight.fly(&mut localiser, &poses, |_| None);
    assert_eq!(estimates[0].status, Status::Relocalised);
    for (e, truth) in estimates.iter().zip(&poses) {
        let (d, dyaw) = error(e, truth);
        assert!(d < 0.03 && dyaw < 2.0, "{d} m {dyaw} deg at {e:?}");
    }
}

#[test]
fn dim_blurred_noisy_frames_still_localise_from_an_unknown_start() {
    let mut flight = Flight::over(World::demo_room());
    flight.look = SyntheticOptions {
        sampling: super::synthetic::Sampling::Bilinear,
        gain: 0.5,
        offset: 30.0,
        blur: true,
        noise_sigma: 6.0,
        seed: 0,
    };
    let poses = figure_eight_poses(&flight.world, 12, 10.0);
    let mut localiser = flight.localiser(MclConfig::default());
    let estimates = flight.fly(&mut localiser, &poses, |_| None);
    assert_eq!(estimates[0].status, Status::Relocalised);
    for (e, truth) in estimates.iter().zip(&poses) {
        let (d, dyaw) = error(e, truth);
        assert!(d < 0.03 && dyaw < 2.0, "{d} m {dyaw} deg at {e:?}");
    }
}

#[test]
fn a_kidnapped_drone_is_found_again_within_a_few_updates() {
    let flight = Flight::over(World::demo_room());
    let flown = figure_eight_poses(&flight.world, 30, 10.0);
    let mut poses = flown.clone();
    // From frame 15 on the drone is 0.5 m away, and its odometry never saw it move (away
    // from the boxes: synthetic frames draw no box tops for the range finder to read). The
    // views before and after overlap, so visual odometry would see the jump: it is off, and
    // the vehicle's odometry is the motion it flew.
    for p in &mut poses[15..] {
        p.position_m[0] -= 0.35;
        p.position_m[1] -= 0.35;
    }
    let mut localiser = flight.localiser(MclConfig {
        visual_odometry: false,
        ..MclConfig::default()
    });
    let start = poses[0];
    localiser.start_at(
        start.position_m[0],
        start.position_m[1],
        start.yaw_rad,
        0.02,
    );
    let estimates = flight.fly(&mut localiser, &poses, |i| true_motion(&flown, i, 1.0));
    let found = estimates[15..]
        .iter()
        .position(|e| e.status == Status::Relocalised)
        .expect("relocalised");
    assert!(found <= 4, "relocalised {found} updates after the kidnap");
    for (e, truth) in estimates[15 + found..].iter().zip(&poses[15 + found..]) {
        let (d, dyaw) = error(e, truth);
        assert!(d < 0.03 && dyaw < 2.0, "{d} m {dyaw} deg at {e:?}");
    }
}

#[test]
fn over_a_plain_patch_it_dead_reckons_and_then_reacquires() {
    let mut world = World::demo_room();
    world.plain_floor.push(Rect {
        min: Column { x: 1, y: 1 },
        max: Column { x: 2, y: 2 },
    });
    let flight = Flight::over(world);
    // Straight across the middle of the room at 0.3 m/s, 15 frames a second.
    let poses: Vec<BodyPose> = (0..70)
        .map(|i| BodyPose {
            position_m: [0.3 + 0.02 * i as f64, 1.0, 0.5],
            roll_rad: 0.0,
            pitch_rad: 0.03,
            yaw_rad: 0.1,
        })
        .collect();
    let mut localiser = flight.localiser(MclConfig::default());
    localiser.start_at(0.3, 1.0, 0.1, 0.02);
    // The vehicle's dead reckoning overestimates its motion by 5%.
    let estimates = flight.fly(&mut localiser, &poses, |i| true_motion(&poses, i, 1.05));
    let blind = estimates
        .iter()
        .filter(|e| e.status == Status::DeadReckoning)
        .count();
    assert!(blind >= 5, "{blind} frames dead-reckoned");
    for (e, truth) in estimates.iter().zip(&poses) {
        let (d, _) = error(e, truth);
        assert!(d < 0.06, "{d} m off at {e:?}");
    }
    let last = estimates.last().unwrap();
    assert_eq!(last.status, Status::Tracking);
    let (d, dyaw) = error(last, poses.last().unwrap());
    assert!(d < 0.03 && dyaw < 2.0, "{d} m {dyaw} deg at the end");
}

#[test]
fn a_frame_of_the_wrong_size_is_an_error_naming_both_sizes() {
    let flight = Flight::over(World::demo_room());
    let mut localiser = flight.localiser(MclConfig::default());
    let image = GrayImage::new(640, 480);
    let input = LocaliserInput {
        time_s: 0.0,
        image: &image,
        range_m: Some(0.5),
        roll_rad: 0.0,
        pitch_rad: 0.0,
        odometry: None,
    };
    let err = localiser.update(&input).unwrap_err();
    assert_eq!(
        err,
        LocaliseError::FrameSize {
            expected: (320, 240),
            got: (640, 480)
        }
    );
    assert!(err.to_string().contains("640x480"));
}

#[test]
fn the_same_flight_twice_gives_the_same_estimates_bit_for_bit() {
    let flight = Flight::over(World::demo_room());
    let poses = figure_eight_poses(&flight.world, 6, 10.0);
    let run = || {
        let mut localiser = flight.localiser(MclConfig::default());
        localiser.start_unknown();
        flight
            .fly(&mut localiser, &poses, |i| true_motion(&poses, i, 1.0))
            .iter()
            .map(|e| {
                (
                    e.position_m.map(f64::to_bits),
                    e.yaw_rad.to_bits(),
                    e.spread_m.to_bits(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn over_a_box_the_range_reads_its_top_and_the_height_stays_above_the_floor() {
    let flight = Flight::over(World::demo_room());
    // Sideways across the green box at cell (2, 0), nose to +y, 0.5 m above the floor.
    let poses: Vec<BodyPose> = (0..50)
        .map(|i| BodyPose {
            position_m: [0.6 + 0.025 * i as f64, 0.25, 0.5],
            roll_rad: -0.02,
            pitch_rad: 0.0,
            yaw_rad: std::f64::consts::FRAC_PI_2,
        })
        .collect();
    let mut localiser = flight.localiser(MclConfig::default());
    localiser.start_at(0.6, 0.25, std::f64::consts::FRAC_PI_2, 0.02);
    let estimates = flight.fly(&mut localiser, &poses, |i| true_motion(&poses, i, 1.0));
    let over_box = poses
        .iter()
        .filter(|p| (1.0..1.5).contains(&p.position_m[0]))
        .count();
    assert!(over_box >= 15);
    // Not even where the range steps onto the box before the estimate does.
    for (e, t) in estimates.iter().zip(&poses) {
        assert!(
            (e.position_m[2] - t.position_m[2]).abs() < 0.005,
            "height {} at {:?}",
            e.position_m[2],
            t.position_m
        );
    }
    for (e, truth) in estimates.iter().zip(&poses) {
        let (d, dyaw) = error(e, truth);
        assert!(d < 0.03 && dyaw < 2.0, "{d} m {dyaw} deg at {e:?}");
    }
    assert_eq!(estimates.last().unwrap().status, Status::Tracking);
}

#[test]
fn without_a_range_reading_yet_the_localiser_says_it_needs_the_height() {
    let flight = Flight::over(World::demo_room());
    let mut localiser = flight.localiser(MclConfig::default());
    let image = GrayImage::new(320, 240);
    let input = LocaliserInput {
        time_s: 0.0,
        image: &image,
        range_m: None,
        roll_rad: 0.0,
        pitch_rad: 0.0,
        odometry: None,
    };
    assert_eq!(
        localiser.update(&input).unwrap_err(),
        LocaliseError::NoHeight
    );
}

/// Features of one view, in room metres.
fn room_features(
    flight: &Flight,
    pose: &BodyPose,
) -> (
    super::ground_view::GroundView,
    Vec<([f64; 2], super::orb::Descriptor)>,
) {
    use super::camera::ViewPose;
    use super::ground_view::GroundView;
    use super::orb::{extract_with, OrbConfig};
    let image = flight.frame(pose, 3);
    let view_pose = ViewPose {
        body_height_m: pose.position_m[2],
        roll_rad: pose.roll_rad,
        pitch_rad: pose.pitch_rad,
    };
    let view = GroundView::new(
        &image,
        &CameraModel::twin_downward(),
        &view_pose,
        256.0,
        4.0,
    )
    .unwrap();
    let blurred = view.image.blurred();
    let (s, c) = pose.yaw_rad.sin_cos();
    let found = extract_with(&view.image, &blurred, &OrbConfig::default(), |x, y| {
        view.patch_seen(x, y)
    })
    .iter()
    .map(|f| {
        let p = view.floor_point(f.keypoint.x, f.keypoint.y);
        let room = [
            pose.position_m[0] + c * p[0] - s * p[1],
            pose.position_m[1] + s * p[0] + c * p[1],
        ];
        (room, f.descriptor)
    })
    .collect();
    (view, found)
}

#[test]
fn orb_finds_the_same_floor_features_after_a_turn_a_shift_and_a_climb() {
    use super::orb::hamming;
    let flight = Flight::over(World::demo_room());
    let a = BodyPose {
        position_m: [1.0, 1.0, 0.5],
        roll_rad: 0.02,
        pitch_rad: -0.03,
        yaw_rad: 0.2,
    };
    // 40 degrees of turn, 9 cm of shift, 8 cm higher, another tilt.
    let b = BodyPose {
        position_m: [1.08, 0.96, 0.58],
        roll_rad: -0.05,
        pitch_rad: 0.04,
        yaw_rad: 0.2 + 40f64.to_radians(),
    };
    let (_, in_a) = room_features(&flight, &a);
    let (view_b, in_b) = room_features(&flight, &b);
    // A's features that B could have found: inside B's seen area.
    let (s, c) = b.yaw_rad.sin_cos();
    let visible: Vec<_> = in_a
        .iter()
        .filter(|(p, _)| {
            let (dx, dy) = (p[0] - b.position_m[0], p[1] - b.position_m[1]);
            view_b
                .pixel_of([c * dx + s * dy, -s * dx + c * dy])
                .is_some_and(|(x, y)| view_b.patch_seen(x, y))
        })
        .collect();
    let mut repeated = 0;
    let mut similar = 0;
    for (p, d) in &visible {
        let nearest = in_b
            .iter()
            .min_by(|x, y| {
                let dx = (x.0[0] - p[0]).hypot(x.0[1] - p[1]);
                let dy = (y.0[0] - p[0]).hypot(y.0[1] - p[1]);
                dx.total_cmp(&dy)
            })
            .unwrap();
        // Within two pixels (8 mm) of where A saw it.
        if (nearest.0[0] - p[0]).hypot(nearest.0[1] - p[1]) < 0.008 {
            repeated += 1;
            similar += usize::from(hamming(d, &nearest.1) < 64);
        }
    }
    let n = visible.len();
    assert!(n >= 100, "only {n} of A's features in B's view");
    // 112 of 245 (46%) when written: each view keeps its own strongest 300 by buckets, so
    // a corner kept in one may be crowded out of the other.
    assert!(repeated * 5 >= n * 2, "{repeated} of {n} found again");
    eprintln!("{repeated} of {n} found again, {similar} with similar descriptors");
    assert!(
        similar * 10 >= repeated * 7,
        "{similar} of {repeated} descriptors similar"
    );
}
