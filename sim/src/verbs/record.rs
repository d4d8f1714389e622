//! `aerie record-frames`: flies a command in the twin on ground truth with the sensor stream on,
//! and keeps the downward camera's frames with the ground-truth pose and the range reading at
//! each, in the format `aerie-agent bench localise` reads (`frames.csv` with
//! `t,image,x,y,z,roll,pitch,yaw,range_m`, one PNG per frame, and the world file). The bench then
//! measures the localiser on real twin frames without bevy in its build.

use crate::flight::sensors::SensorNoise;
use crate::render::{LazyCamera, RenderConfig};
use crate::vehicle::SimVehicle;
use crate::verbs::fly::ReadFn;
use aerie_agent::flying::executive::{Executive, ExecutiveConfig};
use aerie_agent::flying::vehicle::{
    CameraFrame, Image, RangeSample, SensorSuite, Vehicle, VehicleCommand, VehicleError,
    VehicleState,
};
use aerie_agent::indoor::localise::localised_vehicle::MIN_VIEW_HEIGHT_M;
use aerie_agent::indoor::sequence::plan_sequence;
use aerie_agent::indoor::world::{Cell, World};

/// One recorded frame and what was true when it was taken.
pub struct RecordedFrame {
    pub frame: CameraFrame,
    pub truth: VehicleState,
    pub range_m: Option<f64>,
}

/// Passes everything to the twin and keeps every `keep_every`-th frame of its stream.
struct Recorder<'a> {
    twin: &'a mut SimVehicle,
    keep_every: usize,
    seen: usize,
    last_range: Option<RangeSample>,
    kept: Vec<RecordedFrame>,
}

impl Vehicle for Recorder<'_> {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        self.twin.state()
    }
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        self.twin.command(cmd)
    }
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        let state = self.twin.advance(dt_s)?;
        let readings = self.twin.take_sensor_readings()?;
        let mut ranges = readings.range.into_iter().peekable();
        let frames_truth = self.twin.truth_at_frames();
        for frame in readings.frames {
            while let Some(r) = ranges.next_if(|r| r.time_s <= frame.time_s + 1e-9) {
                self.last_range = Some(r);
            }
            // Only frames the localisation loop would use: on the ground and just off it the
            // camera sees a few centimetres of floor.
            let range_m = self.last_range.and_then(|r| r.range_m);
            if range_m.is_none_or(|r| r < MIN_VIEW_HEIGHT_M) {
                continue;
            }
            self.seen += 1;
            if !(self.seen - 1).is_multiple_of(self.keep_every) {
                continue;
            }
            let truth = frames_truth
                .iter()
                .rev()
                .find(|t| (t.time_s - frame.time_s).abs() < 1e-9)
                .copied()
                .ok_or_else(|| VehicleError::NoSensor("ground truth at a frame".into()))?;
            self.kept.push(RecordedFrame {
                frame,
                truth,
                range_m,
            });
        }
        if let Some(r) = ranges.last() {
            self.last_range = Some(r);
        }
        Ok(state)
    }
    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        self.twin.capture_photo()
    }
    fn sensor_suite(&self) -> SensorSuite {
        self.twin.sensor_suite()
    }
}

/// Flies `command` from `start` on ground truth and returns every `keep_every`-th frame taken
/// at least [`MIN_VIEW_HEIGHT_M`] above what is below.
pub fn record_frames(
    world: &World,
    start: Cell,
    command: &str,
    read: ReadFn<'_>,
    keep_every: usize,
    seed: u64,
) -> Result<Vec<RecordedFrame>, String> {
    let steps = read(command, world)?;
    let planned = plan_sequence(world, &steps, start).map_err(|e| e.to_string())?;
    let mut twin = SimVehicle::new(world, start, seed)
        .with_camera(Box::new(LazyCamera::new(
            world.clone(),
            RenderConfig::default(),
        )))
        .with_sensors(SensorNoise::default(), None, seed);
    let mut recorder = Recorder {
        twin: &mut twin,
        keep_every: keep_every.max(1),
        seen: 0,
        last_range: None,
        kept: Vec::new(),
    };
    let altitude = world.cell_centre_m(start)[2];
    let execution = Executive::new(ExecutiveConfig::default())
        .execute(&planned.plan, altitude, &mut recorder, &mut |_| {})
        .map_err(|e| e.to_string())?;
    if let Some(f) = execution.failure {
        return Err(format!(
            "the recording flight failed: {} {:?}",
            f.what, f.status
        ));
    }
    Ok(recorder.kept)
}
