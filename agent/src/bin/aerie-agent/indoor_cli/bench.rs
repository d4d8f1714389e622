//! `bench indoor`: grounding latency beside candle's path, the front end beside the
//! single-unit grounder, value iteration beside breadth-first search, goals planned in order
//! beside the joint optimum, and optionally a training run. Timing code: a benchmark is a
//! binary's business.

use super::{default_corpus, load_grounder};
use aerie_agent::indoor::bfs::shortest_plan_length;
use aerie_agent::indoor::command::{CommandReader, Step};
use aerie_agent::indoor::language::drone_corpus::{read_corpus, DroneExample};
use aerie_agent::indoor::language::splits::{corpus_splits, CorpusSplits};
use aerie_agent::indoor::language::train::{accuracy, train as train_model, TrainConfig};
use aerie_agent::indoor::language::Grounder;
use aerie_agent::indoor::sequence::{
    goal_task, joint_shortest_length, plan_sequence_with, GoalPlanner,
};
use aerie_agent::indoor::world::World;
use aerie_agent::indoor::{plan_task, IndoorTask};
use aerie_agent::text::tokenize;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct BenchIndoorArgs {
    /// Also time a full training run from scratch (takes minutes).
    #[arg(long)]
    train: bool,
    /// Commands to time inference on (default: the shipped goal corpus).
    #[arg(long)]
    data: Option<PathBuf>,
    #[arg(long, default_value_t = 20)]
    repeats: usize,
}

pub fn bench(args: &BenchIndoorArgs) -> Result<()> {
    let grounder = load_grounder(None)?;
    let world = World::demo_room();
    let data = match &args.data {
        Some(d) => d.clone(),
        None => default_corpus()?[0].clone(),
    };
    let rows = read_corpus(&data)?;
    let sample: Vec<&DroneExample> = rows.iter().take(200).collect();
    // Warm up allocator and caches once.
    std::hint::black_box(grounder.ground(&sample[0].command, &world).ok());
    let t = Instant::now();
    let results: Vec<_> = sample
        .iter()
        .map(|e| grounder.ground(&e.command, &world))
        .collect();
    let per_command_ms = t.elapsed().as_secs_f64() * 1e3 / sample.len() as f64;
    // A refusal is timed like an answer, so the figure is only honest if the reader knows
    // how many there were and why.
    let mut refusals: BTreeMap<String, usize> = BTreeMap::new();
    for r in &results {
        if let Err(e) = r {
            *refusals.entry(e.refusal_kind().into()).or_default() += 1;
        }
    }
    // Baseline in the same run: the same ensemble through candle's tensor operations.
    let t = Instant::now();
    let mut candle_errors = 0;
    for e in &sample {
        candle_errors += usize::from(
            grounder
                .predictor()
                .predict_with_candle(&e.command)
                .is_err(),
        );
    }
    let candle_ms = t.elapsed().as_secs_f64() * 1e3 / sample.len() as f64;
    let t = Instant::now();
    for e in &sample {
        std::hint::black_box(tokenize(&e.command));
    }
    let tokenize_ms = t.elapsed().as_secs_f64() * 1e3 / sample.len() as f64;
    outln!(
        "threads: {}",
        std::env::var("RAYON_NUM_THREADS")
            .unwrap_or_else(|_| "all (set RAYON_NUM_THREADS=1 for one core)".into())
    );
    outln!(
        "inference_ms_per_command: {per_command_ms:.3} (n={}; target 5 ms: {:.2}x of budget)",
        sample.len(),
        per_command_ms / 5.0
    );
    let refused: usize = refusals.values().sum();
    let kinds: Vec<String> = refusals.iter().map(|(k, n)| format!("{k} {n}")).collect();
    outln!(
        "grounding_errors: {refused} of {} ({})",
        sample.len(),
        if kinds.is_empty() {
            "none".into()
        } else {
            kinds.join(", ")
        }
    );
    outln!(
        "candle_path_ms_per_command: {candle_ms:.3} (the fast path takes {:.2}x of it; {candle_errors} errors)",
        per_command_ms / candle_ms
    );
    outln!("tokenize_ms_per_command: {tokenize_ms:.4}");
    bench_front_end(&grounder, &sample, args.repeats)?;

    for (name, world) in [
        ("4x4x2", World::demo_room()),
        ("7x7x4", World::large_room()),
    ] {
        bench_planning(name, &world, args.repeats)?;
        bench_sequence_vs_joint(name, &world)?;
    }
    if args.train {
        let CorpusSplits { splits, test, .. } = corpus_splits(&default_corpus()?, 0.1, 0, &[])?;
        let t = Instant::now();
        let model = train_model(&splits, &TrainConfig::default(), &mut |_| {})?;
        let secs = t.elapsed().as_secs_f64();
        let config = TrainConfig::default();
        outln!(
            "training_seconds: {secs:.1} ({} members x {} epochs, {} rows; target 300 s: {:.2}x of budget)",
            config.members,
            config.epochs,
            splits.iter().map(|s| s.train.len()).sum::<usize>(),
            secs / 300.0
        );
        outln!("training_validation: {:?}", model.validation);
        for (name, rows) in &test {
            outln!(
                "training_test_{name}: {:.4} (n={})",
                accuracy(model.predictor(), rows)?,
                rows.len()
            );
        }
    }
    Ok(())
}

