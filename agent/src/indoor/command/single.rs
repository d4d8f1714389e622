//! The I-DRAGGN grounder alone, as a reader of whole commands: one callable unit and argument
//! for the whole command, written as steps. It is the baseline the front end is measured
//! against (`eval drone --reader single`).

use super::reader::{Outcome, ReadStep, Reading, Source};
use super::step::{Direction, Step};
use crate::indoor::language::{Grounder, IndoorGroundingError};
use crate::indoor::world::World;
use crate::indoor::IndoorTask;

pub fn read_single(
    grounder: &Grounder,
    command: &str,
    world: &World,
) -> Result<Reading, IndoorGroundingError> {
    let g = grounder.ground(command, world)?;
    let steps = match g.task {
        IndoorTask::AgentInRoom { room } => vec![Step::Room(world.rooms[room].colour.clone())],
        IndoorTask::PhotoInDrone { box_index } => {
            vec![Step::Photo(world.boxes[box_index].colour.clone())]
        }
        IndoorTask::PhotoThenRoom { box_index, room } => vec![
            Step::Photo(world.boxes[box_index].colour.clone()),
            Step::Room(world.rooms[room].colour.clone()),
        ],
        IndoorTask::Primitive { action, count } => match action.delta() {
            None => vec![Step::TakePhoto],
            Some(_) => vec![Step::Move {
                direction: Direction::from_name(action.name()).expect("moves are directions"),
                cells: count,
            }],
        },
    };
    let source = Source::Model {
        unit: g.unit,
        argument: g.argument,
        confidence: g.confidence,
    };
    Ok(Reading {
        outcome: Outcome::Steps(
            steps
                .into_iter()
                .map(|step| ReadStep {
                    step,
                    clause: command.to_string(),
                    source: source.clone(),
                })
                .collect(),
        ),
        notes: Vec::new(),
    })
}
