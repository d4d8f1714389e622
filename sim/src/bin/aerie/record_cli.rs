//! `aerie record-frames`: record the downward camera's frames of a flight with their ground
//! truth, for `aerie-agent bench localise`. The format and its writer are the agent's
//! (`localise::flight`); this only reads the arguments, flies, hands the frames over and says
//! what it wrote.

use aerie_agent::indoor::localise::flight::{
    write_recorded_flight, FramePixels, FrameToRecord, FRAMES_CSV, WORLD_RON,
};
use aerie_agent::indoor::localise::synthetic::BodyPose;
use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::io::Outputs;
use aerie_sim::verbs::record::record_frames;
use clap::Args;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RecordArgs {
    /// The command flown (on ground truth) while recording.
    command: String,
    /// A built-in world name ("indoor", "indoor-7x7x4") or a world file.
    #[arg(long, default_value = "indoor")]
    world: String,
    /// Start cell as x,y,z (default: the world's start).
    #[arg(long)]
    start: Option<Cell>,
    /// Keep every N-th frame of the 20 Hz stream.
    #[arg(long, default_value_t = 1)]
    every: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The folder written: frames.csv, world.ron and frame-NNNN.png (8-bit grey).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: RecordArgs) -> anyhow::Result<()> {
    let world = World::load(&a.world)?;
    let outputs = Outputs::new(Path::new(&a.world).is_file().then_some(Path::new(&a.world)));
    // Refused before anything flies: the outputs must not overwrite the world file.
    outputs.check_all(&[
        a.out.join(FRAMES_CSV).as_path(),
        a.out.join(WORLD_RON).as_path(),
    ])?;
    let read = aerie_sim::verbs::grounding::front_end().map_err(anyhow::Error::msg)?;
    let start = a.start.unwrap_or(world.start);
    let frames = record_frames(&world, start, &a.command, &read, a.every, a.seed)
        .map_err(anyhow::Error::msg)?;
    let to_record = frames.iter().map(|f| {
        let [x, y, z] = f.truth.position_m;
        let [roll, pitch, yaw] = f.truth.attitude_rad;
        FrameToRecord {
            time_s: f.frame.time_s,
            image: Cow::Borrowed(&f.frame.image),
            truth: BodyPose {
                position_m: [x, y, z],
                roll_rad: roll,
                pitch_rad: pitch,
                yaw_rad: yaw,
            },
            range_m: f.range_m,
        }
    });
    let written = write_recorded_flight(&a.out, &world, to_record, FramePixels::Grey, &outputs)?;
    println!(
        "recorded {written} frames of {:?} into {}",
        a.command,
        a.out.display()
    );
    Ok(())
}