/// The front end (clauses, verbs, numbers, spelling around the grounder) timed beside the
/// single-unit grounder on the same commands in the same run: the dev set's commands in their
/// worlds, and the corpus sample in the 4x4x2 room.
fn bench_front_end(grounder: &Grounder, sample: &[&DroneExample], repeats: usize) -> Result<()> {
    let reader = CommandReader::new(Grounder::builtin()?);
    let devset = aerie_agent::assets::asset("devset-indoor/devset-indoor.csv")?;
    let mut commands: Vec<(String, World)> = Vec::new();
    let mut rows =
        csv::Reader::from_path(&devset).with_context(|| format!("reading {}", devset.display()))?;
    for r in rows.records() {
        let r = r?;
        commands.push((r[0].to_string(), World::load(&r[1])?));
    }
    let demo = World::demo_room();
    commands.extend(sample.iter().map(|e| (e.command.clone(), demo.clone())));
    let repeats = repeats.max(1);
    let time = |f: &dyn Fn(&str, &World) -> bool| {
        let t = Instant::now();
        let mut ok = 0;
        for _ in 0..repeats {
            ok = commands.iter().filter(|(c, w)| f(c, w)).count();
        }
        (
            t.elapsed().as_secs_f64() * 1e3 / (repeats * commands.len()) as f64,
            ok,
        )
    };
    let (front_ms, front_ok) = time(&|c, w| reader.read(c, w).is_ok());
    let (single_ms, single_ok) = time(&|c, w| grounder.ground(c, w).is_ok());
    outln!(
        "front_end_ms_per_command: {front_ms:.3} (n={}, {front_ok} read; single-unit grounder on the same commands {single_ms:.3} ms, {single_ok} grounded; ratio {:.2}x; target 5 ms: {:.2}x of budget)",
        commands.len(),
        front_ms / single_ms,
        front_ms / 5.0
    );
    Ok(())
}

