//! `aerie fly --vehicle mavlink:ADDR`: the same agent (front end, `plan_sequence`, the
//! executive) flying a MAVLink autopilot through `MavlinkVehicle` instead of the twin: a real
//! drone, or `aerie sitl` standing in for one. Reading, planning and judging are `fly`'s
//! (`steps_mission`); what differs is what flies and what counts as truth. Over MAVLink
//! nothing knows better than the vehicle's own telemetry, so the trajectory, where the plan
//! ended and where each photo was taken are the telemetry's, the summary says
//! `truth: "telemetry"`, and the photos are judged by their pixels as in the twin.
//!
//! The frame: the autopilot's local origin is taken to be the start cell's centre on the
//! floor (where PX4 starts its estimator when the drone is put down there; `aerie sitl` does
//! the same), with the room's y axis pointing north. The geofence is the room and its
//! ceiling, so no setpoint outside the room is ever sent.

use crate::model::layout::ceiling_height_m;
use crate::verbs::fly::{
    fill_ground_truth, room_at, steps_mission, Flight, PlanFrom, ReadFn, Summary, TrajectoryRow,
    Truth,
};
use aerie_agent::flying::executive::{
    stop_reason, Execution, Executive, ExecutiveConfig, ExecutiveError,
};
use aerie_agent::flying::mavlink::{Geofence, MavlinkConfig, MavlinkVehicle, PlanFrame};
use aerie_agent::flying::vehicle::{Vehicle, VehicleError, VehicleState};
use aerie_agent::indoor::world::{Cell, World};
use std::time::{Duration, Instant};

#[derive(Debug, Clone)]
pub struct MavlinkFlyRequest {
    pub world: World,
    /// The cell the drone stands in; the autopilot's local origin is its centre on the floor.
    pub start: Cell,
    pub command: String,
    pub seed: u64,
    /// A connection string in the mavlink crate's syntax (`udpout:HOST:PORT`, `udpin:...`,
    /// `tcpout:...`, `serial:PORT:BAUD`).
    pub address: String,
    pub config: MavlinkConfig,
}

impl MavlinkFlyRequest {
    /// A request with the frame and geofence of `world` flown from `start`.
    pub fn new(world: World, start: Cell, command: String, seed: u64, address: String) -> Self {
        let config = MavlinkConfig {
            frame: frame_for(&world, start),
            geofence: Some(geofence_for(&world)),
            ..MavlinkConfig::default()
        };
        Self {
            world,
            start,
            command,
            seed,
            address,
            config,
        }
    }
}

/// The autopilot's local origin in the room: the start cell's centre, on the floor.
pub fn frame_for(world: &World, start: Cell) -> PlanFrame {
    let [x, y, _] = world.cell_centre_m(start);
    PlanFrame {
        local_origin_in_plan_m: [x, y, 0.0],
    }
}

/// The room's floor plan up to its ceiling.
pub fn geofence_for(world: &World) -> Geofence {
    let side = world.geometry.cell_side_m;
    Geofence::around(
        [
            f64::from(world.size.x) * side,
            f64::from(world.size.y) * side,
        ],
        ceiling_height_m(world),
    )
}

/// How long the first LOCAL_POSITION_NED may take after the heartbeat.
const FIRST_POSITION_TIMEOUT_S: f64 = 5.0;

