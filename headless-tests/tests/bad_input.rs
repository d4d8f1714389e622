//! A command the grounder cannot ground ends in a failure message that says so, and the drone
//! never leaves the ground.

use aerie_agent::indoor::world::World;
use aerie_sim::verbs::fly::{fly, FlyRequest};

#[test]
fn an_ungroundable_command_fails_with_a_message_and_the_drone_stays_down() {
    let world = World::demo_room();
    let ground = aerie_sim::verbs::grounding::neural().expect("the shipped grounder loads");
    for command in ["make me a sandwich", "fly to the purple room", ""] {
        let req = FlyRequest {
            start: world.start,
            world: world.clone(),
            command: command.into(),
            seed: 0,
            camera: None,
            localisation: Default::default(),
        };
        let flight = fly(&req, &ground);
        let s = &flight.summary;
        let why = s
            .result
            .as_ref()
            .expect_err("an ungroundable command fails");
        assert!(
            !why.trim().is_empty(),
            "{command:?}: an empty failure message"
        );
        assert!(
            s.result_line().starts_with("result: failure: "),
            "{}",
            s.result_line()
        );
        let floor_z = flight.trajectory[0].z;
        assert!(
            flight.trajectory.iter().all(|r| r.z == floor_z),
            "{command:?}: the drone moved"
        );
        assert!(s.max_altitude_m < 0.05, "{command:?}: {s:?}");
        assert!(
            s.steps.is_empty() && flight.photos.is_empty(),
            "{command:?}"
        );
    }
}
