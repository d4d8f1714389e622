//! The live twin: one vehicle on a thread of its own, stepped in real time, taking orders
//! (sticks, missions, buttons) from whoever drives it (the desktop app, a test) and telling
//! them what happens (the latest state, plans, photos, each flight's result). The physics
//! keeps real time whatever the window does, since the window only reads the latest state.
//!
//! Who flies: nobody (the drone holds or stands), the pilot (direct control), or the
//! executive (a mission). A mission runs on this thread through [`Flying`], which paces the
//! twin and watches for orders at every step: a stick moved out of its dead zone, a button or
//! a new mission stops the mission where it is (the executive yields), and the pilot's first
//! setpoint is the drone's own position, so nothing jumps. A new mission takes back from the
//! pilot the same way, from where the drone is.

use super::direct::{DirectConfig, DirectPilot, Stick};
use super::pace::{Clock, Pacer};
use crate::verbs::fly::Truth;
use crate::verbs::fly_city::CityCollision;
use crate::SimVehicle;
use aerie_agent::flying::mavlink::{MavlinkConfig, MavlinkVehicle};
use aerie_agent::flying::plan::{Plan, PlanStep};
use aerie_agent::flying::vehicle::{
    Failsafe, FlightMode, Image, Vehicle, VehicleCommand, VehicleError, VehicleState,
};
use std::collections::VecDeque;
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// A vehicle the live twin can fly: the agent's `Vehicle`, and where it truly is.
pub trait LiveVehicle: Vehicle {
    /// Where the vehicle is by the best account there is, for drawing it and for the judge:
    /// the twin's physics, or a real drone's own telemetry.
    fn truth_state(&self) -> VehicleState;
    /// What that account is, and what flies (`twin`, `mavlink:ADDR`).
    fn truth(&self) -> (String, Truth);
    /// Every touch of a hazard (a building) from `time_s` on, by ground truth; none where
    /// there is no ground truth to see one (a real drone's telemetry).
    fn collisions_since(&self, _time_s: f64) -> Vec<CityCollision> {
        Vec::new()
    }
}

impl LiveVehicle for SimVehicle {
    fn truth_state(&self) -> VehicleState {
        SimVehicle::truth_state(self)
    }
    fn truth(&self) -> (String, Truth) {
        ("twin".into(), Truth::Twin)
    }
    fn collisions_since(&self, time_s: f64) -> Vec<CityCollision> {
        crate::verbs::fly_city::collisions_of(self, time_s)
    }
}

/// A MAVLink autopilot (a real drone, or `aerie sitl`), whose only account of itself is its
/// telemetry: the last state it reported stands until the next.
pub struct Telemetered {
    vehicle: MavlinkVehicle,
    address: String,
    last: VehicleState,
}

impl Telemetered {
    /// Connects and waits for the first position report.
    pub fn connect(address: &str, config: MavlinkConfig) -> Result<Self, String> {
        let mut vehicle = MavlinkVehicle::connect(address, config)
            .map_err(|e| format!("cannot connect to {address}: {e}"))?;
        let last = crate::verbs::fly_mavlink::first_state(&mut vehicle)
            .map_err(|e| format!("{address}: {e}"))?;
        Ok(Self {
            vehicle,
            address: address.to_string(),
            last,
        })
    }
}

impl Vehicle for Telemetered {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        self.vehicle.state()
    }
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        self.vehicle.command(cmd)
    }
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        let s = self.vehicle.advance(dt_s)?;
        self.last = s;
        Ok(s)
    }
    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        self.vehicle.capture_photo()
    }
    fn status(&self) -> aerie_agent::flying::vehicle::VehicleStatus {
        self.vehicle.status()
    }
    fn emergency_stop(&mut self) -> Result<(), VehicleError> {
        self.vehicle.emergency_stop()
    }
}

impl LiveVehicle for Telemetered {
    fn truth_state(&self) -> VehicleState {
        self.last
    }
    fn truth(&self) -> (String, Truth) {
        (format!("mavlink:{}", self.address), Truth::Telemetry)
    }
}

/// A mission: flown on the twin's thread, from wherever the drone is, and judged there.
pub struct Mission {
    /// What it is, in words (the command, or "3 markers").
    pub what: String,
    #[allow(clippy::type_complexity)]
    pub fly: Box<dyn FnOnce(&mut Flying<'_>) -> Result<(), String> + Send>,
}

pub enum Order {
    /// The pilot's sticks now (send every frame: a stick not heard from for
    /// [`LiveConfig::stick_timeout`] reads as centred, so a frozen window cannot fly on).
    Stick(Stick),
    Fly(Mission),
    Arm,
    Disarm,
    /// Arm if need be and climb to the take-off altitude.
    TakeOff,
    Land,
    Hold,
    /// Motors off at once, wherever the drone is (it falls): a real drone's kill switch.
    EmergencyStop,
    Quit,
}

impl Order {
    fn name(&self) -> &'static str {
        match self {
            Order::Stick(_) => "the sticks",
            Order::Fly(_) => "a new mission",
            Order::Arm => "arm",
            Order::Disarm => "disarm",
            Order::TakeOff => "take off",
            Order::Land => "land",
            Order::Hold => "hold",
            Order::EmergencyStop => "emergency stop",
            Order::Quit => "quit",
        }
    }
}

