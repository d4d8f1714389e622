//! The executive: turns a `Plan` into `Vehicle` commands and watches each one until it is
//! reached, times out, or is blocked (no progress towards the goal for a while — a wall, a
//! box). It knows only `Plan` and `Vehicle`, so the same code flies the twin and a real drone,
//! and it keeps time by the vehicle's clock, never a wall clock.

use crate::flying::plan::{Frame, Plan, PlanStep};
use crate::flying::vehicle::{
    dot, norm, sub, Failsafe, FlightMode, Image, Vehicle, VehicleCommand, VehicleError,
    VehicleState,
};
use crate::geom::EnuFrame;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExecutiveConfig {
    /// How often the executive looks at the vehicle.
    pub tick_s: f64,
    /// A position counts as reached within this distance...
    pub reach_tolerance_m: f64,
    /// ...once the vehicle is this slow (so it is settled, not passing through).
    pub settle_speed_m_s: f64,
    /// Consecutive moves are flown as one waypoint route; a waypoint before the last counts
    /// as passed within this distance, at speed (wider than the twin's own 0.1 m, so the
    /// executive sees it before the autopilot moves on).
    pub pass_tolerance_m: f64,
    /// A step that takes longer than this has timed out...
    pub step_timeout_s: f64,
    /// ...plus this much per metre of the step's leg (a 400 m leg outdoors is not a 50 cm
    /// cell move): set it to about twice the inverse of the cruise speed.
    #[serde(default)]
    pub step_timeout_per_m_s: f64,
    /// A step whose best distance to its goal improves less than `blocked_progress_m` in
    /// `blocked_window_s` is blocked.
    pub blocked_window_s: f64,
    pub blocked_progress_m: f64,
    /// Longest wait for the vehicle to settle before a photo.
    pub photo_settle_s: f64,
    /// A turn on the spot is done within this angle of its heading.
    #[serde(default = "default_yaw_tolerance")]
    pub yaw_tolerance_rad: f64,
    /// Land at the end of the plan (and after a failed step).
    pub land: bool,
}

impl Default for ExecutiveConfig {
    fn default() -> Self {
        Self {
            tick_s: 0.01,
            reach_tolerance_m: 0.06,
            settle_speed_m_s: 0.08,
            pass_tolerance_m: 0.15,
            step_timeout_s: 15.0,
            step_timeout_per_m_s: 0.0,
            blocked_window_s: 1.5,
            blocked_progress_m: 0.01,
            photo_settle_s: 1.0,
            yaw_tolerance_rad: default_yaw_tolerance(),
            land: true,
        }
    }
}

impl ExecutiveConfig {
    /// For an outdoor camera drone cruising at `cruise_m_s` among buildings: reached within
    /// a metre (a GPS-class estimate), a waypoint passed within 3 m at speed, a leg allowed
    /// twice its length at cruise speed on top of 20 s (take-off, turns, settling), and no
    /// progress of 0.3 m in 3 s is blocked.
    pub fn outdoor(cruise_m_s: f64) -> Self {
        Self {
            tick_s: 0.01,
            reach_tolerance_m: 1.0,
            settle_speed_m_s: 0.3,
            pass_tolerance_m: 3.0,
            step_timeout_s: 20.0,
            step_timeout_per_m_s: 2.0 / cruise_m_s.max(0.1),
            blocked_window_s: 3.0,
            blocked_progress_m: 0.3,
            photo_settle_s: 2.0,
            yaw_tolerance_rad: default_yaw_tolerance(),
            land: true,
        }
    }

    /// The timeout of a step whose leg is `leg_m` long.
    pub fn timeout_for(&self, leg_m: f64) -> f64 {
        self.step_timeout_s + self.step_timeout_per_m_s * leg_m.max(0.0)
    }
}

fn default_yaw_tolerance() -> f64 {
    3f64.to_radians()
}

/// A reported position that moves further than this between two ticks has been corrected, not
/// flown (at the default 10 ms tick it would be 25 m/s).
pub const ESTIMATE_JUMP_M: f64 = 0.25;

/// The angle between two headings, in 0..=pi.
pub fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// How a monitored step ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepStatus {
    Reached,
    TimedOut,
    Blocked,
}

/// What the executive did for one step of the mission (take-off and landing included).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    pub what: String,
    pub status: StepStatus,
    pub started_s: f64,
    pub ended_s: f64,
    pub position_m: [f64; 3],
}

