//! Indoor verbs: `ground`, `eval drone`, `train drone`, `bench indoor`.

use aerie_agent::indoor::language::drone_corpus::{read_corpus, DroneExample};
use aerie_agent::indoor::language::model::{ModelConfig, Pooling};
use aerie_agent::indoor::language::train::{
    split, train as train_model, Split, TrainConfig, TrainEvent,
};
use aerie_agent::indoor::language::Grounder;
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::indoor::{plan_task, IndoorPlan, IndoorTask};
use aerie_agent::text::tokenize;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped drone corpus (training files only).
fn default_corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/corpora/drone");
    [
        "vanilla_pruned_goals_train.csv",
        "vanilla_pruned_actions_train.csv",
        "unseen_pruned_unseen_actions_train.csv",
    ]
    .iter()
    .map(|f| dir.join(f))
    .collect()
}

#[derive(clap::Args)]
pub struct IndoorGroundArgs {
    /// A built-in world (`indoor`, `indoor-7x7x4`) or a world file (.ron).
    #[arg(long, default_value = "indoor")]
    world: String,
    /// Start cell `x,y,z` (default: the world's start).
    #[arg(long)]
    start: Option<String>,
    /// Model directory (default: the shipped model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Refuse to act below this confidence.
    #[arg(long, default_value_t = aerie_agent::indoor::language::grounder::DEFAULT_CONFIDENCE_THRESHOLD)]
    threshold: f32,
}

fn load_grounder(model: Option<&Path>) -> Result<Grounder> {
    match model {
        None => Ok(Grounder::builtin()?),
        Some(dir) => Grounder::load(dir)
            .with_context(|| format!("loading the grounding model from {}", dir.display())),
    }
}

fn parse_cell(text: &str) -> Result<Cell> {
    let parts: Vec<i32> = text
        .split(',')
        .map(|p| p.trim().parse::<i32>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("start cell {text:?} must be three integers `x,y,z`"))?;
    let [x, y, z] = parts[..] else {
        bail!("start cell {text:?} must be three integers `x,y,z`")
    };
    Ok(Cell::new(x, y, z))
}

pub fn ground(command: &str, args: &IndoorGroundArgs) -> Result<()> {
    let world = World::load(&args.world)?;
    let start = args
        .start
        .as_deref()
        .map(parse_cell)
        .transpose()?
        .unwrap_or(world.start);
    let grounder = load_grounder(args.model.as_deref())?.with_threshold(args.threshold);
    let g = grounder.ground(command, &world)?;
    println!("command: {command}");
    println!("callable unit: {}", g.unit);
    println!("argument: {}", g.argument);
    println!("confidence: {:.3}", g.confidence);
    println!("reward function: {}", g.task.describe(&world));
    let plan = plan_task(&world, &g.task, start)?;
    print_plan(&world, &g.task, &plan);
    Ok(())
}

fn print_plan(world: &World, task: &IndoorTask, p: &IndoorPlan) {
    let actions: Vec<&str> = p.actions.iter().map(|a| a.name()).collect();
    let kind = if matches!(task, IndoorTask::Primitive { .. }) {
        "primitive"
    } else {
        "value iteration"
    };
    println!("plan ({kind}, {} actions):", p.actions.len());
    println!(
        "  actions: {}",
        if actions.is_empty() {
            "(none: already there)".into()
        } else {
            actions.join(" ")
        }
    );
    let cells: Vec<String> = p
        .cells
        .iter()
        .map(|c| format!("({},{},{})", c.x, c.y, c.z))
        .collect();
    println!("  cells: {}", cells.join(" -> "));
    let metres: Vec<String> = p
        .cells
        .iter()
        .map(|c| {
            let m = world.cell_centre_m(*c);
            format!("({:.2},{:.2},{:.2})", m[0], m[1], m[2])
        })
        .collect();
    println!("  metres: {}", metres.join(" -> "));
    if let Some(why) = &p.stopped {
        println!("  stopped early: {why}");
    }
}

