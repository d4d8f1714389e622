//! `map.png` of an outdoor plan, seen from above in the map's east-north frame: building
//! footprints, landmarks (the ones the formula avoids in red, the ones the path visits in
//! green) with their names (the task's large; the others small, where they fit), the planned
//! path (and the flown one), a legend, a scale bar and the OpenStreetMap attribution the
//! licence asks for.

use crate::outdoor::map::landmarks::{Geometry, Polygon};
use crate::outdoor::map::CityMap;
use crate::picture::canvas::{Canvas, Rgb};
use std::collections::BTreeSet;

pub const PATH: Rgb = [230, 0, 230];
/// The flown path, over the planned one.
pub const FLOWN: Rgb = [20, 40, 120];
const BACKGROUND: Rgb = [246, 244, 238];
const BUILDING: Rgb = [218, 214, 208];
const BUILDING_EDGE: Rgb = [175, 170, 165];
const LANDMARK: Rgb = [190, 205, 240];
const LANDMARK_EDGE: Rgb = [50, 80, 170];
const AVOIDED: Rgb = [245, 150, 150];
const AVOIDED_EDGE: Rgb = [200, 0, 0];
const VISITED: Rgb = [150, 220, 150];
const VISITED_EDGE: Rgb = [0, 130, 0];
const INK: Rgb = [0, 0, 0];
/// Names of the landmarks the task is not about.
const PLAIN_LABEL: Rgb = [90, 100, 130];
const WHITE: Rgb = [255, 255, 255];

pub const ATTRIBUTION: &str = "© OpenStreetMap contributors";

/// What one outdoor plan shows.
#[derive(Debug, Clone, Copy)]
pub struct OutdoorPlanView<'a> {
    pub city: &'a CityMap,
    /// The path, east-north metres in the city's frame.
    pub path_en: &'a [[f64; 2]],
    /// The path flown (ground truth), drawn over the plan; empty for a plan alone.
    pub flown_en: &'a [[f64; 2]],
    /// Indices into `city.landmarks` of the landmarks the formula must avoid.
    pub avoided: &'a BTreeSet<usize>,
    /// Indices of the landmarks the path visits.
    pub visited: &'a BTreeSet<usize>,
    /// The formula, printed above the map.
    pub title: &'a str,
}

/// Where the map's square sits on the canvas.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    pub left: f64,
    pub top: f64,
    pub px_per_m: f64,
    pub min_en: [f64; 2],
    pub max_n: f64,
}

const MAP_PX: f64 = 800.0;
const LEGEND_W: f64 = 280.0;

impl Layout {
    /// The city's bounds, widened to hold the whole path.
    pub fn new(city: &CityMap, path_en: &[[f64; 2]]) -> Self {
        let [mut lo, mut hi] = city.bounds_en;
        for p in path_en {
            for i in 0..2 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0);
        Self {
            left: 20.0,
            top: 50.0,
            px_per_m: MAP_PX / extent,
            min_en: lo,
            max_n: lo[1] + extent,
        }
    }

    pub fn px(&self, en: [f64; 2]) -> [f64; 2] {
        [
            self.left + (en[0] - self.min_en[0]) * self.px_per_m,
            self.top + (self.max_n - en[1]) * self.px_per_m,
        ]
    }
}

