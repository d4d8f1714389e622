//! `aerie-agent`: the agent's command line. Each verb is a thin shell over a library call.

/// `println!` for the verbs' output, which ends the program quietly when stdout is a pipe
/// the reader has closed (`aerie-agent ground ... | head`): the reader has what it wanted,
/// so that is no failure. std's `println!` panics there, since Rust ignores SIGPIPE.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!($($arg)*), true)
    };
}

/// `print!` with `outln!`'s handling of a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!($($arg)*), false)
    };
}

mod indoor_cli;
mod localise_cli;
mod outdoor_cli;
mod outdoor_language_cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "aerie-agent",
    version,
    about = "Ground, plan and evaluate natural-language drone commands"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Ground a command: indoor (a reward function and its plan) or, with --map, outdoor (LTL).
    Ground(GroundArgs),
    /// Measure a model on a labelled corpus.
    Eval {
        #[command(subcommand)]
        target: EvalTarget,
    },
    /// Train a model from a seed.
    Train {
        #[command(subcommand)]
        target: TrainTarget,
    },
    /// Export the landmarks of an OSM extract as name -> tags JSON.
    Landmarks(outdoor_cli::LandmarksArgs),
    /// Plan an LTL task over an OSM extract and write GeoJSON waypoints.
    Plan(outdoor_cli::PlanArgs),
    /// The floor localiser: build a floor map, write a synthetic flight.
    Localise {
        #[command(subcommand)]
        target: LocaliseTarget,
    },
    /// Print speed figures.
    Bench {
        #[command(subcommand)]
        target: BenchTarget,
    },
}

#[derive(clap::Args)]
struct GroundArgs {
    /// The command, e.g. "take a photo of the blue box, then go to the green room".
    command: String,
    /// A landmark map (name -> OSM tags JSON): ground an outdoor command to LTL instead.
    #[arg(long)]
    map: Option<std::path::PathBuf>,
    #[command(flatten)]
    indoor: indoor_cli::IndoorGroundArgs,
    #[command(flatten)]
    outdoor: outdoor_language_cli::OutdoorGroundArgs,
}

#[derive(Subcommand)]
enum EvalTarget {
    /// Indoor drone commands (CSV: `unit argument`, `command`; no header).
    Drone(indoor_cli::EvalDroneArgs),
    /// Outdoor commands against landmark maps (CSV header `nl_command,ltl,map_name`).
    Landmarks(outdoor_language_cli::EvalLandmarksArgs),
    /// Outdoor translation on a city the model never saw: trains minilm heads on some maps,
    /// generates commands about another, grounds them there.
    CrossCity(outdoor_language_cli::EvalCrossCityArgs),
}

#[derive(Subcommand)]
enum TrainTarget {
    /// The indoor grounding model (callable unit + argument).
    Drone(indoor_cli::TrainDroneArgs),
    /// The outdoor command -> lifted LTL translation model.
    Ltl(outdoor_language_cli::TrainLtlArgs),
}

#[derive(Subcommand)]
enum LocaliseTarget {
    /// Build the ORB floor map of a world's floor texture and write it (.flm).
    Map(localise_cli::MapArgs),
    /// Write a synthetic flight (frames.csv, world.ron, PNG frames) for the bench.
    Synth(localise_cli::SynthArgs),
}

#[derive(Subcommand)]
enum BenchTarget {
    /// Indoor grounding latency, training time, value-iteration time.
    Indoor(indoor_cli::BenchIndoorArgs),
    /// Outdoor planning and OSM ingest times.
    Plan(outdoor_cli::BenchPlanArgs),
    /// OSM ingest times alone, beside `osmium fileinfo -e`.
    Ingest(outdoor_cli::BenchPlanArgs),
    /// Outdoor grounding latency.
    Language(outdoor_language_cli::BenchLanguageArgs),
    /// Localiser speed and accuracy over a recorded flight, PiDrone's filter first.
    Localise(localise_cli::BenchLocaliseArgs),
}

/// Writes to stdout; a closed pipe ends the program with success (see `outln!`), any other
/// failure to write is a panic, as with `println!`.
fn write_stdout(args: std::fmt::Arguments, newline: bool) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let written = stdout.write_fmt(args).and_then(|()| {
        if newline {
            stdout.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    match written {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => panic!("failed printing to stdout: {e}"),
    }
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Ground(args) => match &args.map {
            Some(map) => outdoor_language_cli::ground(&args.command, map, &args.outdoor),
            // Asking back is neither a plan nor a failure: its own exit status.
            None => match indoor_cli::ground(&args.command, &args.indoor) {
                Ok(code) => return code,
                Err(e) => Err(e),
            },
        },
        Command::Eval {
            target: EvalTarget::Drone(a),
        } => indoor_cli::eval(&a),
        Command::Eval {
            target: EvalTarget::Landmarks(a),
        } => outdoor_language_cli::eval(&a),
        Command::Eval {
            target: EvalTarget::CrossCity(a),
        } => outdoor_language_cli::cross_city(&a),
        Command::Train {
            target: TrainTarget::Drone(a),
        } => indoor_cli::train(&a),
        Command::Train {
            target: TrainTarget::Ltl(a),
        } => outdoor_language_cli::train(&a),
        Command::Landmarks(a) => outdoor_cli::landmarks(&a),
        Command::Plan(a) => outdoor_cli::plan(&a),
        Command::Bench {
            target: BenchTarget::Indoor(a),
        } => indoor_cli::bench(&a),
        Command::Bench {
            target: BenchTarget::Plan(a),
        } => outdoor_cli::bench(&a),
        Command::Bench {
            target: BenchTarget::Ingest(a),
        } => outdoor_cli::bench_ingest(&a),
        Command::Bench {
            target: BenchTarget::Language(a),
        } => outdoor_language_cli::bench(&a),
        Command::Bench {
            target: BenchTarget::Localise(a),
        } => localise_cli::bench(&a),
        Command::Localise {
            target: LocaliseTarget::Map(a),
        } => localise_cli::map(&a),
        Command::Localise {
            target: LocaliseTarget::Synth(a),
        } => localise_cli::synth(&a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