#[derive(clap::Args)]
pub struct EvalDroneArgs {
    /// Corpus file (no header; columns `unit argument`, `command`).
    #[arg(long)]
    data: PathBuf,
    /// Model directory (default: the shipped model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Also list every row the model gets wrong.
    #[arg(long)]
    show_errors: bool,
}

pub fn eval(args: &EvalDroneArgs) -> Result<()> {
    let rows = read_corpus(&args.data)?;
    let grounder = load_grounder(args.model.as_deref())?;
    let tokens: Vec<Vec<String>> = rows.iter().map(|e| tokenize(&e.command)).collect();
    let predictions = grounder.predictor().predict_batch(&tokens)?;
    let mut per_unit: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    let mut correct = 0;
    for (p, e) in predictions.iter().zip(&rows) {
        let ok = p.unit == e.unit && p.argument == e.argument;
        correct += usize::from(ok);
        if !ok && args.show_errors {
            println!(
                "wrong: {:?}: expected `{} {}`, got `{} {}` ({:.2})",
                e.command, e.unit, e.argument, p.unit, p.argument, p.confidence
            );
        }
        let entry = per_unit.entry(e.unit.name()).or_default();
        entry.0 += usize::from(ok);
        entry.1 += 1;
    }
    println!("per callable unit:");
    for (unit, (c, n)) in &per_unit {
        println!("  {unit:<30} {:.4} ({c}/{n})", *c as f64 / *n as f64);
    }
    println!(
        "accuracy: {:.4} (n={})",
        correct as f64 / rows.len() as f64,
        rows.len()
    );
    Ok(())
}