#[derive(Debug, Clone)]
pub struct Photo {
    pub image: Image,
    /// Where the vehicle was when it took the photo.
    pub state: VehicleState,
}

#[derive(Debug, Clone)]
pub struct Execution {
    pub steps: Vec<StepReport>,
    pub photos: Vec<Photo>,
    /// The state when the plan's last step ended (before landing): where the mission ended.
    pub plan_end_state: VehicleState,
    pub final_state: VehicleState,
    /// `None` when every step was reached, landing included; otherwise the first step that
    /// was not.
    pub failure: Option<StepReport>,
}

impl Execution {
    pub fn succeeded(&self) -> bool {
        self.failure.is_none()
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ExecutiveError {
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    #[error(
        "the plan is in WGS84 degrees, and the executive has no map origin to fly it in metres \
         (Executive::with_origin)"
    )]
    NoOrigin,
}

/// Why a mission stopped on a vehicle error, in the words a flight's result uses. A lost
/// link, a pilot (or the autopilot's own failsafe) taking over and a refused command each end
/// the mission at once: `execute` returns at the first error and sends nothing more, since
/// after any of them the agent no longer knows that its commands are flown.
pub fn stop_reason(error: &VehicleError) -> String {
    match error {
        VehicleError::LinkLost { silent_s }
        | VehicleError::TakenOver(Failsafe::LinkLost { silent_s }) => {
            format!("link lost: no heartbeat for {silent_s:.1} s; the agent stopped commanding")
        }
        VehicleError::TakenOver(Failsafe::ModeTakenOver { mode }) => {
            let (who, name) = match mode {
                FlightMode::Pilot(name) => ("the pilot", name.as_str()),
                FlightMode::Other(name) => ("the autopilot", name.as_str()),
                FlightMode::Hold => ("the autopilot", "hold"),
                FlightMode::Land => ("the autopilot", "land"),
                FlightMode::ReturnToLaunch => ("the autopilot", "return to launch"),
                FlightMode::TakeOff => ("the autopilot", "take-off"),
                FlightMode::Offboard => ("the autopilot", "offboard"),
            };
            format!("taken over by {who} (mode {name}); the agent stopped commanding")
        }
        VehicleError::TakenOver(Failsafe::LowBattery { remaining }) => format!(
            "low battery ({:.0}%): the vehicle was told to land; the agent stopped commanding",
            remaining * 100.0
        ),
        VehicleError::Denied { .. } | VehicleError::Refused { .. } => format!("refused: {error}"),
        other => other.to_string(),
    }
}

pub struct Executive {
    config: ExecutiveConfig,
    /// The local ENU frame a WGS84 plan is flown in (the vehicle's positions are metres in it).
    origin: Option<EnuFrame>,
}

impl Executive {
    pub fn new(config: ExecutiveConfig) -> Self {
        Self {
            config,
            origin: None,
        }
    }

    /// Flies WGS84 plans in metres of `frame` (the scene's ENU frame, whose origin the
    /// vehicle's positions are measured from).
    pub fn with_origin(mut self, frame: EnuFrame) -> Self {
        self.origin = Some(frame);
        self
    }

    /// The plan in the vehicle's metres: a `Room` or `LocalEnu` plan as it is, a `Wgs84` one
    /// (latitude, longitude, altitude above take-off) through the origin's ENU frame, so
    /// degrees are never flown as metres.
    pub fn in_metres(&self, plan: &Plan) -> Result<Plan, ExecutiveError> {
        match plan.frame {
            Frame::Room | Frame::LocalEnu => Ok(plan.clone()),
            Frame::Wgs84 => {
                let origin = self.origin.as_ref().ok_or(ExecutiveError::NoOrigin)?;
                let steps = plan
                    .steps
                    .iter()
                    .map(|s| match s {
                        PlanStep::GoTo {
                            position: [lat, lon, alt],
                        } => {
                            // The altitude is above the take-off point, not above the
                            // tangent plane: only the horizontal is projected.
                            let [e, n] = origin.to_en([*lat, *lon]);
                            PlanStep::GoTo {
                                position: [e, n, *alt],
                            }
                        }
                        other => other.clone(),
                    })
                    .collect();
                Ok(Plan {
                    frame: Frame::LocalEnu,
                    steps,
                })
            }
        }
    }

    pub fn config(&self) -> &ExecutiveConfig {
        &self.config
    }

