//! The product of the automaton with the cell graph, searched with Dijkstra for the
//! cheapest path whose trace the automaton accepts. The automaton grows lazily, so only the
//! (cell, obligation) pairs the search reaches are ever made.

use super::partition::CellGraph;
use super::PlanError;
use crate::ltl::automaton::{Automaton, Letter, StateId};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// A cheapest accepted cell path.
#[derive(Debug, Clone, PartialEq)]
pub struct CellPath {
    /// Cells in flight order, the start first; the drone hovers in the last.
    pub cells: Vec<u32>,
    /// Sum of the edge costs (site to site via the shared border).
    pub cost_m: f64,
    /// Product states settled by the search (how much work it did).
    pub settled: usize,
}

/// Each cell's letter: bit `k` set when the cell touches a landmark that atom `k` names.
pub fn cell_letters(graph: &CellGraph, atom_landmarks: &[Vec<usize>]) -> Vec<Letter> {
    let mut letters = vec![0; graph.cells.len()];
    for (k, landmarks) in atom_landmarks.iter().enumerate() {
        for &l in landmarks {
            for &c in &graph.landmark_cells[l] {
                letters[c as usize] |= 1 << k;
            }
        }
    }
    letters
}

struct Queued {
    cost: f64,
    node: usize,
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Queued {
    /// Reversed, so the max-heap pops the cheapest; ties go to the node found first.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then_with(|| other.node.cmp(&self.node))
    }
}

/// Most (cell, automaton state) pairs one search may make: about 100 MB of bookkeeping. Many
/// distinct atoms under `F` multiply the states the map can reach; past this the formula is
/// refused rather than left to eat the machine's memory.
pub const NODE_LIMIT: usize = 2_000_000;

/// Dijkstra over (cell, automaton state) from `start`; `Ok(None)` when no path is accepted
/// (the formula cannot be met on this map from there).
pub fn search(
    graph: &CellGraph,
    letters: &[Letter],
    aut: &mut Automaton,
    start: usize,
) -> Result<Option<CellPath>, PlanError> {
    // Node = (cell, obligation before reading that cell's letter).
    let mut nodes: Vec<(u32, StateId)> = Vec::new();
    let mut ids: HashMap<(u32, StateId), usize> = HashMap::new();
    let mut best: Vec<f64> = Vec::new();
    let mut parent: Vec<usize> = Vec::new();
    let mut done: Vec<bool> = Vec::new();
    let mut heap = BinaryHeap::new();
    let root = (start as u32, aut.initial());
    nodes.push(root);
    ids.insert(root, 0);
    best.push(0.0);
    parent.push(usize::MAX);
    done.push(false);
    heap.push(Queued { cost: 0.0, node: 0 });
    let mut settled = 0;
    while let Some(Queued { cost, node }) = heap.pop() {
        if done[node] {
            continue;
        }
        done[node] = true;
        settled += 1;
        let (cell, q) = nodes[node];
        let letter = letters[cell as usize];
        if aut.accepts_hovering(q, letter) {
            let mut cells = Vec::new();
            let mut n = node;
            while n != usize::MAX {
                cells.push(nodes[n].0);
                n = parent[n];
            }
            cells.reverse();
            return Ok(Some(CellPath {
                cells,
                cost_m: cost,
                settled,
            }));
        }
        let next_q = aut.step(q, letter).map_err(PlanError::Unsupported)?;
        if aut.is_dead(next_q) {
            continue;
        }
        for e in &graph.edges[cell as usize] {
            let key = (e.to, next_q);
            let c = cost + e.cost_m;
            let id = *ids.entry(key).or_insert_with(|| {
                nodes.push(key);
                best.push(f64::INFINITY);
                parent.push(usize::MAX);
                done.push(false);
                nodes.len() - 1
            });
            if nodes.len() > NODE_LIMIT {
                return Err(PlanError::SearchTooLarge { limit: NODE_LIMIT });
            }
            if c < best[id] {
                best[id] = c;
                parent[id] = node;
                heap.push(Queued { cost: c, node: id });
            }
        }
    }
    Ok(None)
}
