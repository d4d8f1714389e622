//! `fly`'s judge decides from ground truth: where the drone ended against the room or cell the
//! task asked for, photos by their pixels, and whether it touched down. Each test here passed
//! under a judge that only asked whether the executive reached every step (the last, a chain
//! whose room on the way was never entered, passed under one that read only where it ended;
//! a landing on a box in the room named passed under one that read only the room).

use aerie_agent::flying::executive::{Execution, StepReport, StepStatus};
use aerie_agent::flying::vehicle::VehicleState;
use aerie_agent::indoor::language::IndoorGrounding;
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::indoor::{Action, CallableUnit, IndoorTask};
use aerie_sim::verbs::fly::{fly, judge, Expected, FlyRequest, Summary};

fn request(command: &str) -> FlyRequest {
    let world = World::demo_room();
    FlyRequest {
        start: world.start,
        world,
        command: command.into(),
        seed: 0,
        camera: None,
        localisation: Default::default(),
    }
}

#[test]
fn a_grounding_that_flies_to_another_room_than_it_names_fails() {
    // Names the blue room but hands over the green room's task: the drone reaches green.
    let lying = |_: &str, w: &World| {
        Ok(IndoorGrounding {
            unit: CallableUnit::AgentInRoom,
            argument: "blue".into(),
            confidence: 0.99,
            task: IndoorTask::AgentInRoom {
                room: w.room_index("green").unwrap(),
            },
        })
    };
    let flight = fly(&request("go to the blue room"), &lying);
    let s = &flight.summary;
    assert_eq!(s.final_room.as_deref(), Some("green"), "{s:?}");
    let why = s
        .result
        .as_ref()
        .expect_err("the blue room was never reached");
    assert!(why.contains("not the blue room"), "{why}");
}

#[test]
fn an_honest_grounding_to_a_room_succeeds() {
    let honest = |_: &str, w: &World| {
        Ok(IndoorGrounding {
            unit: CallableUnit::AgentInRoom,
            argument: "green".into(),
            confidence: 0.99,
            task: IndoorTask::AgentInRoom {
                room: w.room_index("green").unwrap(),
            },
        })
    };
    let flight = fly(&request("go to the green room"), &honest);
    assert_eq!(flight.summary.result, Ok(()), "{:?}", flight.summary);
    let landed = flight.summary.steps.last().unwrap();
    assert_eq!(
        (landed.what.as_str(), landed.status),
        ("land", StepStatus::Reached)
    );
}

fn state(position_m: [f64; 3], on_ground: bool) -> VehicleState {
    VehicleState {
        time_s: 10.0,
        position_m,
        velocity_m_s: [0.0; 3],
        attitude_rad: [0.0; 3],
        armed: !on_ground,
        on_ground,
    }
}

/// A flight whose every step the executive reached, ending (before landing) at `end`.
fn execution(world: &World, end: Cell, on_ground: bool) -> (Execution, Summary) {
    let mut p = world.cell_centre_m(end);
    let plan_end = state(p, false);
    if on_ground {
        p[2] = 0.0;
    }
    let e = Execution {
        steps: vec![StepReport {
            what: "go to".into(),
            status: StepStatus::Reached,
            started_s: 0.0,
            ended_s: 10.0,
            position_m: plan_end.position_m,
        }],
        photos: Vec::new(),
        plan_end_state: plan_end,
        final_state: state(p, on_ground),
        failure: None,
    };
    let flight = fly(&request(""), &|_, _| Err("unused".into()));
    let mut summary = flight.summary;
    summary.final_position_m = plan_end.position_m;
    summary.touchdown_m = on_ground.then_some(p);
    summary.final_cell = world.cell_at_m(plan_end.position_m);
    summary.final_room = world
        .room_of(aerie_agent::indoor::world::Column { x: end.x, y: end.y })
        .map(|r| world.rooms[r].colour.clone());
    (e, summary)
}

#[test]
fn reaching_every_step_in_the_wrong_room_is_a_failure() {
    let world = World::demo_room();
    let task = IndoorTask::AgentInRoom {
        room: world.room_index("blue").unwrap(),
    };
    let green = Cell::new(0, 3, 0);
    let (e, s) = execution(&world, green, true);
    let expected = Expected {
        task: &task,
        end_cell: green,
        photos: 0,
        lands: true,
    };
    let why = judge(&world, &expected, &e, &s).unwrap_err();
    assert_eq!(why, "ended in the green room, not the blue room");
}

#[test]
fn a_primitive_move_that_ends_in_another_cell_is_a_failure() {
    let world = World::demo_room();
    let task = IndoorTask::Primitive {
        action: Action::Right,
        count: 2,
    };
    let (e, s) = execution(&world, Cell::new(1, 0, 0), true);
    let expected = Expected {
        task: &task,
        end_cell: Cell::new(2, 0, 0),
        photos: 0,
        lands: true,
    };
    let why = judge(&world, &expected, &e, &s).unwrap_err();
    assert!(why.contains("not the planned"), "{why}");
    // The same flight, planned to end where it did, passes.
    let planned_there = Expected {
        end_cell: Cell::new(1, 0, 0),
        ..expected
    };
    assert_eq!(judge(&world, &planned_there, &e, &s), Ok(()));
}

