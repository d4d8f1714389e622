//! Planning a flight among buildings: the same automaton-product search as the partition's,
//! over a fine grid of the streets.
//!
//! The Voronoi partition ([`super::partition`]) cuts holes for landmarks only. That answers
//! the thesis's question (which landmarks, in which order), but a drone cruising below the
//! roofs must keep off every building that reaches into its cruise layer. Here:
//! - the free map is a uniform grid of `grid_m` squares whose centres keep `clearance_m`
//!   plus half a square's diagonal from every footprint in the cruise layer, so any point of a
//!   free square keeps `clearance_m` (the drone's radius plus a safety margin);
//! - a square is "at" a landmark when its centre lies within `visit_distance_m` (less a
//!   margin for corner cutting) of the landmark's shape; the judge reads the flown trajectory
//!   at the full visit distance;
//! - the product search finds the cheapest path whose letters the automaton accepts;
//! - the path is shortened by line of sight, never changing the letters it reads, and a path
//!   that ends over a lower roof is extended to open ground so that the drone lands in the
//!   street.

use super::partition::{CellGraph, Edge, PartitionCell, PartitionError, PartitionKind};
use super::scene::{Holes, Scene, Shape};
use super::{OutdoorPlan, PlanError, Planner};
use crate::geom::{self, P2};
use crate::ltl::automaton::Letter;
use crate::ltl::Formula;
use std::collections::VecDeque;

/// How the drone may fly among the buildings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StreetConfig {
    /// Height of the cruise layer above the ground.
    pub cruise_alt_m: f64,
    /// Horizontal distance every point of the path keeps from a footprint in the cruise
    /// layer: the drone's radius plus a safety margin.
    pub clearance_m: f64,
    /// A building is in the cruise layer when its roof is higher than the cruise altitude
    /// minus this (and its base lower than the cruise altitude plus this).
    pub vertical_clearance_m: f64,
    /// Being within this of a landmark's shape is being at it.
    pub visit_distance_m: f64,
    /// The plan aims this much further in than the visit distance, so a drone that cuts a
    /// corner by its waypoint pass radius still arrives, and keeps this much further than the
    /// visit distance from a landmark it avoids.
    #[serde(default = "default_visit_margin")]
    pub visit_margin_m: f64,
    /// Side of a grid square.
    pub grid_m: f64,
}

/// The outdoor camera drone's radius (its frame and props seen from above), for the default
/// clearance.
pub const DRONE_RADIUS_M: f64 = 0.35;
/// What the path keeps from a wall beyond the drone's radius: room for a gust and for the
/// controller's corner cutting at cruise speed.
pub const SAFETY_MARGIN_M: f64 = 3.0;

impl Default for StreetConfig {
    fn default() -> Self {
        StreetConfig {
            cruise_alt_m: 30.0,
            clearance_m: DRONE_RADIUS_M + SAFETY_MARGIN_M,
            vertical_clearance_m: 5.0,
            visit_distance_m: 20.0,
            visit_margin_m: default_visit_margin(),
            grid_m: 2.0,
        }
    }
}

fn default_visit_margin() -> f64 {
    4.0
}

impl StreetConfig {
    /// The distance a goal's letter is read at.
    fn planned_visit_m(&self) -> f64 {
        (self.visit_distance_m - self.visit_margin_m).max(self.visit_distance_m / 2.0)
    }

    /// The distance an avoided landmark's letter is read at.
    fn planned_avoid_m(&self) -> f64 {
        self.visit_distance_m + self.visit_margin_m.max(0.0)
    }
}

/// A building's footprint and the heights it spans.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    /// Outer rings, ENU metres.
    pub rings: Vec<Vec<P2>>,
    pub min_height_m: f64,
    pub height_m: f64,
}

impl Footprint {
    fn in_cruise_layer(&self, cfg: &StreetConfig) -> bool {
        self.height_m > cfg.cruise_alt_m - cfg.vertical_clearance_m
            && self.min_height_m < cfg.cruise_alt_m + cfg.vertical_clearance_m
    }

    fn contains(&self, p: P2) -> bool {
        self.rings.iter().any(|r| geom::point_in_ring(p, r))
    }
}

