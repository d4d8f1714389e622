//! Walls and boxes are solid: a drone sent through a wall is stopped by it and the executive
//! calls the step blocked; a drone thrown at a wall much faster than it can fly does not
//! tunnel through.

use aerie_agent::flying::executive::{Executive, ExecutiveConfig, StepStatus};
use aerie_agent::flying::plan::{Frame, Plan, PlanStep};
use aerie_agent::flying::vehicle::Vehicle;
use aerie_agent::indoor::world::{Cell, World};
use aerie_sim::SimVehicle;
use rapier3d::glamx::DVec3;

/// The wall between red (0,1) and green (0,2) of the demo room lies on y = 1.0 m.
const WALL_Y_M: f64 = 1.0;

#[test]
fn a_wall_stops_the_drone_and_the_step_is_blocked() {
    let world = World::demo_room();
    let start = Cell::new(0, 1, 0);
    assert!(
        world.step(start, (0, 1, 0)).is_err(),
        "the world has a wall here"
    );
    let mut v = SimVehicle::new(&world, start, 5);
    // A plan the planner would never make: straight through the wall into green.
    let plan = Plan {
        frame: Frame::Room,
        steps: vec![PlanStep::GoTo {
            position: world.cell_centre_m(Cell::new(0, 2, 0)),
        }],
    };
    let mut furthest = 0.0f64;
    let run = Executive::new(ExecutiveConfig::default())
        .execute(&plan, 0.5, &mut v, &mut |s| {
            furthest = furthest.max(s.position_m[1])
        })
        .unwrap();
    let failure = run.failure.expect("the wall should stop the step");
    assert_eq!(failure.status, StepStatus::Blocked, "{failure:?}");
    assert!(
        furthest < WALL_Y_M,
        "the drone reached y = {furthest:.3} m, through the wall"
    );
    assert!(
        furthest > WALL_Y_M - 0.2,
        "it never came near the wall ({furthest:.3} m)"
    );
    assert!(run.final_state.on_ground, "it lands after the blocked step");
}

#[test]
fn a_drone_thrown_at_a_wall_does_not_tunnel() {
    let world = World::demo_room();
    for speed in [2.0, 10.0, 30.0] {
        let mut v = SimVehicle::new(&world, Cell::new(0, 1, 0), 0);
        let id = v.drone_id();
        let p = v.physics().body_state(id).position_m;
        // Lift it to mid-wall height and throw it at the wall, motors off.
        v.physics_mut()
            .set_velocity(id, DVec3::new(0.0, speed, 3.0));
        let mut furthest = p.y;
        for _ in 0..500 {
            v.advance(0.002).unwrap();
            furthest = furthest.max(v.state().unwrap().position_m[1]);
        }
        assert!(
            furthest < WALL_Y_M,
            "at {speed} m/s it reached y = {furthest:.3} m"
        );
    }
}

#[test]
fn a_box_stops_a_drone_flying_low_into_its_side() {
    let world = World::demo_room();
    // The green box stands on (2, 0); fly at 12 cm, below its 20 cm top, from (1, 0) into it.
    let green = world.box_index("green").unwrap();
    assert_eq!(world.boxes[green].cell.x, 2);
    let mut v = SimVehicle::new(&world, Cell::new(1, 0, 0), 9);
    let low = 0.12;
    let [x, y, _] = world.cell_centre_m(Cell::new(2, 0, 0));
    let plan = Plan {
        frame: Frame::Room,
        steps: vec![PlanStep::GoTo {
            position: [x, y, low],
        }],
    };
    let mut furthest = 0.0f64;
    let run = Executive::new(ExecutiveConfig::default())
        .execute(&plan, low, &mut v, &mut |s| {
            furthest = furthest.max(s.position_m[0])
        })
        .unwrap();
    assert_eq!(run.failure.map(|f| f.status), Some(StepStatus::Blocked));
    let side = world.geometry.cell_side_m;
    let box_face_x = x - side * aerie_sim::model::layout::BOX_FOOTPRINT / 2.0;
    let half_width = aerie_sim::flight::quad::QuadParams::default().half_extents_m[0];
    assert!(
        furthest < box_face_x - half_width + 0.01,
        "the drone's centre reached x = {furthest:.3} m; the box face is at {box_face_x:.3} m"
    );
}