pub fn draw(v: &OutdoorPlanView<'_>) -> Canvas {
    let layout = Layout::new(v.city, v.path_en);
    let width = (layout.left + MAP_PX + 20.0 + LEGEND_W) as u32;
    let height = (layout.top + MAP_PX + 50.0) as u32;
    let mut c = Canvas::new(width, height, WHITE);
    c.fill_rect(
        layout.left,
        layout.top,
        layout.left + MAP_PX,
        layout.top + MAP_PX,
        BACKGROUND,
    );
    let to_px = |lat_lon: [f64; 2]| layout.px(v.city.frame.to_en(lat_lon));
    let rings = |p: &Polygon| -> Vec<Vec<[f64; 2]>> {
        std::iter::once(&p.outer)
            .chain(&p.holes)
            .map(|r| r.iter().map(|&q| to_px(q)).collect())
            .collect()
    };
    c.set_clip(Some([
        layout.left,
        layout.top,
        layout.left + MAP_PX,
        layout.top + MAP_PX,
    ]));
    // Plain landmark areas (parks, districts) under the buildings, so they do not hide them.
    for (i, l) in v.city.landmarks.iter().enumerate() {
        if let (false, false, Geometry::Polygons(polys)) =
            (v.avoided.contains(&i), v.visited.contains(&i), &l.geometry)
        {
            for p in polys {
                c.fill_polygon(&rings(p), LANDMARK);
            }
        }
    }
    for b in &v.city.buildings {
        for p in &b.footprint {
            let r = rings(p);
            c.fill_polygon(&r, BUILDING);
            c.ring_outline(&r[0], 1.0, BUILDING_EDGE);
        }
    }
    // Plain landmarks first, so avoided and visited ones are drawn over them.
    let order = (0..v.city.landmarks.len())
        .filter(|i| !v.avoided.contains(i) && !v.visited.contains(i))
        .chain(v.visited.iter().copied())
        .chain(v.avoided.iter().copied());
    for i in order {
        let (fill, edge) = if v.avoided.contains(&i) {
            (AVOIDED, AVOIDED_EDGE)
        } else if v.visited.contains(&i) {
            (VISITED, VISITED_EDGE)
        } else {
            (LANDMARK, LANDMARK_EDGE)
        };
        let emphasised = fill != LANDMARK;
        match &v.city.landmarks[i].geometry {
            Geometry::Point(p) => {
                let [x, y] = to_px(*p);
                let r = if emphasised { 7.0 } else { 3.5 };
                c.disc(x, y, r + 1.5, edge);
                c.disc(x, y, r, fill);
            }
            Geometry::Line(points) => {
                let pts: Vec<[f64; 2]> = points.iter().map(|&q| to_px(q)).collect();
                c.polyline(&pts, if emphasised { 4.0 } else { 2.0 }, edge);
            }
            Geometry::Polygons(polys) => {
                for p in polys {
                    let r = rings(p);
                    if emphasised {
                        c.fill_polygon(&r, fill);
                    }
                    c.ring_outline(&r[0], if emphasised { 2.5 } else { 1.0 }, edge);
                }
            }
        }
    }
    c.polyline(
        v.path_en
            .iter()
            .map(|&p| layout.px(p))
            .collect::<Vec<_>>()
            .as_slice(),
        3.0,
        PATH,
    );
    c.polyline(
        v.flown_en
            .iter()
            .map(|&p| layout.px(p))
            .collect::<Vec<_>>()
            .as_slice(),
        1.5,
        FLOWN,
    );
    if let (Some(&first), Some(&last)) = (v.path_en.first(), v.path_en.last()) {
        c.start_mark(layout.px(first));
        c.end_mark(layout.px(last));
    }
    // Every other landmark's name, small and grey, where it does not cover a name already
    // placed (the task's names are placed first, so they always show). A label's box runs
    // from over its capitals' accents to under its descenders.
    let task_box = |i: usize| {
        let [x, y] = to_px(anchor(&v.city.landmarks[i].geometry));
        let w = Canvas::text_width(&v.city.landmarks[i].name, 2);
        [x + 8.0, y - 12.0, x + 12.0 + w, y + 13.0]
    };
    let mut placed: Vec<[f64; 4]> = v
        .visited
        .iter()
        .chain(v.avoided)
        .map(|&i| task_box(i))
        .collect();
    let overlaps =
        |a: &[f64; 4], b: &[f64; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    for (i, l) in v.city.landmarks.iter().enumerate() {
        if v.visited.contains(&i) || v.avoided.contains(&i) {
            continue;
        }
        let [x, y] = to_px(anchor(&l.geometry));
        let w = Canvas::text_width(&l.name, 1);
        let label = [x + 5.0, y - 5.0, x + 7.0 + w, y + 7.0];
        if !placed.iter().any(|p| overlaps(p, &label)) {
            c.text(x + 6.0, y - 3.0, 1, &l.name, PLAIN_LABEL);
            placed.push(label);
        }
    }
    // Labels of the landmarks the task is about, on a white patch so they read over anything.
    for &i in v.visited.iter().chain(v.avoided) {
        let l = &v.city.landmarks[i];
        let [x, y] = to_px(anchor(&l.geometry));
        let w = Canvas::text_width(&l.name, 2);
        c.fill_rect(x + 8.0, y - 12.0, x + 12.0 + w, y + 13.0, WHITE);
        let ink = if v.avoided.contains(&i) {
            AVOIDED_EDGE
        } else {
            VISITED_EDGE
        };
        c.text(x + 10.0, y - 7.0, 2, &l.name, ink);
    }
    c.set_clip(None);
    c.text(layout.left, 14.0, 2, v.title, INK);
    legend(&mut c, layout.left + MAP_PX + 20.0, layout.top);
    scale_bar(&mut c, &layout);
    let w = Canvas::text_width(ATTRIBUTION, 2);
    let (ax, ay) = (layout.left + MAP_PX - w - 6.0, layout.top + MAP_PX - 20.0);
    c.fill_rect(ax - 4.0, ay - 4.0, ax + w + 2.0, ay + 20.0, WHITE);
    c.text(ax, ay, 2, ATTRIBUTION, INK);
    c
}

/// A point to hang a label on: the point itself, a line's first vertex, a polygon's mean vertex.
fn anchor(g: &Geometry) -> [f64; 2] {
    match g {
        Geometry::Point(p) => *p,
        Geometry::Line(points) => points[0],
        Geometry::Polygons(polys) => {
            let ring = &polys[0].outer;
            let n = ring.len() as f64;
            let sum = ring
                .iter()
                .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
            [sum[0] / n, sum[1] / n]
        }
    }
}

fn legend(c: &mut Canvas, x: f64, y: f64) {
    c.text(x, y, 2, "Legend", INK);
    let row = |i: usize| y + 30.0 * i as f64;
    c.legend_row(x, row(1), "Path", |c, [cx, cy]| {
        c.line([cx - 20.0, cy], [cx + 20.0, cy], 3.0, PATH)
    });
    for (i, (fill, edge, label)) in [
        (VISITED, VISITED_EDGE, "Visited"),
        (AVOIDED, AVOIDED_EDGE, "Avoided"),
        (LANDMARK, LANDMARK_EDGE, "Landmark"),
        (BUILDING, BUILDING_EDGE, "Building"),
    ]
    .into_iter()
    .enumerate()
    {
        c.legend_row(x, row(2 + i), label, |c, [cx, cy]| {
            c.fill_rect(cx - 12.0, cy - 9.0, cx + 12.0, cy + 9.0, edge);
            c.fill_rect(cx - 10.0, cy - 7.0, cx + 10.0, cy + 7.0, fill);
        });
    }
    c.legend_row(x, row(6), "Start", Canvas::start_mark);
    c.legend_row(x, row(7), "End", Canvas::end_mark);
    c.legend_row(x, row(8) + 6.0, "North", |c, [cx, cy]| {
        let top = cy - 13.0;
        c.line([cx, cy + 11.0], [cx, top], 3.0, INK);
        c.line([cx, top], [cx - 6.0, top + 8.0], 3.0, INK);
        c.line([cx, top], [cx + 6.0, top + 8.0], 3.0, INK);
    });
}

/// A bar of a round length (1, 2 or 5 times a power of ten metres) near a fifth of the map.
fn scale_bar(c: &mut Canvas, layout: &Layout) {
    let target_m = MAP_PX / 5.0 / layout.px_per_m;
    let power = 10f64.powf(target_m.log10().floor());
    let metres = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * power)
        .find(|&m| m <= target_m)
        .unwrap_or(power);
    let label = if metres >= 1000.0 {
        format!("{} km", metres / 1000.0)
    } else {
        format!("{metres} m")
    };
    c.scale_bar(
        layout.left,
        layout.top + MAP_PX + 25.0,
        metres * layout.px_per_m,
        &label,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::outdoor::map::{EnuFrame, Landmark, OsmKind};

    fn landmark(name: &str, lat_lon: [f64; 2]) -> Landmark {
        Landmark {
            name: name.into(),
            kind: OsmKind::Node,
            osm_id: 1,
            tags: Default::default(),
            geometry: Geometry::Point(lat_lon),
        }
    }

    #[test]
    fn the_path_avoided_and_visited_landmarks_and_attribution_are_drawn() {
        let frame = EnuFrame::new([43.0, 7.0]);
        let at = |e: f64, n: f64| frame.to_wgs84([e, n, 0.0]);
        let city = CityMap {
            frame,
            bounds_en: [[-100.0, -100.0], [100.0, 100.0]],
            landmarks: vec![
                landmark("Goal", {
                    let p = at(50.0, 50.0);
                    [p[0], p[1]]
                }),
                landmark("Keep Out", {
                    let p = at(-50.0, 50.0);
                    [p[0], p[1]]
                }),
            ],
            buildings: Vec::new(),
            roads: Vec::new(),
            areas: Vec::new(),
        };
        let path = [[0.0, 0.0], [50.0, 0.0], [50.0, 50.0]];
        let (visited, avoided) = (BTreeSet::from([0]), BTreeSet::from([1]));
        let c = draw(&OutdoorPlanView {
            city: &city,
            path_en: &path,
            flown_en: &[],
            avoided: &avoided,
            visited: &visited,
            title: "F goal & G ~ keep_out",
        });
        let layout = Layout::new(&city, &path);
        let [x, y] = layout.px([25.0, 0.0]);
        assert_eq!(c.get(x as u32, y as u32), Some(PATH));
        let [x, y] = layout.px([-50.0, 50.0]);
        assert_eq!(c.get(x as u32, y as u32), Some(AVOIDED));
        let [x, y] = layout.px([50.0, 50.0]);
        assert_ne!(c.get(x as u32, y as u32), Some(LANDMARK));
        // Nothing of the path strays to where it never went.
        let [x, y] = layout.px([-50.0, -50.0]);
        assert_eq!(c.get(x as u32, y as u32), Some(BACKGROUND));
        // The attribution's box, bottom right of the map, holds its letters.
        let right = (layout.left + MAP_PX) as u32;
        let w = Canvas::text_width(ATTRIBUTION, 2) as u32;
        let top = (layout.top + MAP_PX) as u32 - 20;
        let ink = (top..top + 14)
            .flat_map(|y| (right - w - 6..right).map(move |x| (x, y)))
            .filter(|&(x, y)| c.get(x, y) == Some(INK))
            .count();
        assert!(ink > 300, "the attribution is drawn ({ink} ink pixels)");
    }
}
