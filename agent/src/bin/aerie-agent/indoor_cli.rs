//! Indoor verbs: `ground`, `eval drone`, `train drone`, `bench indoor`.

use aerie_agent::indoor::bfs::shortest_plan_length;
use aerie_agent::indoor::command::blind_eval::{evaluate, evaluate_with, has_blind_header, Answer};
use aerie_agent::indoor::command::single::read_single;
use aerie_agent::indoor::command::{CommandReader, Outcome, Source, Step};
use aerie_agent::indoor::language::drone_corpus::{read_corpus, DroneExample};
use aerie_agent::indoor::language::model::{ModelConfig, Pooling};
use aerie_agent::indoor::language::predictor::{CARD_FILE, WEIGHTS_FILE};
use aerie_agent::indoor::language::splits::is_test_command;
use aerie_agent::indoor::language::splits::{corpus_splits, CorpusSplits};
use aerie_agent::indoor::language::train::{
    accuracy, train as train_model, Split, TrainConfig, TrainEvent,
};
use aerie_agent::indoor::language::{Grounder, IndoorGroundingError};
use aerie_agent::indoor::sequence::{
    goal_task, joint_shortest_length, plan_sequence, plan_sequence_with, GoalPlanner,
};
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::indoor::{plan_task, Action, IndoorPlan, IndoorTask};
use aerie_agent::io::Outputs;
use aerie_agent::flying::plan::PlanStep;
use aerie_agent::text::tokenize;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped drone corpus (training files only), from the assets folder found at run time.
fn default_corpus() -> Result<Vec<PathBuf>> {
    let dir = aerie_agent::assets::asset("corpora/drone")?;
    Ok([
        "vanilla_pruned_goals_train.csv",
        "vanilla_pruned_actions_train.csv",
        "unseen_pruned_unseen_actions_train.csv",
    ]
    .iter()
    .map(|f| dir.join(f))
    .collect())
}

#[derive(clap::Args)]
pub struct IndoorGroundArgs {
    /// A built-in world (`indoor`, `indoor-7x7x4`) or a world file (.ron).
    #[arg(long, default_value = "indoor")]
    world: String,
    /// Start cell `x,y,z` (default: the world's start).
    #[arg(long)]
    start: Option<Cell>,
    /// Model directory (default: the shipped model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Refuse to act below this confidence.
    #[arg(long, default_value_t = aerie_agent::indoor::language::grounder::DEFAULT_CONFIDENCE_THRESHOLD)]
    threshold: f32,
    /// `clauses` (default): chains, flight verbs, numbers, spelling and questions around the
    /// I-DRAGGN grounder; `single`: the I-DRAGGN grounder alone, one unit per command.
    #[arg(long, value_enum, default_value_t = ReaderArg::Clauses)]
    reader: ReaderArg,
    /// How a run of goals is planned: `joint` (default: fewest actions over the run) or
    /// `in-order` (one reward function after another, by value iteration).
    #[arg(long, value_enum, default_value_t = PlannerArg::Joint)]
    planner: PlannerArg,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlannerArg {
    Joint,
    InOrder,
}

fn load_grounder(model: Option<&Path>) -> Result<Grounder> {
    match model {
        None => Ok(Grounder::builtin()?),
        Some(dir) => Grounder::load(dir)
            .with_context(|| format!("loading the grounding model from {}", dir.display())),
    }
}

/// Exit status of `ground` when the command leaves something open and the CLI asks back
/// (0 is a plan, 1 a refusal or an error, 2 a usage error from the argument parser).
pub const ASK_EXIT_CODE: u8 = 3;

/// Which reader grounds a command.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReaderArg {
    /// Clauses, flight verbs, numbers and spelling around the I-DRAGGN grounder.
    Clauses,
    /// The I-DRAGGN grounder alone: one callable unit and argument per command.
    Single,
}

