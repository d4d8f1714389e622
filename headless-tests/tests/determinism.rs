//! Same seed, same trajectory to the bit; another seed, another trajectory (so the seed is
//! really in the loop, not ignored).

use aerie_agent::flying::executive::{Executive, ExecutiveConfig};
use aerie_agent::indoor::world::World;
use aerie_agent::indoor::{plan_task, CallableUnit, IndoorTask};
use aerie_sim::SimVehicle;

fn fly_to_blue_room(seed: u64) -> Vec<[u64; 7]> {
    let world = World::demo_room();
    let task = IndoorTask::from_grounding(CallableUnit::AgentInRoom, "blue", &world).unwrap();
    let plan = plan_task(&world, &task, world.start).unwrap().plan;
    let mut v = SimVehicle::new(&world, world.start, seed);
    let mut rows = Vec::new();
    let altitude = world.cell_centre_m(world.start)[2];
    let run = Executive::new(ExecutiveConfig::default())
        .execute(&plan, altitude, &mut v, &mut |s| {
            let [x, y, z] = s.position_m;
            let [r, p, w] = s.attitude_rad;
            rows.push([s.time_s, x, y, z, r, p, w].map(f64::to_bits));
        })
        .unwrap();
    assert!(run.succeeded(), "{:?}", run.failure);
    rows
}

#[test]
fn the_same_seed_flies_a_bit_identical_trajectory() {
    let a = fly_to_blue_room(42);
    let b = fly_to_blue_room(42);
    assert!(a.len() > 100);
    assert_eq!(a.len(), b.len());
    let first_difference = a.iter().zip(&b).position(|(x, y)| x != y);
    assert_eq!(
        first_difference, None,
        "trajectories part at row {first_difference:?}"
    );
}

#[test]
fn another_seed_flies_another_trajectory() {
    assert_ne!(fly_to_blue_room(1), fly_to_blue_room(2));
}

/// The flight on the localiser, rendered frames, sensor noise and particle filter included, is
/// just as repeatable: the same seed gives the same ground truth and the same estimates.
#[test]
fn the_same_seed_flies_the_localised_loop_to_the_bit() {
    use aerie_sim::render::RenderConfig;
    use aerie_sim::verbs::fly::{fly_steps, FlyRequest, Localisation};
    use aerie_sim::verbs::localisation::LocaliserChoice;
    let fly = || {
        let world = World::demo_room();
        let req = FlyRequest {
            start: world.start,
            world,
            command: "go forward one".into(),
            seed: 9,
            camera: Some(RenderConfig::default()),
            localisation: Localisation {
                localiser: LocaliserChoice::Mcl,
                ..Localisation::default()
            },
        };
        let read = aerie_sim::verbs::grounding::front_end().unwrap();
        let flight = fly_steps(&req, &read);
        assert!(flight.summary.result.is_ok(), "{:?}", flight.summary.result);
        let truth: Vec<[u64; 4]> = flight
            .trajectory
            .iter()
            .map(|r| [r.t, r.x, r.y, r.z].map(f64::to_bits))
            .collect();
        let estimates: Vec<[u64; 4]> = flight
            .estimates
            .iter()
            .map(|e| [e.t, e.x, e.y, e.spread_m].map(f64::to_bits))
            .collect();
        (truth, estimates)
    };
    let (a, b) = (fly(), fly());
    assert!(a.1.len() > 20, "only {} estimates", a.1.len());
    assert!(
        a == b,
        "the localised flight differs between two runs of one seed"
    );
}
