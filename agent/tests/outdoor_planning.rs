//! Outdoor planning against an independent trace checker and a brute-force search, on seeded
//! random maps, and end to end on the shipped Monaco extract.

use aerie_agent::geom::{self, P2};
use aerie_agent::ltl::{self, trace, Formula};
use aerie_agent::outdoor::planner::avoid;
use aerie_agent::outdoor::planner::scene::touch_rings;
use aerie_agent::outdoor::planner::{
    CellGraph, PartitionConfig, PartitionError, PartitionKind, PlanError, Planner, Scene,
    SceneLandmark, Shape,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The three task shapes and the lifted corpus's patterns (placeholders a, b, c), prefix.
const PATTERNS: &[&str] = &[
    "F a",
    "F & a F b",
    "F & a ! b",
    "& F a F b",
    "F & a F & b F c",
    "& U ! b a F b",
    "& U ! b a & U ! c b F c",
    "& & U ! b a F b U ! a U a U ! a b",
    "& G ! a F b",
    "& G ! a & G ! b F c",
    "U ! a b",
    "! F & a U a & ! a U ! a F a",
    "F & a U a & ! a U ! a F a",
    "M & a F & ! a F a | ! a G | a G ! a",
    "& F a G i a X G ! b",
    "& F a G e a X b",
    "U a b",
    "& F a G i a X b",
    "& F a G ! a",
];

const NAMES: [&str; 3] = ["a", "b", "c"];

/// A 60 m square with a few point and square landmarks; some names repeat (chains).
fn random_scene(rng: &mut ChaCha8Rng) -> Scene {
    let mut landmarks = Vec::new();
    for name in NAMES {
        for _ in 0..rng.random_range(1..=2) {
            let c = [rng.random_range(5.0..55.0), rng.random_range(5.0..55.0)];
            let shape = if rng.random_bool(0.5) {
                Shape::Point(c)
            } else {
                let h = rng.random_range(2.0..6.0);
                Shape::Area(vec![vec![
                    [c[0] - h, c[1] - h],
                    [c[0] + h, c[1] - h],
                    [c[0] + h, c[1] + h],
                    [c[0] - h, c[1] + h],
                ]])
            };
            landmarks.push(SceneLandmark {
                name: name.to_string(),
                alias: None,
                shape,
            });
        }
    }
    sixty_metre_square(landmarks)
}

/// The atoms true in a cell, read straight from the partition's landmark cells.
fn cell_atoms(scene: &Scene, graph: &CellGraph, cell: u32) -> trace::Step {
    scene
        .landmarks
        .iter()
        .zip(&graph.landmark_cells)
        .filter(|(_, cells)| cells.contains(&cell))
        .map(|(l, _)| l.name.clone())
        .collect()
}

/// The cheapest walk of at most `max_edges` edges whose trace satisfies `f`, by trying them all.
fn brute_force(
    f: &Formula,
    scene: &Scene,
    graph: &CellGraph,
    start: u32,
    max_edges: usize,
) -> Option<f64> {
    fn go(
        f: &Formula,
        steps: &mut Vec<trace::Step>,
        cell: u32,
        cost: f64,
        left: usize,
        ctx: (&Scene, &CellGraph),
        best: &mut Option<f64>,
    ) {
        if trace::satisfies(f, steps) && best.is_none_or(|b| cost < b) {
            *best = Some(cost);
        }
        if left == 0 {
            return;
        }
        for e in &ctx.1.edges[cell as usize] {
            steps.push(cell_atoms(ctx.0, ctx.1, e.to));
            go(f, steps, e.to, cost + e.cost_m, left - 1, ctx, best);
            steps.pop();
        }
    }
    let mut best = None;
    let mut steps = vec![cell_atoms(scene, graph, start)];
    go(
        f,
        &mut steps,
        start,
        0.0,
        max_edges,
        (scene, graph),
        &mut best,
    );
    best
}

fn instantiate(pattern: &str, rng: &mut ChaCha8Rng) -> Formula {
    // A random renaming of the placeholders, so every landmark plays every role.
    let mut names = NAMES.to_vec();
    for i in (1..names.len()).rev() {
        names.swap(i, rng.random_range(0..=i));
    }
    ltl::parse_prefix(pattern).unwrap().map_atoms(&mut |a| {
        let k = NAMES.iter().position(|n| *n == a).unwrap();
        names[k].to_string()
    })
}

#[test]
fn plans_satisfy_the_formula_and_are_as_short_as_brute_force() {
    const MAX_EDGES: usize = 6;
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (mut planned, mut unsat, mut compared) = (0, 0, 0);
    for map_no in 0..8 {
        let scene = random_scene(&mut rng);
        for kind in [PartitionKind::Voronoi, PartitionKind::Grid] {
            let cfg = PartitionConfig {
                kind,
                cell_size_m: 18.0,
                seed: map_no,
                ..Default::default()
            };
            let planner = Planner::new(scene.clone(), &cfg).unwrap();
            let graph = &planner.graph;
            for pattern in PATTERNS {
                let f = instantiate(pattern, &mut rng);
                let start_en = [rng.random_range(0.0..60.0), rng.random_range(0.0..60.0)];
                let start = graph.cell_at(start_en) as u32;
                // The planner plans for avoidance as people mean it; hold it to that.
                let goal = avoid::rewrite(&f);
                let brute = brute_force(&goal, &scene, graph, start, MAX_EDGES);
                match planner.plan(&f, start_en) {
                    Ok(p) => {
                        planned += 1;
                        assert_eq!((&p.formula, &p.planned), (&f, &goal));
                        assert_eq!(p.cells[0], start);
                        let steps: Vec<trace::Step> = p
                            .cells
                            .iter()
                            .map(|&c| cell_atoms(&scene, graph, c))
                            .collect();
                        assert!(trace::satisfies(&f, &steps), "{f} on {steps:?} ({kind:?})");
                        assert!(trace::satisfies(&goal, &steps), "{goal} on {steps:?}");
                        let cost: f64 = p
                            .cells
                            .windows(2)
                            .map(|w| graph.edge(w[0] as usize, w[1] as usize).unwrap().cost_m)
                            .sum();
                        if let Some(b) = brute {
                            assert!(cost <= b + 1e-9, "{f}: planner {cost} > brute force {b}");
                        }
                        if p.cells.len() <= MAX_EDGES + 1 {
                            let b = brute.expect("brute force sees every walk this short");
                            assert!(
                                (cost - b).abs() < 1e-9,
                                "{f}: planner {cost}, brute force {b}"
                            );
                            compared += 1;
                        }
                    }
                    Err(PlanError::Unsatisfiable { .. }) => {
                        unsat += 1;
                        assert_eq!(brute, None, "{f} was called unsatisfiable ({kind:?})");
                    }
                    Err(e) => panic!("{f}: {e}"),
                }
            }
        }
    }
    // The seeds must exercise both outcomes, or the test proves little.
    eprintln!("planned {planned}, compared with brute force {compared}, unsatisfiable {unsat}");
    assert!(
        planned > 150 && compared > 150 && unsat >= 16,
        "{planned} {compared} {unsat}"
    );
}

#[test]
fn avoided_landmarks_are_never_flown_over() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for seed in 0..20 {
        let scene = random_scene(&mut rng);
        let kind = [PartitionKind::Voronoi, PartitionKind::Grid][seed as usize % 2];
        let cfg = PartitionConfig {
            kind,
            cell_size_m: 6.0,
            seed,
            ..Default::default()
        };
        let planner = Planner::new(scene.clone(), &cfg).unwrap();
        let f = ltl::parse("F a & G ~ b").unwrap();
        let Ok(p) = planner.plan(&f, [30.0, 30.0]) else {
            continue;
        };
        let avoided: Vec<Vec<P2>> = scene
            .landmarks
            .iter()
            .filter(|l| l.name == "b")
            .flat_map(|l| touch_rings(&l.shape, cfg.point_half_m))
            .collect();
        // Skip the take-off leg: the drone starts wherever it is put.
        for w in p.waypoints_en[1..].windows(2) {
            for ring in &avoided {
                let touches = geom::point_in_ring(w[0], ring)
                    || geom::edges(ring).any(|(a, b)| geom::segments_intersect(w[0], w[1], a, b));
                assert!(
                    !touches,
                    "{kind:?}: segment {w:?} touches an avoided landmark"
                );
            }
        }
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} maps had a plan");
}

