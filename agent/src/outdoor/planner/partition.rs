//! The free region cut into cells: seeded Voronoi cells (spade's Delaunay triangulation) or
//! the landmark-resolution study's uniform grid, with a metric adjacency graph and each landmark's cells.
//!
//! Why flying the graph is flying the cells: an edge `i -> j` is flown as site `i` -> a
//! point `via` on the border the two cells share -> site `j`. A Voronoi cell (and a grid
//! square) is convex and holds its site, so each half lies in its own cell; an edge exists
//! only if neither half touches a hole. Hence the cells a flight passes through are exactly
//! the cells of its graph path, which is what the automaton reads.

use super::label::label;
use super::scene::{Holes, Scene};
use crate::geom::{self, P2};
use rand::{Rng, SeedableRng};
use spade::{DelaunayTriangulation, Point2, Triangulation};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PartitionKind {
    Voronoi,
    Grid,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PartitionConfig {
    pub kind: PartitionKind,
    /// Grid side, or for Voronoi the spacing that sets the number of sites (area / size²).
    pub cell_size_m: f64,
    /// Seed of the Voronoi sites.
    pub seed: u64,
    /// Half the side of the square standing for a point landmark (the landmark-resolution study's 5 m square).
    pub point_half_m: f64,
    /// Landmark areas larger than this are flown over, not cut out (see [`Holes::new`]).
    pub max_hole_area_m2: f64,
}

impl Default for PartitionConfig {
    fn default() -> Self {
        PartitionConfig {
            kind: PartitionKind::Voronoi,
            cell_size_m: 10.0,
            seed: 0,
            point_half_m: 2.5,
            max_hole_area_m2: 40_000.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PartitionError {
    #[error("cell size {0} m must be a positive number")]
    BadCellSize(f64),
    #[error("the region {width_m:.0} x {height_m:.0} m at {cell_size_m} m cells would need {cells} cells (limit {limit})")]
    TooManyCells {
        width_m: f64,
        height_m: f64,
        cell_size_m: f64,
        cells: usize,
        limit: usize,
    },
    #[error(
        "the region is {width_m} x {height_m} m: it has no area to plan over (an extract \
         whose nodes share a latitude or longitude, such as a single node); plan over a \
         larger extract or region"
    )]
    NoArea { width_m: f64, height_m: f64 },
    #[error("no free space: landmark footprints cover the whole region")]
    NoFreeSpace,
    #[error("triangulating the Voronoi sites failed: {0}")]
    Triangulation(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct PartitionCell {
    pub site: P2,
    /// The convex cell before holes are cut out.
    pub polygon: Vec<P2>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub to: u32,
    pub via: P2,
    pub cost_m: f64,
}

#[derive(Debug, Clone)]
pub struct CellGraph {
    pub kind: PartitionKind,
    pub bounds: [P2; 2],
    pub cells: Vec<PartitionCell>,
    pub edges: Vec<Vec<Edge>>,
    /// For each scene landmark (same order), the cells that touch it, sorted.
    pub landmark_cells: Vec<Vec<u32>>,
    pub holes: Holes,
}

const MAX_CELLS: usize = 2_000_000;

impl CellGraph {
    /// The cell whose site is nearest `p` (for Voronoi, the cell holding `p`).
    pub fn cell_at(&self, p: P2) -> usize {
        (0..self.cells.len())
            .min_by(|&a, &b| {
                geom::dist(self.cells[a].site, p).total_cmp(&geom::dist(self.cells[b].site, p))
            })
            .expect("a graph has cells")
    }

    pub fn edge(&self, from: usize, to: usize) -> Option<&Edge> {
        self.edges[from].iter().find(|e| e.to as usize == to)
    }
}

/// Builds the partition of `scene` described by `cfg`.
pub fn build(scene: &Scene, cfg: &PartitionConfig) -> Result<CellGraph, PartitionError> {
    let s = cfg.cell_size_m;
    if !(s.is_finite() && s > 0.0) {
        return Err(PartitionError::BadCellSize(s));
    }
    let [lo, hi] = scene.bounds;
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    // Sites are drawn from `lo..hi`, which must not be empty (nor NaN).
    if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
        return Err(PartitionError::NoArea {
            width_m: w,
            height_m: h,
        });
    }
    let cells_wanted = ((w / s).ceil() * (h / s).ceil()) as usize;
    if cells_wanted > MAX_CELLS {
        return Err(PartitionError::TooManyCells {
            width_m: w,
            height_m: h,
            cell_size_m: s,
            cells: cells_wanted,
            limit: MAX_CELLS,
        });
    }
    let holes = Holes::new(scene, cfg.point_half_m, cfg.max_hole_area_m2);
    let (cells, edges) = match cfg.kind {
        PartitionKind::Voronoi => voronoi(scene.bounds, cells_wanted, cfg.seed, &holes)?,
        PartitionKind::Grid => grid(scene.bounds, s, &holes),
    };
    if cells.is_empty() {
        return Err(PartitionError::NoFreeSpace);
    }
    let polygons: Vec<&[P2]> = cells.iter().map(|c| c.polygon.as_slice()).collect();
    let landmark_cells = label(scene, &polygons, cfg.point_half_m, s);
    Ok(CellGraph {
        kind: cfg.kind,
        bounds: scene.bounds,
        cells,
        edges,
        landmark_cells,
        holes,
    })
}

/// Cheapest border point between sites `a` and `b` along border `p`–`q` whose two halves
/// avoid every hole. Candidates are tried cheapest first, so the usual case costs two
/// segment tests.
fn best_via(
    a: P2,
    b: P2,
    p: P2,
    q: P2,
    holes: &Holes,
    scratch: &mut Vec<u32>,
) -> Option<(P2, f64)> {
    let mut candidates: Vec<(P2, f64)> = [0.5, 0.3, 0.7, 0.1, 0.9]
        .into_iter()
        .map(|t| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])])
        .map(|v| (v, geom::dist(a, v) + geom::dist(v, b)))
        .collect();
    candidates.sort_by(|x, y| x.1.total_cmp(&y.1));
    candidates
        .into_iter()
        .find(|&(v, _)| !holes.blocks(a, v, scratch) && !holes.blocks(b, v, scratch))
}

