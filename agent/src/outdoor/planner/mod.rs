//! Outdoor planning: a partition of the free region ([`partition`]), atoms grounded to
//! landmarks ([`atoms`]), the product of the formula's automaton with the cell graph
//! ([`product`]), and the result as a [`Plan`] of WGS84 waypoints or GeoJSON ([`geojson`]).
//!
//! ```no_run
//! use aerie_agent::ltl;
//! use aerie_agent::outdoor::{map, planner as outdoor};
//! let city = map::load("assets/maps/monaco.osm.pbf".as_ref(), &map::LoadOptions {
//!     region: Some(map::Region::square([43.7393, 7.4279], 150.0)), ..Default::default() }).unwrap();
//! let planner = outdoor::Planner::new(outdoor::Scene::from_city(&city), &Default::default()).unwrap();
//! let f = ltl::parse("F ( Casino_de_Monte_Carlo & F ( Café_de_Paris ) )").unwrap();
//! let result = planner.plan(&f, [0.0, 0.0]).unwrap();
//! let plan = result.to_wgs84_plan(&city.frame, 30.0);
//! ```

pub mod atoms;
pub mod avoid;
pub mod geojson;
mod label;
pub mod partition;
pub mod patrol;
pub mod product;
pub mod scene;
pub mod streets;

pub use atoms::{NameIndex, UnknownLandmark};
pub use partition::{CellGraph, PartitionConfig, PartitionError, PartitionKind};
pub use scene::{Scene, SceneLandmark, Shape};

use crate::flying::plan::{Frame, Plan, PlanStep};
use crate::geom::{self, P2};
use crate::ltl::automaton::{Automaton, AutomatonError};
use crate::ltl::Formula;
use crate::outdoor::map::EnuFrame;
use std::collections::{BTreeMap, BTreeSet};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    UnknownLandmark(#[from] UnknownLandmark),
    // Not `#[from]`: that would also make it the source, and print the reason twice.
    #[error("cannot plan this formula: {0}")]
    Unsupported(AutomatonError),
    #[error("no path on this map satisfies `{formula}` (from the start cell){}", notes_text(.notes))]
    Unsatisfiable {
        formula: String,
        /// What may be why: atoms whose landmarks no cell touches, or that the start cannot
        /// reach. Empty when every atom is reachable (the formula's parts then conflict).
        notes: Vec<String>,
    },
    #[error(
        "the search passed {limit} (cell, automaton state) pairs: the formula asks for too \
         many places at once on this map"
    )]
    SearchTooLarge { limit: usize },
    #[error("found no patrol for `{formula}`: {why}")]
    NoPatrol { formula: String, why: String },
}

fn notes_text(notes: &[String]) -> String {
    notes.iter().map(|n| format!("; {n}")).collect()
}

impl From<AutomatonError> for PlanError {
    fn from(e: AutomatonError) -> Self {
        PlanError::Unsupported(e)
    }
}

/// A partitioned scene, ready to answer formulas.
#[derive(Debug, Clone)]
pub struct Planner {
    pub scene: Scene,
    pub graph: CellGraph,
    names: NameIndex,
}

/// What [`Planner::plan`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct OutdoorPlan {
    /// The formula with atoms as written.
    pub formula: Formula,
    /// What the automaton read: `formula` with "go to X but avoid Y" made to avoid Y all the
    /// way to X (see [`avoid`]); equal to `formula` when that shape does not occur.
    pub planned: Formula,
    /// Start point, then for each move the border point and the next site (ENU metres);
    /// for a patrol, one round of the loop ends back at `waypoints_en[loop_waypoint]`.
    pub waypoints_en: Vec<P2>,
    pub cells: Vec<u32>,
    /// For a patrol: `cells[loop_start..]` repeat for ever.
    pub loop_start: Option<usize>,
    /// For a patrol: the waypoint the loop restarts from.
    pub loop_waypoint: Option<usize>,
    /// Flight length from the start point, metres (for a patrol, with one round of the loop).
    pub length_m: f64,
    /// For each atom, the landmarks it names whose cells the path enters, and the first
    /// step (index into `cells`) at which it does.
    pub visited: BTreeMap<String, Vec<(usize, usize)>>,
    /// The atoms true in each cell of the path (what the automaton read).
    pub trace: Vec<BTreeSet<String>>,
    pub automaton_states: usize,
    pub settled: usize,
}

