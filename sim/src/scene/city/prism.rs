//! A building as a prism: its footprint (outer rings with courtyards) triangulated by
//! earcutr for the roof (and the underside of a lifted part), walls as one quad per edge,
//! every face facing out of the solid.

use super::mesh::CityMesh;

/// A polygon in scene metres `[east, north]`: an outer ring and the holes cut out of it,
/// each ring without its closing vertex, in any orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct EnPolygon {
    pub outer: Vec<[f64; 2]>,
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// Twice the signed area: positive for a counter-clockwise ring.
fn doubled_area(ring: &[[f64; 2]]) -> f64 {
    (0..ring.len())
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// Drops repeated consecutive vertices (OSM has a few), which would make zero-length walls.
fn cleaned(ring: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(ring.len());
    for &p in ring {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

/// `ring` counter-clockwise when `ccw`, else clockwise; `None` when it has no area.
fn oriented(ring: &[[f64; 2]], ccw: bool) -> Option<Vec<[f64; 2]>> {
    let mut ring = cleaned(ring);
    let area = doubled_area(&ring);
    if ring.len() < 3 || !area.is_finite() || area.abs() < 1e-9 {
        return None;
    }
    if (area > 0.0) != ccw {
        ring.reverse();
    }
    Some(ring)
}

/// The rings' vertices flattened (`x0, y0, x1, ...`, outer first) and earcutr's triangles
/// over them; `None` when earcutr fails or finds none.
pub(super) fn triangulate(
    outer: &[[f64; 2]],
    holes: &[Vec<[f64; 2]>],
) -> Option<(Vec<f64>, Vec<usize>)> {
    let mut flat: Vec<f64> =
        Vec::with_capacity(2 * (outer.len() + holes.iter().map(Vec::len).sum::<usize>()));
    let mut hole_starts = Vec::with_capacity(holes.len());
    flat.extend(outer.iter().flatten());
    for ring in holes {
        hole_starts.push(flat.len() / 2);
        flat.extend(ring.iter().flatten());
    }
    let triangles = earcutr::earcut(&flat, &hole_starts, 2).ok()?;
    (!triangles.is_empty()).then_some((flat, triangles))
}

/// The polygon's rings oriented (outer counter-clockwise, holes clockwise; degenerate holes
/// dropped) and its triangulation, or `None` for a degenerate outline.
#[allow(clippy::type_complexity)]
fn oriented_triangles(
    polygon: &EnPolygon,
) -> Option<(Vec<[f64; 2]>, Vec<Vec<[f64; 2]>>, Vec<f64>, Vec<usize>)> {
    let outer = oriented(&polygon.outer, true)?;
    let holes: Vec<Vec<[f64; 2]>> = polygon
        .holes
        .iter()
        .filter_map(|h| oriented(h, false))
        .collect();
    let (flat, triangles) = triangulate(&outer, &holes)?;
    Some((outer, holes, flat, triangles))
}

/// A flat polygon at height `z_m`, facing up (water, a park, a square).
pub fn flat_area(polygon: &EnPolygon, z_m: f32, colour: [u8; 4], mesh: &mut CityMesh) -> bool {
    let Some((_, _, flat, triangles)) = oriented_triangles(polygon) else {
        return false;
    };
    let first = mesh.vertex_count() as u32;
    for p in flat.chunks_exact(2) {
        mesh.push_vertex([p[0] as f32, p[1] as f32, z_m], [0.0, 0.0, 1.0], colour);
    }
    for t in triangles.chunks_exact(3) {
        let v = |i: usize| [flat[2 * i], flat[2 * i + 1]];
        let (a, mut b, mut c) = (t[0], t[1], t[2]);
        if doubled_area(&[v(a), v(b), v(c)]) < 0.0 {
            std::mem::swap(&mut b, &mut c);
        }
        mesh.push_triangle(first + a as u32, first + b as u32, first + c as u32);
    }
    true
}

/// A road as a ribbon `width_m` wide along `line` at height `z_m`: one quad per segment,
/// each lengthened by half the width at both ends so bends have no gaps.
pub fn ribbon(line: &[[f64; 2]], width_m: f64, z_m: f32, colour: [u8; 4], mesh: &mut CityMesh) {
    let half = width_m / 2.0;
    for pair in line.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let length = dx.hypot(dy);
        // NaN (a bad coordinate) fails this too.
        if length.is_nan() || length < 1e-6 {
            continue;
        }
        let (ux, uy) = (dx / length * half, dy / length * half);
        // Left of the direction of travel is (-uy, ux).
        let corner = |p: [f64; 2], along: f64, side: f64| {
            [
                (p[0] + along * ux - side * uy) as f32,
                (p[1] + along * uy + side * ux) as f32,
                z_m,
            ]
        };
        mesh.push_quad(
            [
                corner(a, -1.0, -1.0),
                corner(b, 1.0, -1.0),
                corner(b, 1.0, 1.0),
                corner(a, -1.0, 1.0),
            ],
            [0.0, 0.0, 1.0],
            colour,
        );
    }
}

/// Walls, roof and (for a lifted base) underside of one polygon, appended to `mesh`.
/// Returns false, adding nothing, when the footprint has no area or cannot be triangulated.
pub fn extrude(
    polygon: &EnPolygon,
    base_m: f64,
    top_m: f64,
    wall: [u8; 4],
    roof: [u8; 4],
    mesh: &mut CityMesh,
) -> bool {
    // Outer counter-clockwise and holes clockwise: then every ring has the solid on its left,
    // so the outward normal of an edge is on its right, for walls and courtyard walls alike.
    let Some((outer, holes, flat, triangles)) = oriented_triangles(polygon) else {
        return false;
    };
    let vertex = |i: usize| [flat[2 * i], flat[2 * i + 1]];
    let (base, top) = (base_m as f32, top_m as f32);
    let at = |p: [f64; 2], z: f32| [p[0] as f32, p[1] as f32, z];
    for ring in std::iter::once(&outer).chain(&holes) {
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let length = dx.hypot(dy);
            let normal = [(dy / length) as f32, (-dx / length) as f32, 0.0];
            mesh.push_quad(
                [at(a, base), at(b, base), at(b, top), at(a, top)],
                normal,
                wall,
            );
        }
    }
    let mut cap = |z: f32, up: bool, colour: [u8; 4]| {
        let first = mesh.vertex_count() as u32;
        let normal = [0.0, 0.0, if up { 1.0 } else { -1.0 }];
        for i in 0..flat.len() / 2 {
            mesh.push_vertex(at(vertex(i), z), normal, colour);
        }
        for t in triangles.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]];
            let ccw = doubled_area(&[vertex(a), vertex(b), vertex(c)]) > 0.0;
            let (b, c) = if ccw == up { (b, c) } else { (c, b) };
            mesh.push_triangle(first + a as u32, first + b as u32, first + c as u32);
        }
    };
    cap(top, true, roof);
    if base_m > 0.0 {
        cap(base, false, wall);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(side: f64, at: [f64; 2]) -> Vec<[f64; 2]> {
        vec![
            at,
            [at[0] + side, at[1]],
            [at[0] + side, at[1] + side],
            [at[0], at[1] + side],
        ]
    }

    fn normal_of(mesh: &CityMesh, t: &[u32]) -> [f32; 3] {
        let p = |i: u32| mesh.positions[i as usize];
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let (u, v) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    }

    #[test]
    fn a_box_has_four_walls_and_a_roof_all_facing_out() {
        let mut mesh = CityMesh::default();
        // Clockwise on purpose: the builder orients rings itself.
        let mut ring = square(10.0, [0.0, 0.0]);
        ring.reverse();
        let p = EnPolygon {
            outer: ring,
            holes: vec![],
        };
        assert!(extrude(&p, 0.0, 20.0, [1; 4], [2; 4], &mut mesh));
        assert_eq!(mesh.triangle_count(), 4 * 2 + 2);
        for t in mesh.indices.chunks_exact(3) {
            let geometric = normal_of(&mesh, t);
            let stored = mesh.normals[t[0] as usize];
            let dot: f32 = (0..3).map(|k| geometric[k] * stored[k]).sum();
            assert!(dot > 0.0, "triangle {t:?} faces in");
        }
    }

    #[test]
    fn a_courtyard_stays_open_and_has_its_own_walls() {
        let mut mesh = CityMesh::default();
        let p = EnPolygon {
            outer: square(30.0, [0.0, 0.0]),
            holes: vec![square(10.0, [10.0, 10.0])],
        };
        assert!(extrude(&p, 0.0, 12.0, [1; 4], [2; 4], &mut mesh));
        // 8 walls, and the roof of a square ring: 8 vertices, 8 triangles.
        assert_eq!(mesh.triangle_count(), 8 * 2 + 8);
        let roof_area: f32 = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| mesh.normals[t[0] as usize][2] > 0.5)
            .map(|t| normal_of(&mesh, t)[2] / 2.0)
            .sum();
        assert!((roof_area - 800.0).abs() < 1e-3, "{roof_area}");
    }

    #[test]
    fn a_lifted_part_has_an_underside_and_a_flat_footprint_nothing() {
        let mut mesh = CityMesh::default();
        let p = EnPolygon {
            outer: square(5.0, [0.0, 0.0]),
            holes: vec![],
        };
        assert!(extrude(&p, 9.0, 15.0, [1; 4], [2; 4], &mut mesh));
        assert_eq!(mesh.triangle_count(), 4 * 2 + 2 + 2);
        let line = EnPolygon {
            outer: vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]],
            holes: vec![],
        };
        let before = mesh.clone();
        assert!(!extrude(&line, 0.0, 10.0, [1; 4], [2; 4], &mut mesh));
        assert_eq!(mesh, before);
    }

    #[test]
    fn a_ribbon_covers_its_width_along_every_segment_facing_up() {
        let mut mesh = CityMesh::default();
        ribbon(
            &[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [10.0, 10.0]],
            4.0,
            0.04,
            [1; 4],
            &mut mesh,
        );
        // Two segments (the repeated point makes none).
        assert_eq!(mesh.triangle_count(), 4);
        for t in mesh.indices.chunks_exact(3) {
            assert!(normal_of(&mesh, t)[2] > 0.0);
        }
        let xs: Vec<f32> = mesh.positions[..4].iter().map(|p| p[1]).collect();
        assert_eq!(
            xs,
            [-2.0, -2.0, 2.0, 2.0],
            "the first segment spans y = -2..2"
        );
    }

    #[test]
    fn a_flat_area_keeps_its_hole() {
        let mut mesh = CityMesh::default();
        let p = EnPolygon {
            outer: square(30.0, [0.0, 0.0]),
            holes: vec![square(10.0, [10.0, 10.0])],
        };
        assert!(flat_area(&p, 0.02, [1; 4], &mut mesh));
        let area: f32 = mesh
            .indices
            .chunks_exact(3)
            .map(|t| normal_of(&mesh, t)[2] / 2.0)
            .sum();
        assert!((area - 800.0).abs() < 1e-3, "{area}");
    }
}