fn push_edge(edges: &mut [Vec<Edge>], i: usize, j: usize, via: P2, cost_m: f64) {
    edges[i].push(Edge {
        to: j as u32,
        via,
        cost_m,
    });
    edges[j].push(Edge {
        to: i as u32,
        via,
        cost_m,
    });
}

fn voronoi(
    bounds: [P2; 2],
    count: usize,
    seed: u64,
    holes: &Holes,
) -> Result<(Vec<PartitionCell>, Vec<Vec<Edge>>), PartitionError> {
    let [lo, hi] = bounds;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut scratch = Vec::new();
    let mut sites: Vec<P2> = Vec::with_capacity(count);
    for _ in 0..count.max(1) * 20 {
        if sites.len() == count.max(1) {
            break;
        }
        let p = [
            rng.random_range(lo[0]..hi[0]),
            rng.random_range(lo[1]..hi[1]),
        ];
        if !holes.contains(p, &mut scratch) {
            sites.push(p);
        }
    }
    if sites.is_empty() {
        return Ok((Vec::new(), Vec::new()));
    }
    let real = sites.len();
    // A ring of far sites puts every real site inside the hull, so every real cell is bounded.
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let r = 2.0 * geom::dist(lo, hi) + 10.0;
    let mut all: Vec<Point2<f64>> = sites.iter().map(|p| Point2::new(p[0], p[1])).collect();
    all.extend((0..16).map(|k| {
        let a = k as f64 * std::f64::consts::TAU / 16.0;
        Point2::new(c[0] + r * a.cos(), c[1] + r * a.sin())
    }));
    let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(all)
        .map_err(|e| PartitionError::Triangulation(format!("{e:?}")))?;
    if dt.num_vertices() != real + 16 {
        return Err(PartitionError::Triangulation("two sites coincide".into()));
    }
    let mut cells = Vec::with_capacity(real);
    for v in dt.vertices().take(real) {
        let ring: Vec<P2> = v
            .out_edges()
            .filter_map(|e| e.face().as_inner().map(|f| f.circumcenter()))
            .map(|p| [p.x, p.y])
            .collect();
        cells.push(PartitionCell {
            site: sites[v.fix().index()],
            polygon: geom::clip_to_box(&ring, bounds),
        });
    }
    let mut edges = vec![Vec::new(); real];
    for e in dt.undirected_edges() {
        let d = e.as_directed();
        let (i, j) = (d.from().fix().index(), d.to().fix().index());
        if i >= real || j >= real {
            continue;
        }
        let (Some(f1), Some(f2)) = (d.face().as_inner(), d.rev().face().as_inner()) else {
            continue;
        };
        let (c1, c2) = (f1.circumcenter(), f2.circumcenter());
        let Some((p, q)) = geom::clip_segment_to_box([c1.x, c1.y], [c2.x, c2.y], bounds) else {
            continue;
        };
        if let Some((via, cost)) = best_via(sites[i], sites[j], p, q, holes, &mut scratch) {
            push_edge(&mut edges, i, j, via, cost);
        }
    }
    Ok((cells, edges))
}

