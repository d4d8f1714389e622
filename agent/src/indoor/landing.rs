//! Where a drone may set down in a room: over bare floor (no box below, nothing standing in
//! its column under it), and the shortest way there from where it arrived. A landing in a
//! named room plans to such a cell, so the drone touches down on the room's floor and not on
//! a box in it (coming straight down over a box, it stands on the box's top).

use super::task::Action;
use super::world::{Cell, Column, World};
use std::collections::{HashMap, HashSet};

/// Whether the drone at `cell`, coming straight down, stands on the floor: no box below and
/// no obstacle in its column at or under its layer.
pub fn lands_on_floor(world: &World, cell: Cell) -> bool {
    world.box_below(cell).is_none()
        && (0..=cell.z).all(|z| world.is_free(Cell::new(cell.x, cell.y, z)))
}

/// The way from `from` to the nearest cell of room `room` over bare floor, never leaving the
/// room: the cells it visits (starting with `from`) and the moves between them. Nearest by
/// moves; among cells equally near, the first in the world's cell order (x fastest, then y,
/// then z), so the same cell is chosen on every run. `None` when `from` is not in the room
/// or no such cell can be reached inside it.
pub fn path_to_floor(world: &World, room: usize, from: Cell) -> Option<(Vec<Cell>, Vec<Action>)> {
    let in_room = |c: Cell| world.room_of(Column { x: c.x, y: c.y }) == Some(room);
    if !in_room(from) || !world.is_free(from) {
        return None;
    }
    let mut came: HashMap<Cell, (Cell, Action)> = HashMap::new();
    let mut level = vec![from];
    let mut seen = HashSet::from([from]);
    while !level.is_empty() {
        // The whole level is searched before choosing, so a tie goes by cell order and not by
        // the order the search happened to reach the cells in.
        if let Some(&goal) = level
            .iter()
            .filter(|c| lands_on_floor(world, **c))
            .min_by_key(|c| (c.z, c.y, c.x))
        {
            return Some(walk_back(&came, goal));
        }
        let mut next = Vec::new();
        for &c in &level {
            for a in &Action::ALL[..6] {
                let Ok(n) = world.step(c, a.delta().expect("a move")) else {
                    continue;
                };
                if in_room(n) && seen.insert(n) {
                    came.insert(n, (c, *a));
                    next.push(n);
                }
            }
        }
        level = next;
    }
    None
}

/// The cells and moves from a search's start to `goal`, read back through `came` (each
/// cell's predecessor and the move that left it).
pub(crate) fn walk_back(
    came: &HashMap<Cell, (Cell, Action)>,
    goal: Cell,
) -> (Vec<Cell>, Vec<Action>) {
    let (mut cells, mut actions) = (vec![goal], Vec::new());
    let mut at = goal;
    while let Some(&(prev, a)) = came.get(&at) {
        cells.push(prev);
        actions.push(a);
        at = prev;
    }
    cells.reverse();
    actions.reverse();
    (cells, actions)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_or_an_obstacle_below_is_no_floor_to_land_on() {
        let w = World::large_room();
        let red = w.boxes[w.box_index("red").unwrap()].cell;
        assert!(!lands_on_floor(&w, Cell::new(red.x, red.y, 2)));
        // The obstacle fills layers 0 and 1 of column (3, 1): layer 2 above it is free air,
        // but coming down from there the drone would stand on it.
        assert!(w.is_free(Cell::new(3, 1, 2)));
        assert!(!lands_on_floor(&w, Cell::new(3, 1, 2)));
        assert!(lands_on_floor(&w, Cell::new(2, 1, 3)));
    }

    #[test]
    fn the_nearest_floor_cell_wins_and_a_tie_goes_by_cell_order() {
        let w = World::demo_room();
        let green = w.room_index("green").unwrap();
        // Over the red box, in the green room: (0, 2) and (1, 3) are both one move away;
        // (0, 2) comes first in cell order.
        let (cells, actions) = path_to_floor(&w, green, Cell::new(0, 3, 0)).unwrap();
        assert_eq!(cells, [Cell::new(0, 3, 0), Cell::new(0, 2, 0)]);
        assert_eq!(actions, [Action::Back]);
        // Already over bare floor: nowhere to go.
        let (cells, actions) = path_to_floor(&w, green, Cell::new(1, 2, 1)).unwrap();
        assert_eq!((cells.len(), actions.len()), (1, 0));
        // Not in the room: no way to its floor from here.
        assert_eq!(path_to_floor(&w, green, w.start), None);
    }

    #[test]
    fn a_room_whose_floor_is_all_boxes_has_no_way_down() {
        let text = "(name: \"cupboard\", size: (x: 1, y: 1, z: 2),
            rooms: [(colour: \"red\", cells: [(min: (x: 0, y: 0), max: (x: 0, y: 0))])],
            boxes: [(colour: \"blue\", cell: (x: 0, y: 0))],
            start: (x: 0, y: 0, z: 1))";
        let w = World::from_ron_str(text, "<cupboard>").unwrap();
        assert_eq!(path_to_floor(&w, 0, w.start), None);
    }
}
