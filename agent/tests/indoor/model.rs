//! The shipped model against the validation rows it was not trained on (the same seeded
//! split `train drone --seed 0` makes), and grounding through the library API.

use aerie_agent::indoor::language::drone_corpus::read_corpus;
use aerie_agent::indoor::language::train::{accuracy, split};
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
fn shipped_model_is_accurate_on_its_validation_splits() {
    let grounder = Grounder::builtin().unwrap();
    for (i, file) in FILES.iter().enumerate() {
        let s = split(file, read_corpus(&corpus(file)).unwrap(), 0.1, i as u64);
        let acc = accuracy(grounder.predictor(), &s.validation).unwrap();
        assert!(
            acc >= 0.95,
            "{file}: validation accuracy {acc:.4} < 0.95 (n={})",
            s.validation.len()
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