fn grid(bounds: [P2; 2], s: f64, holes: &Holes) -> (Vec<PartitionCell>, Vec<Vec<Edge>>) {
    let [lo, hi] = bounds;
    let nx = ((hi[0] - lo[0]) / s).ceil() as usize;
    let ny = ((hi[1] - lo[1]) / s).ceil() as usize;
    let mut scratch = Vec::new();
    let mut id = vec![None; nx * ny];
    let mut cells = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            let (x0, y0) = (lo[0] + x as f64 * s, lo[1] + y as f64 * s);
            let square = geom::clip_to_box(
                &[[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]],
                bounds,
            );
            let Some([a, b]) = geom::bbox(square.iter().copied()) else {
                continue;
            };
            // The centre if it is free, else another free point of the square: any point of a
            // convex cell will do as its site, and a square half over a building still has
            // free space worth flying.
            let at = |fx: f64, fy: f64| [a[0] + fx * (b[0] - a[0]), a[1] + fy * (b[1] - a[1])];
            let free_site = [
                (0.5, 0.5),
                (0.25, 0.25),
                (0.75, 0.25),
                (0.25, 0.75),
                (0.75, 0.75),
            ]
            .into_iter()
            .map(|(fx, fy)| at(fx, fy))
            .find(|&p| !holes.contains(p, &mut scratch));
            if let Some(site) = free_site {
                id[y * nx + x] = Some(cells.len());
                cells.push(PartitionCell {
                    site,
                    polygon: square,
                });
            }
        }
    }
    let mut edges = vec![Vec::new(); cells.len()];
    for y in 0..ny {
        for x in 0..nx {
            let Some(i) = id[y * nx + x] else { continue };
            // Right, up, up-right and up-left: each unordered pair once.
            for (dx, dy) in [(1i64, 0i64), (0, 1), (1, 1), (-1, 1)] {
                let (x2, y2) = (x as i64 + dx, y as i64 + dy);
                if x2 < 0 || x2 >= nx as i64 || y2 >= ny as i64 {
                    continue;
                }
                let Some(j) = id[y2 as usize * nx + x2 as usize] else {
                    continue;
                };
                // The shared side's midpoint, or for diagonals the shared corner.
                let corner_x = lo[0] + (x as i64 + dx.max(0)) as f64 * s;
                let corner_y = lo[1] + (y + 1) as f64 * s;
                let centre = geom::bbox(cells[i].polygon.iter().copied())
                    .map(|[a, b]| [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0])
                    .expect("cells have corners");
                let via = match (dx, dy) {
                    (1, 0) => [corner_x, centre[1]],
                    (0, 1) => [centre[0], corner_y],
                    _ => [corner_x, corner_y],
                };
                let (a, b) = (cells[i].site, cells[j].site);
                if !holes.blocks(a, via, &mut scratch) && !holes.blocks(via, b, &mut scratch) {
                    push_edge(
                        &mut edges,
                        i,
                        j,
                        via,
                        geom::dist(a, via) + geom::dist(via, b),
                    );
                }
            }
        }
    }
    (cells, edges)
}
