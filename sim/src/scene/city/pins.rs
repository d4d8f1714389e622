//! Landmark markers drawn into the city, so a photo of a landmark can be judged by its pixels:
//! a point landmark gets a beacon (a pole with a block on top) in its tint, an area landmark
//! gets its footprint tinted on the ground, the buildings standing on it recoloured and a
//! beacon at its centre. The
//! tints are saturated hues that nothing else in the city has, so [`tint_share`] can count a
//! pin's pixels under the matte shading.

use super::mesh::CityMesh;
use super::prism::{extrude, flat_area, EnPolygon};
use super::CityScene;
use crate::model::colour::hsv;
use aerie_agent::flying::vehicle::Image;
use aerie_agent::geom::point_in_ring;
use aerie_agent::outdoor::map::{EnuFrame, Geometry};

/// A landmark to mark in the drawn city.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkPin {
    pub name: String,
    /// ENU metres: a point, or the outer rings of an area
    pub shape: PinShape,
    /// sRGB, distinct per pin so a photo can be judged by its pixels
    pub tint: [u8; 3],
    pub kind: PinKind,
}

/// How loudly a landmark is marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PinKind {
    /// A landmark the task is about: a tall beacon in its tint, its footprint and buildings
    /// tinted, so a photo of it is judged by its pixels.
    #[default]
    Task,
    /// Any other landmark of the map: a short marker in [`PLAIN_MARKER`], an unsaturated
    /// colour [`tint_share`] never counts, so it marks the place without faking a task pin.
    Plain,
}

/// The plain markers' colour: a pale slate, saturation 0.2.
pub const PLAIN_MARKER: [u8; 3] = [150, 160, 190];
/// A plain marker's height: a lamp-post-like pole with its block at the top.
pub const PLAIN_MARKER_HEIGHT_M: f64 = 8.0;

#[derive(Debug, Clone, PartialEq)]
pub enum PinShape {
    /// `[east, north]` metres.
    Point([f64; 2]),
    /// Outer rings, `[east, north]` metres, without their closing vertex (a repeated one is
    /// tolerated).
    Area(Vec<Vec<[f64; 2]>>),
}

impl PinShape {
    /// A landmark's geometry (`[lat, lon]`) in `frame`'s metres: polygons keep their outer
    /// rings, a line (rare once route relations are dropped) is marked at its middle vertex.
    pub fn from_geometry(geometry: &Geometry, frame: &EnuFrame) -> PinShape {
        match geometry {
            Geometry::Point(p) => PinShape::Point(frame.to_en(*p)),
            Geometry::Line(line) => PinShape::Point(frame.to_en(line[line.len() / 2])),
            Geometry::Polygons(polygons) => PinShape::Area(
                polygons
                    .iter()
                    .map(|p| p.outer.iter().map(|&q| frame.to_en(q)).collect())
                    .collect(),
            ),
        }
    }
}

/// The beacon of a point landmark: a pole this tall... The forward camera (10 degrees down,
/// 70 across at 4:3) sees from about 38 degrees below the horizon to 18 above, so a short
/// beacon would leave the view as the drone comes near it (a 12 m one shows from 23 m away
/// at 30 m up, and the drone photographs from within the visit distance). Rising through any
/// cruise layer, the pole is in view from every distance, like a map pin in the sky.
pub const BEACON_HEIGHT_M: f64 = 150.0;
/// ...this wide...
const POLE_SIDE_M: f64 = 2.0;
/// ...with a block this big at its top, so it shows from a street away.
const MARKER_SIDE_M: f64 = 4.0;
/// Tinted ground lies above the city's areas (0.02 m) and roads (0.04 m), so it shows
/// through neither.
const PIN_AREA_Z_M: f32 = 0.06;

