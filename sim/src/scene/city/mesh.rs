//! A triangle mesh of our own (positions, normals, colours, indices), independent of bevy so
//! the city builder can be tested and cached without an App; [`CityMesh::to_bevy_mesh`]
//! hands it to the renderer.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology};

/// Flat-shaded triangles in the scene's ENU metres (x east, y north, z up). Every triangle is
/// counter-clockwise seen from the side its vertices' normal points to.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CityMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// sRGB colour with alpha, one per vertex.
    pub colours: Vec<[u8; 4]>,
    pub indices: Vec<u32>,
}

impl CityMesh {
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Appends a vertex; returns its index.
    pub fn push_vertex(&mut self, position: [f32; 3], normal: [f32; 3], colour: [u8; 4]) -> u32 {
        let i = self.positions.len() as u32;
        self.positions.push(position);
        self.normals.push(normal);
        self.colours.push(colour);
        i
    }

    pub fn push_triangle(&mut self, a: u32, b: u32, c: u32) {
        self.indices.extend_from_slice(&[a, b, c]);
    }

    /// A flat quad `a b c d`, counter-clockwise seen from `normal`'s side.
    pub fn push_quad(&mut self, corners: [[f32; 3]; 4], normal: [f32; 3], colour: [u8; 4]) {
        let [a, b, c, d] = corners.map(|p| self.push_vertex(p, normal, colour));
        self.push_triangle(a, b, c);
        self.push_triangle(a, c, d);
    }

    /// The same triangles as a bevy mesh (colours as linear RGBA, what bevy's vertex colour
    /// attribute holds).
    pub fn to_bevy_mesh(&self) -> Mesh {
        let colours: Vec<[f32; 4]> = self
            .colours
            .iter()
            .map(|&[r, g, b, a]| {
                let c = bevy::color::Color::srgba_u8(r, g, b, a).to_linear();
                [c.red, c.green, c.blue, c.alpha]
            })
            .collect();
        Mesh::new(
            PrimitiveTopology::TriangleList,
            RenderAssetUsages::RENDER_WORLD,
        )
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, self.positions.clone())
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, self.normals.clone())
        .with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, colours)
        .with_inserted_indices(Indices::U32(self.indices.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_is_two_triangles_and_converts_to_a_bevy_mesh() {
        let mut m = CityMesh::default();
        m.push_quad(
            [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            [0.0, 0.0, 1.0],
            [200, 200, 200, 255],
        );
        assert_eq!((m.vertex_count(), m.triangle_count()), (4, 2));
        let bevy_mesh = m.to_bevy_mesh();
        assert_eq!(bevy_mesh.count_vertices(), 4);
        assert_eq!(bevy_mesh.indices().map(|i| i.len()), Some(6));
    }
}
