//! Landmarks in the planning plane (ENU metres), the obstacles ("holes") they make, and a
//! bucket grid so segment and overlap tests only look at nearby shapes.

use crate::geom::{self, P2};
use crate::outdoor::map::{CityMap, Geometry};

/// A landmark's shape on the ground.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Point(P2),
    Line(Vec<P2>),
    /// Outer rings.
    Area(Vec<Vec<P2>>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct SceneLandmark {
    pub name: String,
    /// The name the name -> tags export gives it when another spelling of its name is the
    /// same atom (`Gregory's Coffee (5th Avenue)`, see `map::export::export_names`); the
    /// language side may write either.
    pub alias: Option<String>,
    pub shape: Shape,
}

/// What the partition is built over: a box and the landmarks in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub bounds: [P2; 2],
    pub landmarks: Vec<SceneLandmark>,
}

impl Scene {
    /// Projects a city's landmarks into its ENU frame.
    pub fn from_city(city: &CityMap) -> Scene {
        let en = |p: &[f64; 2]| city.frame.to_en(*p);
        let exported = crate::outdoor::map::export::export_names(&city.landmarks);
        let landmarks = city
            .landmarks
            .iter()
            .zip(exported)
            .map(|(l, export)| SceneLandmark {
                name: l.name.clone(),
                alias: (export != l.name).then_some(export),
                shape: match &l.geometry {
                    Geometry::Point(p) => Shape::Point(en(p)),
                    Geometry::Line(pts) => Shape::Line(pts.iter().map(en).collect()),
                    // Outer rings only: a footprint is a hole in the free map, and a
                    // courtyard is reached by flying over the footprint, which plans do not.
                    Geometry::Polygons(polygons) => Shape::Area(
                        polygons
                            .iter()
                            .map(|p| p.outer.iter().map(en).collect())
                            .collect(),
                    ),
                },
            })
            .collect();
        Scene {
            bounds: city.bounds_en,
            landmarks,
        }
    }
}

/// Rings standing for a landmark's area: a point becomes a square of half-side `half_m`.
pub fn touch_rings(shape: &Shape, half_m: f64) -> Vec<Vec<P2>> {
    match shape {
        Shape::Point([x, y]) => vec![vec![
            [x - half_m, y - half_m],
            [x + half_m, y - half_m],
            [x + half_m, y + half_m],
            [x - half_m, y + half_m],
        ]],
        Shape::Area(rings) => rings.clone(),
        Shape::Line(_) => Vec::new(),
    }
}

/// Items bucketed by bounding box on a uniform grid.
#[derive(Debug, Clone)]
pub struct GridIndex {
    origin: P2,
    cell_m: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<u32>>,
}

impl GridIndex {
    pub fn new(bounds: [P2; 2], cell_m: f64) -> Self {
        let nx = (((bounds[1][0] - bounds[0][0]) / cell_m).ceil() as usize).max(1);
        let ny = (((bounds[1][1] - bounds[0][1]) / cell_m).ceil() as usize).max(1);
        GridIndex {
            origin: bounds[0],
            cell_m,
            nx,
            ny,
            buckets: vec![Vec::new(); nx * ny],
        }
    }

    /// Bucket ranges a box covers (clamped, so shapes past the edge land in edge buckets).
    fn range(
        &self,
        bb: [P2; 2],
    ) -> (
        std::ops::RangeInclusive<usize>,
        std::ops::RangeInclusive<usize>,
    ) {
        let c = |v: f64, o: f64, n: usize| {
            (((v - o) / self.cell_m).floor().max(0.0) as usize).min(n - 1)
        };
        (
            c(bb[0][0], self.origin[0], self.nx)..=c(bb[1][0], self.origin[0], self.nx),
            c(bb[0][1], self.origin[1], self.ny)..=c(bb[1][1], self.origin[1], self.ny),
        )
    }

