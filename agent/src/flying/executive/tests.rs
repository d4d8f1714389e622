use super::*;
use crate::flying::plan::Frame;

/// A point that flies straight at its goal at `speed`, and cannot pass `wall_x`.
struct PointVehicle {
    state: VehicleState,
    goal: [f64; 3],
    /// Waypoints after `goal`, taken in turn as each is reached.
    then: std::collections::VecDeque<[f64; 3]>,
    speed: f64,
    wall_x: f64,
    /// Lowest height it can reach (above 0 it never touches down).
    floor_z: f64,
    /// Commands received, for the tests to read.
    commands: Vec<VehicleCommand>,
    /// At this time its reported position is corrected by this much (a relocalisation).
    jump: Option<(f64, [f64; 3])>,
}

impl PointVehicle {
    fn new(speed: f64, wall_x: f64) -> Self {
        Self {
            state: VehicleState {
                time_s: 0.0,
                position_m: [0.25, 0.25, 0.0],
                velocity_m_s: [0.0; 3],
                attitude_rad: [0.0; 3],
                armed: false,
                on_ground: true,
            },
            goal: [0.25, 0.25, 0.0],
            then: Default::default(),
            speed,
            wall_x,
            floor_z: 0.0,
            commands: Vec::new(),
            jump: None,
        }
    }
}

impl Vehicle for PointVehicle {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        Ok(self.state)
    }
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        let p = self.state.position_m;
        self.commands.push(cmd.clone());
        self.then.clear();
        match cmd {
            VehicleCommand::Arm => self.state.armed = true,
            VehicleCommand::Disarm => self.state.armed = false,
            VehicleCommand::TakeOff { altitude_m } => self.goal = [p[0], p[1], altitude_m],
            VehicleCommand::GoTo { position_m } => self.goal = position_m,
            VehicleCommand::FollowWaypoints { waypoints_m } => {
                self.then = waypoints_m.into();
                self.goal = self.then.pop_front().unwrap();
            }
            VehicleCommand::Hold => self.goal = p,
            VehicleCommand::Yaw { yaw_rad } => {
                self.goal = p;
                self.state.attitude_rad[2] = yaw_rad;
            }
            VehicleCommand::Land => self.goal = [p[0], p[1], 0.0],
        }
        Ok(())
    }
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        let s = &mut self.state;
        if s.position_m == self.goal {
            if let Some(g) = self.then.pop_front() {
                self.goal = g;
            }
        }
        let d = crate::flying::vehicle::sub(self.goal, s.position_m);
        let n = crate::flying::vehicle::norm(d);
        let step = (self.speed * dt_s).min(n);
        let old = s.position_m;
        if n > 0.0 {
            s.position_m = std::array::from_fn(|i| s.position_m[i] + d[i] / n * step);
        }
        s.position_m[0] = s.position_m[0].min(self.wall_x);
        s.position_m[2] = s.position_m[2].max(self.floor_z);
        s.velocity_m_s = std::array::from_fn(|i| (s.position_m[i] - old[i]) / dt_s);
        s.on_ground = s.position_m[2] <= 1e-9;
        s.time_s += dt_s;
        if let Some((at, by)) = self.jump {
            if s.time_s >= at {
                s.position_m = std::array::from_fn(|i| s.position_m[i] + by[i]);
                self.jump = None;
            }
        }
        Ok(*s)
    }
    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        Ok(Image {
            width: 1,
            height: 1,
            rgba: vec![0, 0, 0, 255],
        })
    }
}

fn plan(steps: Vec<PlanStep>) -> Plan {
    Plan {
        frame: Frame::Room,
        steps,
    }
}

fn run(v: &mut PointVehicle, p: &Plan) -> (Execution, usize) {
    let mut ticks = 0;
    let e = Executive::new(ExecutiveConfig::default())
        .execute(p, 0.5, v, &mut |_| ticks += 1)
        .unwrap();
    (e, ticks)
}

#[test]
fn a_reachable_plan_is_flown_photographed_and_landed() {
    let mut v = PointVehicle::new(0.5, f64::INFINITY);
    let p = plan(vec![
        PlanStep::GoTo {
            position: [0.75, 0.25, 0.5],
        },
        PlanStep::TakePhoto,
        PlanStep::Hold { seconds: 0.5 },
    ]);
    let (e, ticks) = run(&mut v, &p);
    assert!(e.succeeded(), "{:?}", e.failure);
    assert_eq!(e.photos.len(), 1);
    assert!(e.plan_end_state.distance_to([0.75, 0.25, 0.5]) < 0.06);
    assert!(e.final_state.on_ground);
    // take off, go to, photo, hold, land
    assert_eq!(e.steps.len(), 5);
    assert!(ticks > 0);
}

