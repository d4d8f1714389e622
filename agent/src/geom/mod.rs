//! Plane geometry in ENU metres: the few exact predicates the partition needs (segments,
//! rings, convex clipping). Rings are implicitly closed.

pub mod enu;

pub use enu::EnuFrame;

pub type P2 = [f64; 2];

pub fn dist(a: P2, b: P2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn cross(o: P2, a: P2, b: P2) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn on_segment(p: P2, a: P2, b: P2) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Whether closed segments `ab` and `cd` share a point.
pub fn segments_intersect(a: P2, b: P2, c: P2, d: P2) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(a, c, d))
        || (d2 == 0.0 && on_segment(b, c, d))
        || (d3 == 0.0 && on_segment(c, a, b))
        || (d4 == 0.0 && on_segment(d, a, b))
}

/// Even-odd rule; points on the boundary may go either way.
pub fn point_in_ring(p: P2, ring: &[P2]) -> bool {
    let mut inside = false;
    let mut j = ring.len().wrapping_sub(1);
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The ring's edges as point pairs.
pub fn edges(ring: &[P2]) -> impl Iterator<Item = (P2, P2)> + '_ {
    (0..ring.len()).map(move |i| (ring[i], ring[(i + 1) % ring.len()]))
}

/// Whether two rings (areas, boundary included) share a point.
pub fn rings_intersect(a: &[P2], b: &[P2]) -> bool {
    if a.is_empty() || b.is_empty() {
        return false;
    }
    let (Some(ba), Some(bb)) = (bbox(a.iter().copied()), bbox(b.iter().copied())) else {
        return false;
    };
    let overlaps = |x: [P2; 2], y: [P2; 2]| {
        x[0][0] <= y[1][0] && y[0][0] <= x[1][0] && x[0][1] <= y[1][1] && y[0][1] <= x[1][1]
    };
    if !overlaps(ba, bb) {
        return false;
    }
    // Only edges near the other ring can cross it; big rings have many far edges.
    let near = |ring: &'_ [P2], other: [P2; 2]| -> Vec<(P2, P2)> {
        edges(ring)
            .filter(|&(p, q)| overlaps(bbox([p, q]).expect("two points"), other))
            .collect()
    };
    let (ea, eb) = (near(a, bb), near(b, ba));
    point_in_ring(a[0], b)
        || point_in_ring(b[0], a)
        || ea
            .iter()
            .any(|&(p, q)| eb.iter().any(|&(r, s)| segments_intersect(p, q, r, s)))
}

/// Whether a polyline touches a ring's area.
pub fn polyline_touches_ring(line: &[P2], ring: &[P2]) -> bool {
    !ring.is_empty()
        && (line.iter().any(|&p| point_in_ring(p, ring))
            || line
                .windows(2)
                .any(|w| edges(ring).any(|(r, s)| segments_intersect(w[0], w[1], r, s))))
}

/// Signed area (positive when counter-clockwise).
pub fn signed_area(ring: &[P2]) -> f64 {
    edges(ring)
        .map(|(a, b)| a[0] * b[1] - b[0] * a[1])
        .sum::<f64>()
        / 2.0
}

/// `[[min_x, min_y], [max_x, max_y]]` of some points.
pub fn bbox(points: impl IntoIterator<Item = P2>) -> Option<[P2; 2]> {
    points.into_iter().fold(None, |acc, p| {
        let [lo, hi] = acc.unwrap_or([p, p]);
        Some([
            [lo[0].min(p[0]), lo[1].min(p[1])],
            [hi[0].max(p[0]), hi[1].max(p[1])],
        ])
    })
}

/// A convex polygon clipped to an axis-aligned box (Sutherland–Hodgman).
pub fn clip_to_box(poly: &[P2], bx: [P2; 2]) -> Vec<P2> {
    let mut out = poly.to_vec();
    // (axis, bound, keep points with coord >= bound when `lower`)
    for (axis, bound, lower) in [
        (0, bx[0][0], true),
        (0, bx[1][0], false),
        (1, bx[0][1], true),
        (1, bx[1][1], false),
    ] {
        let inside = |p: P2| {
            if lower {
                p[axis] >= bound
            } else {
                p[axis] <= bound
            }
        };
        let input = std::mem::take(&mut out);
        for (i, &cur) in input.iter().enumerate() {
            let prev = input[(i + input.len() - 1) % input.len()];
            let cross_at = |a: P2, b: P2| {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            };
            match (inside(prev), inside(cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cross_at(prev, cur)),
                (false, true) => {
                    out.push(cross_at(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// The part of segment `ab` inside a box, if any (Liang–Barsky).
pub fn clip_segment_to_box(a: P2, b: P2, bx: [P2; 2]) -> Option<(P2, P2)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = [b[0] - a[0], b[1] - a[1]];
    for axis in 0..2 {
        for (p, q) in [
            (-d[axis], a[axis] - bx[0][axis]),
            (d[axis], bx[1][axis] - a[axis]),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
    }
    (t0 <= t1).then(|| {
        let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1]];
        (at(t0), at(t1))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQ: [P2; 4] = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];

    #[test]
    fn predicates() {
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        assert!(point_in_ring([5.0, 5.0], &SQ) && !point_in_ring([11.0, 5.0], &SQ));
        let inner = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0]];
        assert!(rings_intersect(&SQ, &inner) && rings_intersect(&inner, &SQ));
        assert!(!rings_intersect(
            &SQ,
            &[[20.0, 20.0], [21.0, 20.0], [21.0, 21.0]]
        ));
        assert_eq!(signed_area(&SQ), 100.0);
    }

    #[test]
    fn clipping() {
        let c = clip_to_box(&SQ, [[5.0, -1.0], [20.0, 5.0]]);
        assert!((signed_area(&c) - 25.0).abs() < 1e-9, "{c:?}");
        let (p, q) =
            clip_segment_to_box([-5.0, 5.0], [15.0, 5.0], [[0.0, 0.0], [10.0, 10.0]]).unwrap();
        assert_eq!((p, q), ([0.0, 5.0], [10.0, 5.0]));
        assert!(
            clip_segment_to_box([-5.0, 20.0], [15.0, 20.0], [[0.0, 0.0], [10.0, 10.0]]).is_none()
        );
    }
}
