//! Recorded flights for the bench and the tests: a folder holding `world.ron` (the world file
//! flown in) and `frames.csv` with the header `t,image,x,y,z,roll,pitch,yaw,range_m` — time
//! (s), a PNG file name in the folder (RGBA or grey, the camera's size), the body's true
//! pose in the room frame (m, rad; Z-Y-X attitude) and the range reading (m, empty for none).
//! [`write_recorded_flight`] is the one writer of the format, beside its reader: the twin's
//! `aerie record-frames` writes real frames through it (grey), and
//! [`write_synthetic_flight`] writes `synthetic`'s CPU view through it (RGBA).

use super::camera::CameraModel;
use super::gray::GrayImage;
use super::synthetic::{render_view, BodyPose, SyntheticOptions, SyntheticScene};
use crate::flying::vehicle::Image;
use crate::indoor::world::{World, WorldError};
use crate::io::{OutputError, Outputs};
use std::borrow::Cow;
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
    #[error("cannot write {path}: {reason}")]
    Encode { path: PathBuf, reason: String },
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

/// How a recorded flight's PNG frames hold their pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FramePixels {
    /// 8-bit grey, the localiser's own luma of the camera's colours: a quarter of the bytes,
    /// and read back it is the grey image the RGBA frame would have given.
    Grey,
    /// The camera's RGBA as it is.
    Rgba,
}

/// One frame to record: when it was taken, the camera's image, the body's true pose then and
/// the range reading (`None` for none).
#[derive(Debug, Clone)]
pub struct FrameToRecord<'a> {
    pub time_s: f64,
    /// Borrowed when the caller keeps its frames, owned when it renders them one by one.
    pub image: Cow<'a, Image>,
    pub truth: BodyPose,
    pub range_m: Option<f64>,
}

/// One line of `frames.csv`; the field names are the header, in its order.
#[derive(serde::Serialize)]
struct Row<'a> {
    t: f64,
    image: &'a str,
    x: f64,
    y: f64,
    z: f64,
    roll: f64,
    pitch: f64,
    yaw: f64,
    range_m: Option<f64>,
}

/// The file name of frame `index` in a recorded flight's folder.
pub fn frame_file_name(index: usize) -> String {
    format!("frame-{index:04}.png")
}

/// Writes a recorded flight into `dir` (created if need be): `world.ron` (`world` as RON), one
/// PNG per frame ([`frame_file_name`], pixels as `pixels` says) and `frames.csv` last, so a
/// folder whose writing stopped half way has no index to be read as a whole flight. Numbers
/// are written in full (the shortest text that reads back as the same `f64`). Returns how
/// many frames it wrote; `frames` may render each frame as it is asked for.
pub fn write_recorded_flight<'a>(
    dir: &Path,
    world: &World,
    frames: impl IntoIterator<Item = FrameToRecord<'a>>,
    pixels: FramePixels,
    outputs: &Outputs,
) -> Result<usize, FlightError> {
    outputs.check_all(&[
        dir.join(FRAMES_CSV).as_path(),
        dir.join(WORLD_RON).as_path(),
    ])?;
    outputs.create_dir(dir)?;
    let encode = |path: PathBuf| {
        move |reason: String| FlightError::Encode {
            path: path.clone(),
            reason,
        }
    };
    let world_path = dir.join(WORLD_RON);
    let world_text = ron::ser::to_string_pretty(world, ron::ser::PrettyConfig::default())
        .map_err(|e| encode(world_path.clone())(e.to_string()))?;
    outputs.write(&world_path, world_text.as_bytes())?;
    let csv_path = dir.join(FRAMES_CSV);
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut count = 0;
    for (i, frame) in frames.into_iter().enumerate() {
        let name = frame_file_name(i);
        let path = dir.join(&name);
        let png = png_bytes(&frame.image, pixels).map_err(encode(path.clone()))?;
        outputs.write(&path, &png)?;
        let [x, y, z] = frame.truth.position_m;
        csv.serialize(Row {
            t: frame.time_s,
            image: &name,
            x,
            y,
            z,
            roll: frame.truth.roll_rad,
            pitch: frame.truth.pitch_rad,
            yaw: frame.truth.yaw_rad,
            range_m: frame.range_m,
        })
        .map_err(|e| encode(csv_path.clone())(e.to_string()))?;
        count += 1;
    }
    if count == 0 {
        // A header alone: the reader then says the flight has no frames.
        csv.write_record(HEADER)
            .map_err(|e| encode(csv_path.clone())(e.to_string()))?;
    }
    let text = csv
        .into_inner()
        .map_err(|e| encode(csv_path.clone())(e.to_string()))?;
    outputs.write(&csv_path, &text)?;
    Ok(count)
}