    pub fn insert(&mut self, bb: [P2; 2], id: u32) {
        let (xs, ys) = self.range(bb);
        for y in ys {
            for x in xs.clone() {
                self.buckets[y * self.nx + x].push(id);
            }
        }
    }

    /// Ids whose boxes may overlap `bb`, sorted and distinct, into `out`.
    pub fn query(&self, bb: [P2; 2], out: &mut Vec<u32>) {
        out.clear();
        let (xs, ys) = self.range(bb);
        for y in ys {
            for x in xs.clone() {
                out.extend_from_slice(&self.buckets[y * self.nx + x]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The holes cut out of the free region, with their edges bucketed for segment tests.
#[derive(Debug, Clone)]
pub struct Holes {
    pub rings: Vec<Vec<P2>>,
    boxes: Vec<[P2; 2]>,
    index: GridIndex,
    edges: Vec<(P2, P2)>,
    edge_index: GridIndex,
}

fn boxes_overlap(a: [P2; 2], b: [P2; 2]) -> bool {
    a[0][0] <= b[1][0] && b[0][0] <= a[1][0] && a[0][1] <= b[1][1] && b[0][1] <= a[1][1]
}

impl Holes {
    /// Landmark areas no larger than `max_area_m2` and a square around each point landmark.
    /// Larger areas (a campus, a park) stay flyable: being over them is being at them.
    pub fn new(scene: &Scene, point_half_m: f64, max_area_m2: f64) -> Holes {
        let mut rings = Vec::new();
        for l in &scene.landmarks {
            let keep = match &l.shape {
                Shape::Point(_) => true,
                Shape::Area(rs) => {
                    rs.iter().map(|r| geom::signed_area(r).abs()).sum::<f64>() <= max_area_m2
                }
                Shape::Line(_) => false,
            };
            if keep {
                rings.extend(
                    touch_rings(&l.shape, point_half_m)
                        .into_iter()
                        .filter(|r| r.len() >= 3),
                );
            }
        }
        Holes::from_rings(rings, scene.bounds)
    }

    /// Holes from rings (building footprints for the street grid), bucketed over `bounds`.
    pub fn from_rings(rings: Vec<Vec<P2>>, bounds: [P2; 2]) -> Holes {
        let rings: Vec<Vec<P2>> = rings.into_iter().filter(|r| r.len() >= 3).collect();
        let boxes: Vec<[P2; 2]> = rings
            .iter()
            .map(|r| geom::bbox(r.iter().copied()).expect("rings have points"))
            .collect();
        let mut index = GridIndex::new(bounds, 25.0);
        for (i, bb) in boxes.iter().enumerate() {
            index.insert(*bb, i as u32);
        }
        let edges: Vec<(P2, P2)> = rings.iter().flat_map(|r| geom::edges(r)).collect();
        let mut edge_index = GridIndex::new(bounds, 10.0);
        for (i, &(a, b)) in edges.iter().enumerate() {
            edge_index.insert(geom::bbox([a, b]).expect("two points"), i as u32);
        }
        Holes {
            rings,
            boxes,
            index,
            edges,
            edge_index,
        }
    }

    pub fn contains(&self, p: P2, scratch: &mut Vec<u32>) -> bool {
        self.index.query([p, p], scratch);
        scratch.iter().any(|&i| {
            boxes_overlap(self.boxes[i as usize], [p, p])
                && geom::point_in_ring(p, &self.rings[i as usize])
        })
    }

    /// Whether segment `ab`, one end of which is outside every hole, touches one: it then must cross
    /// a hole's edge, so only nearby edges are tested.
    pub fn blocks(&self, a: P2, b: P2, scratch: &mut Vec<u32>) -> bool {
        let bb = geom::bbox([a, b]).expect("two points");
        self.edge_index.query(bb, scratch);
        scratch.iter().any(|&i| {
            let (p, q) = self.edges[i as usize];
            boxes_overlap(bb, geom::bbox([p, q]).expect("two points"))
                && geom::segments_intersect(a, b, p, q)
        })
    }
}
