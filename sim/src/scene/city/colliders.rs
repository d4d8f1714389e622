//! The city's buildings as rapier colliders, one per building, for
//! [`crate::flight::physics::TwinPhysics::add_fixed_colliders`]: all on one fixed body, so
//! the broad phase holds them in one static tree however many there are.

use super::{CityScene, SceneBuilding};
use rapier3d::prelude::*;

/// How a building becomes a collider; `aerie bench city` measures both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BuildingShape {
    /// The building's own triangles (walls, roof, underside) as one triangle mesh.
    #[default]
    Trimesh,
    /// A compound of convex prisms, one per roof triangle from base to top: every piece is
    /// convex, so contacts use the convex-convex paths.
    ConvexPrisms,
}

/// Walls grip less than the indoor floor: a drone scraping a facade should slide.
const FRICTION: f32 = 0.5;

fn positions(scene: &CityScene, b: &SceneBuilding) -> Vec<Vector> {
    scene.mesh.positions[b.vertices.start as usize..b.vertices.end as usize]
        .iter()
        .map(|&[x, y, z]| Vector::new(x, y, z))
        .collect()
}

fn triangles(scene: &CityScene, b: &SceneBuilding) -> Vec<[u32; 3]> {
    scene.mesh.indices[b.indices.start as usize..b.indices.end as usize]
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]].map(|i| i - b.vertices.start))
        .collect()
}

fn trimesh(scene: &CityScene, b: &SceneBuilding) -> Option<Collider> {
    // No merging of duplicate vertices and no topology checks: the walls' corners are
    // duplicated for flat shading, which contact generation does not mind.
    ColliderBuilder::trimesh(positions(scene, b), triangles(scene, b))
        .ok()
        .map(|c| c.friction(FRICTION).build())
}

fn convex_prisms(scene: &CityScene, b: &SceneBuilding) -> Option<Collider> {
    let points = positions(scene, b);
    let (base, top) = (b.min_height_m, b.height_m);
    let pieces: Vec<(Pose, SharedShape)> = triangles(scene, b)
        .into_iter()
        .filter(|t| scene.mesh.normals[(t[0] + b.vertices.start) as usize][2] > 0.5)
        .filter_map(|t| {
            let corners: Vec<Vector> = t
                .iter()
                .flat_map(|&i| {
                    let p = points[i as usize];
                    [Vector::new(p.x, p.y, base), Vector::new(p.x, p.y, top)]
                })
                .collect();
            SharedShape::convex_hull(&corners).map(|s| (Pose::IDENTITY, s))
        })
        .collect();
    (!pieces.is_empty()).then(|| ColliderBuilder::compound(pieces).friction(FRICTION).build())
}

/// One collider per building of `scene`, in its order (a building whose triangles rapier
/// refuses, degenerate slivers, gets none).
pub fn building_colliders(scene: &CityScene, shape: BuildingShape) -> Vec<Collider> {
    scene
        .buildings
        .iter()
        .filter_map(|b| match shape {
            BuildingShape::Trimesh => trimesh(scene, b),
            BuildingShape::ConvexPrisms => convex_prisms(scene, b),
        })
        .collect()
}
