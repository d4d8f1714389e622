//! Which cells each landmark touches: a cell is "at" a landmark when its convex polygon
//! meets the landmark's area (a point's square) or line. Visiting means entering such a cell;
//! avoiding means entering none of them. A landmark inside another's area (which is a hole,
//! so no cell touches it) takes that area's cells.

use super::scene::{touch_rings, GridIndex, Scene, Shape};
use crate::geom::{self, P2};

/// One landmark outline (ring or polyline) prepared for many cell tests: its box, and for
/// long outlines an index of its edges, so a test near one corner of a big park does not
/// walk the whole boundary.
struct Outline<'a> {
    points: &'a [P2],
    closed: bool,
    bb: [P2; 2],
    edges: Vec<(P2, P2)>,
    index: Option<GridIndex>,
}

fn overlap(a: [P2; 2], b: [P2; 2]) -> bool {
    a[0][0] <= b[1][0] && b[0][0] <= a[1][0] && a[0][1] <= b[1][1] && b[0][1] <= a[1][1]
}

impl<'a> Outline<'a> {
    fn new(points: &'a [P2], closed: bool, cell_m: f64) -> Option<Self> {
        let bb = geom::bbox(points.iter().copied())?;
        let edges: Vec<(P2, P2)> = if closed {
            geom::edges(points).collect()
        } else {
            points.windows(2).map(|w| (w[0], w[1])).collect()
        };
        let index = (edges.len() > 32).then(|| {
            // At most 16 x 16 buckets: enough to skip far edges, cheap to allocate.
            let extent = (bb[1][0] - bb[0][0]).max(bb[1][1] - bb[0][1]);
            let mut idx = GridIndex::new(bb, (extent / 16.0).max(cell_m));
            for (i, &(p, q)) in edges.iter().enumerate() {
                idx.insert(geom::bbox([p, q]).expect("two points"), i as u32);
            }
            idx
        });
        Some(Outline {
            points,
            closed,
            bb,
            edges,
            index,
        })
    }

    /// Whether the outline (its area, when closed) touches convex polygon `poly`.
    fn touches(&self, poly: &[P2], poly_bb: [P2; 2], scratch: &mut Vec<u32>) -> bool {
        if poly.is_empty() || !overlap(self.bb, poly_bb) {
            return false;
        }
        let crosses = |&(p, q): &(P2, P2)| {
            overlap(geom::bbox([p, q]).expect("two points"), poly_bb)
                && geom::edges(poly).any(|(r, s)| geom::segments_intersect(p, q, r, s))
        };
        let crossed = match &self.index {
            Some(idx) => {
                idx.query(poly_bb, scratch);
                scratch.iter().any(|&i| crosses(&self.edges[i as usize]))
            }
            None => self.edges.iter().any(crosses),
        };
        // Without a crossing, one lies wholly inside the other (or they are apart).
        crossed
            || geom::point_in_ring(self.points[0], poly)
            || (self.closed && geom::point_in_ring(poly[0], self.points))
    }
}

/// The cells each landmark touches, given each cell's polygon (holes not yet cut out).
pub(super) fn label(
    scene: &Scene,
    cell_polygons: &[&[P2]],
    point_half_m: f64,
    cell_size_m: f64,
) -> Vec<Vec<u32>> {
    let mut index = GridIndex::new(scene.bounds, 2.0 * cell_size_m);
    let boxes: Vec<Option<[P2; 2]>> = cell_polygons
        .iter()
        .map(|polygon| geom::bbox(polygon.iter().copied()))
        .collect();
    for (i, bb) in boxes.iter().enumerate() {
        if let Some(bb) = bb {
            index.insert(*bb, i as u32);
        }
    }
    let (mut candidates, mut scratch) = (Vec::new(), Vec::new());
    let labels = scene
        .landmarks
        .iter()
        .map(|l| {
            let rings = touch_rings(&l.shape, point_half_m);
            let outlines: Vec<Outline<'_>> = match &l.shape {
                Shape::Line(line) => Outline::new(line, false, cell_size_m).into_iter().collect(),
                _ => rings
                    .iter()
                    .filter_map(|r| Outline::new(r, true, cell_size_m))
                    .collect(),
            };
            let mut touched = Vec::new();
            for o in &outlines {
                index.query(o.bb, &mut candidates);
                for &c in &candidates {
                    let Some(bb) = boxes[c as usize] else {
                        continue;
                    };
                    if o.touches(cell_polygons[c as usize], bb, &mut scratch) {
                        touched.push(c);
                    }
                }
            }
            touched.sort_unstable();
            touched.dedup();
            touched
        })
        .collect::<Vec<_>>();
    inherit_enclosing_areas(scene, labels)
}

/// A landmark that no free cell touches lies inside another landmark's area, which is a hole
/// in the free map: a shop in a named mall, a statue in a fenced park. Flying to it can only
/// mean flying to that area, and avoiding it means avoiding the area, so it takes the cells of
/// the smallest area around it that has cells.
fn inherit_enclosing_areas(scene: &Scene, mut labels: Vec<Vec<u32>>) -> Vec<Vec<u32>> {
    // Most partitions leave no landmark without cells; measure the areas only when one does.
    if labels.iter().all(|l| !l.is_empty()) {
        return labels;
    }
    let areas: Vec<(usize, f64, [P2; 2])> = scene
        .landmarks
        .iter()
        .enumerate()
        .filter(|(i, _)| !labels[*i].is_empty())
        .filter_map(|(i, l)| match &l.shape {
            Shape::Area(rings) => {
                let size: f64 = rings.iter().map(|r| geom::signed_area(r).abs()).sum();
                geom::bbox(rings.iter().flatten().copied()).map(|bb| (i, size, bb))
            }
            _ => None,
        })
        .collect();
    for (i, l) in scene.landmarks.iter().enumerate() {
        if !labels[i].is_empty() {
            continue;
        }
        let inside_at = match &l.shape {
            Shape::Point(p) => *p,
            Shape::Line(v) => v[0],
            Shape::Area(rings) => match rings.first().and_then(|r| r.first()) {
                Some(p) => *p,
                None => continue,
            },
        };
        let contains = |a: usize, bb: [P2; 2]| {
            let Shape::Area(rings) = &scene.landmarks[a].shape else {
                return false;
            };
            overlap(bb, [inside_at, inside_at])
                && rings.iter().any(|r| geom::point_in_ring(inside_at, r))
        };
        let smallest = areas
            .iter()
            .filter(|&&(a, _, bb)| a != i && contains(a, bb))
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some(&(a, _, _)) = smallest {
            labels[i] = labels[a].clone();
        }
    }
    labels
}
