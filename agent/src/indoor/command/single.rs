//! The I-DRAGGN grounder alone, as a reader of whole commands: one callable unit and argument
//! for the whole command, written as steps. It is the baseline the front end is measured
//! against (`eval drone --reader single`).

use super::reader::{Outcome, ReadStep, Reading};
use super::step::Source;
use super::step::{goal_steps, Direction, Step};
use crate::indoor::language::{Grounder, IndoorGroundingError};
use crate::indoor::world::World;
use crate::indoor::IndoorTask;

pub fn read_single(
    grounder: &Grounder,
    command: &str,
    world: &World,
) -> Result<Reading, IndoorGroundingError> {
    let g = grounder.ground(command, world)?;
    let steps = match (goal_steps(&g.task, world), &g.task) {
        (Some(steps), _) => steps,
        (None, IndoorTask::Primitive { action, count }) => match Direction::of_action(*action) {
            None => vec![Step::TakePhoto],
            Some(direction) => vec![Step::Move {
                direction,
                cells: *count,
            }],
        },
        (None, _) => unreachable!("goal_steps reads every goal task"),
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