#[test]
fn an_unsatisfiable_formula_gets_no_plan() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let planner = Planner::new(random_scene(&mut rng), &PartitionConfig::default()).unwrap();
    let f = ltl::parse("F ( a & F ( b ) ) & G ~ a").unwrap();
    assert!(matches!(
        planner.plan(&f, [1.0, 1.0]),
        Err(PlanError::Unsatisfiable { .. })
    ));
}

#[test]
fn unknown_atoms_and_recurrences_are_refused_with_reasons() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let planner = Planner::new(random_scene(&mut rng), &PartitionConfig::default()).unwrap();
    let e = planner
        .plan(&ltl::parse("F zz").unwrap(), [1.0, 1.0])
        .unwrap_err();
    assert!(matches!(&e, PlanError::UnknownLandmark(u) if u.atom == "zz" && !u.closest.is_empty()));
    let e = planner
        .plan(&ltl::parse("G i a F b").unwrap(), [1.0, 1.0])
        .unwrap_err();
    assert!(e.to_string().contains("G"), "{e}");
}

#[test]
fn patrols_are_lassos_that_satisfy_the_formula() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut planned = 0;
    for seed in 0..8 {
        let scene = random_scene(&mut rng);
        let cfg = PartitionConfig {
            cell_size_m: 8.0,
            seed,
            ..Default::default()
        };
        let planner = Planner::new(scene.clone(), &cfg).unwrap();
        for pattern in [
            "G F a",
            "& G F a G F b",
            "& G F a & G F b G F c",
            "& G F a & G F b G ! c",
            "& F c & G F a G F b",
        ] {
            let f = instantiate(pattern, &mut rng);
            let p = match planner.plan(&f, [30.0, 30.0]) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("{f}: {e}");
                    continue;
                }
            };
            let l = p.loop_start.expect("a patrol has a loop");
            let steps: Vec<trace::Step> = p
                .cells
                .iter()
                .map(|&c| cell_atoms(&scene, &planner.graph, c))
                .collect();
            assert!(
                trace::satisfies_lasso(&f, &steps[..l], &steps[l..]),
                "{f} on {steps:?} looping from {l}"
            );
            // One round of the loop ends where the loop starts.
            let w = p.loop_waypoint.unwrap();
            assert_eq!(p.waypoints_en.last(), p.waypoints_en.get(w));
            planned += 1;
        }
    }
    assert!(planned >= 20, "only {planned} patrols planned");
}

