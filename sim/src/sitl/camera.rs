//! The twin's onboard camera over MAVLink. MAV_CMD_IMAGE_START_CAPTURE takes the drone's pose
//! at the trigger and hands it to a thread of its own, which renders it with the twin's
//! offscreen renderer, writes `photo-N.png` into the photo directory and reports back; the
//! MAVLink loop then sends CAMERA_IMAGE_CAPTURED with the image's `file://` URI. Rendering
//! off the loop matters: the first photo starts a renderer (seconds on a CPU rasteriser), and
//! a loop that stopped for it would miss heartbeats, telemetry and setpoints, so its peer
//! would see a lost link and PX4's rules an offboard loss.

use crate::flight::camera::OnboardCamera;
use crate::flight::controller::BodyState;
use aerie_agent::flying::mavlink::camera::file_uri;
use aerie_agent::io::Outputs;
use mavlink::dialects::ardupilotmega::{MavBool, MavMessage, CAMERA_IMAGE_CAPTURED_DATA};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;
use std::time::Instant;

/// One photo asked for: its index and the pose it is taken from.
struct Trigger {
    index: i32,
    body: BodyState,
    time_boot_ms: u32,
    at: Instant,
}

/// A photo done (or failed), ready to be announced.
#[derive(Debug, Clone)]
pub struct Captured {
    pub index: i32,
    pub time_boot_ms: u32,
    /// The image's `file://` URI, or why there is none.
    pub uri: Result<String, String>,
    /// Wall seconds from the trigger to the file on disk.
    pub took_s: f64,
}

impl Captured {
    pub fn message(&self) -> MavMessage {
        let (capture_result, url) = match &self.uri {
            Ok(uri) => (MavBool::MAV_BOOL_TRUE, uri.as_str()),
            Err(_) => (MavBool::MAV_BOOL_FALSE, ""),
        };
        MavMessage::CAMERA_IMAGE_CAPTURED(CAMERA_IMAGE_CAPTURED_DATA {
            time_boot_ms: self.time_boot_ms,
            q: [1.0, 0.0, 0.0, 0.0],
            image_index: self.index,
            capture_result,
            file_url: url.into(),
            ..Default::default()
        })
    }
}

pub struct SitlCamera {
    dir: PathBuf,
    next_index: i32,
    /// Photos reported finished so far.
    finished: std::cell::Cell<i32>,
    triggers: Option<Sender<Trigger>>,
    done: Receiver<Captured>,
    thread: Option<JoinHandle<()>>,
}

impl SitlCamera {
    /// A camera writing into `dir` (created with the first photo, so a sitl that takes none
    /// leaves nothing behind); `outputs` knows the sitl's inputs, so no photo replaces one.
    /// The camera (the room's or the city's) is made on the camera thread by `make`, so the
    /// renderer stays on the thread that uses it.
    pub fn start_with(make: CameraMaker, dir: PathBuf, outputs: Outputs) -> Result<Self, String> {
        outputs
            .check(&dir)
            .map_err(|e| format!("the photo directory {}: {e}", dir.display()))?;
        // file:// URIs need an absolute path.
        let dir = std::path::absolute(&dir)
            .map_err(|e| format!("the photo directory {}: {e}", dir.display()))?;
        let (triggers, inbox) = channel::<Trigger>();
        let (report, done) = channel();
        let out = dir.clone();
        let thread = std::thread::Builder::new()
            .name("sitl-camera".into())
            .spawn(move || {
                // Made here: the renderer stays on the thread that uses it.
                let mut camera = make();
                for t in inbox {
                    let uri = shoot(camera.as_mut(), &t, &out, &outputs);
                    let captured = Captured {
                        index: t.index,
                        time_boot_ms: t.time_boot_ms,
                        uri,
                        took_s: t.at.elapsed().as_secs_f64(),
                    };
                    if report.send(captured).is_err() {
                        break;
                    }
                }
            })
            .map_err(|e| format!("starting the camera thread: {e}"))?;
        Ok(Self {
            dir,
            next_index: 0,
            finished: std::cell::Cell::new(0),
            triggers: Some(triggers),
            done,
            thread: Some(thread),
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Asks for a photo from `body`; returns its image index (0, 1, ... in this run).
    pub fn trigger(&mut self, body: BodyState, time_boot_ms: u32) -> i32 {
        let index = self.next_index;
        self.next_index += 1;
        if let Some(tx) = &self.triggers {
            // A camera thread that died answers nothing; the peer's photo timeout names it.
            let _ = tx.send(Trigger {
                index,
                body,
                time_boot_ms,
                at: Instant::now(),
            });
        }
        index
    }

    /// The photos finished since the last call.
    pub fn finished(&self) -> Vec<Captured> {
        let done: Vec<Captured> = self.done.try_iter().collect();
        self.finished.set(self.finished.get() + done.len() as i32);
        done
    }

    /// Photos triggered and not yet reported finished.
    pub fn pending(&self) -> i32 {
        self.next_index - self.finished.get()
    }
}

impl Drop for SitlCamera {
    fn drop(&mut self) {
        // Closing the channel ends the thread after the photo it is on.
        self.triggers = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Makes the camera on the camera thread.
pub type CameraMaker = Box<dyn FnOnce() -> Box<dyn OnboardCamera> + Send>;

fn shoot(
    camera: &mut dyn OnboardCamera,
    t: &Trigger,
    dir: &Path,
    outputs: &Outputs,
) -> Result<String, String> {
    let image = camera.capture(&t.body)?;
    let rgba = image::RgbaImage::from_raw(image.width, image.height, image.rgba)
        .ok_or("the rendered photo's pixels do not fill its size")?;
    let mut png = std::io::Cursor::new(Vec::new());
    rgba.write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    let path = dir.join(format!("photo-{}.png", t.index));
    outputs.create_dir(dir).map_err(|e| e.to_string())?;
    outputs
        .write(&path, &png.into_inner())
        .map_err(|e| e.to_string())?;
    file_uri(&path).map_err(|e| e.to_string())
}

/// A fresh photo directory for a sitl that was given none: under the system's temporary
/// directory, one per sitl (several may run in one process, as in the tests).
pub fn default_photo_dir() -> PathBuf {
    static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    std::env::temp_dir().join(format!("aerie-sitl-{}-{n}-photos", std::process::id()))
}