#[derive(Debug, Clone)]
pub enum Event {
    /// A mission's plan, as the route it flies (metres, from where the drone is).
    Planned {
        what: String,
        route_m: Vec<[f64; 3]>,
    },
    Photo {
        image: Image,
        at_m: [f64; 3],
    },
    /// A mission ended: `Ok` when the judge (ground truth) says it did what it was asked.
    Finished {
        what: String,
        result: Result<(), String>,
    },
    /// Something the pilot should know (a collision, an order that cannot be done now).
    Note(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Nobody flies: the drone stands, or holds where it was left.
    Idle,
    /// The pilot's sticks fly it.
    Direct,
    /// The executive flies a mission.
    Mission,
}

/// The latest of the twin, for drawing.
#[derive(Debug, Clone)]
pub struct Live {
    /// What the vehicle reports.
    pub state: VehicleState,
    /// Where it truly is.
    pub truth: VehicleState,
    pub mode: Mode,
    pub mission: Option<String>,
    /// Twin seconds per wall second since the start (1.0: real time).
    pub real_time_factor: Option<f64>,
    /// Times the twin fell behind and gave the time up.
    pub slips: u32,
}

#[derive(Debug, Clone, Copy)]
pub struct LiveConfig {
    /// The twin's step between orders and setpoints.
    pub tick_s: f64,
    pub takeoff_altitude_m: f64,
    pub direct: DirectConfig,
    pub stick_timeout: Duration,
}

impl LiveConfig {
    pub fn indoor(takeoff_altitude_m: f64, ceiling_m: f64) -> Self {
        Self {
            tick_s: 0.02,
            takeoff_altitude_m,
            direct: DirectConfig::indoor(ceiling_m),
            stick_timeout: Duration::from_millis(500),
        }
    }

    /// Over a city: take off to the cruise altitude the street planner flies at.
    pub fn outdoor(takeoff_altitude_m: f64) -> Self {
        Self {
            direct: DirectConfig::outdoor(),
            ..Self::indoor(takeoff_altitude_m, DirectConfig::outdoor().ceiling_m)
        }
    }
}

/// Builds the vehicle on the twin's thread (a renderer, for one, is made where it is used).
pub type BuildVehicle = Box<dyn FnOnce() -> Result<Box<dyn LiveVehicle>, String> + Send>;

/// The handle the driver holds; dropping it stops the twin.
pub struct LiveTwin {
    orders: Sender<Order>,
    events: Receiver<Event>,
    live: Arc<Mutex<Live>>,
    thread: Option<JoinHandle<()>>,
}

impl LiveTwin {
    /// Starts the twin on its own thread; an error is the vehicle's, from `build`.
    pub fn start(
        build: BuildVehicle,
        clock: Box<dyn Clock>,
        cfg: LiveConfig,
    ) -> Result<Self, String> {
        let (order_tx, order_rx) = mpsc::channel();
        let (event_tx, event_rx) = mpsc::channel();
        let (ready_tx, ready_rx) = mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("aerie-live-twin".into())
            .spawn(move || {
                let mut vehicle = match build() {
                    Ok(v) => v,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return;
                    }
                };
                let state = match vehicle.state() {
                    Ok(s) => s,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e.to_string()));
                        return;
                    }
                };
                let live = Arc::new(Mutex::new(Live {
                    state,
                    truth: vehicle.truth_state(),
                    mode: Mode::Idle,
                    mission: None,
                    real_time_factor: None,
                    slips: 0,
                }));
                let _ = ready_tx.send(Ok(live.clone()));
                let mut control = Control {
                    orders: order_rx,
                    events: event_tx,
                    live,
                    pacer: Pacer::new(clock),
                    cfg,
                    stick: Stick::default(),
                    stick_at: Duration::ZERO,
                    pending: VecDeque::new(),
                };
                control.run(vehicle.as_mut());
            })
            .map_err(|e| format!("cannot start the twin's thread: {e}"))?;
        let live = ready_rx
            .recv()
            .map_err(|_| "the twin's thread ended before it started".to_string())??;
        Ok(Self {
            orders: order_tx,
            events: event_rx,
            live,
            thread: Some(thread),
        })
    }

    /// Hands an order to the twin (ignored once it has stopped).
    pub fn send(&self, order: Order) {
        let _ = self.orders.send(order);
    }

    /// The latest state.
    pub fn live(&self) -> Live {
        self.live.lock().expect("the twin's state lock").clone()
    }

    /// What happened since the last call.
    pub fn events(&self) -> Vec<Event> {
        self.events.try_iter().collect()
    }

    /// Waits up to `timeout` for the next event.
    pub fn next_event(&self, timeout: Duration) -> Option<Event> {
        self.events.recv_timeout(timeout).ok()
    }
}