/// The buildings of a city in its ENU frame.
pub fn footprints(city: &crate::outdoor::map::CityMap) -> Vec<Footprint> {
    city.buildings
        .iter()
        .map(|b| Footprint {
            rings: b
                .footprint
                .iter()
                .map(|p| p.outer.iter().map(|q| city.frame.to_en(*q)).collect())
                .collect(),
            min_height_m: b.min_height_m,
            height_m: b.height_m,
        })
        .collect()
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StreetError {
    #[error("street grid: {0}")]
    Grid(#[from] PartitionError),
    #[error(
        "the start {start:.1?} (ENU metres) is inside a building footprint, or walled in closer than \
         {clearance_m} m; start in a street or a square (the nearest open point is {nearest:.1?}, \
         {distance_m:.0} m away)"
    )]
    StartBlocked {
        start: P2,
        clearance_m: f64,
        /// The nearest free square's centre, and how far it is.
        nearest: P2,
        distance_m: f64,
    },
    #[error("the start {start:.1?} (ENU metres) is outside the region {bounds:.1?}")]
    StartOutside { start: P2, bounds: [P2; 2] },
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// A street plan: the outdoor plan (its waypoints are the corners of the shortened path) and,
/// for each waypoint, the index into `plan.cells` of the cell it stands for.
#[derive(Debug, Clone, PartialEq)]
pub struct StreetPlan {
    pub plan: OutdoorPlan,
    pub corners: Vec<usize>,
}

impl StreetPlan {
    /// The waypoint at which each visited atom is first visited, with the landmark visited
    /// (the first the path reaches when the atom names several), in flight order.
    pub fn visits(&self) -> Vec<(String, usize, usize)> {
        let mut out: Vec<(String, usize, usize)> = self
            .plan
            .visited
            .iter()
            .filter_map(|(atom, hits)| {
                let &(landmark, step) = hits.iter().min_by_key(|h| h.1)?;
                let waypoint = self.corners.iter().position(|&c| c == step)?;
                Some((atom.clone(), landmark, waypoint))
            })
            .collect();
        out.sort_by_key(|v| v.2);
        out
    }
}

/// The street grid: which squares are free, and the product planner over them.
#[derive(Debug, Clone)]
pub struct StreetPlanner {
    pub planner: Planner,
    pub config: StreetConfig,
    origin: P2,
    nx: usize,
    ny: usize,
    /// Grid square -> graph cell, for free squares.
    cell_of: Vec<Option<u32>>,
    /// Squares over any building at all (where the drone cannot take off).
    over_roof: Vec<bool>,
    /// Squares over a building or nearer one than the clearance (where it must not land).
    no_landing: Vec<bool>,
    /// Each landmark's cells as a goal (the graph's own) and as something avoided.
    goal_cells: Vec<Vec<u32>>,
    avoid_cells: Vec<Vec<u32>>,
}

/// Most grid squares: a 3 km square at 2 m.
const MAX_SQUARES: usize = 2_250_000;

impl StreetPlanner {
    /// The grid over `scene.bounds`, with `buildings` as obstacles where they reach the cruise
    /// layer.
    pub fn new(
        scene: Scene,
        buildings: &[Footprint],
        config: StreetConfig,
    ) -> Result<Self, StreetError> {
        let s = config.grid_m;
        if !(s.is_finite() && s > 0.0) {
            return Err(PartitionError::BadCellSize(s).into());
        }
        let [lo, hi] = scene.bounds;
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
            return Err(PartitionError::NoArea {
                width_m: w,
                height_m: h,
            }
            .into());
        }
        let (nx, ny) = ((w / s).ceil() as usize, (h / s).ceil() as usize);
        if nx * ny > MAX_SQUARES {
            return Err(PartitionError::TooManyCells {
                width_m: w,
                height_m: h,
                cell_size_m: s,
                cells: nx * ny,
                limit: MAX_SQUARES,
            }
            .into());
        }
        let centre =
            |x: usize, y: usize| [lo[0] + (x as f64 + 0.5) * s, lo[1] + (y as f64 + 0.5) * s];
        let keep_off = config.clearance_m + s * std::f64::consts::FRAC_1_SQRT_2;
        let mut blocked = vec![false; nx * ny];
        let mut over_roof = vec![false; nx * ny];
        let mut no_landing = vec![false; nx * ny];
        let mut walls: Vec<Vec<P2>> = Vec::new();
        for b in buildings {
            let layer = b.in_cruise_layer(&config);
            // Every building is kept off on the way down to land, whatever its height.
            let reach = keep_off;
            let Some([blo, bhi]) = geom::bbox(b.rings.iter().flatten().copied()) else {
                continue;
            };
            let span = |v0: f64, v1: f64, o: f64, n: usize| {
                let a = (((v0 - reach - o) / s).floor().max(0.0)) as usize;
                let b = ((((v1 + reach - o) / s).ceil()).max(0.0) as usize).min(n);
                a..b
            };
            for y in span(blo[1], bhi[1], lo[1], ny) {
                for x in span(blo[0], bhi[0], lo[0], nx) {
                    let q = y * nx + x;
                    let p = centre(x, y);
                    let inside = b.contains(p);
                    over_roof[q] |= inside;
                    let near = inside || b.rings.iter().any(|r| ring_distance(p, r) < keep_off);
                    no_landing[q] |= near;
                    blocked[q] |= layer && near;
                }
            }
            if layer {
                walls.extend(b.rings.iter().cloned());
            }
        }
        let mut cell_of = vec![None; nx * ny];
        let mut cells = Vec::new();
        for y in 0..ny {
            for x in 0..nx {
                if !blocked[y * nx + x] {
                    cell_of[y * nx + x] = Some(cells.len() as u32);
                    let (x0, y0) = (lo[0] + x as f64 * s, lo[1] + y as f64 * s);
                    cells.push(PartitionCell {
                        site: centre(x, y),
                        polygon: vec![[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]],
                    });
                }
            }
        }
        if cells.is_empty() {
            return Err(PartitionError::NoFreeSpace.into());
        }
        let mut edges = vec![Vec::new(); cells.len()];
        let free = |x: i64, y: i64| {
            (0..nx as i64).contains(&x)
                && (0..ny as i64).contains(&y)
                && !blocked[y as usize * nx + x as usize]
        };
        for y in 0..ny as i64 {
            for x in 0..nx as i64 {
                let Some(i) = cell_of[y as usize * nx + x as usize] else {
                    continue;
                };
                for (dx, dy) in [(1i64, 0i64), (0, 1), (1, 1), (-1, 1)] {
                    let (x2, y2) = (x + dx, y + dy);
                    // A diagonal only where both squares beside it are free, so the move stays
                    // in free squares.
                    if !free(x2, y2)
                        || (dx != 0 && dy != 0 && !(free(x + dx, y) && free(x, y + dy)))
                    {
                        continue;
                    }
                    let j = cell_of[y2 as usize * nx + x2 as usize].expect("free");
                    let (a, b) = (cells[i as usize].site, cells[j as usize].site);
                    let via = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                    let cost_m = geom::dist(a, b);
                    edges[i as usize].push(Edge { to: j, via, cost_m });
                    edges[j as usize].push(Edge { to: i, via, cost_m });
                }
            }
        }
        let cells_at = |d: f64| -> Vec<Vec<u32>> {
            scene
                .landmarks
                .iter()
                .map(|l| visit_cells(&l.shape, d, lo, s, nx, ny, &cell_of))
                .collect()
        };
        let goal_cells = cells_at(config.planned_visit_m());
        let avoid_cells = cells_at(config.planned_avoid_m());
        let landmark_cells = goal_cells.clone();
        let graph = CellGraph {
            kind: PartitionKind::Grid,
            bounds: scene.bounds,
            cells,
            edges,
            landmark_cells,
            holes: Holes::from_rings(walls, scene.bounds),
        };
        Ok(StreetPlanner {
            planner: Planner::with_graph(scene, graph),
            config,
            origin: lo,
            nx,
            ny,
            cell_of,
            over_roof,
            no_landing,
            goal_cells,
            avoid_cells,
        })
    }

    /// Labels the graph for `formula`: a landmark only an avoided atom names is read at the
    /// avoidance distance, every other at the goal distance.
    fn label_for(&mut self, formula: &Formula) {
        let avoided = crate::ltl::avoided_atoms(formula);
        let sought: Vec<String> = formula
            .atoms()
            .into_iter()
            .filter(|a| !avoided.contains(a))
            .collect();
        let avoided: Vec<String> = avoided.into_iter().collect();
        let landmarks = |atoms: &[String]| -> std::collections::BTreeSet<usize> {
            self.planner
                .ground(atoms)
                .unwrap_or_default()
                .into_iter()
                .flatten()
                .collect()
        };
        let (sought, avoided) = (landmarks(&sought), landmarks(&avoided));
        for (l, cells) in self.planner.graph.landmark_cells.iter_mut().enumerate() {
            let source = if avoided.contains(&l) && !sought.contains(&l) {
                &self.avoid_cells[l]
            } else {
                &self.goal_cells[l]
            };
            cells.clone_from(source);
        }
    }

    fn square_of(&self, p: P2) -> Option<usize> {
        let s = self.config.grid_m;
        let (fx, fy) = ((p[0] - self.origin[0]) / s, (p[1] - self.origin[1]) / s);
        let inside = fx >= 0.0 && fy >= 0.0 && (fx as usize) < self.nx && (fy as usize) < self.ny;
        inside.then(|| fy as usize * self.nx + fx as usize)
    }

    /// The graph cell holding `p`, if `p` is in a free square.
    pub fn cell_at(&self, p: P2) -> Option<u32> {
        self.square_of(p).and_then(|q| self.cell_of[q])
    }

    /// The cheapest flight from `start_en` that satisfies `formula` on the street grid,
    /// shortened by line of sight, ending over open ground.
    pub fn plan(&mut self, formula: &Formula, start_en: P2) -> Result<StreetPlan, StreetError> {
        self.label_for(&super::avoid::rewrite(formula));
        let bounds = self.planner.scene.bounds;
        let inside = |p: P2| {
            (bounds[0][0]..=bounds[1][0]).contains(&p[0])
                && (bounds[0][1]..=bounds[1][1]).contains(&p[1])
        };
        if !inside(start_en) {
            return Err(StreetError::StartOutside {
                start: start_en,
                bounds,
            });
        }
        // Inside a footprint is an error; closer to a wall than the clearance (a start on the
        // pavement) is not: the drone climbs where it stands and the path begins at the
        // nearest free square, which must be near.
        let near = self.config.clearance_m + 2.0 * self.config.grid_m;
        let graph = &self.planner.graph;
        let nearest = graph
            .cells
            .iter()
            .filter(|c| self.square_of(c.site).is_some_and(|q| !self.over_roof[q]))
            .map(|c| c.site)
            .min_by(|a, b| geom::dist(*a, start_en).total_cmp(&geom::dist(*b, start_en)))
            .expect("a street grid has free squares");
        let distance_m = geom::dist(nearest, start_en);
        if self.square_of(start_en).is_some_and(|q| self.over_roof[q]) || distance_m > near {
            return Err(StreetError::StartBlocked {
                start: start_en,
                clearance_m: self.config.clearance_m,
                nearest,
                distance_m,
            });
        }
        let mut plan = self.planner.plan(formula, start_en)?;
        if plan.loop_start.is_some() {
            // A patrol keeps its lasso as found; shortening it would have to keep the loop's
            // seam, and landing is not its end.
            let corners = (0..plan.waypoints_en.len())
                .map(|i| i.saturating_sub(1) / 2)
                .collect();
            return Ok(StreetPlan { plan, corners });
        }
        let letters = self.letters(&plan);
        if !self.land_in_the_open(&mut plan, &letters, true) {
            // No open ground reads the last letter: leave its zone, if the formula still
            // holds of the longer path (an `F` goal does; a "stay there" would not).
            let mut longer = plan.clone();
            if self.land_in_the_open(&mut longer, &letters, false)
                && crate::ltl::trace::satisfies(&longer.planned, &longer.trace)
            {
                plan = longer;
            }
        }
        let letters = self.letters(&plan);
        let corners = self.shorten(&mut plan, &letters);
        Ok(StreetPlan { plan, corners })
    }

    /// Each cell's letter over the plan's atoms (bit k: atom k of the automaton, in the
    /// order of the plan's trace).
    fn letters(&self, plan: &OutdoorPlan) -> Vec<Letter> {
        let atoms: Vec<String> = plan.planned.atoms().into_iter().collect();
        let grounded = self.planner.ground(&atoms).unwrap_or_default();
        super::product::cell_letters(&self.planner.graph, &grounded)
    }

    /// Extends a path that ends over a roof (a building below the cruise layer) to the
    /// nearest free square over open ground; with `same_letter`, only through squares that
    /// read the last one's letter (so the formula's verdict at the end is unchanged). Returns
    /// whether the path now ends over open ground.
    fn land_in_the_open(
        &self,
        plan: &mut OutdoorPlan,
        letters: &[Letter],
        same_letter: bool,
    ) -> bool {
        let graph = &self.planner.graph;
        let last = *plan.cells.last().expect("a path has a cell");
        let roof = |c: u32| {
            self.square_of(graph.cells[c as usize].site)
                .is_some_and(|q| self.no_landing[q])
        };
        if !roof(last) {
            return true;
        }
        let atoms: Vec<String> = plan.planned.atoms().into_iter().collect();
        let step_of = |c: u32| -> crate::ltl::trace::Step {
            (0..atoms.len())
                .filter(|k| letters[c as usize] >> k & 1 == 1)
                .map(|k| atoms[k].clone())
                .collect()
        };
        let mut parent = vec![u32::MAX; graph.cells.len()];
        parent[last as usize] = last;
        let mut queue = VecDeque::from([last]);
        while let Some(c) = queue.pop_front() {
            if !roof(c) {
                let mut tail = vec![c];
                let mut at = c;
                while parent[at as usize] != at {
                    at = parent[at as usize];
                    tail.push(at);
                }
                tail.pop();
                tail.reverse();
                for &t in &tail {
                    let prev = *plan.cells.last().expect("non-empty");
                    let e = graph.edge(prev as usize, t as usize).expect("neighbours");
                    plan.waypoints_en.push(e.via);
                    plan.waypoints_en.push(graph.cells[t as usize].site);
                    plan.length_m += e.cost_m;
                    plan.cells.push(t);
                    plan.trace.push(step_of(t));
                }
                return true;
            }
            for e in &graph.edges[c as usize] {
                let allowed = !same_letter || letters[e.to as usize] == letters[last as usize];
                if parent[e.to as usize] == u32::MAX && allowed {
                    parent[e.to as usize] = c;
                    queue.push_back(e.to);
                }
            }
        }
        false
    }

    /// Replaces the waypoints with the fewest corners that keep every flown point in a free
    /// square and read the same letters in the same order: from each corner, the furthest
    /// later cell in view along which every square reads the corner's letter (bar the last).
    /// The first cell at which each atom is first visited stays a corner: a photo is taken
    /// there.
    fn shorten(&self, plan: &mut OutdoorPlan, letters: &[Letter]) -> Vec<usize> {
        let graph = &self.planner.graph;
        let site = |c: u32| graph.cells[c as usize].site;
        let cells = &plan.cells;
        let keep: Vec<usize> = plan
            .visited
            .values()
            .flatten()
            .map(|&(_, step)| step)
            .collect();
        let mut corners = vec![0usize];
        let mut from = 0usize;
        while from + 1 < cells.len() {
            let mut best = from + 1;
            for to in from + 2..cells.len() {
                // Cells between must read the corner's letter for the shortcut to read it too.
                if letters[cells[to - 1] as usize] != letters[cells[from] as usize] {
                    break;
                }
                if keep.contains(&(to - 1)) && to - 1 > from {
                    break;
                }
                let a = if from == 0 {
                    plan.waypoints_en[0]
                } else {
                    site(cells[from])
                };
                if self.in_view(
                    a,
                    site(cells[to]),
                    letters[cells[from] as usize],
                    letters[cells[to] as usize],
                    letters,
                ) {
                    best = to;
                }
            }
            corners.push(best);
            from = best;
        }
        // The start point stands for the first cell, which holds it.
        let mut waypoints = vec![plan.waypoints_en[0]];
        waypoints.extend(corners.iter().skip(1).map(|&k| site(cells[k])));
        if corners.len() == 1 {
            waypoints.push(site(cells[0]));
            corners.push(0);
        }
        plan.length_m = waypoints.windows(2).map(|w| geom::dist(w[0], w[1])).sum();
        plan.waypoints_en = waypoints;
        corners
    }

    /// Whether the straight flight `a -> b` stays in free squares that read `letter`, except
    /// for the last stretch, in `b`'s square, which reads `end_letter`.
    fn in_view(
        &self,
        a: P2,
        b: P2,
        letter: Letter,
        end_letter: Letter,
        letters: &[Letter],
    ) -> bool {
        let n = (geom::dist(a, b) / (self.config.grid_m / 4.0))
            .ceil()
            .max(1.0) as usize;
        let end = self.cell_at(b);
        (0..=n).all(|k| {
            let t = k as f64 / n as f64;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            match self.cell_at(p) {
                None => false,
                Some(c) if Some(c) == end => {
                    letters[c as usize] == end_letter || letters[c as usize] == letter
                }
                Some(c) => letters[c as usize] == letter,
            }
        })
    }

    /// The atoms true at `p` (within the visit distance of a landmark they name).
    pub fn atoms_at(
        &self,
        p: P2,
        atoms: &[String],
        atom_landmarks: &[Vec<usize>],
    ) -> crate::ltl::trace::Step {
        let d = self.config.visit_distance_m;
        atoms
            .iter()
            .zip(atom_landmarks)
            .filter(|(_, ls)| {
                ls.iter()
                    .any(|&l| shape_distance(p, &self.planner.scene.landmarks[l].shape) <= d)
            })
            .map(|(a, _)| a.clone())
            .collect()
    }
}