pub fn ground(command: &str, args: &IndoorGroundArgs) -> Result<std::process::ExitCode> {
    let world = World::load(&args.world)?;
    let start = args.start.unwrap_or(world.start);
    let grounder = load_grounder(args.model.as_deref())?.with_threshold(args.threshold);
    if args.reader == ReaderArg::Single {
        ground_single(&grounder, command, &world, start)?;
        return Ok(std::process::ExitCode::SUCCESS);
    }
    let reader = CommandReader::new(grounder);
    let reading = reader.read(command, &world)?;
    outln!("command: {command}");
    for note in &reading.notes {
        outln!("note: {note}");
    }
    let read = match &reading.outcome {
        Outcome::Ask(q) => {
            outln!("ask: {q}");
            outln!("  (from {:?}; choices: {})", q.clause, q.choices.join(", "));
            return Ok(std::process::ExitCode::from(ASK_EXIT_CODE));
        }
        Outcome::Steps(read) => read,
    };
    outln!("steps ({}):", read.len());
    for (i, r) in read.iter().enumerate() {
        let how = match &r.source {
            Source::Rule => {
                "rules: a flight verb, the words' own direction, room or box, or a photo of nothing named".to_string()
            }
            Source::Model {
                unit,
                argument,
                confidence,
            } => format!("callable unit: {unit}, argument: {argument}, confidence {confidence:.3}"),
        };
        outln!("  {}. {}  <- {:?} ({how})", i + 1, r.step, r.clause);
    }
    let steps: Vec<Step> = read.iter().map(|r| r.step.clone()).collect();
    let planner = match args.planner {
        PlannerArg::Joint => GoalPlanner::Joint,
        PlannerArg::InOrder => GoalPlanner::InOrder,
    };
    let planned = plan_sequence_with(&world, &steps, start, planner)?;
    outln!(
        "plan ({} actions; {}):",
        planned.action_count(),
        match planner {
            GoalPlanner::Joint =>
                "each run of goals planned jointly, the product of its LTL automaton with the grid",
            GoalPlanner::InOrder => "each goal's reward solved by value iteration in order",
        }
    );
    for (i, leg) in planned.legs.iter().enumerate() {
        let reward = goal_task(&leg.step, &world)
            .and_then(|t| t.ok())
            .map(|t| t.describe(&world));
        outln!(
            "  {}. {}{}",
            i + 1,
            leg.step,
            reward.map(|r| format!(": {r}")).unwrap_or_default()
        );
        print_leg(&world, &leg.actions, &leg.cells, &leg.plan_steps);
        if let Some(why) = &leg.stopped {
            outln!("     stopped early: {why}");
        }
    }
    Ok(std::process::ExitCode::SUCCESS)
}

fn print_leg(world: &World, actions: &[Action], cells: &[Cell], plan_steps: &[PlanStep]) {
    if !actions.is_empty() {
        let names: Vec<&str> = actions.iter().map(|a| a.name()).collect();
        outln!("     actions: {}", names.join(" "));
        let cs: Vec<String> = cells
            .iter()
            .map(|c| format!("({},{},{})", c.x, c.y, c.z))
            .collect();
        outln!("     cells: {}", cs.join(" -> "));
        let ms: Vec<String> = cells
            .iter()
            .map(|c| {
                let m = world.cell_centre_m(*c);
                format!("({:.2},{:.2},{:.2})", m[0], m[1], m[2])
            })
            .collect();
        outln!("     metres: {}", ms.join(" -> "));
    } else {
        let what: Vec<String> = plan_steps
            .iter()
            .map(|s| match s {
                PlanStep::Hold { seconds } => format!("hold {seconds} s"),
                PlanStep::Yaw { degrees } => format!("yaw {degrees:+} deg"),
                PlanStep::Face { heading_deg } => format!("face {heading_deg:.0} deg"),
                PlanStep::Land => "land".into(),
                PlanStep::TakeOff => "take off".into(),
                other => format!("{other:?}"),
            })
            .collect();
        outln!(
            "     executive: {}",
            if what.is_empty() {
                "(nothing: already there)".to_string()
            } else {
                what.join(", ")
            }
        );
    }
}