#[test]
fn a_mission_still_in_the_air_at_the_end_is_a_failure() {
    let world = World::demo_room();
    let task = IndoorTask::AgentInRoom {
        room: world.room_index("red").unwrap(),
    };
    let red = Cell::new(0, 0, 0);
    let (e, s) = execution(&world, red, false);
    let expected = Expected {
        task: &task,
        end_cell: red,
        photos: 0,
        lands: true,
    };
    let why = judge(&world, &expected, &e, &s).unwrap_err();
    assert!(why.starts_with("did not touch down"), "{why}");
}

#[test]
fn a_photo_task_without_the_photo_is_a_failure() {
    let world = World::demo_room();
    let task = IndoorTask::PhotoInDrone {
        box_index: world.box_index("blue").unwrap(),
    };
    let at = world.boxes[world.box_index("blue").unwrap()].cell;
    let (e, s) = execution(&world, Cell::new(at.x, at.y, 0), true);
    let expected = Expected {
        task: &task,
        end_cell: Cell::new(at.x, at.y, 0),
        photos: 1,
        lands: true,
    };
    let why = judge(&world, &expected, &e, &s).unwrap_err();
    assert_eq!(why, "no photo shows the blue box");
}

#[test]
fn a_chain_that_never_enters_a_room_it_names_on_the_way_is_a_failure() {
    // "Go to the green room, then to the red room", from the red room: the executive reached
    // every step and the drone ends in red, but ground truth never had it in green.
    use aerie_agent::indoor::command::Step;
    use aerie_sim::verbs::fly::judge_steps;
    let world = World::demo_room();
    let steps = [Step::Room("green".into()), Step::Room("red".into())];
    let planned =
        aerie_agent::indoor::sequence::plan_sequence(&world, &steps, world.start).unwrap();
    let end = planned.end().unwrap();
    let (e, mut s) = execution(&world, end, true);
    s.rooms_visited = vec!["red".into()];
    let why = judge_steps(&world, &planned, &e, &s).unwrap_err();
    assert!(why.starts_with("never entered the green room"), "{why}");
    s.rooms_visited = vec!["red".into(), "green".into(), "red".into()];
    assert_eq!(judge_steps(&world, &planned, &e, &s), Ok(()));
}

#[test]
fn a_touch_down_on_a_box_in_the_right_room_is_a_failure() {
    // "Land in the green room": the red box stands in it, and a drone that came down over the
    // box stands on its top, in the green room but not on its floor.
    use aerie_agent::indoor::command::Step;
    use aerie_sim::verbs::fly::judge_steps;
    let world = World::demo_room();
    let red_box = world.boxes[world.box_index("red").unwrap()].cell;
    let over_box = Cell::new(red_box.x, red_box.y, 0);
    let on_box = |s: &mut Summary| {
        let [x, y, _] = world.cell_centre_m(over_box);
        s.touchdown_m = Some([x, y, world.geometry.box_height_m + 0.05]);
    };
    let green = IndoorTask::AgentInRoom {
        room: world.room_index("green").unwrap(),
    };
    let expected = Expected {
        task: &green,
        end_cell: over_box,
        photos: 0,
        lands: true,
    };
    let (e, mut s) = execution(&world, over_box, true);
    on_box(&mut s);
    let why = judge(&world, &expected, &e, &s).unwrap_err();
    assert_eq!(why, "landed on the red box, not on the green room's floor");
    // The chain's judge says the same of "go to the green room and land".
    let steps = [Step::Room("green".into()), Step::Land];
    let planned =
        aerie_agent::indoor::sequence::plan_sequence(&world, &steps, world.start).unwrap();
    s.rooms_visited = vec!["red".into(), "green".into()];
    let why = judge_steps(&world, &planned, &e, &s).unwrap_err();
    assert_eq!(why, "landed on the red box, not on the green room's floor");
    // Beside the box, on the floor of the green room, the same flight passes.
    let beside = Cell::new(0, 2, 0);
    let (e, mut s) = execution(&world, beside, true);
    s.rooms_visited = vec!["red".into(), "green".into()];
    assert_eq!(judge(&world, &expected, &e, &s), Ok(()));
    assert_eq!(judge_steps(&world, &planned, &e, &s), Ok(()));
    // On the floor but in another room is no landing in the green room.
    let (e, mut s) = execution(&world, Cell::new(0, 3, 0), true);
    s.touchdown_m = Some([0.25, 0.75, 0.05]);
    let why = judge(&world, &expected, &e, &s).unwrap_err();
    assert!(why.starts_with("touched down in the red room"), "{why}");
}
