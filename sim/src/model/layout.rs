//! The solid parts of an indoor world as boxes in the room frame — floor, ceiling, walls
//! (between rooms where no door joins them, and around the grid), boxes, obstacle cells. The
//! physics and the renderer both build from this one list, so what the camera sees is what
//! the drone hits.

use aerie_agent::indoor::world::{Column, World};

/// What a solid part is, for colouring it and for the checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Floor,
    Ceiling,
    Wall,
    /// A world box, by index into `World::boxes`.
    Box {
        index: usize,
    },
    Obstacle,
}

/// An axis-aligned solid, room frame (metres, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    pub centre_m: [f64; 3],
    pub half_extents_m: [f64; 3],
    pub part: Part,
}

pub const WALL_THICKNESS_M: f64 = 0.02;
pub const FLOOR_THICKNESS_M: f64 = 0.05;
pub use aerie_agent::indoor::world::BOX_FOOTPRINT;

/// Height of walls and ceiling: half a layer above the top layer's centre.
pub fn ceiling_height_m(world: &World) -> f64 {
    let g = world.geometry;
    g.first_layer_altitude_m + (world.size.z as f64 - 0.5) * g.layer_height_m
}

/// Every solid of the world, in a fixed order (floor, ceiling, walls, boxes, obstacles).
pub fn solids(world: &World) -> Vec<Solid> {
    let g = world.geometry;
    let s = g.cell_side_m;
    let height = ceiling_height_m(world);
    let (nx, ny) = (world.size.x, world.size.y);
    let (w, d) = (nx as f64 * s, ny as f64 * s);
    // One slab for the whole floor: the physics needs no seams, and fewer colliders keep the
    // broad phase cheap.
    let mut out = vec![Solid {
        centre_m: [w / 2.0, d / 2.0, -FLOOR_THICKNESS_M / 2.0],
        half_extents_m: [w / 2.0, d / 2.0, FLOOR_THICKNESS_M / 2.0],
        part: Part::Floor,
    }];
    out.push(Solid {
        centre_m: [w / 2.0, d / 2.0, height + FLOOR_THICKNESS_M / 2.0],
        half_extents_m: [w / 2.0, d / 2.0, FLOOR_THICKNESS_M / 2.0],
        part: Part::Ceiling,
    });
    let t = WALL_THICKNESS_M / 2.0;
    let wall = |centre: [f64; 2], half: [f64; 2]| Solid {
        centre_m: [centre[0], centre[1], height / 2.0],
        half_extents_m: [half[0], half[1], height / 2.0],
        part: Part::Wall,
    };
    // Outer walls stand just outside the grid so every cell keeps its full width.
    out.push(wall([-t, d / 2.0], [t, d / 2.0 + 2.0 * t]));
    out.push(wall([w + t, d / 2.0], [t, d / 2.0 + 2.0 * t]));
    out.push(wall([w / 2.0, -t], [w / 2.0, t]));
    out.push(wall([w / 2.0, d + t], [w / 2.0, t]));
    // Inner walls: one segment per pair of neighbouring columns that a wall separates.
    for y in 0..ny {
        for x in 0..nx {
            let here = Column { x, y };
            if x + 1 < nx && world.wall_between(here, Column { x: x + 1, y }) {
                out.push(wall(
                    [(x + 1) as f64 * s, (y as f64 + 0.5) * s],
                    [t, s / 2.0 + t],
                ));
            }
            if y + 1 < ny && world.wall_between(here, Column { x, y: y + 1 }) {
                out.push(wall(
                    [(x as f64 + 0.5) * s, (y + 1) as f64 * s],
                    [s / 2.0 + t, t],
                ));
            }
        }
    }
    for (index, b) in world.boxes.iter().enumerate() {
        let half = s * BOX_FOOTPRINT / 2.0;
        out.push(Solid {
            centre_m: [
                (b.cell.x as f64 + 0.5) * s,
                (b.cell.y as f64 + 0.5) * s,
                g.box_height_m / 2.0,
            ],
            half_extents_m: [half, half, g.box_height_m / 2.0],
            part: Part::Box { index },
        });
    }
    for c in &world.obstacles {
        let [x, y, z] = world.cell_centre_m(*c);
        // An obstacle in the lowest layer stands on the floor rather than floating over it.
        let bottom = if c.z == 0 {
            0.0
        } else {
            z - g.layer_height_m / 2.0
        };
        let top = z + g.layer_height_m / 2.0;
        out.push(Solid {
            centre_m: [x, y, (bottom + top) / 2.0],
            half_extents_m: [s / 2.0, s / 2.0, (top - bottom) / 2.0],
            part: Part::Obstacle,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_demo_room_has_walls_only_where_the_world_says() {
        let w = World::demo_room();
        let walls: Vec<_> = solids(&w)
            .into_iter()
            .filter(|s| s.part == Part::Wall)
            .collect();
        // 4 outer; inner: red|green (y=1/2) at x=0 (x=1 is a door), red|blue at x=2 (x=3 is
        // a door), green|blue (x=1/2) at y=2 and y=3.
        assert_eq!(walls.len(), 4 + 2 + 2, "{walls:?}");
        assert_eq!(
            solids(&w)
                .iter()
                .filter(|s| matches!(s.part, Part::Box { .. }))
                .count(),
            w.boxes.len()
        );
    }
}