#[test]
fn same_seed_same_partition_and_plan() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let scene = random_scene(&mut rng);
    let f = ltl::parse("F & a F & b F c").unwrap();
    let run = || {
        Planner::new(scene.clone(), &PartitionConfig::default())
            .unwrap()
            .plan(&f, [2.0, 3.0])
            .unwrap()
    };
    let (x, y) = (run(), run());
    assert_eq!(x.waypoints_en, y.waypoints_en);
    assert_eq!(x.length_m.to_bits(), y.length_m.to_bits());
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Shape {
    Shape::Area(vec![vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]])
}

fn landmark(name: &str, shape: Shape) -> SceneLandmark {
    SceneLandmark {
        name: name.into(),
        alias: None,
        shape,
    }
}

fn sixty_metre_square(landmarks: Vec<SceneLandmark>) -> Scene {
    Scene {
        bounds: [[0.0, 0.0], [60.0, 60.0]],
        landmarks,
    }
}

#[test]
fn a_landmark_inside_another_ones_area_is_reached_and_avoided_through_it() {
    // A shop in the middle of a named mall: the mall is a hole in the free map. A grid keeps
    // no square inside it, so no cell touches the shop itself and the shop takes the mall's
    // cells; Voronoi cells reach over holes, and those touching the shop touch the mall too.
    let scene = sixty_metre_square(vec![
        landmark("mall", rect(18.0, 18.0, 42.0, 42.0)),
        landmark("shop", Shape::Point([30.0, 30.0])),
        landmark("kiosk", Shape::Point([55.0, 30.0])),
    ]);
    for kind in [PartitionKind::Voronoi, PartitionKind::Grid] {
        let cfg = PartitionConfig {
            kind,
            cell_size_m: 4.0,
            ..Default::default()
        };
        let planner = Planner::new(scene.clone(), &cfg).unwrap();
        let cells = &planner.graph.landmark_cells;
        assert!(!cells[0].is_empty() && !cells[1].is_empty(), "{kind:?}");
        assert!(
            cells[1].iter().all(|c| cells[0].contains(c)),
            "{kind:?}: a shop cell that is not the mall's"
        );
        if kind == PartitionKind::Grid {
            assert_eq!(cells[1], cells[0], "the shop takes the mall's cells");
        }
        let p = planner
            .plan(&ltl::parse("F shop").unwrap(), [5.0, 30.0])
            .unwrap();
        assert!(p.visited.contains_key("shop"), "{kind:?}");
        // West to east around the mall, never touching it.
        let p = planner
            .plan(&ltl::parse("F kiosk & G ~ shop").unwrap(), [5.0, 30.0])
            .unwrap();
        let Shape::Area(mall) = rect(18.0, 18.0, 42.0, 42.0) else {
            unreachable!()
        };
        let mall = &mall[0];
        for w in p.waypoints_en[1..].windows(2) {
            assert!(
                !geom::point_in_ring(w[0], mall)
                    && !geom::edges(mall).any(|(a, b)| geom::segments_intersect(w[0], w[1], a, b)),
                "{kind:?}: {w:?} crosses the mall"
            );
        }
    }
}