/// Hues [`pin_tints`] hands out, 30 degrees apart: wider than twice [`HUE_TOLERANCE_DEG`],
/// so no two are confused.
const PIN_HUES: usize = 12;
/// A pixel shows a tint when its hue is this close (degrees)...
const HUE_TOLERANCE_DEG: f64 = 12.0;
/// ...and it is this saturated and bright. The city's own colours (stone, brick, asphalt,
/// grass, water, sky) are all below 0.55 saturation.
const MIN_SATURATION: f64 = 0.65;
const MIN_VALUE: f64 = 0.08;

/// `n` tints for `n` pins: fully saturated hues 30 degrees apart, in an order that puts
/// neighbours in the list far apart on the colour wheel. Past 12 they repeat, and
/// [`tint_share`] cannot tell pins of one hue apart.
pub fn pin_tints(n: usize) -> Vec<[u8; 3]> {
    // 5 is coprime with 12: steps of 150 degrees visit every hue once.
    (0..n)
        .map(|i| hue_rgb(((i * 5) % PIN_HUES) as f64 * 360.0 / PIN_HUES as f64))
        .collect()
}

/// A fully saturated, full-value colour of hue `hue_deg`.
fn hue_rgb(hue_deg: f64) -> [u8; 3] {
    let h = hue_deg.rem_euclid(360.0) / 60.0;
    let x = 1.0 - (h % 2.0 - 1.0).abs();
    let (r, g, b) = match h as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    [r, g, b].map(|c: f64| (c * 255.0).round() as u8)
}

/// The pins of a task over `city`: each landmark named in `task` in a tint of its own, the
/// tints handed out in the names' sorted order (so the twin, `aerie sitl` and the judge agree
/// on them from the names alone), and a plain marker for every other landmark.
pub fn city_pins(
    city: &aerie_agent::outdoor::map::CityMap,
    task: &std::collections::BTreeSet<String>,
) -> Vec<LandmarkPin> {
    city.landmarks
        .iter()
        .map(|l| {
            let tint = task_tint(task, &l.name);
            LandmarkPin {
                name: l.name.clone(),
                shape: PinShape::from_geometry(&l.geometry, &city.frame),
                tint: tint.unwrap_or(PLAIN_MARKER),
                kind: if tint.is_some() {
                    PinKind::Task
                } else {
                    PinKind::Plain
                },
            }
        })
        .collect()
}

/// The tint of `name` among the task's landmarks (see [`city_pins`]).
pub fn task_tint(task: &std::collections::BTreeSet<String>, name: &str) -> Option<[u8; 3]> {
    let i = task.iter().position(|n| n == name)?;
    pin_tints(task.len()).get(i).copied()
}

/// Share of the image's pixels that show `tint`: hue within 12 degrees and saturated, at any
/// brightness, so the sunlit and the shaded sides of a pin both count. 0 for an unsaturated
/// tint, which the city's own colours could fake.
pub fn tint_share(image: &Image, tint: [u8; 3]) -> f64 {
    let (hue, sat, _) = hsv(tint);
    if sat < MIN_SATURATION || image.width == 0 || image.height == 0 {
        return 0.0;
    }
    let matching = image
        .pixels()
        .filter(|p| {
            let (h, s, v) = hsv([p[0], p[1], p[2]]);
            let d = (h - hue).abs();
            s >= MIN_SATURATION && v >= MIN_VALUE && d.min(360.0 - d) <= HUE_TOLERANCE_DEG
        })
        .count();
    matching as f64 / (f64::from(image.width) * f64::from(image.height))
}

