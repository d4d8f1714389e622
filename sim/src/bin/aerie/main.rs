//! `aerie`: fly a plain-language command in the digital twin, or measure the twin.
//! Each verb is a few lines over a library call in `aerie_sim`.

mod app_cli;
mod bench_cli;
mod bench_mavlink;
mod fly_city_cli;
mod fly_cli;
mod record_cli;
mod sitl_cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "aerie",
    about = "Fly a drone with plain language, in the digital twin"
)]
struct Cli {
    #[command(subcommand)]
    verb: Verb,
}

#[derive(Subcommand)]
enum Verb {
    /// Ground, plan and fly a command; write photos, trajectory and summary.
    Fly(Box<fly_cli::FlyArgs>),
    /// Record the downward camera's frames of a flight with their ground truth (for
    /// `aerie-agent bench localise`).
    RecordFrames(record_cli::RecordArgs),
    /// Speed figures for the twin.
    #[command(subcommand)]
    Bench(bench_cli::BenchVerb),
    /// The twin as a PX4-like MAVLink vehicle, for ground stations and MavlinkVehicle.
    Sitl(sitl_cli::SitlArgs),
    /// The interactive desktop simulation: a live window with a command box, markers and
    /// direct control (built with the `window` feature).
    App(Box<app_cli::AppArgs>),
}

fn main() -> std::process::ExitCode {
    let result = match Cli::parse().verb {
        Verb::Fly(args) => fly_cli::run(*args),
        Verb::Bench(verb) => bench_cli::run(verb),
        Verb::RecordFrames(args) => record_cli::run(args),
        Verb::Sitl(args) => sitl_cli::run(args),
        Verb::App(args) => app_cli::run(*args),
    };
    // One line that says what is wrong (with its causes), as `aerie-agent` does; no backtrace.
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
