//! `aerie record-frames`: record the downward camera's frames of a flight with their ground
//! truth, for `aerie-agent bench localise`.

use aerie_agent::indoor::world::{Cell, World};
use aerie_agent::io::Outputs;
use aerie_sim::verbs::record::record_frames;
use anyhow::Context;
use clap::Args;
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

#[derive(serde::Serialize)]
struct Row {
    t: f64,
    image: String,
    x: f64,
    y: f64,
    z: f64,
    roll: f64,
    pitch: f64,
    yaw: f64,
    range_m: Option<f64>,
}

pub fn run(a: RecordArgs) -> anyhow::Result<()> {
    let world = World::load(&a.world)?;
    let outputs = Outputs::new(Path::new(&a.world).is_file().then_some(Path::new(&a.world)));
    outputs.check_all(&[
        a.out.join("frames.csv").as_path(),
        a.out.join("world.ron").as_path(),
    ])?;
    outputs.create_dir(&a.out)?;
    let read = aerie_sim::verbs::grounding::front_end().map_err(anyhow::Error::msg)?;
    let start = a.start.unwrap_or(world.start);
    let frames = record_frames(&world, start, &a.command, &read, a.every, a.seed)
        .map_err(anyhow::Error::msg)?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    for (i, f) in frames.iter().enumerate() {
        let name = format!("frame-{i:04}.png");
        let img = &f.frame.image;
        let grey: Vec<u8> = img
            .rgba
            .chunks_exact(4)
            .map(|p| {
                ((299 * u32::from(p[0]) + 587 * u32::from(p[1]) + 114 * u32::from(p[2])) / 1000)
                    as u8
            })
            .collect();
        let png = image::GrayImage::from_raw(img.width, img.height, grey)
            .context("a frame's pixels do not fill its size")?;
        let mut bytes = std::io::Cursor::new(Vec::new());
        png.write_to(&mut bytes, image::ImageFormat::Png)?;
        outputs.write(&a.out.join(&name), &bytes.into_inner())?;
        let [x, y, z] = f.truth.position_m;
        let [roll, pitch, yaw] = f.truth.attitude_rad;
        csv.serialize(Row {
            t: f.frame.time_s,
            image: name,
            x,
            y,
            z,
            roll,
            pitch,
            yaw,
            range_m: f.range_m,
        })?;
    }
    outputs.write(&a.out.join("frames.csv"), &csv.into_inner()?)?;
    let ron = ron::ser::to_string_pretty(&world, ron::ser::PrettyConfig::default())?;
    outputs.write(&a.out.join("world.ron"), ron.as_bytes())?;
    println!(
        "recorded {} frames of {:?} into {}",
        frames.len(),
        a.command,
        a.out.display()
    );
    Ok(())
}
