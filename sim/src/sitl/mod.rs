//! `aerie sitl`: the twin as a MAVLink vehicle, so that any MAVLink tool (QGroundControl,
//! MAVProxy, pymavlink, aerie's own `MavlinkVehicle`) can fly it. It answers like PX4 in
//! offboard (`px4`), sends its telemetry (`telemetry`), photographs with the twin's renderer
//! when asked over MAVLink (`camera`), and runs in real time, or `speed` times faster.
//!
//! The local NED origin is the drone's start on the floor; the plan (room) frame is ENU, so a
//! peer that flies `MavlinkVehicle` with `PlanFrame { local_origin_in_plan_m: start }` works in
//! room coordinates.

pub mod camera;
pub mod proxy;
pub mod px4;
pub mod telemetry;

use aerie_agent::flying::mavlink::frames::PlanFrame;
use aerie_agent::flying::mavlink::link::{Link, LinkError};
use aerie_agent::indoor::world::World;
use camera::SitlCamera;
use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage, MavResult, COMMAND_ACK_DATA};
use mavlink::MavHeader;
use px4::Px4Twin;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::render::RenderConfig;
use crate::SimVehicle;

#[derive(Debug, thiserror::Error)]
pub enum SitlError {
    #[error(transparent)]
    Link(#[from] LinkError),
    #[error("--speed {0} must be a number from 0.1 to 20")]
    Speed(f64),
    #[error("the twin's thread stopped unexpectedly")]
    Died,
    #[error("the sitl's camera: {0}")]
    Camera(String),
}

#[derive(Debug, Clone)]
pub struct SitlConfig {
    /// Simulated seconds per wall second.
    pub speed: f64,
    /// Stop after this much simulated time (None: until stopped).
    pub duration_s: Option<f64>,
    /// Telemetry (position, attitude, global position) per second of simulated time.
    pub telemetry_hz: f64,
    pub seed: u64,
    pub system_id: u8,
    /// Stamp time_boot_ms with wall milliseconds since this instant instead of simulated
    /// time, so that a peer in the same process can measure telemetry latency (the bench).
    pub stamp_epoch: Option<Instant>,
    /// The onboard camera that answers MAV_CMD_IMAGE_START_CAPTURE (None: no camera, and the
    /// command is answered MAV_RESULT_UNSUPPORTED).
    pub camera: Option<RenderConfig>,
    /// Where the camera writes its photos (None: a fresh directory under the system's
    /// temporary directory).
    pub photos_dir: Option<PathBuf>,
    /// The files the sitl reads (a world file): no photo is ever written over one.
    pub inputs: Vec<PathBuf>,
}

impl Default for SitlConfig {
    fn default() -> Self {
        Self {
            speed: 1.0,
            duration_s: None,
            telemetry_hz: 50.0,
            seed: 1,
            system_id: 1,
            stamp_epoch: None,
            camera: None,
            photos_dir: None,
            inputs: Vec::new(),
        }
    }
}

/// The twin's step between looks at the link: one physics step, so a command waits at most
/// that long (wall time at speed 1) before it is answered.
const TICK_S: f64 = crate::flight::physics::PHYSICS_DT_S;

/// An open link and a twin waiting to be flown.
pub struct Sitl {
    link: Link,
    twin: Px4Twin,
    config: SitlConfig,
    sequence: u8,
    camera: Option<SitlCamera>,
    /// While a photo renders: how the telemetry stream fares meanwhile.
    photo_watch: Option<StreamWatch>,
}

/// The longest wall-clock gap between telemetry sends over a span (a photo's rendering): the
/// evidence that a capture does not stall the MAVLink loop.
struct StreamWatch {
    last_sent: Instant,
    longest_gap_s: f64,
}

impl StreamWatch {
    fn sent(&mut self) {
        let now = Instant::now();
        let gap = now.duration_since(self.last_sent).as_secs_f64();
        self.longest_gap_s = self.longest_gap_s.max(gap);
        self.last_sent = now;
    }
}

/// The sitl's camera thread when `config` asks for a camera, the camera made by `make` there.
fn start_camera(
    config: &SitlConfig,
    make: impl FnOnce(RenderConfig) -> camera::CameraMaker,
) -> Result<Option<SitlCamera>, SitlError> {
    let Some(render) = config.camera else {
        return Ok(None);
    };
    let dir = config
        .photos_dir
        .clone()
        .unwrap_or_else(camera::default_photo_dir);
    SitlCamera::start_with(
        make(render),
        dir,
        aerie_agent::io::Outputs::new(&config.inputs),
    )
    .map(Some)
    .map_err(SitlError::Camera)
}

impl Sitl {
    /// Opens `address` (usually `udpin:HOST:PORT`: a ground station sends first) over a drone
    /// resting at the world's start.
    pub fn open(world: &World, address: &str, config: SitlConfig) -> Result<Self, SitlError> {
        if !(config.speed.is_finite() && (0.1..=20.0).contains(&config.speed)) {
            return Err(SitlError::Speed(config.speed));
        }
        // UDP polls without blocking; the loop paces itself to the wall clock.
        let link = Link::open(address, Duration::ZERO)?;
        let vehicle = SimVehicle::new(world, world.start, config.seed);
        let [x, y, _] = world.cell_centre_m(world.start);
        let frame = PlanFrame {
            local_origin_in_plan_m: [x, y, 0.0],
        };
        let room = world.clone();
        let camera = start_camera(&config, move |render| {
            Box::new(move || Box::new(crate::render::LazyCamera::new(room, render)))
        })?;
        Ok(Self {
            link,
            twin: Px4Twin::new(vehicle, world.clone(), frame),
            config,
            sequence: 0,
            camera,
            photo_watch: None,
        })
    }

