//! The shipped model against the test rows its training never touched (the corpus's one
//! split rule, `splits::corpus_splits`, as `train drone --seed 0` used it: test commands are
//! neither trained on nor used to choose an epoch), and grounding through the library API.

use aerie_agent::indoor::language::drone_corpus::read_corpus;
use aerie_agent::indoor::language::splits::corpus_splits;
use aerie_agent::indoor::language::train::accuracy;
use aerie_agent::indoor::language::{Grounder, IndoorGroundingError};
use aerie_agent::indoor::world::World;
use aerie_agent::indoor::{CallableUnit, IndoorTask};

use super::cli::corpus;

const FILES: [&str; 3] = [
    "vanilla_pruned_goals_train.csv",
    "vanilla_pruned_actions_train.csv",
    "unseen_pruned_unseen_actions_train.csv",
];

#[test]
fn shipped_model_is_accurate_on_test_rows_training_never_saw() {
    let grounder = Grounder::builtin().unwrap();
    let files: Vec<_> = FILES.iter().map(|f| corpus(f)).collect();
    let splits = corpus_splits(&files, 0.1, 0, &[]).unwrap();
    // The shipped model's card lists its training splits; they must be this rule's.
    let card_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/models/drone-grounding/model.json");
    let card: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(card_path).unwrap()).unwrap();
    let card = &card["training"];
    for (card_split, s) in card["splits"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&splits.splits)
    {
        assert_eq!(card_split["name"], s.name.as_str());
        assert_eq!(
            card_split["train"],
            s.train.len(),
            "{}: retrain the shipped model",
            s.name
        );
        assert_eq!(card_split["validation"], s.validation.len(), "{}", s.name);
    }
    for (name, rows) in &splits.test {
        assert!(rows.len() >= 90, "{name}: only {} test rows", rows.len());
        let acc = accuracy(grounder.predictor(), rows).unwrap();
        assert!(
            acc >= 0.95,
            "{name}: test accuracy {acc:.4} < 0.95 (n={})",
            rows.len()
        );
    }
}

#[test]
fn library_grounding_checks_the_world() {
    let grounder = Grounder::builtin().unwrap();
    let world = World::demo_room();
    let g = grounder.ground("fly to the blue room", &world).unwrap();
    assert_eq!(g.unit, CallableUnit::AgentInRoom);
    assert_eq!(
        g.task,
        IndoorTask::AgentInRoom {
            room: world.room_index("blue").unwrap()
        }
    );
    // A world without a blue box cannot photograph one, even when the model is sure.
    let mut no_blue = world.clone();
    no_blue.boxes.retain(|b| b.colour != "blue");
    let err = grounder
        .ground("take a picture of the blue box", &no_blue)
        .unwrap_err();
    assert!(matches!(err, IndoorGroundingError::Task(_)), "{err}");
    // An impossible threshold turns every answer into a refusal.
    let strict = Grounder::builtin().unwrap().with_threshold(1.01);
    assert!(matches!(
        strict.ground("go up 2", &world),
        Err(IndoorGroundingError::LowConfidence { .. })
    ));
}

#[test]
fn fast_path_agrees_with_the_candle_network() {
    let grounder = Grounder::builtin().unwrap();
    let p = grounder.predictor();
    let rows = read_corpus(&corpus(FILES[0])).unwrap();
    let actions = read_corpus(&corpus(FILES[1])).unwrap();
    let mut commands: Vec<String> = rows
        .iter()
        .chain(&actions)
        .step_by(17)
        .map(|e| e.command.clone())
        .collect();
    commands.push("zorblax".into());
    commands.push(String::new());
    for c in &commands {
        let (fast, slow) = (p.predict(c).unwrap(), p.predict_with_candle(c).unwrap());
        assert_eq!(
            (fast.unit, &fast.argument),
            (slow.unit, &slow.argument),
            "{c:?}"
        );
        assert!(
            (fast.confidence - slow.confidence).abs() < 1e-4,
            "{c:?}: {} vs {}",
            fast.confidence,
            slow.confidence
        );
    }
}