/// Chains of two and three goals solved in order (one reward after another, as `ground`
/// plans them) against the joint optimum over the whole chain (what a product of the
/// chain's LTL automaton with the grid finds): actions and planning time.
fn bench_sequence_vs_joint(name: &str, world: &World) -> Result<()> {
    let goals: Vec<Step> = world
        .rooms
        .iter()
        .map(|r| Step::Room(r.colour.clone()))
        .chain(world.boxes.iter().map(|b| Step::Photo(b.colour.clone())))
        .collect();
    let mut chains: Vec<Vec<Step>> = Vec::new();
    for a in &goals {
        for b in &goals {
            if a != b {
                chains.push(vec![a.clone(), b.clone()]);
                for c in &goals {
                    if c != b {
                        chains.push(vec![a.clone(), b.clone(), c.clone()]);
                    }
                }
            }
        }
    }
    let t = Instant::now();
    let mut sequence = Vec::new();
    for chain in &chains {
        sequence.push(
            plan_sequence_with(world, chain, world.start, GoalPlanner::InOrder)?.action_count(),
        );
    }
    let sequence_ms = t.elapsed().as_secs_f64() * 1e3 / chains.len() as f64;
    let t = Instant::now();
    let mut joint = Vec::new();
    for chain in &chains {
        let planned = plan_sequence_with(world, chain, world.start, GoalPlanner::Joint)?;
        joint.push(Some(planned.action_count()));
    }
    let joint_ms = t.elapsed().as_secs_f64() * 1e3 / chains.len() as f64;
    // The joint plans are the optimum a separate search finds, too.
    for (chain, j) in chains.iter().zip(&joint) {
        let tasks: Vec<IndoorTask> = chain
            .iter()
            .map(|s| {
                goal_task(s, world)
                    .expect("goals")
                    .map_err(anyhow::Error::from)
            })
            .collect::<Result<_>>()?;
        anyhow::ensure!(joint_shortest_length(world, &tasks, world.start) == *j);
    }
    let equal = sequence
        .iter()
        .zip(&joint)
        .filter(|(s, j)| Some(**s) == **j)
        .count();
    let total = |v: &[usize]| v.iter().sum::<usize>() as f64 / v.len().max(1) as f64;
    let joint_found: Vec<usize> = joint.iter().flatten().copied().collect();
    outln!(
        "sequence_vs_joint_{name}: {} chains of 2-3 goals; rewards in order (value iteration) {:.2} actions, planned in {sequence_ms:.3} ms; joint (LTL product) {:.2} actions, {joint_ms:.3} ms; in order as short in {equal} of {}, {:.1}% longer overall",
        chains.len(),
        total(&sequence),
        total(&joint_found),
        chains.len(),
        100.0 * (sequence.iter().sum::<usize>() as f64 / joint_found.iter().sum::<usize>().max(1) as f64 - 1.0)
    );
    Ok(())
}

/// Value iteration on every goal task of `world`, timed beside the breadth-first baseline,
/// and the two plans' lengths compared (they must agree: both are shortest plans).
fn bench_planning(name: &str, world: &World, repeats: usize) -> Result<()> {
    let tasks: Vec<IndoorTask> = (0..world.rooms.len())
        .map(|room| IndoorTask::AgentInRoom { room })
        .chain((0..world.boxes.len()).map(|box_index| IndoorTask::PhotoInDrone { box_index }))
        .chain((0..world.boxes.len()).flat_map(|b| {
            (0..world.rooms.len()).map(move |r| IndoorTask::PhotoThenRoom {
                box_index: b,
                room: r,
            })
        }))
        .collect();
    let t = Instant::now();
    let mut sweeps = 0;
    let mut vi_lengths = Vec::new();
    for _ in 0..repeats {
        vi_lengths.clear();
        for task in &tasks {
            let p = plan_task(world, task, world.start)?;
            sweeps += p.sweeps;
            vi_lengths.push(p.actions.len());
        }
    }
    let runs = (repeats * tasks.len()) as f64;
    let vi_ms = t.elapsed().as_secs_f64() * 1e3 / runs;
    // Baseline in the same run: breadth-first search over the same state graph.
    let t = Instant::now();
    let mut bfs_lengths = Vec::new();
    for _ in 0..repeats {
        bfs_lengths.clear();
        for task in &tasks {
            bfs_lengths.push(shortest_plan_length(world, task, world.start));
        }
    }
    let bfs_ms = t.elapsed().as_secs_f64() * 1e3 / runs;
    outln!(
        "value_iteration_{name}_ms: {vi_ms:.3} (mean sweeps {:.1}; bfs baseline {bfs_ms:.4} ms; ratio {:.1}x)",
        sweeps as f64 / runs,
        vi_ms / bfs_ms
    );
    let differ: Vec<String> = tasks
        .iter()
        .zip(vi_lengths.iter().zip(&bfs_lengths))
        .filter(|(_, (vi, bfs))| Some(**vi) != **bfs)
        .map(|(task, (vi, bfs))| format!("{} vi {vi} bfs {bfs:?}", task.describe(world)))
        .collect();
    outln!(
        "plan_lengths_{name}: {} of {} tasks as short as bfs (mean {:.2} actions){}",
        tasks.len() - differ.len(),
        tasks.len(),
        vi_lengths.iter().sum::<usize>() as f64 / tasks.len().max(1) as f64,
        if differ.is_empty() {
            String::new()
        } else {
            format!("; differ: {}", differ.join("; "))
        }
    );
    Ok(())
}
