//! The controller and dynamics against the twin's flight requirements: hover holds within 5 cm under the
//! seeded gusts, a one-cell move does not overshoot into the next cell, and landing lands.

use aerie_agent::flying::vehicle::Vehicle;
use aerie_agent::indoor::world::{Cell, World};
use aerie_sim::SimVehicle;

fn airborne(world: &World, start: Cell, seed: u64) -> SimVehicle {
    let mut v = SimVehicle::new(world, start, seed);
    v.arm().unwrap();
    v.take_off(world.cell_centre_m(start)[2]).unwrap();
    v.advance(4.0).unwrap();
    v
}

#[test]
fn hover_holds_within_5_cm_for_20_seconds() {
    let world = World::demo_room();
    for seed in [1, 2, 3] {
        let mut v = airborne(&world, Cell::new(0, 0, 0), seed);
        let target = world.cell_centre_m(Cell::new(0, 0, 0));
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            let s = v.advance(0.01).unwrap();
            worst = worst.max(s.distance_to(target));
        }
        assert!(worst < 0.05, "seed {seed}: hover strayed {worst:.3} m");
    }
}

#[test]
fn a_one_cell_move_settles_without_entering_the_next_cell() {
    let world = World::large_room();
    let start = Cell::new(1, 0, 0);
    let mut v = airborne(&world, start, 7);
    let next = Cell::new(2, 0, 0);
    let goal = world.cell_centre_m(next);
    v.go_to(goal).unwrap();
    let beyond_x = world.cell_centre_m(Cell::new(3, 0, 0))[0] - world.geometry.cell_side_m / 2.0;
    let mut furthest: f64 = 0.0;
    let mut last = v.state().unwrap();
    for _ in 0..500 {
        last = v.advance(0.01).unwrap();
        furthest = furthest.max(last.position_m[0]);
    }
    assert!(
        furthest < beyond_x,
        "overshot to x = {furthest:.3} (next cell starts at {beyond_x})"
    );
    assert!(
        last.distance_to(goal) < 0.05,
        "ended {:.3} m from the goal",
        last.distance_to(goal)
    );
    let overshoot = furthest - goal[0];
    assert!(overshoot < 0.08, "overshoot {overshoot:.3} m");
}

#[test]
fn landing_comes_to_rest_on_the_floor_and_disarms() {
    let world = World::demo_room();
    let mut v = airborne(&world, Cell::new(1, 0, 1), 3);
    v.land().unwrap();
    v.advance(5.0).unwrap();
    let s = v.state().unwrap();
    assert!(s.on_ground && !s.armed, "{s:?}");
    assert!(s.position_m[2] < 0.05, "{s:?}");
}

/// A twin flying on its own estimate, fed vision poses from ground truth with centimetre
/// noise at 20 Hz (a localiser that works), or with none (dead reckoning on the IMU alone).
fn on_estimate(vision: bool) -> (f64, f64) {
    use aerie_agent::flying::vehicle::VisionPose;
    use aerie_sim::flight::estimator::EstimatorConfig;
    use aerie_sim::flight::sensors::SensorNoise;
    use rand::{Rng, SeedableRng};
    let world = World::demo_room();
    let start = Cell::new(1, 1, 0);
    // No frames (camera rate 0), so no renderer is needed: the poses come from truth.
    let noise = SensorNoise {
        camera_hz: 0.0,
        ..SensorNoise::default()
    };
    let mut v =
        SimVehicle::new(&world, start, 4).with_sensors(noise, Some(EstimatorConfig::default()), 4);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let target = world.cell_centre_m(start);
    v.arm().unwrap();
    v.take_off(target[2]).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..1500 {
        v.advance(0.01).unwrap();
        v.take_sensor_readings().unwrap();
        let truth = v.truth_state();
        if vision && i % 5 == 0 {
            let n = |rng: &mut rand_chacha::ChaCha8Rng| (rng.random::<f64>() - 0.5) * 0.02;
            let p = truth.position_m;
            v.send_vision_pose(VisionPose {
                time_s: truth.time_s,
                position_m: [p[0] + n(&mut rng), p[1] + n(&mut rng), p[2] + n(&mut rng)],
                yaw_rad: truth.attitude_rad[2] + n(&mut rng),
                spread_m: 0.01,
                yaw_spread_rad: 0.01,
            })
            .unwrap();
        }
        if i > 400 {
            worst = worst.max(truth.distance_to(target));
        }
    }
    let believed = v.state().unwrap();
    (worst, believed.distance_to(v.truth_state().position_m))
}

#[test]
fn a_twin_flying_on_vision_poses_hovers_within_5_cm_and_without_them_drifts() {
    let (worst, belief_error) = on_estimate(true);
    eprintln!("vision: worst {worst:.4} belief {belief_error:.4}");
    assert!(worst < 0.05, "strayed {worst:.3} m from the hover point");
    assert!(belief_error < 0.03, "believed {belief_error:.3} m off");
    let (blind_worst, _) = on_estimate(false);
    eprintln!("blind: worst {blind_worst:.4}");
    assert!(
        blind_worst > 2.0 * worst,
        "dead reckoning alone strayed {blind_worst:.3} m, vision {worst:.3} m"
    );
}