/// The scene's mesh with `pins` drawn in: beacons and tinted footprints appended, and every
/// building whose footprint's centre lies inside an area pin painted in its tint.
pub fn pinned_mesh(scene: &CityScene, pins: &[LandmarkPin]) -> CityMesh {
    let mut mesh = scene.mesh.clone();
    for pin in pins {
        let [r, g, b] = pin.tint;
        let tint = [r, g, b, 255];
        if pin.kind == PinKind::Plain {
            let [r, g, b] = PLAIN_MARKER;
            let at = match &pin.shape {
                PinShape::Point(p) => *p,
                PinShape::Area(rings) => mean_vertex(rings),
            };
            beacon(
                at,
                PLAIN_MARKER_HEIGHT_M,
                1.0,
                2.0,
                [r, g, b, 255],
                &mut mesh,
            );
            continue;
        }
        match &pin.shape {
            PinShape::Point(p) => beacon(
                *p,
                BEACON_HEIGHT_M,
                POLE_SIDE_M,
                MARKER_SIDE_M,
                tint,
                &mut mesh,
            ),
            PinShape::Area(rings) => {
                for ring in rings {
                    let polygon = EnPolygon {
                        outer: ring.clone(),
                        holes: vec![],
                    };
                    flat_area(&polygon, PIN_AREA_Z_M, tint, &mut mesh);
                }
                // And a beacon at its centre (the mean of its vertices, where the drone aims
                // its photo): a tinted footprint near the drone lies under the camera's view,
                // and one that does not triangulate (a self-touching ring) is not drawn.
                beacon(
                    mean_vertex(rings),
                    BEACON_HEIGHT_M,
                    POLE_SIDE_M,
                    MARKER_SIDE_M,
                    tint,
                    &mut mesh,
                );
                for b in &scene.buildings {
                    let range = b.vertices.start as usize..b.vertices.end as usize;
                    let centre = centre_en(&scene.mesh.positions[range.clone()]);
                    if rings.iter().any(|ring| point_in_ring(centre, ring)) {
                        mesh.colours[range].fill(tint);
                    }
                }
            }
        }
    }
    mesh
}

/// The mean of rings' vertices: where an area's beacon stands (and the drone aims).
fn mean_vertex(rings: &[Vec<[f64; 2]>]) -> [f64; 2] {
    let n = rings.iter().map(Vec::len).sum::<usize>().max(1) as f64;
    let (e, north) = rings
        .iter()
        .flatten()
        .fold((0.0, 0.0), |(e, n), p| (e + p[0], n + p[1]));
    [e / n, north / n]
}

/// A pole `pole_m` wide with a block `block_m` wide at its top, `top_m` tall, at `at`.
fn beacon(at: [f64; 2], top_m: f64, pole_m: f64, block_m: f64, tint: [u8; 4], mesh: &mut CityMesh) {
    let square = |side: f64| {
        let h = side / 2.0;
        EnPolygon {
            outer: vec![
                [at[0] - h, at[1] - h],
                [at[0] + h, at[1] - h],
                [at[0] + h, at[1] + h],
                [at[0] - h, at[1] + h],
            ],
            holes: vec![],
        }
    };
    extrude(&square(pole_m), 0.0, top_m, tint, tint, mesh);
    extrude(&square(block_m), top_m - block_m, top_m, tint, tint, mesh);
}