#[test]
fn an_unreachable_landmark_is_named_in_the_refusal() {
    // Four walls (area landmarks, so holes) around a statue: the cells inside are cut off.
    let scene = sixty_metre_square(vec![
        landmark("south_wall", rect(18.0, 18.0, 42.0, 21.0)),
        landmark("north_wall", rect(18.0, 39.0, 42.0, 42.0)),
        landmark("west_wall", rect(18.0, 18.0, 21.0, 42.0)),
        landmark("east_wall", rect(39.0, 18.0, 42.0, 42.0)),
        landmark("statue", Shape::Point([30.0, 30.0])),
        landmark("kiosk", Shape::Point([5.0, 5.0])),
    ]);
    let cfg = PartitionConfig {
        cell_size_m: 3.0,
        ..Default::default()
    };
    let planner = Planner::new(scene, &cfg).unwrap();
    let e = planner
        .plan(&ltl::parse("F statue").unwrap(), [5.0, 55.0])
        .unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(&e, PlanError::Unsatisfiable { notes, .. } if notes.len() == 1)
            && text.contains("`statue` cannot be reached"),
        "{text}"
    );
    // A reachable landmark plans, and a conflicting formula over it gets no note.
    assert!(planner
        .plan(&ltl::parse("F kiosk").unwrap(), [5.0, 55.0])
        .is_ok());
    let e = planner
        .plan(&ltl::parse("F kiosk & G ~ kiosk").unwrap(), [5.0, 55.0])
        .unwrap_err();
    assert!(matches!(e, PlanError::Unsatisfiable { notes, .. } if notes.is_empty()));
}

#[test]
fn a_one_node_extract_is_refused_with_a_reason_not_a_panic_in_random_range() {
    let dir = tempfile::tempdir().unwrap();
    let osm = dir.path().join("one-node.osm");
    std::fs::write(
        &osm,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6"><node id="1" lat="43.7393" lon="7.4279"><tag k="name" v="Kiosk"/><tag k="shop" v="kiosk"/></node></osm>"#,
    )
    .unwrap();
    let city = aerie_agent::outdoor::map::load(&osm, &Default::default()).unwrap();
    for kind in [PartitionKind::Voronoi, PartitionKind::Grid] {
        let cfg = PartitionConfig {
            kind,
            ..Default::default()
        };
        let err = Planner::new(Scene::from_city(&city), &cfg).unwrap_err();
        assert!(
            matches!(err, PartitionError::NoArea { .. }),
            "{kind:?}: {err}"
        );
        assert!(err.to_string().contains("no area to plan over"), "{err}");
    }
    // Nodes on one meridian: a line, not an area.
    let line = Scene {
        bounds: [[0.0, 0.0], [0.0, 50.0]],
        landmarks: vec![landmark("a", Shape::Point([0.0, 10.0]))],
    };
    assert!(matches!(
        Planner::new(line, &PartitionConfig::default()),
        Err(PartitionError::NoArea { .. })
    ));
}

/// Cells of every landmark called `name`.
fn cells_named(scene: &Scene, graph: &CellGraph, name: &str) -> Vec<u32> {
    scene
        .landmarks
        .iter()
        .zip(&graph.landmark_cells)
        .filter(|(l, _)| l.name == name)
        .flat_map(|(_, cells)| cells.iter().copied())
        .collect()
}