impl Drop for LiveTwin {
    fn drop(&mut self) {
        let _ = self.orders.send(Order::Quit);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The twin's side: its orders, its pacing, the sticks.
struct Control {
    orders: Receiver<Order>,
    events: Sender<Event>,
    live: Arc<Mutex<Live>>,
    pacer: Pacer,
    cfg: LiveConfig,
    stick: Stick,
    /// Clock time the sticks were last heard from.
    stick_at: Duration,
    /// Orders that arrived during a mission and stopped it, handled after it.
    pending: VecDeque<Order>,
}

impl Control {
    fn run(&mut self, vehicle: &mut dyn LiveVehicle) {
        let mut pilot: Option<DirectPilot> = None;
        let mut told_to_take_off = false;
        loop {
            let order = match self.pending.pop_front() {
                Some(o) => Some(o),
                None => match self.orders.try_recv() {
                    Ok(o) => Some(o),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => return,
                },
            };
            if let Some(order) = order {
                if matches!(order, Order::Quit) {
                    return;
                }
                if let Order::Fly(mission) = order {
                    pilot = None;
                    self.fly_mission(vehicle, mission);
                    continue;
                }
                let name = order.name();
                let result = match order {
                    Order::Stick(s) => {
                        self.hear_stick(s);
                        Ok(())
                    }
                    Order::Arm => vehicle.arm(),
                    Order::Disarm => {
                        pilot = None;
                        vehicle.command(VehicleCommand::Disarm)
                    }
                    Order::TakeOff => {
                        pilot = None;
                        let armed = vehicle.state().map(|s| s.armed).unwrap_or(false);
                        let arm = if armed { Ok(()) } else { vehicle.arm() };
                        arm.and_then(|()| vehicle.take_off(self.cfg.takeoff_altitude_m))
                    }
                    Order::Land => {
                        pilot = None;
                        vehicle.land()
                    }
                    Order::Hold => {
                        pilot = None;
                        vehicle.hold()
                    }
                    Order::EmergencyStop => {
                        pilot = None;
                        self.note("emergency stop: motors off".into());
                        vehicle.emergency_stop()
                    }
                    Order::Fly(_) | Order::Quit => unreachable!("handled above"),
                };
                if let Err(e) = result {
                    self.note(format!("cannot {name}: {e}"));
                }
                continue;
            }
            let state = match vehicle.state() {
                Ok(s) => s,
                Err(e) => {
                    self.note(format!("the vehicle does not answer: {e}"));
                    return;
                }
            };
            let stick = self.stick();
            let airborne = state.armed && !state.on_ground;
            if pilot.is_none() && !stick.is_neutral() {
                if airborne {
                    pilot = Some(DirectPilot::take_over(&state));
                    told_to_take_off = false;
                } else if !told_to_take_off {
                    self.note("take off first: the sticks fly a drone in the air".into());
                    told_to_take_off = true;
                }
            }
            if !airborne {
                pilot = None;
            }
            if let Some(p) = &mut pilot {
                p.step(stick, &state, self.cfg.tick_s, &self.cfg.direct);
                let commanded = vehicle
                    .command(VehicleCommand::Yaw { yaw_rad: p.yaw_rad })
                    .and_then(|()| {
                        vehicle.command(VehicleCommand::GoTo {
                            position_m: p.setpoint_m,
                        })
                    });
                if let Err(e) = commanded {
                    self.note(format!("the sticks: {e}"));
                    pilot = None;
                }
            }
            let mode = if pilot.is_some() {
                Mode::Direct
            } else {
                Mode::Idle
            };
            match vehicle.advance(self.cfg.tick_s) {
                Ok(s) => self.publish(&s, vehicle.truth_state(), mode, None),
                Err(e) => self.note(e.to_string()),
            }
        }
    }

    fn fly_mission(&mut self, vehicle: &mut dyn LiveVehicle, mission: Mission) {
        let what = mission.what.clone();
        let first = vehicle.truth_state();
        let mut flying = Flying {
            vehicle,
            control: self,
            what: what.clone(),
            track: vec![first],
        };
        let result = (mission.fly)(&mut flying);
        let _ = self.events.send(Event::Finished { what, result });
    }

    fn hear_stick(&mut self, s: Stick) {
        self.stick = s.clamped();
        self.stick_at = self.pacer.clock_elapsed();
    }

    /// The sticks as last heard, or centred when not heard from lately.
    fn stick(&self) -> Stick {
        let age = self.pacer.clock_elapsed().saturating_sub(self.stick_at);
        if age > self.cfg.stick_timeout {
            Stick::default()
        } else {
            self.stick
        }
    }

    fn note(&self, text: String) {
        let _ = self.events.send(Event::Note(text));
    }

    fn publish(
        &mut self,
        state: &VehicleState,
        truth: VehicleState,
        mode: Mode,
        mission: Option<&str>,
    ) {
        self.pacer.pace(state.time_s);
        let mut live = self.live.lock().expect("the twin's state lock");
        live.state = *state;
        live.truth = truth;
        live.mode = mode;
        live.mission = mission.map(str::to_string);
        live.real_time_factor = self.pacer.real_time_factor();
        live.slips = self.pacer.slips();
    }
}

/// The vehicle as a mission sees it: paced to the clock, its photos and plans told to the
/// driver, and stopped by any order that arrives while it flies.
pub struct Flying<'a> {
    vehicle: &'a mut dyn LiveVehicle,
    control: &'a mut Control,
    what: String,
    /// The vehicle's true states (the twin's physics, or the telemetry) since the mission
    /// began, each once: what the judge reads.
    track: Vec<VehicleState>,
}

impl Flying<'_> {
    /// Where the vehicle was at each step of this mission, by the best account there is.
    pub fn track(&self) -> &[VehicleState] {
        &self.track
    }