    /// As [`Self::open`], over the city twin: the camera drone resting on the ground of
    /// `scene` at `start_en` (ENU metres), its local NED origin there, GLOBAL_POSITION_INT
    /// counted from `home_lat_lon` (the same point), arming refused inside a footprint. With
    /// `config.camera`, its forward camera answers MAV_CMD_IMAGE_START_CAPTURE over the city
    /// drawn with `pins`.
    pub fn open_city(
        scene: &crate::scene::city::CityScene,
        pins: Vec<crate::scene::city::LandmarkPin>,
        footprints: Vec<aerie_agent::outdoor::planner::streets::Footprint>,
        start_en: [f64; 2],
        home_lat_lon: [f64; 2],
        address: &str,
        config: SitlConfig,
    ) -> Result<Self, SitlError> {
        if !(config.speed.is_finite() && (0.1..=20.0).contains(&config.speed)) {
            return Err(SitlError::Speed(config.speed));
        }
        let scene_for_camera = std::sync::Arc::new(scene.clone());
        let camera = start_camera(&config, move |render| {
            Box::new(move || {
                Box::new(crate::render::CityCamera::new(
                    scene_for_camera,
                    pins,
                    render,
                ))
            })
        })?;
        let link = Link::open(address, Duration::ZERO)?;
        let airframe = crate::flight::airframe::Airframe::camera_drone();
        let vehicle = SimVehicle::in_city(scene, start_en, &airframe, config.seed);
        let frame = PlanFrame {
            local_origin_in_plan_m: [start_en[0], start_en[1], 0.0],
        };
        let site = px4::Site::City {
            footprints,
            home_lat_lon,
        };
        Ok(Self {
            link,
            twin: Px4Twin::at(vehicle, site, frame),
            config,
            sequence: 0,
            camera,
            photo_watch: None,
        })
    }

    /// Where the camera writes its photos, if there is a camera.
    pub fn photos_dir(&self) -> Option<&Path> {
        self.camera.as_ref().map(SitlCamera::dir)
    }

    pub fn local_addr(&self) -> Option<std::net::SocketAddr> {
        self.link.local_addr()
    }

    pub fn frame(&self) -> PlanFrame {
        self.twin.frame
    }

    fn send(&mut self, message: &MavMessage) {
        let header = MavHeader {
            system_id: u32::from(self.config.system_id),
            component_id: 1,
            sequence: self.sequence,
        };
        self.sequence = self.sequence.wrapping_add(1);
        // A ground station that went away is not the twin's failure: it keeps flying.
        let _ = self.link.send(header, message);
    }

