//! The city mesh cut into square tiles, each drawn as its own bevy mesh: bevy culls a mesh by
//! its bounding box, so a camera in the streets then draws the tiles in front of it rather
//! than every triangle of the city. Triangles go to the tile under their centre; the few
//! wider than a tile (the ground plane, a long road quad) make one mesh of their own.

use super::mesh::CityMesh;
use std::collections::BTreeMap;

/// A city mesh in tiles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tiles {
    /// By tile (west to east, then south to north within a column).
    pub tiles: Vec<CityMesh>,
    /// Triangles wider than a tile (the ground), if any.
    pub oversized: Option<CityMesh>,
}

/// `mesh` in tiles `side_m` metres square (ENU x, y), each re-indexed over the vertices its
/// triangles use. Every triangle lands in exactly one tile.
pub fn tiles(mesh: &CityMesh, side_m: f32) -> Tiles {
    // `None`: a triangle wider than a tile.
    let mut by_tile: BTreeMap<Option<(i32, i32)>, Vec<usize>> = BTreeMap::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let p = [tri[0], tri[1], tri[2]].map(|i| mesh.positions[i as usize]);
        let (lo, hi) = p
            .iter()
            .fold(([f32::MAX; 2], [f32::MIN; 2]), |(lo, hi), v| {
                (
                    [lo[0].min(v[0]), lo[1].min(v[1])],
                    [hi[0].max(v[0]), hi[1].max(v[1])],
                )
            });
        let key = (hi[0] - lo[0] <= side_m && hi[1] - lo[1] <= side_m).then(|| {
            let c = |k: usize| (p[0][k] + p[1][k] + p[2][k]) / 3.0;
            (
                (c(0) / side_m).floor() as i32,
                (c(1) / side_m).floor() as i32,
            )
        });
        by_tile.entry(key).or_default().push(t);
    }
    let oversized = by_tile.remove(&None);
    // Where each vertex went in the tile being made: (tile number, index in it).
    let mut placed = vec![(usize::MAX, 0u32); mesh.vertex_count()];
    let mut made: Vec<CityMesh> = by_tile
        .into_values()
        .chain(oversized.clone())
        .enumerate()
        .map(|(tile, triangles)| {
            let mut out = CityMesh::default();
            for t in triangles {
                for &i in &mesh.indices[3 * t..3 * t + 3] {
                    let i = i as usize;
                    if placed[i].0 != tile {
                        let j =
                            out.push_vertex(mesh.positions[i], mesh.normals[i], mesh.colours[i]);
                        placed[i] = (tile, j);
                    }
                    out.indices.push(placed[i].1);
                }
            }
            out
        })
        .collect();
    let oversized = oversized.and_then(|_| made.pop());
    Tiles {
        tiles: made,
        oversized,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_at(mesh: &mut CityMesh, x: f32, y: f32, side: f32) {
        mesh.push_quad(
            [
                [x, y, 0.0],
                [x + side, y, 0.0],
                [x + side, y + side, 0.0],
                [x, y + side, 0.0],
            ],
            [0.0, 0.0, 1.0],
            [1, 2, 3, 255],
        );
    }

    #[test]
    fn every_triangle_lands_in_one_tile_and_the_ground_in_its_own() {
        let mut mesh = CityMesh::default();
        quad_at(&mut mesh, 10.0, 10.0, 5.0);
        quad_at(&mut mesh, 20.0, 12.0, 5.0);
        quad_at(&mut mesh, 150.0, -40.0, 5.0);
        quad_at(&mut mesh, -500.0, -500.0, 1000.0);
        let Tiles { tiles, oversized } = tiles(&mesh, 100.0);
        let counts: Vec<usize> = tiles.iter().map(|t| t.triangle_count()).collect();
        // Tile (0,0) holds the first two quads, tile (1,-1) the third; the ground its own.
        assert_eq!(counts, [4, 2]);
        let ground = oversized.expect("the ground is wider than a tile");
        assert_eq!(ground.triangle_count(), 2);
        assert_eq!(ground.positions[0], [-500.0, -500.0, 0.0]);
        for t in tiles.iter().chain([&ground]) {
            assert!(t.indices.iter().all(|&i| (i as usize) < t.vertex_count()));
            // Each quad's 4 vertices come along, no more.
            assert_eq!(t.vertex_count(), 2 * t.triangle_count());
        }
    }
}