impl Planner {
    pub fn new(scene: Scene, cfg: &PartitionConfig) -> Result<Planner, PartitionError> {
        let graph = partition::build(&scene, cfg)?;
        let names = NameIndex::new(&scene);
        Ok(Planner {
            scene,
            graph,
            names,
        })
    }

    /// A planner over a graph made elsewhere (the street grid, [`streets`]).
    pub fn with_graph(scene: Scene, graph: CellGraph) -> Planner {
        let names = NameIndex::new(&scene);
        Planner {
            scene,
            graph,
            names,
        }
    }

    /// The landmarks each of the formula's atoms names, in the automaton's atom order.
    pub fn ground(&self, atoms: &[String]) -> Result<Vec<Vec<usize>>, UnknownLandmark> {
        atoms
            .iter()
            .map(|a| self.names.resolve(a).map(<[usize]>::to_vec))
            .collect()
    }

    /// The cheapest flight from `start_en` whose cells satisfy `formula`, hovering at the
    /// end; a patrol (`G F a & G F b`, with optional other conjuncts) gets a lasso instead,
    /// see [`patrol`]. "Go to X but avoid Y" (`F ( x & ~ y )`) is planned as avoiding Y all
    /// the way ([`avoid::rewrite`]).
    pub fn plan(&self, formula: &Formula, start_en: P2) -> Result<OutdoorPlan, PlanError> {
        let planned = avoid::rewrite(formula);
        let mut result = match Automaton::new(&planned) {
            Err(AutomatonError::Recurrence { .. }) if patrol::split(&planned).is_some() => {
                patrol::plan(self, &planned, start_en)
            }
            Err(e) => Err(e.into()),
            Ok(aut) => self.plan_hovering(&planned, aut, start_en),
        }?;
        result.formula = formula.clone();
        Ok(result)
    }

    /// For an unsatisfiable formula, says which atoms cannot be visited at all from `start`.
    fn unreachable_atoms(
        &self,
        atoms: &[String],
        atom_landmarks: &[Vec<usize>],
        start: usize,
    ) -> Vec<String> {
        let mut reached = vec![false; self.graph.cells.len()];
        let mut stack = vec![start];
        reached[start] = true;
        while let Some(c) = stack.pop() {
            for e in &self.graph.edges[c] {
                if !std::mem::replace(&mut reached[e.to as usize], true) {
                    stack.push(e.to as usize);
                }
            }
        }
        let mut notes = Vec::new();
        for (atom, landmarks) in atoms.iter().zip(atom_landmarks) {
            let cells = || {
                landmarks
                    .iter()
                    .flat_map(|&l| &self.graph.landmark_cells[l])
            };
            if cells().next().is_none() {
                notes.push(format!(
                    "`{atom}` touches no cell of the partition (it lies inside other \
                     landmarks' footprints, walled in by buildings further than the visit \
                     distance from any street, or outside the region)"
                ));
            } else if !cells().any(|&c| reached[c as usize]) {
                notes.push(format!(
                    "`{atom}` cannot be reached: the free map around it is cut off from the start"
                ));
            }
        }
        notes
    }

    fn plan_hovering(
        &self,
        formula: &Formula,
        mut aut: Automaton,
        start_en: P2,
    ) -> Result<OutdoorPlan, PlanError> {
        let atoms = aut.atoms().to_vec();
        let atom_landmarks = self.ground(&atoms)?;
        let letters = product::cell_letters(&self.graph, &atom_landmarks);
        let start = self.graph.cell_at(start_en);
        let path = product::search(&self.graph, &letters, &mut aut, start)?.ok_or_else(|| {
            PlanError::Unsatisfiable {
                formula: formula.to_string(),
                notes: self.unreachable_atoms(&atoms, &atom_landmarks, start),
            }
        })?;
        let found = Found {
            atoms: &atoms,
            atom_landmarks: &atom_landmarks,
            letters: &letters,
            automaton_states: aut.state_count(),
            settled: path.settled,
        };
        Ok(self.assemble(formula, start_en, path.cells, None, &found))
    }