    /// Runs until `stop` is set or the duration is over, pacing the twin to the wall clock.
    pub fn run(&mut self, stop: &AtomicBool) -> Result<(), SitlError> {
        let wall = Instant::now();
        let mut now_s = 0.0;
        let mut next_heartbeat = 0.0;
        let mut next_telemetry = 0.0;
        let mut next_status = 0.0;
        let mut last_shown = None;
        let mut last_beat_wall = Instant::now();
        while !stop.load(Ordering::Relaxed) && self.config.duration_s.is_none_or(|d| now_s < d) {
            // Everything that arrived since the last tick (a datagram of pure garbage ends
            // the drain early; the rest waits one tick).
            loop {
                let frames = self.link.recv();
                if frames.is_empty() {
                    break;
                }
                for frame in frames {
                    if self.link.peer().is_none() {
                        if let Some(from) = frame.from {
                            self.link.pin_peer(from);
                        }
                    }
                    self.handle(&frame.message, now_s);
                }
            }
            self.announce_photos();
            self.twin.tick(TICK_S, now_s);
            let _ = aerie_agent::flying::vehicle::Vehicle::advance(&mut self.twin.vehicle, TICK_S);
            now_s += TICK_S;
            // 1 Hz, and at once on a change of mode or arming, so a ground station (and the
            // recovery bench) sees a failsafe when it happens rather than up to 1 s later. A
            // twin that falls behind the wall clock (a starved machine) still beats each wall
            // second: its peer would otherwise declare the link lost.
            let shown = (self.twin.custom_mode, self.twin.vehicle.truth_state().armed);
            let wall_due = last_beat_wall.elapsed().as_secs_f64() >= 1.0 / self.config.speed;
            if now_s >= next_heartbeat || wall_due || last_shown != Some(shown) {
                last_shown = Some(shown);
                last_beat_wall = Instant::now();
                while next_heartbeat <= now_s {
                    next_heartbeat += 1.0;
                }
                let hb = telemetry::heartbeat(&self.twin);
                self.send(&hb);
            }
            if now_s >= next_telemetry {
                next_telemetry += 1.0 / self.config.telemetry_hz;
                let stamp_s = self
                    .config
                    .stamp_epoch
                    .map_or(now_s, |e| e.elapsed().as_secs_f64());
                for m in telemetry::fast(&self.twin, stamp_s) {
                    self.send(&m);
                }
                if let Some(w) = &mut self.photo_watch {
                    w.sent();
                }
            }
            if now_s >= next_status {
                next_status += 0.2;
                for m in telemetry::slow(&self.twin) {
                    self.send(&m);
                }
            }
            let due = Duration::from_secs_f64(now_s / self.config.speed);
            if let Some(wait) = due.checked_sub(wall.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        Ok(())
    }

    fn handle(&mut self, message: &MavMessage, now_s: f64) {
        let ours = |target: u8| target == 0 || target == self.config.system_id;
        match message {
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(sp) if ours(sp.target_system) => {
                self.twin.on_setpoint(sp, now_s)
            }
            MavMessage::COMMAND_LONG(c) if ours(c.target_system) => {
                let result = if c.command == MavCmd::MAV_CMD_IMAGE_START_CAPTURE {
                    self.trigger_photo(now_s)
                } else {
                    self.twin.on_command(c, now_s)
                };
                self.send(&MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                    command: c.command,
                    result,
                }));
            }
            _ => {}
        }
    }
}

impl Sitl {
    /// Hands the pose now to the camera thread; CAMERA_IMAGE_CAPTURED follows once the photo
    /// is on disk (see [`camera`]).
    fn trigger_photo(&mut self, now_s: f64) -> MavResult {
        let body = self.twin.vehicle.body_state();
        match &mut self.camera {
            Some(c) => {
                c.trigger(body, (now_s * 1000.0) as u32);
                self.photo_watch.get_or_insert(StreamWatch {
                    last_sent: Instant::now(),
                    longest_gap_s: 0.0,
                });
                MavResult::MAV_RESULT_ACCEPTED
            }
            None => MavResult::MAV_RESULT_UNSUPPORTED,
        }
    }

    fn announce_photos(&mut self) {
        let Some(camera) = &self.camera else {
            return;
        };
        let done = camera.finished();
        let pending = camera.pending();
        for c in done {
            let gap_ms = self
                .photo_watch
                .as_ref()
                .map_or(0.0, |w| w.longest_gap_s * 1e3);
            // Said on stderr: stdout's first line is the address peers read, and nothing else.
            // A closed stderr is no reason to stop flying.
            let mut err = std::io::stderr();
            let _ = match &c.uri {
                Ok(uri) => writeln!(
                    err,
                    "aerie sitl: photo {} in {:.2} s (longest telemetry gap meanwhile \
                     {gap_ms:.0} ms): {uri}",
                    c.index, c.took_s
                ),
                Err(why) => writeln!(err, "aerie sitl: photo {} failed: {why}", c.index),
            };
            self.send(&c.message());
        }
        if pending == 0 {
            self.photo_watch = None;
        }
    }
}

/// A twin serving on its own thread (the twin is built there: `SimVehicle` stays on one
/// thread), for tests and the bench that fly it from the same process.
pub struct SitlThread {
    pub local_addr: Option<std::net::SocketAddr>,
    pub frame: PlanFrame,
    stop: std::sync::Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<Result<(), SitlError>>>,
}

impl SitlThread {
    pub fn spawn(world: World, address: &str, config: SitlConfig) -> Result<Self, SitlError> {
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let (tx, rx) = std::sync::mpsc::channel();
        let (address, flag) = (address.to_string(), stop.clone());
        let thread = std::thread::spawn(move || {
            let mut sitl = match Sitl::open(&world, &address, config) {
                Ok(s) => s,
                Err(e) => {
                    let _ = tx.send(Err(e));
                    return Ok(());
                }
            };
            let _ = tx.send(Ok((sitl.local_addr(), sitl.frame())));
            sitl.run(&flag)
        });
        match rx.recv() {
            Ok(Ok((local_addr, frame))) => Ok(Self {
                local_addr,
                frame,
                stop,
                thread: Some(thread),
            }),
            Ok(Err(e)) => Err(e),
            Err(_) => Err(SitlError::Died),
        }
    }

    /// Stops the twin and returns how its loop ended.
    pub fn stop(mut self) -> Result<(), SitlError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(SitlError::Died),
            None => Ok(()),
        }
    }
}

impl Drop for SitlThread {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
