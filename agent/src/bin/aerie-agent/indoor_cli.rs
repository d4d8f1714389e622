//! Indoor verbs: `ground`, `eval drone`, `train drone`, `bench indoor`. Each parses its
//! arguments, calls the library (`aerie_agent::indoor`, the protocol in `indoor::eval`) and
//! prints the result.

mod bench;

pub use bench::{bench, BenchIndoorArgs};

use aerie_agent::flying::plan::PlanStep;
use aerie_agent::indoor::command::blind_eval::has_blind_header;
use aerie_agent::indoor::command::{CommandReader, Outcome, Source, Step};
use aerie_agent::indoor::eval::{
    answer, corpus_kind, evaluate_blind, evaluate_corpus_as_steps, unit_accuracy, ReaderKind,
};
use aerie_agent::indoor::language::drone_corpus::{read_corpus, DroneExample};
use aerie_agent::indoor::language::model::{ModelConfig, Pooling};
use aerie_agent::indoor::language::predictor::{CARD_FILE, WEIGHTS_FILE};
use aerie_agent::indoor::language::splits::is_test_command;
use aerie_agent::indoor::language::splits::{corpus_splits, CorpusSplits};
use aerie_agent::indoor::language::train::{train as train_model, Split, TrainConfig, TrainEvent};
use aerie_agent::indoor::language::Grounder;
use aerie_agent::indoor::sequence::{goal_task, plan_sequence_with, GoalPlanner};
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::indoor::{plan_task, Action, IndoorPlan, IndoorTask};
use aerie_agent::io::Outputs;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped drone corpus (training files only), from the assets folder found at run time.
pub(crate) fn default_corpus() -> Result<Vec<PathBuf>> {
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

pub(crate) fn load_grounder(model: Option<&Path>) -> Result<Grounder> {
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

impl From<ReaderArg> for ReaderKind {
    fn from(r: ReaderArg) -> Self {
        match r {
            ReaderArg::Clauses => ReaderKind::Clauses,
            ReaderArg::Single => ReaderKind::Single,
        }
    }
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
    let report = unit_accuracy(grounder.predictor(), &rows)?;
    out!("{}", report.render(args.show_errors));
    Ok(())
}

/// The corpus rows as commands with expected steps, scored like a --blind file.
fn eval_corpus_as_steps(path: &Path, rows: &[DroneExample], args: &EvalDroneArgs) -> Result<()> {
    let reader = CommandReader::new(load_grounder(args.model.as_deref())?);
    let report = evaluate_corpus_as_steps(
        rows,
        &corpus_kind(path),
        &path.display().to_string(),
        &mut |command, world| answer(&reader, args.reader.into(), command, world),
    )?;
    out!("{}", report.render(args.show_errors));
    Ok(())
}

fn eval_blind(path: &Path, args: &EvalDroneArgs) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let reader = CommandReader::new(load_grounder(args.model.as_deref())?);
    let kind = ReaderKind::from(args.reader);
    let report = evaluate_blind(&text, &path.display().to_string(), &reader, kind)?;
    outln!("reader: {}", kind.describe());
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