fn ground_single(grounder: &Grounder, command: &str, world: &World, start: Cell) -> Result<()> {
    let g = grounder.ground(command, world)?;
    outln!("command: {command}");
    outln!("callable unit: {}", g.unit);
    outln!("argument: {}", g.argument);
    outln!("confidence: {:.3}", g.confidence);
    outln!("reward function: {}", g.task.describe(world));
    let plan = plan_task(world, &g.task, start)?;
    print_plan(world, &g.task, &plan);
    Ok(())
}

fn print_plan(world: &World, task: &IndoorTask, p: &IndoorPlan) {
    let actions: Vec<&str> = p.actions.iter().map(|a| a.name()).collect();
    let kind = if matches!(task, IndoorTask::Primitive { .. }) {
        "primitive"
    } else {
        "value iteration"
    };
    outln!("plan ({kind}, {} actions):", p.actions.len());
    outln!(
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
    outln!("  cells: {}", cells.join(" -> "));
    let metres: Vec<String> = p
        .cells
        .iter()
        .map(|c| {
            let m = world.cell_centre_m(*c);
            format!("({:.2},{:.2},{:.2})", m[0], m[1], m[2])
        })
        .collect();
    outln!("  metres: {}", metres.join(" -> "));
    if let Some(why) = &p.stopped {
        outln!("  stopped early: {why}");
    }
}

#[derive(clap::Args)]
pub struct EvalDroneArgs {
    /// Corpus file (no header; columns `unit argument`, `command`), or a file with the header
    /// `command,world,kind,expected`, which is scored end to end as with --blind.
    #[arg(long, required_unless_present = "blind", conflicts_with = "blind")]
    data: Option<PathBuf>,
    /// Commands with their expected steps (header `command,world,kind,expected`), scored end
    /// to end per kind.
    #[arg(long)]
    blind: Option<PathBuf>,
    /// The reader scored on a --blind file.
    #[arg(long, value_enum, default_value_t = ReaderArg::Clauses)]
    reader: ReaderArg,
    /// Model directory (default: the shipped model).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Also list every row the model gets wrong.
    #[arg(long)]
    show_errors: bool,
    /// Score a corpus file end to end with --reader, its labels written as steps (in the
    /// 7x7 room made 7 layers high, so every count of the corpus fits).
    #[arg(long)]
    as_steps: bool,
    /// Only the corpus rows of the test split (`splits::is_test_command`), which training
    /// never sees.
    #[arg(long)]
    test_rows: bool,
}

pub fn eval(args: &EvalDroneArgs) -> Result<()> {
    let path = match (&args.blind, &args.data) {
        (Some(b), _) => return eval_blind(b, args),
        (None, Some(d)) => d,
        (None, None) => bail!("give --data FILE or --blind FILE"),
    };
    let head = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    if has_blind_header(&String::from_utf8_lossy(&head[..head.len().min(200)])) {
        return eval_blind(path, args);
    }
    let mut rows = read_corpus(path)?;
    if args.test_rows {
        rows.retain(|e| is_test_command(&e.command));
        if rows.is_empty() {
            bail!("{} has no test-split rows", path.display());
        }
    }
    if args.as_steps {
        return eval_corpus_as_steps(path, &rows, args);
    }
    let grounder = load_grounder(args.model.as_deref())?;
    let tokens: Vec<Vec<String>> = rows.iter().map(|e| tokenize(&e.command)).collect();
    let predictions = grounder.predictor().predict_batch(&tokens)?;
    let mut per_unit: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    let mut correct = 0;
    for (p, e) in predictions.iter().zip(&rows) {
        let ok = p.unit == e.unit && p.argument == e.argument;
        correct += usize::from(ok);
        if !ok && args.show_errors {
            outln!(
                "wrong: {:?}: expected `{} {}`, got `{} {}` ({:.2})",
                e.command,
                e.unit,
                e.argument,
                p.unit,
                p.argument,
                p.confidence
            );
        }
        let entry = per_unit.entry(e.unit.name()).or_default();
        entry.0 += usize::from(ok);
        entry.1 += 1;
    }
    outln!("per callable unit:");
    for (unit, (c, n)) in &per_unit {
        outln!("  {unit:<30} {:.4} ({c}/{n})", *c as f64 / *n as f64);
    }
    outln!(
        "accuracy: {:.4} (n={})",
        correct as f64 / rows.len() as f64,
        rows.len()
    );
    Ok(())
}

/// What a reader makes of one command, end to end: its steps, planned (a chain that cannot
/// be planned is refused like one that cannot be read), a question, or a refusal.
pub fn answer(reader: &CommandReader, kind: ReaderArg, command: &str, world: &World) -> Answer {
    let reading = match kind {
        ReaderArg::Clauses => reader.read(command, world).map_err(|e| e.to_string()),
        ReaderArg::Single => {
            read_single(reader.grounder(), command, world).map_err(|e| e.to_string())
        }
    };
    match reading {
        Err(why) => Answer::Refused(why),
        Ok(r) => match r.outcome {
            Outcome::Ask(q) => Answer::Ask(q.about, q.to_string()),
            Outcome::Steps(read) => {
                let steps: Vec<Step> = read.into_iter().map(|r| r.step).collect();
                match plan_sequence(world, &steps, world.start) {
                    Ok(_) => Answer::Steps(steps),
                    Err(e) => Answer::Refused(e.to_string()),
                }
            }
        },
    }
}

/// The corpus rows as commands with expected steps, scored like a --blind file.
fn eval_corpus_as_steps(path: &Path, rows: &[DroneExample], args: &EvalDroneArgs) -> Result<()> {
    let kind = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut text = String::from("command,world,kind,expected\n");
    let mut writer = csv::Writer::from_writer(Vec::new());
    for e in rows {
        let expected = corpus_steps(e);
        writer.write_record([
            e.command.as_str(),
            "corpus",
            kind.as_str(),
            expected.as_str(),
        ])?;
    }
    text += &String::from_utf8(writer.into_inner()?)?;
    let mut tall = World::large_room();
    tall.size.z = 7;
    let reader = CommandReader::new(load_grounder(args.model.as_deref())?);
    let report = evaluate_with(
        &text,
        &path.display().to_string(),
        &mut |_| Ok(tall.clone()),
        &mut |command, world| answer(&reader, args.reader, command, world),
    )?;
    out!("{}", report.render(args.show_errors));
    Ok(())
}

/// A corpus label as steps: `photo_in_drone_agent_in_room red_blue` is `photo red ; room blue`.
fn corpus_steps(e: &DroneExample) -> String {
    use aerie_agent::indoor::CallableUnit as U;
    match e.unit {
        U::AgentInRoom => format!("room {}", e.argument),
        U::PhotoInDrone => format!("photo {}", e.argument),
        U::PhotoInDroneAgentInRoom => {
            let (b, r) = e.argument.split_once('_').unwrap_or((&e.argument, ""));
            format!("photo {b} ; room {r}")
        }
        U::TakePhoto => "take_photo".into(),
        u => format!("move {} {}", u.name(), e.argument),
    }
}

fn eval_blind(path: &Path, args: &EvalDroneArgs) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let reader = CommandReader::new(load_grounder(args.model.as_deref())?);
    let report = evaluate(&text, &path.display().to_string(), &mut |command, world| {
        answer(&reader, args.reader, command, world)
    })?;
    outln!(
        "reader: {}",
        match args.reader {
            ReaderArg::Clauses => "clauses (front end around the I-DRAGGN grounder)",
            ReaderArg::Single => "single (the I-DRAGGN grounder alone)",
        }
    );
    out!("{}", report.render(args.show_errors));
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
    /// Let the unit encoder read the words that name an argument ("3", "five", "blue"),
    /// which it reads as `<unk>` by default (measured: see README, held-out pairs).
    #[arg(long)]
    unit_reads_argument_words: bool,
    /// `unit argument` pairs removed from training and validated on alone (comma-separated,
    /// e.g. "back 4,down 3"): measures unit x argument combinations never seen together.
    #[arg(long)]
    holdout_pairs: Option<String>,
}