#[test]
fn go_to_x_but_avoid_y_never_enters_y_on_the_way() {
    // Y stands on the straight line from the start to X: the corpus's `F ( x & ~ y )` alone
    // would let the cheapest plan fly through it.
    let scene = sixty_metre_square(vec![
        landmark("x", Shape::Point([55.0, 30.0])),
        landmark("y", Shape::Point([30.0, 30.0])),
    ]);
    for kind in [PartitionKind::Voronoi, PartitionKind::Grid] {
        let cfg = PartitionConfig {
            kind,
            cell_size_m: 4.0,
            ..Default::default()
        };
        let planner = Planner::new(scene.clone(), &cfg).unwrap();
        let graph = &planner.graph;
        let y_cells = cells_named(&scene, graph, "y");
        assert!(!y_cells.is_empty());
        let direct = planner
            .plan(&ltl::parse("F x").unwrap(), [5.0, 30.0])
            .unwrap();
        assert!(
            direct.cells.iter().any(|c| y_cells.contains(c)),
            "{kind:?}: the scene must put y in the way for the test to mean anything"
        );
        let f = ltl::parse_infix("F ( x & ~ y )").unwrap();
        let p = planner.plan(&f, [5.0, 30.0]).unwrap();
        assert_eq!(p.formula, f, "the plan reports the formula as asked");
        assert_eq!(p.planned, ltl::parse_infix("~ y U ( x & ~ y )").unwrap());
        assert!(
            p.cells.iter().all(|c| !y_cells.contains(c)),
            "{kind:?}: the path {:?} enters y's cells {y_cells:?}",
            p.cells
        );
        assert!(p.visited.contains_key("x") && !p.visited.contains_key("y"));
        assert!(p.length_m > direct.length_m, "going round costs something");
        let steps: Vec<trace::Step> = p
            .cells
            .iter()
            .map(|&c| cell_atoms(&scene, graph, c))
            .collect();
        assert!(trace::satisfies(&p.planned, &steps));
        assert!(trace::satisfies(&f, &steps));
        // The direct path satisfies the corpus's formula but not the rewritten one.
        let direct_steps: Vec<trace::Step> = direct
            .cells
            .iter()
            .map(|&c| cell_atoms(&scene, graph, c))
            .collect();
        assert!(trace::satisfies(&f, &direct_steps));
        assert!(!trace::satisfies(&p.planned, &direct_steps));
    }
}

#[test]
fn avoidance_in_random_maps_and_sequences_never_enters_the_avoided_cells() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut checked = 0;
    for seed in 0..16 {
        let scene = random_scene(&mut rng);
        let kind = [PartitionKind::Voronoi, PartitionKind::Grid][seed as usize % 2];
        let cfg = PartitionConfig {
            kind,
            cell_size_m: 6.0,
            seed,
            ..Default::default()
        };
        let planner = Planner::new(scene.clone(), &cfg).unwrap();
        // (formula, landmarks it avoids on the way to `a`; none checked cell by cell for
        // the sequence, whose avoided stretch starts wherever the plan meets c).
        for (text, avoided) in [
            ("F ( a & ~ b )", &["b"][..]),
            ("F ( a & ~ b & ~ c )", &["b", "c"][..]),
            ("F ( c & F ( a & ~ b ) )", &[][..]),
        ] {
            let f = ltl::parse_infix(text).unwrap();
            let Ok(p) = planner.plan(&f, [30.0, 30.0]) else {
                continue;
            };
            let a_cells = cells_named(&scene, &planner.graph, "a");
            let avoided_cells: Vec<u32> = avoided
                .iter()
                .flat_map(|n| cells_named(&scene, &planner.graph, n))
                .collect();
            // Up to the first cell of a that is free of them, none of them is entered.
            let reach = p
                .cells
                .iter()
                .position(|c| a_cells.contains(c) && !avoided_cells.contains(c))
                .expect("the plan reaches a");
            assert!(
                p.cells[..=reach].iter().all(|c| !avoided_cells.contains(c)),
                "{text}: {:?} enters {avoided:?} at {avoided_cells:?}",
                p.cells
            );
            let steps: Vec<trace::Step> = p
                .cells
                .iter()
                .map(|&c| cell_atoms(&scene, &planner.graph, c))
                .collect();
            assert!(trace::satisfies(&p.planned, &steps), "{text}");
            assert!(trace::satisfies(&f, &steps), "{text}");
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} plans");
}
