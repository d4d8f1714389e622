use super::*;
use crate::indoor::language::Grounder;

fn row(unit: CallableUnit, argument: &str, command: &str) -> DroneExample {
    DroneExample {
        unit,
        argument: argument.into(),
        command: command.into(),
    }
}

fn prediction(unit: CallableUnit, argument: &str) -> Prediction {
    Prediction {
        unit,
        argument: argument.into(),
        confidence: 0.75,
    }
}

#[test]
fn a_row_is_right_only_with_its_unit_and_its_argument() {
    use CallableUnit as U;
    let rows = [
        row(U::AgentInRoom, "red", "go to the red room"),
        row(U::AgentInRoom, "blue", "go to the blue room"),
        row(U::Up, "3", "fly up three"),
    ];
    let predictions = [
        prediction(U::AgentInRoom, "red"),
        prediction(U::AgentInRoom, "green"),
        prediction(U::Up, "3"),
    ];
    let report = score_predictions(&rows, &predictions);
    assert_eq!((report.correct, report.n), (2, 3));
    assert_eq!(report.per_unit["agent_in_room"], (1, 2));
    assert_eq!(report.per_unit["up"], (1, 1));
    assert_eq!(report.wrong.len(), 1);
    assert_eq!(report.wrong[0].argument, "green");
    assert!((report.accuracy() - 2.0 / 3.0).abs() < 1e-12);
    let printed = report.render(true);
    assert_eq!(
        printed,
        "wrong: \"go to the blue room\": expected `agent_in_room blue`, got `agent_in_room green` (0.75)\n\
         per callable unit:\n  \
         agent_in_room                  0.5000 (1/2)\n  \
         up                             1.0000 (1/1)\n\
         accuracy: 0.6667 (n=3)\n"
    );
    assert!(!report.render(false).contains("wrong:"));
}

#[test]
fn the_shipped_model_is_scored_on_every_row() {
    use CallableUnit as U;
    let grounder = Grounder::builtin().unwrap();
    let rows = [
        row(U::AgentInRoom, "red", "go to the red room"),
        row(U::PhotoInDrone, "blue", "take a photo of the blue box"),
    ];
    let report = unit_accuracy(grounder.predictor(), &rows).unwrap();
    assert_eq!(report.n, 2);
    assert_eq!(report.correct + report.wrong.len(), 2);
    let counted: usize = report.per_unit.values().map(|(_, n)| n).sum();
    assert_eq!(counted, 2);
}

#[test]
fn corpus_labels_become_steps() {
    use CallableUnit as U;
    let steps = |unit, argument: &str| corpus_steps(&row(unit, argument, "x"));
    assert_eq!(steps(U::AgentInRoom, "red"), "room red");
    assert_eq!(steps(U::PhotoInDrone, "blue"), "photo blue");
    assert_eq!(
        steps(U::PhotoInDroneAgentInRoom, "red_blue"),
        "photo red ; room blue"
    );
    assert_eq!(steps(U::TakePhoto, ""), "take_photo");
    assert_eq!(steps(U::Back, "4"), "move back 4");
    assert_eq!(
        corpus_kind(Path::new("corpora/drone/vanilla_goals_test.csv")),
        "vanilla_goals_test"
    );
}

#[test]
fn corpus_rows_are_scored_as_steps_in_the_tall_room() {
    use CallableUnit as U;
    let rows = [
        row(U::AgentInRoom, "red", "go to the red room"),
        row(U::PhotoInDrone, "blue", "photograph the blue box"),
        row(U::Up, "6", "climb, six"),
    ];
    let text = corpus_as_blind_csv(&rows, "goals");
    assert!(
        text.contains("\"climb, six\",corpus,goals,move up 6\n"),
        "{text}"
    );
    let mut heights = Vec::new();
    let report = evaluate_corpus_as_steps(&rows, "goals", "<rows>", &mut |command, world| {
        heights.push(world.size.z);
        match command {
            "go to the red room" => Answer::Steps(vec![Step::Room("red".into())]),
            "climb, six" => Answer::Steps(vec!["move up 6".parse().unwrap()]),
            _ => Answer::Refused("no box".into()),
        }
    })
    .unwrap();
    assert_eq!(heights, [7, 7, 7]);
    assert_eq!(report.correct(), 2);
    assert_eq!(report.per_kind()["goals"], (2, 3));
    assert!(report
        .render(false)
        .ends_with("accuracy: 2/3 = 0.6667 (n=3)\n"));
}

#[test]
fn a_labelled_set_is_read_end_to_end() {
    let reader = CommandReader::new(Grounder::builtin().unwrap());
    let text = "command,world,kind,expected\n\
                take off,indoor,verb,takeoff\n\
                land,indoor,verb,land\n\
                land,nowhere,verb,land\n";
    let report = evaluate_blind(text, "<set>", &reader, ReaderKind::Clauses).unwrap();
    assert_eq!(report.rows.len(), 3);
    assert_eq!(report.correct(), 2);
    // The row in a world that does not exist counts, as a failure.
    assert_eq!(report.per_kind()["verb"], (2, 3));
    assert_eq!(
        ReaderKind::Single.describe(),
        "single (the I-DRAGGN grounder alone)"
    );
}
