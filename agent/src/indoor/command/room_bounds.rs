//! A move's amount against the room: an amount of no distance, or one longer than the whole
//! room along the move's axis, is an error naming the wall; the model's input keeps to the
//! counts its corpus has.

use super::errors::StepError;
use super::numbers::{Quantity, Unit};
use super::step::Direction;
use crate::indoor::world::World;

/// The most cells one clause may move; past it the count is the model's own range anyway.
pub(super) const MODEL_MAX_COUNT: f64 = 6.0;

/// The clause as the model is given it: an amount it could not read (past six, a length, a
/// number word it never saw) becomes a small count in cells, as in its corpus; the count the
/// step takes comes from the amount itself.
pub(super) fn model_text(clause: &[String], amount: Option<Quantity>) -> String {
    let Some(q) = amount else {
        return clause.join(" ");
    };
    let in_range = q.value.fract() == 0.0 && (1.0..=MODEL_MAX_COUNT).contains(&q.value);
    let replacement: Vec<String> = match q.unit {
        Some(Unit::Times) => clause[q.start..q.end].to_vec(),
        Some(Unit::Cells) if in_range => {
            vec![format!("{}", q.value as u32), clause[q.end - 1].clone()]
        }
        None if in_range => vec![format!("{}", q.value as u32)],
        _ => vec!["2".into(), "cells".into()],
    };
    clause[..q.start]
        .iter()
        .cloned()
        .chain(replacement)
        .chain(clause[q.end..].iter().cloned())
        .collect::<Vec<_>>()
        .join(" ")
}

pub(super) fn checked_cells(
    q: &Quantity,
    direction: Direction,
    world: &World,
) -> Result<u32, StepError> {
    let cells = q.cells(&world.geometry, direction.is_vertical());
    if cells < 1.0 {
        return Err(StepError::NoDistance {
            amount: format!("{}", q.value),
        });
    }
    Ok(cells.min(u32::MAX as f64) as u32)
}

/// A move longer than the whole room along its axis cannot be what was meant: an error that
/// names the wall it would hit. A shorter one that meets a wall stops there (the planner says
/// so).
pub(super) fn check_within_room(
    direction: Direction,
    cells: u32,
    world: &World,
) -> Result<(), StepError> {
    let g = &world.geometry;
    let (size, side, wall, extent) = match direction {
        Direction::Forward => (world.size.y, g.cell_side_m, "the front wall", "deep"),
        Direction::Back => (world.size.y, g.cell_side_m, "the back wall", "deep"),
        Direction::Left => (world.size.x, g.cell_side_m, "the left wall", "wide"),
        Direction::Right => (world.size.x, g.cell_side_m, "the right wall", "wide"),
        Direction::Up => (world.size.z, g.layer_height_m, "the ceiling", "high"),
        Direction::Down => (world.size.z, g.layer_height_m, "the floor", "high"),
    };
    if cells as i64 > size as i64 {
        return Err(StepError::PastWall {
            direction: direction.name(),
            cells,
            metres: cells as f64 * side,
            wall,
            size,
            size_m: size as f64 * side,
            extent,
        });
    }
    Ok(())
}