#[derive(clap::Args)]
pub struct TrainDroneArgs {
    /// Corpus files (repeatable; default: the shipped training files).
    #[arg(long)]
    data: Vec<PathBuf>,
    /// Where to write model.safetensors and model.json.
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[arg(long, default_value_t = 8)]
    epochs: usize,
    /// Share of each file held out for validation.
    #[arg(long, default_value_t = 0.1)]
    validation_fraction: f64,
    #[arg(long, default_value_t = 64)]
    hidden: usize,
    /// How the unit head pools its encoder.
    #[arg(long, value_enum, default_value_t = PoolingArg::Attention)]
    pooling: PoolingArg,
    /// How the argument head pools its encoder.
    #[arg(long, value_enum, default_value_t = PoolingArg::Attention)]
    argument_pooling: PoolingArg,
    /// Probability of hiding a training word as `<unk>` from the unit encoder.
    #[arg(long, default_value_t = 0.05)]
    word_dropout: f32,
    /// The same for the argument encoder (measured: 0.3 generalises best to unit x argument
    /// pairs never seen together).
    #[arg(long, default_value_t = 0.3)]
    argument_word_dropout: f32,
    /// Networks in the ensemble (each from its own seed; probabilities averaged).
    #[arg(long, default_value_t = 5)]
    members: usize,
    /// One encoder for both heads (the J-DRAGGN variant) instead of one per head.
    #[arg(long)]
    shared_encoder: bool,
    /// `unit argument` pairs removed from training and validated on alone (comma-separated,
    /// e.g. "back 4,down 3"): measures unit x argument combinations never seen together.
    #[arg(long)]
    holdout_pairs: Option<String>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PoolingArg {
    Last,
    Attention,
    AttentionOnly,
    Words,
}

impl From<PoolingArg> for Pooling {
    fn from(p: PoolingArg) -> Self {
        match p {
            PoolingArg::Last => Pooling::Last,
            PoolingArg::Attention => Pooling::Attention,
            PoolingArg::AttentionOnly => Pooling::AttentionOnly,
            PoolingArg::Words => Pooling::Words,
        }
    }
}

pub fn train(args: &TrainDroneArgs) -> Result<()> {
    aerie_agent::indoor::language::train::check_validation_fraction(args.validation_fraction)?;
    let files = if args.data.is_empty() {
        default_corpus()
    } else {
        args.data.clone()
    };
    let holdout: Vec<(String, String)> = match &args.holdout_pairs {
        None => Vec::new(),
        Some(text) => text
            .split(',')
            .map(|p| {
                let mut it = p.split_whitespace();
                match (it.next(), it.next(), it.next()) {
                    (Some(u), Some(a), None) => Ok((u.to_string(), a.to_string())),
                    _ => bail!("held-out pair {p:?} must be `unit argument`"),
                }
            })
            .collect::<Result<_>>()?,
    };
    let (mut splits, held_out_rows) =
        corpus_splits(&files, args.validation_fraction, args.seed, &holdout)?;
    if !holdout.is_empty() {
        if held_out_rows.is_empty() {
            bail!(
                "no row matches the held-out pairs {:?}",
                args.holdout_pairs.as_deref().unwrap_or("")
            );
        }
        splits.push(Split {
            name: "held_out_pairs".into(),
            train: Vec::new(),
            validation: held_out_rows,
        });
    }
    for s in &splits {
        println!(
            "{}: {} train, {} validation",
            s.name,
            s.train.len(),
            s.validation.len()
        );
    }
    let config = TrainConfig {
        model: ModelConfig {
            hidden_dim: args.hidden,
            pooling: args.pooling.into(),
            argument_pooling: args.argument_pooling.into(),
            independent: !args.shared_encoder,
            ..ModelConfig::default()
        },
        epochs: args.epochs,
        word_dropout: args.word_dropout,
        argument_word_dropout: args.argument_word_dropout,
        members: args.members,
        seed: args.seed,
        ..TrainConfig::default()
    };
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} steps {elapsed_precise} (eta {eta})",
        )
        .expect("valid template"),
    );
    let started = Instant::now();
    let model = train_model(&splits, &config, &mut |event| match event {
        TrainEvent::Step { done, total } => {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
        TrainEvent::Epoch(r) => {
            let val: Vec<String> = r
                .validation
                .iter()
                .map(|(k, v)| format!("{k}={v:.4}"))
                .collect();
            let line = format!(
                "member {} epoch {:>2}: loss {:.4}  validation {}",
                r.member,
                r.epoch,
                r.mean_loss,
                val.join(" ")
            );
            // A hidden bar (output not a terminal) swallows println: print directly then.
            if bar.is_hidden() {
                println!("{line}");
            } else {
                bar.println(line);
            }
        }
    })?;
    bar.finish_and_clear();
    model.save(&args.out)?;
    let ensemble: Vec<String> = model
        .validation
        .iter()
        .map(|(k, v)| format!("{k}={v:.4}"))
        .collect();
    println!("ensemble validation: {}", ensemble.join(" "));
    println!(
        "kept epochs {:?} of {}; trained in {:.1} s; wrote {}",
        model.best_epochs,
        args.epochs,
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// Reads each corpus file and splits it (the `i`th file's shuffle seeded by `seed + i`, as
/// the shipped model's validation test expects), after taking out the rows of held-out
/// `(unit, argument)` pairs, which come back apart.
fn corpus_splits(
    files: &[PathBuf],
    validation_fraction: f64,
    seed: u64,
    holdout: &[(String, String)],
) -> Result<(Vec<Split>, Vec<DroneExample>)> {
    let is_held_out = |e: &DroneExample| {
        holdout
            .iter()
            .any(|(u, a)| e.unit.name() == u && &e.argument == a)
    };
    let mut splits = Vec::new();
    let mut held_out_rows = Vec::new();
    for (i, file) in files.iter().enumerate() {
        let (held, kept): (Vec<DroneExample>, Vec<DroneExample>) =
            read_corpus(file)?.into_iter().partition(|e| is_held_out(e));
        held_out_rows.extend(held);
        let name = file
            .file_stem()
            .map_or_else(|| format!("file{i}"), |s| s.to_string_lossy().into_owned());
        splits.push(split(
            &name,
            kept,
            validation_fraction,
            seed.wrapping_add(i as u64),
        ));
    }
    Ok((splits, held_out_rows))
}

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
    let data = args
        .data
        .clone()
        .unwrap_or_else(|| default_corpus()[0].clone());
    let rows = read_corpus(&data)?;
    let sample: Vec<&DroneExample> = rows.iter().take(200).collect();
    // Warm up allocator and caches once.
    let _ = grounder.ground(&sample[0].command, &world);
    let t = Instant::now();
    for e in &sample {
        let _ = grounder.ground(&e.command, &world);
    }
    let per_command_ms = t.elapsed().as_secs_f64() * 1e3 / sample.len() as f64;
    // Baseline in the same run: the same ensemble through candle's tensor operations.
    let t = Instant::now();
    for e in &sample {
        let _ = grounder.predictor().predict_with_candle(&e.command);
    }
    let candle_ms = t.elapsed().as_secs_f64() * 1e3 / sample.len() as f64;
    let t = Instant::now();
    for e in &sample {
        let _ = tokenize(&e.command);
    }
    let tokenize_ms = t.elapsed().as_secs_f64() * 1e3 / sample.len() as f64;
    println!(
        "threads: {}",
        std::env::var("RAYON_NUM_THREADS")
            .unwrap_or_else(|_| "all (set RAYON_NUM_THREADS=1 for one core)".into())
    );
    println!(
        "inference_ms_per_command: {per_command_ms:.3} (n={}; target 5 ms: {:.2}x of budget)",
        sample.len(),
        per_command_ms / 5.0
    );
    println!(
        "candle_path_ms_per_command: {candle_ms:.3} (the fast path takes {:.2}x of it)",
        per_command_ms / candle_ms
    );
    println!("tokenize_ms_per_command: {tokenize_ms:.4}");

    for (name, world) in [
        ("4x4x2", World::demo_room()),
        ("7x7x4", World::large_room()),
    ] {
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
        for _ in 0..args.repeats {
            for task in &tasks {
                sweeps += plan_task(&world, task, world.start)?.sweeps;
            }
        }
        let runs = (args.repeats * tasks.len()) as f64;
        let vi_ms = t.elapsed().as_secs_f64() * 1e3 / runs;
        // Baseline in the same run: breadth-first search over the same state graph, which
        // finds the same shortest plans without values.
        let t = Instant::now();
        for _ in 0..args.repeats {
            for task in &tasks {
                std::hint::black_box(bfs_plan_length(&world, task));
            }
        }
        let bfs_ms = t.elapsed().as_secs_f64() * 1e3 / runs;
        println!(
            "value_iteration_{name}_ms: {vi_ms:.3} (mean sweeps {:.1}; bfs baseline {bfs_ms:.4} ms; ratio {:.1}x)",
            sweeps as f64 / runs,
            vi_ms / bfs_ms
        );
    }
    if args.train {
        let (splits, _) = corpus_splits(&default_corpus(), 0.1, 0, &[])?;
        let t = Instant::now();
        let model = train_model(&splits, &TrainConfig::default(), &mut |_| {})?;
        let secs = t.elapsed().as_secs_f64();
        let config = TrainConfig::default();
        println!(
            "training_seconds: {secs:.1} ({} members x {} epochs, {} rows; target 300 s: {:.2}x of budget)",
            config.members,
            config.epochs,
            splits.iter().map(|s| s.train.len()).sum::<usize>(),
            secs / 300.0
        );
        println!("training_validation: {:?}", model.validation);
    }
    Ok(())
}

/// Length of the shortest plan by breadth-first search over (cell, photo) states.
fn bfs_plan_length(world: &World, task: &IndoorTask) -> Option<usize> {
    use aerie_agent::indoor::mdp::{DroneMdp, DroneState};
    use aerie_agent::indoor::Action;
    let mdp = DroneMdp::new(world, task.clone());
    let start = DroneState {
        cell: world.start,
        photo: None,
    };
    let mut seen = std::collections::HashSet::from([start]);
    let mut frontier = std::collections::VecDeque::from([(start, 0)]);
    while let Some((s, d)) = frontier.pop_front() {
        if mdp.is_goal(s) {
            return Some(d);
        }
        for a in Action::ALL {
            if let Some(n) = mdp.successor(s, a) {
                if seen.insert(n) {
                    frontier.push_back((n, d + 1));
                }
            }
        }
    }
    None
}