    /// What flies and what the track is.
    pub fn truth(&self) -> (String, Truth) {
        self.vehicle.truth()
    }

    pub fn truth_state(&self) -> VehicleState {
        self.vehicle.truth_state()
    }

    /// Touches of a hazard from `time_s` on, by ground truth (see
    /// [`LiveVehicle::collisions_since`]).
    pub fn collisions_since(&self, time_s: f64) -> Vec<CityCollision> {
        self.vehicle.collisions_since(time_s)
    }

    /// Tells the driver the route a plan flies from here (`plan` in the vehicle's metres).
    pub fn announce(&mut self, plan: &Plan) {
        let here = self.vehicle.truth_state().position_m;
        let route_m = std::iter::once(here)
            .chain(plan.steps.iter().filter_map(|s| match s {
                PlanStep::GoTo { position } => Some(*position),
                _ => None,
            }))
            .collect();
        let _ = self.control.events.send(Event::Planned {
            what: self.what.clone(),
            route_m,
        });
    }

    /// An order that arrived: a centred stick only updates the sticks; anything else stops
    /// the mission, and is kept to be done after it.
    fn interruption(&mut self) -> Option<VehicleError> {
        loop {
            let order = match self.control.orders.try_recv() {
                Ok(o) => o,
                Err(TryRecvError::Empty) => return None,
                Err(TryRecvError::Disconnected) => Order::Quit,
            };
            if let Order::Stick(s) = order {
                self.control.hear_stick(s);
                if self.control.stick().is_neutral() {
                    continue;
                }
            }
            let mode = match &order {
                Order::Stick(_) => FlightMode::Pilot("direct control".into()),
                other => FlightMode::Other(other.name().into()),
            };
            self.control.pending.push_back(order);
            return Some(VehicleError::TakenOver(Failsafe::ModeTakenOver { mode }));
        }
    }
}

impl Vehicle for Flying<'_> {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        self.vehicle.state()
    }

    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        self.vehicle.command(cmd)
    }

    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        if let Some(stop) = self.interruption() {
            return Err(stop);
        }
        let state = self.vehicle.advance(dt_s)?;
        let truth = self.vehicle.truth_state();
        if self.track.last().is_none_or(|l| l.time_s != truth.time_s) {
            self.track.push(truth);
        }
        self.control
            .publish(&state, truth, Mode::Mission, Some(&self.what));
        Ok(state)
    }

    fn status(&self) -> aerie_agent::flying::vehicle::VehicleStatus {
        self.vehicle.status()
    }

    fn emergency_stop(&mut self) -> Result<(), VehicleError> {
        self.vehicle.emergency_stop()
    }

    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        let image = self.vehicle.capture_photo()?;
        let at_m = self.vehicle.truth_state().position_m;
        let _ = self.control.events.send(Event::Photo {
            image: image.clone(),
            at_m,
        });
        Ok(image)
    }
}