fn png_bytes(image: &Image, pixels: FramePixels) -> Result<Vec<u8>, String> {
    let short = || "the frame's pixels do not fill its size".to_string();
    let mut bytes = std::io::Cursor::new(Vec::new());
    let written = match pixels {
        FramePixels::Grey => {
            let grey = GrayImage::from_vehicle_image(image).ok_or_else(short)?;
            image::GrayImage::from_raw(grey.width, grey.height, grey.pixels)
                .ok_or_else(short)?
                .write_to(&mut bytes, image::ImageFormat::Png)
        }
        FramePixels::Rgba => {
            image::RgbaImage::from_raw(image.width, image.height, image.rgba.clone())
                .ok_or_else(short)?
                .write_to(&mut bytes, image::ImageFormat::Png)
        }
    };
    written.map_err(|e| e.to_string())?;
    Ok(bytes.into_inner())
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
/// recorded-flight format, in RGBA ([`write_recorded_flight`]).
pub fn write_synthetic_flight(
    world: &World,
    camera: &CameraModel,
    dir: &Path,
    flight: &SyntheticFlight,
    outputs: &Outputs,
) -> Result<(), FlightError> {
    let scene = SyntheticScene::new(world);
    let options = &flight.look;
    // Rendered one by one as the writer asks, so a long flight is never all in memory.
    let frames = (0..flight.frames).map(|i| {
        let time_s = i as f64 / flight.rate_hz;
        let pose = figure_eight_at(world, time_s, flight.altitude_m);
        let image = render_view(
            &scene,
            camera,
            &pose,
            &SyntheticOptions {
                seed: options.seed.wrapping_add(i as u64),
                ..*options
            },
        );
        FrameToRecord {
            time_s,
            image: Cow::Owned(image),
            range_m: Some(range_reading(world, &pose)),
            truth: pose,
        }
    });
    write_recorded_flight(dir, world, frames, FramePixels::Rgba, outputs)?;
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
    fn what_the_writer_writes_the_reader_reads_back_exactly_in_grey_and_in_rgba() {
        let world = World::demo_room();
        // A small image with colours whose greys differ, so a wrong luma would show.
        let image = Image {
            width: 3,
            height: 2,
            rgba: [
                [255, 0, 0, 255],
                [0, 255, 0, 255],
                [0, 0, 255, 255],
                [10, 200, 30, 255],
                [255, 255, 255, 255],
                [1, 2, 3, 255],
            ]
            .concat(),
        };
        let pose = |k: f64| BodyPose {
            position_m: [0.1 * k + 1.0 / 3.0, 2.0_f64.sqrt(), 0.5 + 1e-9 * k],
            roll_rad: -0.000023610716053343958,
            pitch_rad: 0.011110530329846659 * k,
            yaw_rad: std::f64::consts::PI,
        };
        let frames = [
            FrameToRecord {
                time_s: 0.55,
                image: Cow::Borrowed(&image),
                truth: pose(0.0),
                range_m: Some(0.16412165435132386),
            },
            FrameToRecord {
                time_s: 0.65,
                image: Cow::Borrowed(&image),
                truth: pose(1.0),
                range_m: None,
            },
        ];
        let want_grey = GrayImage::from_vehicle_image(&image).unwrap();
        for pixels in [FramePixels::Grey, FramePixels::Rgba] {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("flight");
            let n = write_recorded_flight(
                &out,
                &world,
                frames.iter().cloned(),
                pixels,
                &Outputs::default(),
            )
            .unwrap();
            assert_eq!(n, 2);
            let csv = std::fs::read_to_string(out.join(FRAMES_CSV)).unwrap();
            assert_eq!(
                csv.lines().next(),
                Some("t,image,x,y,z,roll,pitch,yaw,range_m")
            );
            let flight = RecordedFlight::load(&out).unwrap();
            assert_eq!(flight.world, world);
            let read: Vec<(f64, &str, BodyPose, Option<f64>)> = flight
                .frames
                .iter()
                .map(|f| (f.time_s, f.image.as_str(), f.truth, f.range_m))
                .collect();
            let written: Vec<(f64, String, BodyPose, Option<f64>)> = frames
                .iter()
                .enumerate()
                .map(|(i, f)| (f.time_s, frame_file_name(i), f.truth, f.range_m))
                .collect();
            assert_eq!(read.len(), written.len());
            for (r, w) in read.iter().zip(&written) {
                assert_eq!(
                    (r.0, r.1, r.2, r.3),
                    (w.0, w.1.as_str(), w.2, w.3),
                    "{pixels:?}"
                );
            }
            for f in &flight.frames {
                assert_eq!(flight.image(f).unwrap(), want_grey, "{pixels:?}");
            }
        }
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