/// The validation split of the held-out pairs' rows, which trains nothing.
const HELD_OUT_SPLIT: &str = "held_out_pairs";
/// Where `train drone --holdout-pairs` writes those rows, beside the model.
const HELD_OUT_FILE: &str = "held_out_pairs.csv";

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
        default_corpus()?
    } else {
        args.data.clone()
    };
    // The model is written into --out: refuse before training if that would replace a corpus.
    let outputs = Outputs::new(&files);
    for name in [CARD_FILE, WEIGHTS_FILE] {
        outputs.check(&args.out.join(name))?;
    }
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
    let CorpusSplits {
        mut splits,
        test,
        held_out: held_out_rows,
    } = corpus_splits(&files, args.validation_fraction, args.seed, &holdout)?;
    if !holdout.is_empty() {
        if held_out_rows.is_empty() {
            bail!(
                "no row matches the held-out pairs {:?}",
                args.holdout_pairs.as_deref().unwrap_or("")
            );
        }
        splits.push(Split {
            name: HELD_OUT_SPLIT.into(),
            train: Vec::new(),
            validation: held_out_rows,
        });
    }
    for (s, (_, t)) in splits.iter().zip(&test) {
        outln!(
            "{}: {} train, {} validation, {} test (never used in training)",
            s.name,
            s.train.len(),
            s.validation.len(),
            t.len()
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
        hide_argument_words_from_unit: !args.unit_reads_argument_words && !args.shared_encoder,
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
                outln!("{line}");
            } else {
                bar.println(line);
            }
        }
    })?;
    bar.finish_and_clear();
    model.save(&args.out, &outputs)?;
    if let Some(held) = splits.iter().find(|s| s.name == HELD_OUT_SPLIT) {
        // The held-out rows beside the model, to score them again, alone and end to end.
        let path = args.out.join(HELD_OUT_FILE);
        let mut writer = csv::Writer::from_writer(Vec::new());
        for e in &held.validation {
            writer.write_record([format!("{} {}", e.unit, e.argument), e.command.clone()])?;
        }
        outputs.write(&path, &writer.into_inner()?)?;
        let (data, model) = (path.display(), args.out.display());
        outln!(
            "held-out pairs: {} rows in {data}; score them with\n  \
             aerie-agent eval drone --data {data} --model {model}   (the model alone)\n  \
             aerie-agent eval drone --data {data} --model {model} --as-steps   (through the front end)",
            held.validation.len()
        );
    }
    let ensemble: Vec<String> = model
        .validation
        .iter()
        .map(|(k, v)| format!("{k}={v:.4}"))
        .collect();
    outln!("ensemble validation: {}", ensemble.join(" "));
    outln!(
        "kept epochs {:?} of {}; trained in {:.1} s; wrote {}",
        model.best_epochs,
        args.epochs,
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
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
            *refusals.entry(refusal_kind(e).into()).or_default() += 1;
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

/// A grounding error's kind, for counting.
fn refusal_kind(e: &IndoorGroundingError) -> &'static str {
    match e {
        IndoorGroundingError::Empty => "empty",
        IndoorGroundingError::NoKnownWords { .. } => "no_known_words",
        IndoorGroundingError::LowConfidence { .. } => "low_confidence",
        IndoorGroundingError::NotInWorld { .. } | IndoorGroundingError::Task(_) => "not_in_world",
        IndoorGroundingError::Model(_) => "model",
    }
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