    /// Flies `plan`: arm, take off to `takeoff_altitude_m`, each step, land. `observe` sees the
    /// state at every tick (for a trajectory log). A step that is not reached ends the mission
    /// (the vehicle lands where it is) and is returned as the failure, not as an error; errors
    /// are the vehicle's own.
    pub fn execute(
        &self,
        plan: &Plan,
        takeoff_altitude_m: f64,
        vehicle: &mut dyn Vehicle,
        observe: &mut dyn FnMut(&VehicleState),
    ) -> Result<Execution, ExecutiveError> {
        let mut run = Run {
            cfg: self.config,
            vehicle,
            observe,
            steps: Vec::new(),
            photos: Vec::new(),
            estimate_corrected: false,
        };
        let plan = self.in_metres(plan)?;
        let mut failure = run.fly(&plan, takeoff_altitude_m)?;
        let plan_end_state = run.vehicle.state()?;
        // A plan that ended with its own landing has nothing left to land.
        if self.config.land && !plan_end_state.on_ground {
            run.vehicle.land()?;
            let start = plan_end_state.time_s;
            let report = run.wait_for_landing(start)?;
            run.steps.push(report.clone());
            // A mission that never touched down has not ended well, however its steps went;
            // an earlier failure stays the one reported, as it is why the vehicle landed.
            if report.status != StepStatus::Reached && failure.is_none() {
                failure = Some(report);
            }
        }
        Ok(Execution {
            steps: run.steps,
            photos: run.photos,
            plan_end_state,
            final_state: run.vehicle.state()?,
            failure,
        })
    }
}

struct Run<'a> {
    cfg: ExecutiveConfig,
    vehicle: &'a mut dyn Vehicle,
    observe: &'a mut dyn FnMut(&VehicleState),
    steps: Vec<StepReport>,
    photos: Vec<Photo>,
    /// Whether the vehicle's estimate jumped (was corrected) during the current route.
    estimate_corrected: bool,
}

