//! Commands the way people give them: each of the first-use failures the front end was built
//! for, through the library and through the CLI (steps printed, questions and their exit
//! status, refusals that name the step, the evaluation's last line).

use super::cli::{agent, stderr, stdout};
use aerie_agent::flying::plan::PlanStep;
use aerie_agent::indoor::command::{
    steps_text, Asked, CommandError, CommandReader, Outcome, Reading, Step,
};
use aerie_agent::indoor::language::Grounder;
use aerie_agent::indoor::sequence::plan_sequence;
use aerie_agent::indoor::world::{Column, World};

fn reader() -> CommandReader {
    CommandReader::new(Grounder::builtin().unwrap())
}

fn steps(r: &CommandReader, command: &str, world: &World) -> String {
    match r.read(command, world) {
        Ok(Reading {
            outcome: Outcome::Steps(s),
            ..
        }) => steps_text(&s.into_iter().map(|r| r.step).collect::<Vec<_>>()),
        other => panic!("{command:?}: {other:?}"),
    }
}

#[test]
fn the_commands_a_new_user_tried_first_are_read_as_meant() {
    let r = reader();
    let w = World::demo_room();
    assert_eq!(steps(&r, "land", &w), "land");
    assert_eq!(
        steps(&r, "go to the green room and then the red room", &w),
        "room green ; room red"
    );
    let bleu = r.read("photograph the bleu box", &w).unwrap();
    assert_eq!(bleu.steps().unwrap(), [Step::Photo("blue".into())]);
    assert!(
        bleu.notes.iter().any(|n| n == "read \"bleu\" as \"blue\""),
        "{:?}",
        bleu.notes
    );
    // Nine cells forward is past the 4-cell room: refused, naming the wall.
    let err = r.read("fly forward 9", &w).unwrap_err().to_string();
    assert!(err.contains("would pass the front wall"), "{err}");
    assert!(err.contains("the room is 4 cells (2.00 m) deep"), "{err}");
    // ...while the 7-cell room takes seven.
    let large = World::large_room();
    assert_eq!(
        steps(&r, "fly forward seven cells", &large),
        "move forward 7"
    );
    match r.read("go to the room", &w).unwrap().outcome {
        Outcome::Ask(q) => {
            assert_eq!(q.about, Asked::Room);
            assert_eq!(q.to_string(), "which room: red, green or blue?");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_issue_chain_is_read_and_planned_in_order() {
    let r = reader();
    let w = World::demo_room();
    let command = "Take a photo of the red box, then go to the blue room and photograph the \
                   green box, and come back to the red room";
    let reading = r.read(command, &w).unwrap();
    let s = reading.steps().unwrap();
    assert_eq!(
        steps_text(&s),
        "photo red ; room blue ; photo green ; room red"
    );
    let plan = plan_sequence(&w, &s, w.start).unwrap();
    let photos: Vec<usize> = plan
        .legs
        .iter()
        .filter(|l| l.plan_steps.last() == Some(&PlanStep::TakePhoto))
        .map(|l| w.box_below(*l.cells.last().unwrap()).unwrap())
        .collect();
    assert_eq!(
        photos,
        [w.box_index("red").unwrap(), w.box_index("green").unwrap()]
    );
    let end = plan.end().unwrap();
    assert_eq!(
        w.room_of(Column { x: end.x, y: end.y }),
        w.room_index("red")
    );
}

#[test]
fn flight_verbs_alone_and_in_chains_become_executive_steps() {
    let r = reader();
    let w = World::large_room();
    let s = r
        .read(
            "take off, fly up half a metre, turn left and hover for three seconds, then \
             return to start and land",
            &w,
        )
        .unwrap()
        .steps()
        .unwrap();
    assert_eq!(
        steps_text(&s),
        "takeoff ; move up 2 ; yaw left 90 ; hover 3 ; return ; land"
    );
    let plan = plan_sequence(&w, &s, w.start).unwrap();
    assert!(plan.plan.steps.contains(&PlanStep::TakeOff));
    assert!(plan.plan.steps.contains(&PlanStep::Yaw { degrees: 90.0 }));
    assert!(plan.plan.steps.contains(&PlanStep::Hold { seconds: 3.0 }));
    assert_eq!(plan.plan.steps.last(), Some(&PlanStep::Land));
    assert_eq!(plan.end().map(|c| (c.x, c.y)), Some((w.start.x, w.start.y)));
    for (command, want) in [
        ("turn right", "yaw right 90"),
        ("wait 2 seconds", "hover 2"),
        ("come back", "return"),
        ("stop", "stop"),
        ("lift off", "takeoff"),
    ] {
        assert_eq!(steps(&r, command, &w), want, "{command}");
    }
}

#[test]
fn amounts_in_words_and_metres_use_the_world_cell_size() {
    let r = reader();
    let w = World::large_room();
    for (command, want) in [
        ("go back a couple of cells", "move back 2"),
        ("move forward a cell", "move forward 1"),
        ("fly right 1 m", "move right 2"),
        ("fly forward half a metre", "move forward 1"),
        ("go up 0.6 metres", "move up 2"),
        ("move left six squares", "move left 6"),
    ] {
        assert_eq!(steps(&r, command, &w), want, "{command}");
    }
    let mut wide = World::large_room();
    wide.geometry.cell_side_m = 1.0;
    assert_eq!(steps(&r, "fly right 2 m", &wide), "move right 2");
}

#[test]
fn a_chain_with_one_impossible_step_is_refused_whole_naming_the_step() {
    let r = reader();
    let w = World::demo_room();
    let err = r
        .read(
            "take a photo of the red box, then go to the purple room",
            &w,
        )
        .unwrap_err();
    match &err {
        CommandError::Step { index, clause, .. } => {
            assert_eq!(*index, 2);
            assert_eq!(clause, "go to the purple room");
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("nothing is flown"), "{err}");
    let err = r
        .read("go to the green room, fly up 9 cells", &w)
        .unwrap_err();
    assert!(err.to_string().contains("would pass the ceiling"), "{err}");
}

#[test]
fn a_word_like_nothing_known_is_ignored_when_the_rest_is_clear() {
    let r = reader();
    let w = World::demo_room();
    let reading = r.read("fly to the green room zzxq", &w).unwrap();
    assert_eq!(reading.steps().unwrap(), [Step::Room("green".into())]);
    assert!(
        reading.notes.iter().any(|n| n.contains("ignored \"zzxq\"")),
        "{:?}",
        reading.notes
    );
    assert!(matches!(
        r.read("zorblax quuxify plonk", &w),
        Err(CommandError::NothingUnderstood { .. })
    ));
}

#[test]
fn ground_prints_every_step_of_a_chain_and_its_plan() {
    let o = agent(&[
        "ground",
        "take a photo of the blue box, then go to the green room",
    ]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("steps (2):"), "{out}");
    assert!(out.contains("1. photo blue"), "{out}");
    assert!(out.contains("2. room green"), "{out}");
    assert!(out.contains("callable unit: photo_in_drone"), "{out}");
    assert!(out.contains("each run of goals planned jointly"), "{out}");
}

#[test]
fn an_underspecified_command_asks_with_its_own_exit_status() {
    let o = agent(&["ground", "take a photo of the box"]);
    assert_eq!(o.status.code(), Some(3), "{}\n{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains("ask: which box: red, green or blue?"),
        "{}",
        stdout(&o)
    );
    let refused = agent(&["ground", "go to the purple room"]);
    assert_eq!(refused.status.code(), Some(1));
}

#[test]
fn eval_scores_the_blind_format_per_kind_and_counts_every_row() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fixture.csv");
    std::fs::write(
        &file,
        "command,world,kind,expected\n\
         land,indoor,verb,land\n\
         \"take a photo of the red box, then go to the blue room\",indoor,chain,photo red ; room blue\n\
         go to the room,indoor-7x7x4,ask,ask room\n\
         go to the purple room,indoor,refuse,refuse\n\
         fly forward 9,indoor,number,move forward 9\n\
         hover,nowhere,verb,hover 5\n",
    )
    .unwrap();
    let o = agent(&["eval", "drone", "--blind", file.to_str().unwrap()]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    // Nine cells is past the 4-cell room (refused, not `move forward 9`); the unknown world
    // is an unreadable row, counted.
    assert_eq!(
        out.lines().last().unwrap(),
        "accuracy: 4/6 = 0.6667 (n=6)",
        "{out}"
    );
    assert!(out.contains("  chain        1.0000 (1/1)"), "{out}");
    assert!(out.contains("line 7: world \"nowhere\""), "{out}");
    // The header alone says which format --data holds.
    let o = agent(&["eval", "drone", "--data", file.to_str().unwrap()]);
    assert_eq!(
        stdout(&o).lines().last().unwrap(),
        "accuracy: 4/6 = 0.6667 (n=6)"
    );
}

#[test]
fn seeded_random_commands_are_read_or_refused_and_never_panic() {
    use rand::{Rng, SeedableRng};
    let r = reader();
    let worlds = [World::demo_room(), World::large_room()];
    let pieces = [
        "go",
        "to",
        "the",
        "red",
        "blue",
        "green",
        "purple",
        "room",
        "box",
        "take",
        "a",
        "photo",
        "of",
        "then",
        "and",
        "after",
        "before",
        ",",
        ";",
        "fly",
        "up",
        "down",
        "left",
        "right",
        "forward",
        "back",
        "3",
        "nine",
        "twenty",
        "half",
        "metre",
        "m",
        "cells",
        "seconds",
        "hover",
        "wait",
        "turn",
        "degrees",
        "land",
        "take off",
        "return",
        "stop",
        "bleu",
        "zq",
        "99999999999",
        "0",
        "0.0",
        "it",
        "twice",
        "a couple of",
        "1.5",
        "-",
        "°",
        "!",
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut read, mut asked, mut refused) = (0, 0, 0);
    for _ in 0..400 {
        let n = rng.random_range(0..14);
        let command: Vec<&str> = (0..n)
            .map(|_| pieces[rng.random_range(0..pieces.len())])
            .collect();
        let command = command.join(" ");
        let world = &worlds[rng.random_range(0..worlds.len())];
        match r.read(&command, world) {
            Ok(Reading {
                outcome: Outcome::Steps(steps),
                ..
            }) => {
                assert!(!steps.is_empty(), "{command:?}");
                let steps: Vec<Step> = steps.into_iter().map(|s| s.step).collect();
                // Planning either works or names the step; it never panics.
                if let Err(e) = plan_sequence(world, &steps, world.start) {
                    assert!(e.index >= 1 && e.index <= steps.len(), "{command:?}: {e}");
                }
                read += 1;
            }
            Ok(Reading {
                outcome: Outcome::Ask(q),
                ..
            }) => {
                assert!(q.choices.len() > 1, "{command:?}: {q}");
                asked += 1;
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                refused += 1;
            }
        }
    }
    assert!(
        read > 0 && refused > 0 && asked > 0,
        "{read} read, {asked} asked, {refused} refused"
    );
}

/// The causes behind the crowd tuning set's misses, each in words of its own (not the
/// set's rows): a hedge read as a colour, "right" as emphasis, a landing said with "set",
/// a photo of nothing named, and "one of the boxes" read as an amount.
#[test]
fn hedges_emphasis_and_choices_are_not_read_as_colours_directions_or_amounts() {
    let r = reader();
    let w = World::demo_room();
    assert_eq!(
        steps(&r, "take off, then wait for like 6 seconds", &w),
        "takeoff ; hover 6"
    );
    assert_eq!(steps(&r, "snap a picture right now", &w), "take_photo");
    assert_eq!(steps(&r, "take a photo right here", &w), "take_photo");
    assert_eq!(steps(&r, "turn right now", &w), "yaw right 90");
    assert_eq!(
        steps(&r, "fly up one cell and set it down", &w),
        "move up 1 ; land"
    );
    for command in [
        "go to one of the rooms",
        "take a picture of one of the boxes",
    ] {
        match r.read(command, &w).unwrap().outcome {
            Outcome::Ask(q) => assert_eq!(q.choices, ["red", "green", "blue"], "{command}"),
            other => panic!("{command}: {other:?}"),
        }
    }
}