#[test]
fn turns_landings_and_take_offs_inside_a_plan_are_flown_in_order() {
    let mut v = PointVehicle::new(0.5, f64::INFINITY);
    let p = plan(vec![
        PlanStep::Yaw { degrees: 90.0 },
        PlanStep::Land,
        PlanStep::GoTo {
            position: [0.75, 0.25, 0.5],
        },
        PlanStep::Yaw { degrees: -180.0 },
        PlanStep::Land,
    ]);
    let (e, _) = run(&mut v, &p);
    assert!(e.succeeded(), "{:?}", e.failure);
    let what: Vec<&str> = e.steps.iter().map(|s| s.what.as_str()).collect();
    assert_eq!(
        what,
        [
            "take off to 0.50 m",
            "yaw +90 deg",
            "land",
            "take off to 0.50 m",
            "go to [0.75, 0.25, 0.50]",
            "yaw -180 deg",
            "land"
        ]
    );
    assert!((e.final_state.attitude_rad[2] + 90f64.to_radians()).abs() < 1e-9);
    assert!(e.final_state.on_ground);
    assert!(angle_between(3.1, -3.1) < 0.1);
}

#[test]
fn a_wall_in_the_way_is_reported_as_blocked_and_the_vehicle_lands() {
    let mut v = PointVehicle::new(0.5, 0.6);
    let p = plan(vec![PlanStep::GoTo {
        position: [1.25, 0.25, 0.5],
    }]);
    let (e, _) = run(&mut v, &p);
    let failure = e.failure.expect("blocked");
    assert_eq!(failure.status, StepStatus::Blocked);
    assert!(failure.position_m[0] <= 0.6);
    assert!(e.final_state.on_ground);
}

#[test]
fn consecutive_moves_are_one_route_that_stops_only_at_its_end() {
    let mut v = PointVehicle::new(0.5, f64::INFINITY);
    let cells = [[0.75, 0.25, 0.5], [1.25, 0.25, 0.5], [1.25, 0.75, 0.5]];
    let mut steps: Vec<_> = cells
        .iter()
        .map(|&position| PlanStep::GoTo { position })
        .collect();
    steps.push(PlanStep::TakePhoto);
    steps.push(PlanStep::GoTo {
        position: [0.75, 0.75, 0.5],
    });
    let (e, _) = run(&mut v, &plan(steps));
    assert!(e.succeeded(), "{:?}", e.failure);
    assert!(v.commands.contains(&VehicleCommand::FollowWaypoints {
        waypoints_m: cells.to_vec()
    }));
    // The lone move after the photo is a plain go-to.
    assert!(v.commands.contains(&VehicleCommand::GoTo {
        position_m: [0.75, 0.75, 0.5]
    }));
    let what: Vec<&str> = e.steps.iter().map(|s| s.what.as_str()).collect();
    assert!(
        what[1].starts_with("pass") && what[2].starts_with("pass"),
        "{what:?}"
    );
    assert!(
        what[3].starts_with("go to") && what[4] == "take photo",
        "{what:?}"
    );
    assert!(e.photos[0].state.distance_to(cells[2]) < 0.06);
}

#[test]
fn a_waypoint_the_route_turns_back_at_is_passed_only_when_reached() {
    // Into a room and out again the way it came: the last waypoint is nearer than the
    // turning one from the start, so the corner rule alone would count the turn as passed
    // before the vehicle got there.
    let mut v = PointVehicle::new(0.5, f64::INFINITY);
    let route = [[0.75, 0.25, 0.5], [1.25, 0.25, 0.5], [0.75, 0.25, 0.5]];
    let steps = route.map(|position| PlanStep::GoTo { position }).to_vec();
    let (e, _) = run(&mut v, &plan(steps));
    assert!(e.succeeded(), "{:?}", e.failure);
    let turn = e
        .steps
        .iter()
        .find(|s| s.what == "pass [1.25, 0.25, 0.50]")
        .expect("the turn is a step");
    let d = crate::flying::vehicle::norm(crate::flying::vehicle::sub(turn.position_m, route[1]));
    assert!(d < ExecutiveConfig::default().pass_tolerance_m, "{turn:?}");
}