/// The mean of the vertices' `[east, north]`: inside a convex footprint, and inside most
/// others.
fn centre_en(positions: &[[f32; 3]]) -> [f64; 2] {
    let n = positions.len().max(1) as f64;
    let (e, north) = positions.iter().fold((0.0, 0.0), |(e, n), p| {
        (e + f64::from(p[0]), n + f64::from(p[1]))
    });
    [e / n, north / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(rgb: [u8; 3], n: u32) -> Image {
        Image {
            width: n,
            height: 1,
            rgba: (0..n).flat_map(|_| [rgb[0], rgb[1], rgb[2], 255]).collect(),
        }
    }

    #[test]
    fn every_tint_reads_as_itself_only_even_in_shade() {
        let tints = pin_tints(12);
        for (i, &t) in tints.iter().enumerate() {
            // Matte shading scales the linear colour; a pure power curve keeps the hue.
            let shaded = t.map(|c| ((f64::from(c) / 255.0).powf(2.2) * 0.3).powf(1.0 / 2.2));
            let shaded = shaded.map(|c| (c * 255.0).round() as u8);
            for (j, &other) in tints.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert_eq!(tint_share(&solid(t, 3), other), want, "{t:?} vs {other:?}");
                assert_eq!(tint_share(&solid(shaded, 3), other), want, "{shaded:?}");
            }
        }
    }

    #[test]
    fn the_citys_own_colours_are_no_tint() {
        // Stone, brick, asphalt, grass ground, park, water and the sky.
        let city = [
            [196, 190, 178],
            [186, 160, 140],
            [80, 80, 84],
            [150, 158, 140],
            [110, 160, 90],
            [90, 140, 190],
            [160, 196, 232],
        ];
        for c in city {
            for t in pin_tints(12) {
                assert_eq!(tint_share(&solid(c, 2), t), 0.0, "{c:?} read as {t:?}");
            }
        }
        assert_eq!(tint_share(&solid([200, 200, 200], 2), [200, 200, 200]), 0.0);
    }

    /// Two 10 m buildings side by side: one at x 0..10, one at x 20..30.
    fn two_buildings() -> CityScene {
        use super::super::SceneBuilding;
        use aerie_agent::outdoor::map::OsmKind;
        let mut mesh = CityMesh::default();
        let mut buildings = vec![];
        for (id, x) in [(1, 0.0), (2, 20.0)] {
            let (v, i) = (mesh.vertex_count() as u32, mesh.indices.len() as u32);
            let square = EnPolygon {
                outer: vec![[x, 0.0], [x + 10.0, 0.0], [x + 10.0, 10.0], [x, 10.0]],
                holes: vec![],
            };
            assert!(extrude(&square, 0.0, 10.0, [1; 4], [2; 4], &mut mesh));
            buildings.push(SceneBuilding {
                osm_id: id,
                kind: OsmKind::Way,
                vertices: v..mesh.vertex_count() as u32,
                indices: i..mesh.indices.len() as u32,
                min_height_m: 0.0,
                height_m: 10.0,
            });
        }
        CityScene {
            origin_lat_lon: [0.0, 0.0],
            bounds_en: [[-50.0, -50.0], [50.0, 50.0]],
            mesh,
            buildings,
        }
    }

    #[test]
    fn an_area_pin_tints_the_building_standing_on_it_and_a_point_pin_gets_a_beacon() {
        let scene = two_buildings();
        let tints = pin_tints(2);
        let pins = [
            LandmarkPin {
                name: "first".into(),
                shape: PinShape::Area(vec![vec![
                    [-1.0, -1.0],
                    [11.0, -1.0],
                    [11.0, 11.0],
                    [-1.0, 11.0],
                ]]),
                tint: tints[0],
                kind: PinKind::Task,
            },
            LandmarkPin {
                name: "mast".into(),
                shape: PinShape::Point([40.0, 40.0]),
                tint: tints[1],
                kind: PinKind::Task,
            },
        ];
        let mesh = pinned_mesh(&scene, &pins);
        let rgba = |t: [u8; 3]| [t[0], t[1], t[2], 255];
        let first = &scene.buildings[0].vertices;
        let second = &scene.buildings[1].vertices;
        let colours = |r: &std::ops::Range<u32>| &mesh.colours[r.start as usize..r.end as usize];
        assert!(colours(first).iter().all(|&c| c == rgba(tints[0])));
        assert_eq!(
            colours(second),
            &scene.mesh.colours[second.start as usize..second.end as usize]
        );
        // After the scene: the tinted ground (2 triangles) and the area's beacon at its
        // centre, then the point's beacon; a beacon is a pole and a block, each 4 walls and a
        // roof (10 triangles), and the block's underside (2).
        let beacon_triangles = 10 + 10 + 2;
        let added = mesh.triangle_count() - scene.mesh.triangle_count();
        assert_eq!(added, 2 + 2 * beacon_triangles);
        let area_end =
            mesh.vertex_count() - (mesh.vertex_count() - scene.mesh.vertex_count() - 4) / 2;
        let (area_beacon, point_beacon) = (
            &mesh.positions[scene.mesh.vertex_count() + 4..area_end],
            &mesh.positions[area_end..],
        );
        for (beacon, at) in [(area_beacon, 5.0), (point_beacon, 40.0)] {
            let top = beacon.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
            assert_eq!(f64::from(top), BEACON_HEIGHT_M);
            assert!(beacon
                .iter()
                .all(|p| (p[0] - at).abs() <= 2.0 && (p[1] - at).abs() <= 2.0));
        }
        assert!(mesh.colours[area_end..]
            .iter()
            .all(|&c| c == rgba(tints[1])));
    }

    #[test]
    fn a_plain_marker_is_short_unsaturated_and_recolours_nothing() {
        let scene = two_buildings();
        let pins = [LandmarkPin {
            name: "plain".into(),
            shape: PinShape::Area(vec![vec![
                [-1.0, -1.0],
                [11.0, -1.0],
                [11.0, 11.0],
                [-1.0, 11.0],
            ]]),
            tint: PLAIN_MARKER,
            kind: PinKind::Plain,
        }];
        let mesh = pinned_mesh(&scene, &pins);
        // The buildings keep their colours; only a marker was added, at the area's centre.
        let n = scene.mesh.vertex_count();
        assert_eq!(&mesh.colours[..n], &scene.mesh.colours[..]);
        let marker = &mesh.positions[n..];
        let top = marker.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
        assert_eq!(f64::from(top), PLAIN_MARKER_HEIGHT_M);
        assert!(marker
            .iter()
            .all(|p| (p[0] - 5.0).abs() <= 1.0 && (p[1] - 5.0).abs() <= 1.0));
        // Its colour is one no photo judge counts.
        let image = Image {
            width: 1,
            height: 1,
            rgba: vec![PLAIN_MARKER[0], PLAIN_MARKER[1], PLAIN_MARKER[2], 255],
        };
        assert_eq!(tint_share(&image, PLAIN_MARKER), 0.0);
        assert!(pin_tints(12).iter().all(|&t| tint_share(&image, t) == 0.0));
    }

    #[test]
    fn a_landmarks_geometry_becomes_a_pin_in_scene_metres() {
        use aerie_agent::outdoor::map::Polygon;
        let frame = EnuFrame::new([43.7393, 7.4279]);
        let ll = |e: f64, n: f64| {
            let g = frame.to_wgs84([e, n, 0.0]);
            [g[0], g[1]]
        };
        let near = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6;
        match PinShape::from_geometry(&Geometry::Point(ll(30.0, -20.0)), &frame) {
            PinShape::Point(p) => assert!(near(p, [30.0, -20.0]), "{p:?}"),
            other => panic!("{other:?}"),
        }
        let line = Geometry::Line(vec![ll(0.0, 0.0), ll(10.0, 0.0), ll(20.0, 0.0)]);
        match PinShape::from_geometry(&line, &frame) {
            PinShape::Point(p) => assert!(near(p, [10.0, 0.0]), "{p:?}"),
            other => panic!("{other:?}"),
        }
        let square = vec![ll(0.0, 0.0), ll(10.0, 0.0), ll(10.0, 10.0), ll(0.0, 10.0)];
        let polygon = Polygon {
            outer: square,
            holes: vec![vec![ll(4.0, 4.0), ll(6.0, 4.0), ll(6.0, 6.0)]],
        };
        match PinShape::from_geometry(&Geometry::Polygons(vec![polygon]), &frame) {
            PinShape::Area(rings) => {
                assert_eq!(rings.len(), 1, "the outer ring only");
                assert!(near(rings[0][2], [10.0, 10.0]), "{:?}", rings[0]);
            }
            other => panic!("{other:?}"),
        }
    }
}