/// Reads, plans and flies `req` over MAVLink and judges it from telemetry. Never panics on bad
/// input or a bad link: every failure is in `summary.result`, and a command that cannot be
/// read or planned never arms the vehicle.
pub fn fly_steps_mavlink(req: &MavlinkFlyRequest, read: ReadFn<'_>) -> Flight {
    let origin = VehicleState {
        time_s: 0.0,
        position_m: req.config.frame.local_origin_in_plan_m,
        velocity_m_s: [0.0; 3],
        attitude_rad: [0.0; 3],
        armed: false,
        on_ground: true,
    };
    let mut summary = Summary::before_flight(
        &req.world,
        req.start,
        &req.command,
        req.seed,
        &origin,
        (format!("mavlink:{}", req.address), Truth::Telemetry),
    );
    let mut photos = Vec::new();
    let mut telemetry: Vec<VehicleState> = Vec::new();
    summary.result = steps_mission(
        &req.world,
        &req.command,
        read,
        &mut summary,
        &mut photos,
        &mut |plan_from, summary| fly_over_mavlink(req, plan_from, summary, &mut telemetry),
    );
    if let (Some(first), Some(last)) = (telemetry.first(), telemetry.last()) {
        summary.flight_time_s = last.time_s - first.time_s;
        summary.max_altitude_m = telemetry
            .iter()
            .map(|s| s.position_m[2])
            .fold(f64::MIN, f64::max);
    }
    Flight {
        summary,
        trajectory: telemetry.iter().map(TrajectoryRow::from).collect(),
        estimates: Vec::new(),
        photos,
    }
}

/// Connects, waits for a position, plans from the cell the telemetry puts the drone in, and
/// flies the plan with the default executive, recording every new telemetry state.
fn fly_over_mavlink(
    req: &MavlinkFlyRequest,
    plan_from: PlanFrom<'_>,
    summary: &mut Summary,
    telemetry: &mut Vec<VehicleState>,
) -> Result<Execution, String> {
    let mut vehicle =
        MavlinkVehicle::connect(&req.address, req.config.clone()).map_err(|e| e.to_string())?;
    let first = first_position(&mut vehicle)?;
    telemetry.push(first);
    let altitude = req.world.cell_centre_m(req.start)[2];
    let here = [first.position_m[0], first.position_m[1], altitude];
    let start = req.world.cell_at_m(here).ok_or_else(|| {
        format!(
            "the vehicle reports itself at {:.2?}, outside the room",
            first.position_m
        )
    })?;
    let plan = plan_from(start, summary)?;
    let executive = Executive::new(ExecutiveConfig::default());
    let mut record = |s: &VehicleState| {
        // The executive looks more often than telemetry arrives; keep each report once.
        if telemetry.last().is_none_or(|l| l.time_s != s.time_s) {
            telemetry.push(*s);
        }
    };
    match executive.execute(&plan, altitude, &mut vehicle, &mut record) {
        Ok(execution) => {
            fill_ground_truth(&req.world, &execution, telemetry, summary);
            Ok(execution)
        }
        // Nothing more is sent: after a lost link, a takeover or a refusal the agent does not
        // know its commands are flown (the vehicle's own failsafes act). Dropping the vehicle
        // stops its heartbeat and setpoint threads.
        Err(ExecutiveError::Vehicle(e)) => {
            if let Some(last) = telemetry.last() {
                summary.final_position_m = last.position_m;
                summary.final_cell = req.world.cell_at_m(last.position_m);
                summary.final_room = room_at(&req.world, last.position_m);
            }
            Err(stop_reason(&e))
        }
        Err(e @ ExecutiveError::NoOrigin) => Err(e.to_string()),
    }
}

fn first_position(vehicle: &mut MavlinkVehicle) -> Result<VehicleState, String> {
    first_state(vehicle).map_err(|e| stop_reason(&e))
}

/// The vehicle's first reported state, waiting up to [`FIRST_POSITION_TIMEOUT_S`] for it.
pub fn first_state(vehicle: &mut MavlinkVehicle) -> Result<VehicleState, VehicleError> {
    let until = Instant::now() + Duration::from_secs_f64(FIRST_POSITION_TIMEOUT_S);
    loop {
        if let Ok(s) = vehicle.state() {
            return Ok(s);
        }
        if Instant::now() > until {
            return Err(VehicleError::Link(format!(
                "the autopilot sent no LOCAL_POSITION_NED within {FIRST_POSITION_TIMEOUT_S} s \
                 of its heartbeat"
            )));
        }
        vehicle.advance(0.02)?;
    }
}