    /// Waypoints, length, trace and visits of a cell path (a lasso when `loop_start` is set:
    /// after the last cell the drone flies back to `cells[loop_start]` and repeats).
    fn assemble(
        &self,
        formula: &Formula,
        start_en: P2,
        cells: Vec<u32>,
        loop_start: Option<usize>,
        found: &Found<'_>,
    ) -> OutdoorPlan {
        let site = |c: u32| self.graph.cells[c as usize].site;
        let mut waypoints_en = vec![start_en, site(cells[0])];
        let mut length_m = geom::dist(start_en, site(cells[0]));
        let mut hops: Vec<(u32, u32)> = cells.windows(2).map(|w| (w[0], w[1])).collect();
        let last = *cells.last().expect("a path has a cell");
        if let Some(l) = loop_start.filter(|&l| cells[l] != last) {
            hops.push((last, cells[l]));
        }
        for (a, b) in hops {
            let e = self
                .graph
                .edge(a as usize, b as usize)
                .expect("paths follow edges");
            waypoints_en.push(e.via);
            waypoints_en.push(site(b));
            length_m += e.cost_m;
        }
        let atoms = found.atoms;
        let trace: Vec<BTreeSet<String>> = cells
            .iter()
            .map(|&c| {
                (0..atoms.len())
                    .filter(|k| found.letters[c as usize] >> k & 1 == 1)
                    .map(|k| atoms[k].clone())
                    .collect()
            })
            .collect();
        let mut visited = BTreeMap::new();
        for (k, atom) in atoms.iter().enumerate() {
            let hits: Vec<(usize, usize)> = found.atom_landmarks[k]
                .iter()
                .filter_map(|&l| {
                    let lc = &self.graph.landmark_cells[l];
                    cells
                        .iter()
                        .position(|c| lc.binary_search(c).is_ok())
                        .map(|step| (l, step))
                })
                .collect();
            if !hits.is_empty() {
                visited.insert(atom.clone(), hits);
            }
        }
        OutdoorPlan {
            formula: formula.clone(),
            planned: formula.clone(),
            length_m,
            waypoints_en,
            loop_waypoint: loop_start.map(|l| 1 + 2 * l),
            loop_start,
            cells,
            visited,
            trace,
            automaton_states: found.automaton_states,
            settled: found.settled,
        }
    }
}

/// What a search found, for [`Planner::assemble`].
struct Found<'a> {
    atoms: &'a [String],
    atom_landmarks: &'a [Vec<usize>],
    letters: &'a [crate::ltl::automaton::Letter],
    automaton_states: usize,
    settled: usize,
}

impl OutdoorPlan {
    /// Waypoints in the map's ENU frame at a cruise altitude.
    pub fn to_enu_plan(&self, cruise_alt_m: f64) -> Plan {
        Plan {
            frame: Frame::LocalEnu,
            steps: self
                .waypoints_en
                .iter()
                .map(|p| PlanStep::GoTo {
                    position: [p[0], p[1], cruise_alt_m],
                })
                .collect(),
        }
    }

    /// Waypoints as `[lat, lon, alt]`, the altitude above the take-off point.
    pub fn to_wgs84_plan(&self, frame: &EnuFrame, cruise_alt_m: f64) -> Plan {
        Plan {
            frame: Frame::Wgs84,
            steps: self
                .waypoints_en
                .iter()
                .map(|p| {
                    let [lat, lon, _] = frame.to_wgs84([p[0], p[1], 0.0]);
                    PlanStep::GoTo {
                        position: [lat, lon, cruise_alt_m],
                    }
                })
                .collect(),
        }
    }
}