#[test]
fn a_wall_across_a_route_blocks_the_waypoint_behind_it() {
    let mut v = PointVehicle::new(0.5, 1.0);
    let p = plan(vec![
        PlanStep::GoTo {
            position: [0.75, 0.25, 0.5],
        },
        PlanStep::GoTo {
            position: [1.25, 0.25, 0.5],
        },
        PlanStep::GoTo {
            position: [1.75, 0.25, 0.5],
        },
    ]);
    let (e, _) = run(&mut v, &p);
    let failure = e.failure.expect("blocked");
    assert_eq!(failure.status, StepStatus::Blocked);
    assert_eq!(failure.what, "pass [1.25, 0.25, 0.50]");
}

#[test]
fn a_landing_that_never_touches_down_is_the_failure() {
    let mut v = PointVehicle::new(0.5, f64::INFINITY);
    v.floor_z = 0.2;
    v.state.position_m[2] = 0.2;
    v.state.on_ground = false;
    let p = plan(vec![PlanStep::GoTo {
        position: [0.75, 0.25, 0.5],
    }]);
    let (e, _) = run(&mut v, &p);
    assert!(!e.succeeded());
    let failure = e.failure.expect("the landing failed");
    assert_eq!(failure.what, "land");
    assert_eq!(failure.status, StepStatus::TimedOut);
    assert!(!e.final_state.on_ground);
}

#[test]
fn a_vehicle_too_slow_for_the_step_times_out() {
    // Creeps with progress, so it is not blocked, but needs 50 s for a 15 s step.
    let mut v = PointVehicle::new(0.02, f64::INFINITY);
    let p = plan(vec![]);
    let (e, _) = run(&mut v, &p);
    assert_eq!(e.failure.expect("timed out").status, StepStatus::TimedOut);
}

/// A vehicle whose autopilot is taken from the agent after `after_s`: every command and
/// advance from then on is the error.
struct TakenVehicle {
    inner: PointVehicle,
    after_s: f64,
    error: fn() -> VehicleError,
    commands_after: usize,
}

impl Vehicle for TakenVehicle {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        self.inner.state()
    }
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        if self.inner.state.time_s >= self.after_s {
            self.commands_after += 1;
            return Err((self.error)());
        }
        self.inner.command(cmd)
    }
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        if self.inner.state.time_s >= self.after_s {
            return Err((self.error)());
        }
        self.inner.advance(dt_s)
    }
    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        self.inner.capture_photo()
    }
}

#[test]
fn a_lost_link_a_takeover_and_a_refusal_stop_the_mission_and_are_named() {
    type MakeError = fn() -> VehicleError;
    let cases: [(MakeError, &str); 3] = [
        (
            || VehicleError::LinkLost { silent_s: 1.5 },
            "link lost: no heartbeat for 1.5 s",
        ),
        (
            || {
                VehicleError::TakenOver(Failsafe::ModeTakenOver {
                    mode: FlightMode::Pilot("position".into()),
                })
            },
            "taken over by the pilot (mode position)",
        ),
        (
            || VehicleError::Denied {
                command: "set mode OFFBOARD/GUIDED".into(),
                result: "MAV_RESULT_DENIED".into(),
            },
            "refused: command set mode OFFBOARD/GUIDED denied",
        ),
    ];
    for (error, named) in cases {
        let mut v = TakenVehicle {
            inner: PointVehicle::new(0.5, f64::INFINITY),
            after_s: 2.0,
            error,
            commands_after: 0,
        };
        let p = plan(vec![PlanStep::GoTo {
            position: [2.25, 0.25, 0.5],
        }]);
        let err = Executive::new(ExecutiveConfig::default())
            .execute(&p, 0.5, &mut v, &mut |_| {})
            .expect_err("the mission cannot go on");
        let ExecutiveError::Vehicle(e) = &err else {
            panic!("{err}");
        };
        assert!(stop_reason(e).starts_with(named), "{}", stop_reason(e));
        // It stopped at the first error: no landing, no hold, nothing after it.
        assert_eq!(v.commands_after, 0, "{named}");
    }
}

#[test]
fn an_estimate_corrected_mid_step_is_not_mistaken_for_a_blocked_step() {
    // Half way along a 2 m leg the vehicle learns it is 1 m further back than it thought:
    // the distance to the goal grows at once, then shrinks again as it flies on.
    let mut v = PointVehicle::new(0.5, f64::INFINITY);
    v.jump = Some((3.0, [-1.0, 0.0, 0.0]));
    let p = plan(vec![PlanStep::GoTo {
        position: [2.25, 0.25, 0.5],
    }]);
    let (e, _) = run(&mut v, &p);
    assert!(e.succeeded(), "{:?}", e.failure);
    assert!(e.plan_end_state.distance_to([2.25, 0.25, 0.5]) < 0.06);
}
