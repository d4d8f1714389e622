//! Chained commands flown in the twin as one mission, judged from ground truth: the steps in
//! order, the turns and landings inside them, and a chain with one impossible step refused
//! before the drone moves.

use aerie_agent::indoor::world::World;
use aerie_sim::verbs::fly::{fly_steps, FlyRequest};

fn request(world: &World, command: &str) -> FlyRequest {
    FlyRequest {
        start: world.start,
        world: world.clone(),
        command: command.into(),
        seed: 0,
        camera: None,
        localisation: Default::default(),
    }
}

#[test]
fn a_chain_of_rooms_turns_hovers_and_a_landing_is_flown_in_order() {
    let world = World::demo_room();
    let read = aerie_sim::verbs::grounding::front_end().expect("the shipped grounder loads");
    let command = "go to the green room, turn right, hover for 1 second, then come back and land";
    let flight = fly_steps(&request(&world, command), &read);
    let s = &flight.summary;
    assert_eq!(s.result, Ok(()), "{s:?}");
    assert_eq!(
        s.task.as_deref(),
        Some("room green ; yaw right 90 ; hover 1 ; return ; land")
    );
    // It went through the green room and came back to its start column.
    let green = |r: &aerie_sim::verbs::fly::TrajectoryRow| r.x < 1.0 && r.y > 1.0;
    assert!(
        flight.trajectory.iter().any(green),
        "never in the green room"
    );
    // Landed (below the first layer) over the start column.
    let side = world.geometry.cell_side_m;
    let [x, y, _] = s.final_position_m;
    assert_eq!(
        ((x / side).floor() as i32, (y / side).floor() as i32),
        (world.start.x, world.start.y)
    );
    // The turn: the heading reached about -90 degrees at some point.
    assert!(
        flight
            .trajectory
            .iter()
            .any(|r| (r.yaw + std::f64::consts::FRAC_PI_2).abs() < 0.1),
        "never turned right"
    );
    assert!(
        s.steps.iter().any(|st| st.what == "yaw -90 deg"),
        "{:?}",
        s.steps
    );
}

#[test]
fn a_chain_with_an_impossible_step_never_leaves_the_ground() {
    let world = World::demo_room();
    let read = aerie_sim::verbs::grounding::front_end().expect("the shipped grounder loads");
    let flight = fly_steps(
        &request(&world, "go to the green room, then go to the purple room"),
        &read,
    );
    let why = flight.summary.result.clone().expect_err("refused");
    assert!(why.contains("step 2"), "{why}");
    assert!(flight.summary.max_altitude_m < 0.05, "the drone moved");
}