impl Run<'_> {
    /// The mission up to (not including) landing; returns the failed step, if any.
    fn fly(
        &mut self,
        plan: &Plan,
        takeoff_altitude_m: f64,
    ) -> Result<Option<StepReport>, ExecutiveError> {
        self.vehicle.arm()?;
        let start = self.vehicle.state()?;
        let above = [start.position_m[0], start.position_m[1], takeoff_altitude_m];
        self.vehicle.take_off(takeoff_altitude_m)?;
        let report = self.reach(above, format!("take off to {takeoff_altitude_m:.2} m"))?;
        if report.status != StepStatus::Reached {
            return Ok(Some(report));
        }
        let mut next = 0;
        while let Some(step) = plan.steps.get(next) {
            next += 1;
            // After a landing in the plan, any step that flies takes off first.
            let flies = !matches!(step, PlanStep::Land | PlanStep::TakeOff);
            if flies && self.vehicle.state()?.on_ground {
                let report = self.take_off_again(takeoff_altitude_m)?;
                if report.status != StepStatus::Reached {
                    return Ok(Some(report));
                }
            }
            let report = match step {
                PlanStep::GoTo { .. } => {
                    // This move and the ones right after it, flown without stopping between.
                    let route: Vec<[f64; 3]> = plan.steps[next - 1..]
                        .iter()
                        .map_while(|s| match s {
                            PlanStep::GoTo { position } => Some(*position),
                            _ => None,
                        })
                        .collect();
                    next += route.len() - 1;
                    self.follow(&route)?
                }
                PlanStep::TakePhoto => self.photo()?,
                PlanStep::Hold { seconds } => self.hold(*seconds)?,
                PlanStep::Yaw { degrees } => self.yaw(*degrees)?,
                PlanStep::Face { heading_deg } => self.face(*heading_deg)?,
                PlanStep::Land => self.land_here()?,
                PlanStep::TakeOff => self.take_off_again(takeoff_altitude_m)?,
            };
            if report.status != StepStatus::Reached {
                self.vehicle.hold()?;
                return Ok(Some(report));
            }
        }
        Ok(None)
    }

    /// Flies a route of one or more positions, settling only at the last; each waypoint is a
    /// step of its own, so a blocked route says where it stopped.
    fn follow(&mut self, route: &[[f64; 3]]) -> Result<StepReport, ExecutiveError> {
        let (&last, before) = route.split_last().expect("a route has a position");
        self.estimate_corrected = false;
        if before.is_empty() {
            self.vehicle.go_to(last)?;
        } else {
            self.vehicle.follow_waypoints(route.to_vec())?;
        }
        let mut came_from = self.vehicle.state()?.position_m;
        for (i, &wp) in before.iter().enumerate() {
            let after = route[i + 1];
            let tol = self.cfg.pass_tolerance_m;
            let leg = norm(sub(after, wp));
            let start = self.vehicle.state()?.time_s;
            // Passed: near it, or already nearer the next waypoint than it is (a vehicle that
            // cuts the corner has passed it too). Not at a turn of 90 degrees or more: there
            // the next waypoint lies back the way the vehicle came (into a room and out again
            // through its door), and it is nearer it long before it gets to this one.
            let cuttable = dot(sub(wp, came_from), sub(after, wp)) > 0.0;
            came_from = wp;
            // After a corrected estimate the vehicle's own route may still hold waypoints
            // behind this one; it is sent the rest of the route from here.
            let rest = VehicleCommand::FollowWaypoints {
                waypoints_m: route[i..].to_vec(),
            };
            let report = self.wait(
                |s| s.distance_to(wp) < tol || (cuttable && s.distance_to(after) + tol < leg),
                format!("pass {wp:.2?}"),
                start,
                Some(wp),
                Some(rest),
            )?;
            self.steps.push(report.clone());
            if report.status != StepStatus::Reached {
                return Ok(report);
            }
            // Once the estimate has been corrected on this route, the vehicle's own idea of
            // which waypoints are behind it may lag this one: it is sent the rest each time.
            if self.estimate_corrected {
                self.vehicle.follow_waypoints(route[i + 1..].to_vec())?;
            }
        }
        self.reach(last, format!("go to {last:.2?}"))
    }

    fn reach(&mut self, goal: [f64; 3], what: String) -> Result<StepReport, ExecutiveError> {
        let (tol, slow) = (self.cfg.reach_tolerance_m, self.cfg.settle_speed_m_s);
        let start = self.vehicle.state()?.time_s;
        let report = self.wait(
            |s| s.distance_to(goal) < tol && s.speed_m_s() < slow,
            what,
            start,
            Some(goal),
            Some(VehicleCommand::GoTo { position_m: goal }),
        )?;
        self.steps.push(report.clone());
        Ok(report)
    }

    fn photo(&mut self) -> Result<StepReport, ExecutiveError> {
        self.vehicle.hold()?;
        let start = self.vehicle.state()?;
        let slow = self.cfg.settle_speed_m_s;
        let until = start.time_s + self.cfg.photo_settle_s;
        let mut state = start;
        // A photo is taken even if the vehicle never quite settles: a blurred photo is still
        // the photo asked for, and the settle wait is bounded.
        while state.speed_m_s() >= slow && state.time_s < until {
            state = self.tick()?;
        }
        let image = self.vehicle.capture_photo()?;
        self.photos.push(Photo { image, state });
        Ok(self.done("take photo".into(), &start, &state))
    }

    /// Turns on the spot by `degrees` (left positive) and waits until the heading is within
    /// the yaw tolerance and the vehicle is settled.
    fn yaw(&mut self, degrees: f64) -> Result<StepReport, ExecutiveError> {
        let heading = self.vehicle.state()?.attitude_rad[2];
        self.turn_to(
            heading + degrees.to_radians(),
            format!("yaw {degrees:+.0} deg"),
        )
    }

    /// Turns on the spot to `heading_deg` (counter-clockwise from +x), as `yaw` does.
    fn face(&mut self, heading_deg: f64) -> Result<StepReport, ExecutiveError> {
        self.turn_to(
            heading_deg.to_radians(),
            format!("face {heading_deg:.0} deg"),
        )
    }

    fn turn_to(&mut self, target: f64, what: String) -> Result<StepReport, ExecutiveError> {
        let start = self.vehicle.state()?;
        self.vehicle.yaw_to(target)?;
        let (tol, slow) = (self.cfg.yaw_tolerance_rad, self.cfg.settle_speed_m_s);
        let report = self.wait(
            |s| angle_between(s.attitude_rad[2], target) < tol && s.speed_m_s() < slow,
            what,
            start.time_s,
            None,
            None,
        )?;
        self.steps.push(report.clone());
        Ok(report)
    }

    fn land_here(&mut self) -> Result<StepReport, ExecutiveError> {
        let start = self.vehicle.state()?;
        if start.on_ground {
            return Ok(self.done("land (already down)".into(), &start, &start));
        }
        self.vehicle.land()?;
        let report = self.wait_for_landing(start.time_s)?;
        self.steps.push(report.clone());
        Ok(report)
    }

    fn take_off_again(&mut self, altitude_m: f64) -> Result<StepReport, ExecutiveError> {
        let start = self.vehicle.state()?;
        if !start.on_ground {
            return Ok(self.done("take off (already flying)".into(), &start, &start));
        }
        self.vehicle.arm()?;
        self.vehicle.take_off(altitude_m)?;
        let above = [start.position_m[0], start.position_m[1], altitude_m];
        self.reach(above, format!("take off to {altitude_m:.2} m"))
    }

    fn hold(&mut self, seconds: f64) -> Result<StepReport, ExecutiveError> {
        crate::flying::vehicle::check_duration("hold", seconds)?;
        self.vehicle.hold()?;
        let start = self.vehicle.state()?;
        let mut state = start;
        while state.time_s < start.time_s + seconds {
            state = self.tick()?;
        }
        Ok(self.done(format!("hold {seconds} s"), &start, &state))
    }

    /// Records a step that cannot fail (a photo, a hold) as reached.
    fn done(&mut self, what: String, start: &VehicleState, end: &VehicleState) -> StepReport {
        let report = StepReport {
            what,
            status: StepStatus::Reached,
            started_s: start.time_s,
            ended_s: end.time_s,
            position_m: end.position_m,
        };
        self.steps.push(report.clone());
        report
    }

    /// Waits for touch-down, allowing for the height to come down (the leg is the altitude).
    fn wait_for_landing(&mut self, start_s: f64) -> Result<StepReport, ExecutiveError> {
        let height = self.vehicle.state()?.position_m[2];
        let timeout_s = self.cfg.timeout_for(height);
        self.wait_within(
            |s| s.on_ground,
            "land".into(),
            start_s,
            None,
            None,
            timeout_s,
        )
    }

    /// Ticks until `done`, the step timeout (scaled by the distance to the goal), or (with a
    /// goal) no progress towards the goal. A corrected estimate restarts the progress watch
    /// and sends `resume` again (the command that flies the rest of the step from where the
    /// vehicle now knows it is).
    fn wait(
        &mut self,
        done: impl Fn(&VehicleState) -> bool,
        what: String,
        start_s: f64,
        goal: Option<[f64; 3]>,
        resume: Option<VehicleCommand>,
    ) -> Result<StepReport, ExecutiveError> {
        let state = self.vehicle.state()?;
        let timeout_s = self
            .cfg
            .timeout_for(goal.map_or(0.0, |g| state.distance_to(g)));
        self.wait_within(done, what, start_s, goal, resume, timeout_s)
    }

    fn wait_within(
        &mut self,
        done: impl Fn(&VehicleState) -> bool,
        what: String,
        start_s: f64,
        goal: Option<[f64; 3]>,
        resume: Option<VehicleCommand>,
        timeout_s: f64,
    ) -> Result<StepReport, ExecutiveError> {
        let mut state = self.vehicle.state()?;
        let mut best = goal.map_or(f64::INFINITY, |g| state.distance_to(g));
        let mut best_at = state.time_s;
        let mut previous = state.position_m;
        let status = loop {
            if done(&state) {
                break StepStatus::Reached;
            }
            if state.time_s - start_s > timeout_s {
                break StepStatus::TimedOut;
            }
            if let Some(g) = goal {
                let d = state.distance_to(g);
                // A position that jumps further in one tick than anything flies is the
                // vehicle's estimate being corrected (a localiser that re-localised): progress
                // is measured afresh from there.
                let jumped = norm(sub(state.position_m, previous)) > ESTIMATE_JUMP_M;
                previous = state.position_m;
                if jumped {
                    self.estimate_corrected = true;
                    best = d;
                    best_at = state.time_s;
                    if let Some(cmd) = &resume {
                        self.vehicle.command(cmd.clone())?;
                    }
                } else if d < best - self.cfg.blocked_progress_m {
                    best = d;
                    best_at = state.time_s;
                } else if state.time_s - best_at > self.cfg.blocked_window_s {
                    break StepStatus::Blocked;
                }
            }
            state = self.tick()?;
        };
        Ok(StepReport {
            what,
            status,
            started_s: start_s,
            ended_s: state.time_s,
            position_m: state.position_m,
        })
    }

    fn tick(&mut self) -> Result<VehicleState, ExecutiveError> {
        let state = self.vehicle.advance(self.cfg.tick_s)?;
        (self.observe)(&state);
        Ok(state)
    }
}

#[cfg(test)]
mod frame_tests;
#[cfg(test)]
mod tests;