/// Distance from `p` to a ring's boundary.
fn ring_distance(p: P2, ring: &[P2]) -> f64 {
    geom::edges(ring)
        .map(|(a, b)| segment_distance(p, a, b))
        .fold(f64::INFINITY, f64::min)
}

fn segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    geom::dist(p, [a[0] + t * dx, a[1] + t * dy])
}

/// Distance from `p` to a landmark's shape: 0 inside an area.
pub fn shape_distance(p: P2, shape: &Shape) -> f64 {
    match shape {
        Shape::Point(q) => geom::dist(p, *q),
        Shape::Line(pts) => pts
            .windows(2)
            .map(|w| segment_distance(p, w[0], w[1]))
            .fold(
                if pts.len() == 1 {
                    geom::dist(p, pts[0])
                } else {
                    f64::INFINITY
                },
                f64::min,
            ),
        Shape::Area(rings) => {
            if rings.iter().any(|r| geom::point_in_ring(p, r)) {
                0.0
            } else {
                rings
                    .iter()
                    .map(|r| ring_distance(p, r))
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

/// The free squares whose centres lie within `d` of `shape`, as sorted graph cells.
fn visit_cells(
    shape: &Shape,
    d: f64,
    lo: P2,
    s: f64,
    nx: usize,
    ny: usize,
    cell_of: &[Option<u32>],
) -> Vec<u32> {
    let points: Vec<P2> = match shape {
        Shape::Point(p) => vec![*p],
        Shape::Line(pts) => pts.clone(),
        Shape::Area(rings) => rings.iter().flatten().copied().collect(),
    };
    let Some([blo, bhi]) = geom::bbox(points) else {
        return Vec::new();
    };
    let span = |v0: f64, v1: f64, o: f64, n: usize| {
        let a = ((v0 - d - o) / s).floor().max(0.0) as usize;
        let b = (((v1 + d - o) / s).ceil().max(0.0) as usize).min(n);
        a..b
    };
    let mut out = Vec::new();
    for y in span(blo[1], bhi[1], lo[1], ny) {
        for x in span(blo[0], bhi[0], lo[0], nx) {
            if let Some(c) = cell_of[y * nx + x] {
                let p = [lo[0] + (x as f64 + 0.5) * s, lo[1] + (y as f64 + 0.5) * s];
                if shape_distance(p, shape) <= d {
                    out.push(c);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests;
