//! Recorded flights for the bench and the tests: a folder holding `world.ron` (the world file
//! flown in) and `frames.csv` with the header `t,image,x,y,z,roll,pitch,yaw,range_m` — time
//! (s), a PNG file name in the folder (RGBA or grey, the camera's size), the body's true
//! pose in the room frame (m, rad; Z-Y-X attitude) and the range reading (m, empty for none).
//! The twin records real frames in this format; [`write_synthetic_flight`] writes one from
//! `synthetic`'s CPU view.

use super::camera::CameraModel;
use super::gray::GrayImage;
use super::synthetic::{render_view, BodyPose, SyntheticOptions, SyntheticScene};
use crate::indoor::world::{World, WorldError};
use crate::io::{OutputError, Outputs};
use std::path::{Path, PathBuf};

pub const FRAMES_CSV: &str = "frames.csv";
pub const WORLD_RON: &str = "world.ron";
const HEADER: [&str; 9] = [
    "t", "image", "x", "y", "z", "roll", "pitch", "yaw", "range_m",
];

#[derive(Debug, Clone, PartialEq)]
pub struct FlightFrame {
    pub time_s: f64,
    pub image: String,
    pub truth: BodyPose,
    pub range_m: Option<f64>,
}

pub struct RecordedFlight {
    pub dir: PathBuf,
    pub world: World,
    pub frames: Vec<FlightFrame>,
}

#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    #[error(transparent)]
    World(#[from] WorldError),
    #[error("cannot read {path}: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path} line {line}: {reason}")]
    Row {
        path: PathBuf,
        line: u64,
        reason: String,
    },
    #[error("{path} has no frames")]
    Empty { path: PathBuf },
    #[error(transparent)]
    Write(#[from] OutputError),
}

impl RecordedFlight {
    pub fn load(dir: &Path) -> Result<Self, FlightError> {
        let world = World::from_file(&dir.join(WORLD_RON))?;
        let path = dir.join(FRAMES_CSV);
        let read = |reason: String| FlightError::Read {
            path: path.clone(),
            reason,
        };
        let mut reader = csv::Reader::from_path(&path).map_err(|e| read(e.to_string()))?;
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| read(e.to_string()))?
            .iter()
            .map(|h| h.trim().to_string())
            .collect();
        if header != HEADER {
            return Err(read(format!(
                "its header is {:?}, expected {}",
                header.join(","),
                HEADER.join(",")
            )));
        }
        let mut frames = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| read(e.to_string()))?;
            let line = record.position().map_or(0, |p| p.line());
            let row = |reason: String| FlightError::Row {
                path: path.clone(),
                line,
                reason,
            };
            let number = |k: usize| -> Result<f64, FlightError> {
                let text = record.get(k).unwrap_or("").trim();
                text.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| row(format!("{} = {text:?} is not a number", HEADER[k])))
            };
            let range_text = record.get(8).unwrap_or("").trim();
            let range_m = if range_text.is_empty() {
                None
            } else {
                Some(number(8)?)
            };
            let image = record.get(1).unwrap_or("").trim().to_string();
            // A name, not a path: frames stay inside the folder.
            if image.is_empty() || Path::new(&image).components().count() != 1 {
                return Err(row(format!(
                    "image {image:?} must be a file name in the folder"
                )));
            }
            frames.push(FlightFrame {
                time_s: number(0)?,
                image,
                truth: BodyPose {
                    position_m: [number(2)?, number(3)?, number(4)?],
                    roll_rad: number(5)?,
                    pitch_rad: number(6)?,
                    yaw_rad: number(7)?,
                },
                range_m,
            });
        }
        if frames.is_empty() {
            return Err(FlightError::Empty { path });
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            world,
            frames,
        })
    }

    /// A frame's image in grey.
    pub fn image(&self, frame: &FlightFrame) -> Result<GrayImage, FlightError> {
        let path = self.dir.join(&frame.image);
        let read = |reason: String| FlightError::Read {
            path: path.clone(),
            reason,
        };
        let bytes = std::fs::read(&path).map_err(|e| read(e.to_string()))?;
        let rgba = image::load_from_memory(&bytes)
            .map_err(|e| read(e.to_string()))?
            .to_rgba8();
        let (w, h) = rgba.dimensions();
        GrayImage::from_rgba(w, h, rgba.as_raw()).ok_or_else(|| read("bad pixel buffer".into()))
    }
}

/// A figure of eight over the middle of the world's floor at 0.5 m (the first layer's
/// altitude), turning and tilting as a drone does: the pose at `t_s`.
pub fn figure_eight(world: &World, t_s: f64) -> BodyPose {
    figure_eight_at(world, t_s, 0.5)
}

/// [`figure_eight`] around `altitude_m`.
pub fn figure_eight_at(world: &World, t_s: f64, altitude_m: f64) -> BodyPose {
    let side = world.geometry.cell_side_m;
    let (w, d) = (world.size.x as f64 * side, world.size.y as f64 * side);
    let omega = 0.5;
    let a = omega * t_s;
    BodyPose {
        position_m: [
            w / 2.0 + 0.225 * w * a.sin(),
            d / 2.0 + 0.175 * d * (2.0 * a).sin(),
            altitude_m + 0.04 * (1.5 * a).sin(),
        ],
        roll_rad: 0.06 * (2.0 * a).sin(),
        pitch_rad: 0.05 * a.cos(),
        yaw_rad: 0.3 + 0.8 * (0.5 * a).sin(),
    }
}

