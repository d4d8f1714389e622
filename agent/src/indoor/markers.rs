//! Goals placed by hand instead of said: the desktop app's markers (the thesis's mixed-reality
//! interface, with a mouse in place of a HoloLens). Each marker is a cell to reach, and
//! optionally a photo to take there; the markers are flown in their order, each leg planned
//! by the same value iteration as a spoken goal (`IndoorTask::AgentAtCell`), so a marker
//! behind a wall is reached through the doors, never through the wall.

use super::planner::{plan_task, PlanningError};
use super::task::IndoorTask;
use super::world::{Cell, World};
use crate::flying::plan::{Frame, Plan, PlanStep};

/// How long the drone hovers at a goal marker: it stops there, visibly, before going on.
pub const GOAL_HOVER_S: f64 = 0.5;

/// What the drone does at a marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MarkerKind {
    /// Fly to the cell.
    Goal,
    /// Fly to the cell and take a photo of what is below.
    Photo,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    pub cell: Cell,
    pub kind: MarkerKind,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MarkerError {
    #[error("no markers to fly to: place one first")]
    NoMarkers,
    #[error("cell {cell} is outside the room")]
    Outside { cell: Cell },
    #[error("cell {cell} is blocked (an obstacle): a marker must be in free air")]
    Occupied { cell: Cell },
    #[error("marker {number} at {cell}: {source}")]
    Planning {
        number: usize,
        cell: Cell,
        source: PlanningError,
    },
}

/// Whether a marker may stand in `cell`; the app asks this where the marker is placed, so a
/// marker in a box is refused there and then, not when the flight is planned.
pub fn check_cell(world: &World, cell: Cell) -> Result<(), MarkerError> {
    if !world.in_bounds(cell) {
        return Err(MarkerError::Outside { cell });
    }
    if !world.is_free(cell) {
        return Err(MarkerError::Occupied { cell });
    }
    Ok(())
}

/// One marker's leg: the cells flown through to reach it, starting where the leg starts.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerLeg {
    pub marker: Marker,
    pub cells: Vec<Cell>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPlan {
    pub legs: Vec<MarkerLeg>,
    /// Every leg in order, in room metres (the executive lands at its end).
    pub plan: Plan,
}

impl MarkerPlan {
    /// Where the last leg ends.
    pub fn end(&self) -> Option<Cell> {
        self.legs.last().and_then(|l| l.cells.last().copied())
    }
}

/// Plans the markers in order from `start`. Nothing is planned unless every marker can be.
pub fn plan_markers(
    world: &World,
    markers: &[Marker],
    start: Cell,
) -> Result<MarkerPlan, MarkerError> {
    if markers.is_empty() {
        return Err(MarkerError::NoMarkers);
    }
    let mut at = start;
    let mut legs = Vec::with_capacity(markers.len());
    let mut steps = Vec::new();
    for (i, marker) in markers.iter().enumerate() {
        check_cell(world, marker.cell)?;
        let task = IndoorTask::AgentAtCell { cell: marker.cell };
        let leg = plan_task(world, &task, at).map_err(|source| MarkerError::Planning {
            number: i + 1,
            cell: marker.cell,
            source,
        })?;
        steps.extend(leg.plan.steps.iter().cloned());
        steps.push(match marker.kind {
            MarkerKind::Photo => PlanStep::TakePhoto,
            // The executive flies consecutive moves as one route through its waypoints,
            // which may cut a corner past a marker; a short hover makes each one a stop.
            MarkerKind::Goal => PlanStep::Hold {
                seconds: GOAL_HOVER_S,
            },
        });
        at = marker.cell;
        legs.push(MarkerLeg {
            marker: *marker,
            cells: leg.cells,
        });
    }
    Ok(MarkerPlan {
        legs,
        plan: Plan {
            frame: Frame::Room,
            steps,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::world::Column;

    fn goal(x: i32, y: i32, z: i32) -> Marker {
        Marker {
            cell: Cell::new(x, y, z),
            kind: MarkerKind::Goal,
        }
    }

    #[test]
    fn markers_are_flown_in_order_through_free_cells_only() {
        let w = World::demo_room();
        let far = w.cells().filter(|&c| w.is_free(c)).last().unwrap();
        let markers = [
            goal(far.x, far.y, far.z),
            goal(w.start.x, w.start.y, w.start.z),
        ];
        let p = plan_markers(&w, &markers, w.start).unwrap();
        assert_eq!(p.legs.len(), 2);
        assert_eq!(p.legs[0].cells.last(), Some(&far));
        assert_eq!(p.end(), Some(w.start));
        for leg in &p.legs {
            assert!(leg.cells.iter().all(|&c| w.is_free(c)), "{:?}", leg.cells);
            // Each step of a leg moves one cell (no jump through a wall).
            for pair in leg.cells.windows(2) {
                let d = (pair[1].x - pair[0].x).abs()
                    + (pair[1].y - pair[0].y).abs()
                    + (pair[1].z - pair[0].z).abs();
                assert!(d <= 1, "{pair:?}");
                assert!(
                    !w.wall_between(
                        Column {
                            x: pair[0].x,
                            y: pair[0].y
                        },
                        Column {
                            x: pair[1].x,
                            y: pair[1].y
                        }
                    ),
                    "{pair:?}"
                );
            }
        }
        let moves = p
            .plan
            .steps
            .iter()
            .filter(|s| matches!(s, PlanStep::GoTo { .. }));
        assert_eq!(
            moves.count(),
            p.legs.iter().map(|l| l.cells.len() - 1).sum::<usize>()
        );
        let stops = p
            .plan
            .steps
            .iter()
            .filter(|s| matches!(s, PlanStep::Hold { .. }));
        assert_eq!(stops.count(), 2, "one stop per goal marker");
    }

    #[test]
    fn a_photo_marker_takes_one_photo_where_it_stands() {
        let w = World::demo_room();
        let m = Marker {
            cell: w.start,
            kind: MarkerKind::Photo,
        };
        let p = plan_markers(&w, &[m], w.start).unwrap();
        assert_eq!(p.plan.steps, vec![PlanStep::TakePhoto]);
        assert_eq!(p.plan.photo_count(), 1);
    }

    #[test]
    fn a_marker_in_an_obstacle_or_outside_is_refused_and_nothing_is_planned() {
        let w = World::large_room();
        let occupied = w
            .cells()
            .find(|&c| !w.is_free(c))
            .expect("the large room has obstacles");
        let err = plan_markers(&w, &[goal(occupied.x, occupied.y, occupied.z)], w.start);
        assert_eq!(err.unwrap_err(), MarkerError::Occupied { cell: occupied });
        let outside = Cell::new(-1, 0, 0);
        assert_eq!(
            check_cell(&w, outside).unwrap_err(),
            MarkerError::Outside { cell: outside }
        );
        assert_eq!(
            plan_markers(&w, &[], w.start).unwrap_err(),
            MarkerError::NoMarkers
        );
        // A later marker that is bad refuses the whole list.
        let good = goal(w.start.x, w.start.y, w.start.z);
        assert!(plan_markers(&w, &[good, goal(outside.x, outside.y, outside.z)], w.start).is_err());
    }
}