/// The range finder's reading from `pose`: along body -z to the floor or the top of a box
/// below the body centre.
pub fn range_reading(world: &World, pose: &BodyPose) -> f64 {
    let [x, y, z] = pose.position_m;
    let over_box = world.boxes.iter().any(|b| {
        let [x0, y0, x1, y1] = world.box_top_m(b);
        (x0..x1).contains(&x) && (y0..y1).contains(&y)
    });
    let surface = if over_box {
        world.geometry.box_height_m
    } else {
        0.0
    };
    (z - surface) / (pose.roll_rad.cos() * pose.pitch_rad.cos())
}

/// How a synthetic flight is flown and drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticFlight {
    pub frames: usize,
    pub rate_hz: f64,
    pub altitude_m: f64,
    pub look: SyntheticOptions,
}

impl Default for SyntheticFlight {
    /// Ten seconds at 30 Hz at the first layer's altitude, the twin's look with a little
    /// noise.
    fn default() -> Self {
        Self {
            frames: 300,
            rate_hz: 30.0,
            altitude_m: 0.5,
            look: SyntheticOptions {
                noise_sigma: 2.0,
                ..SyntheticOptions::default()
            },
        }
    }
}

/// Writes a [`figure_eight_at`] flight rendered by `synthetic` into `dir` in the
/// recorded-flight format (its `world.ron` is `world` as RON).
pub fn write_synthetic_flight(
    world: &World,
    camera: &CameraModel,
    dir: &Path,
    flight: &SyntheticFlight,
    outputs: &Outputs,
) -> Result<(), FlightError> {
    let (frames, rate_hz, options) = (flight.frames, flight.rate_hz, &flight.look);
    outputs.create_dir(dir)?;
    let world_text =
        ron::ser::to_string_pretty(world, ron::ser::PrettyConfig::default()).map_err(|e| {
            FlightError::Read {
                path: dir.join(WORLD_RON),
                reason: e.to_string(),
            }
        })?;
    outputs.write(&dir.join(WORLD_RON), world_text.as_bytes())?;
    let scene = SyntheticScene::new(world);
    let mut csv_text = HEADER.join(",") + "\n";
    for i in 0..frames {
        let t = i as f64 / rate_hz;
        let pose = figure_eight_at(world, t, flight.altitude_m);
        let frame = render_view(
            &scene,
            camera,
            &pose,
            &SyntheticOptions {
                seed: options.seed.wrapping_add(i as u64),
                ..*options
            },
        );
        let name = format!("frame-{i:05}.png");
        let png = image::RgbaImage::from_raw(frame.width, frame.height, frame.rgba)
            .map(|img| {
                let mut bytes = std::io::Cursor::new(Vec::new());
                img.write_to(&mut bytes, image::ImageFormat::Png)
                    .map(|()| bytes.into_inner())
            })
            .and_then(Result::ok)
            .ok_or_else(|| FlightError::Read {
                path: dir.join(&name),
                reason: "cannot encode the frame as PNG".into(),
            })?;
        outputs.write(&dir.join(&name), &png)?;
        let [x, y, z] = pose.position_m;
        csv_text += &format!(
            "{t:.6},{name},{x:.6},{y:.6},{z:.6},{:.6},{:.6},{:.6},{:.6}\n",
            pose.roll_rad,
            pose.pitch_rad,
            pose.yaw_rad,
            range_reading(world, &pose)
        );
    }
    outputs.write(&dir.join(FRAMES_CSV), csv_text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_synthetic_flight_round_trips_through_the_recorded_format() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("flight");
        let world = World::demo_room();
        let camera = CameraModel::twin_downward();
        write_synthetic_flight(
            &world,
            &camera,
            &out,
            &SyntheticFlight {
                frames: 3,
                ..SyntheticFlight::default()
            },
            &Outputs::default(),
        )
        .unwrap();
        let flight = RecordedFlight::load(&out).unwrap();
        assert_eq!(flight.world, world);
        assert_eq!(flight.frames.len(), 3);
        let f = &flight.frames[2];
        assert!((f.time_s - 2.0 / 30.0).abs() < 1e-6);
        let truth = figure_eight(&world, f.time_s);
        assert!((f.truth.position_m[0] - truth.position_m[0]).abs() < 1e-5);
        let image = flight.image(f).unwrap();
        assert_eq!((image.width, image.height), (320, 240));
        assert!(f.range_m.unwrap() > 0.4);
    }

    #[test]
    fn a_bad_row_names_its_line_and_field() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join(WORLD_RON),
            include_str!("../../../../scenarios/worlds/indoor.ron"),
        )
        .unwrap();
        std::fs::write(
            dir.path().join(FRAMES_CSV),
            "t,image,x,y,z,roll,pitch,yaw,range_m\n0,a.png,1,1,0.5,0,0,0,0.5\n0.1,b.png,1,x,0.5,0,0,0,\n",
        )
        .unwrap();
        let err = RecordedFlight::load(dir.path()).err().unwrap().to_string();
        assert!(err.contains("line 3") && err.contains("y = \"x\""), "{err}");
        std::fs::write(
            dir.path().join(FRAMES_CSV),
            "t,image,x,y,z,roll,pitch,yaw,range_m\n0,../a.png,1,1,0.5,0,0,0,0.5\n",
        )
        .unwrap();
        let err = RecordedFlight::load(dir.path()).err().unwrap().to_string();
        assert!(err.contains("must be a file name"), "{err}");
    }
}
