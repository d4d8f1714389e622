use super::*;
use crate::flying::vehicle::{VehicleCommand, VehicleState};

/// Records where it is sent, and is always already there.
struct Teleport {
    state: VehicleState,
    sent: Vec<[f64; 3]>,
}

impl Default for Teleport {
    fn default() -> Self {
        Teleport {
            state: VehicleState {
                time_s: 0.0,
                position_m: [0.0; 3],
                velocity_m_s: [0.0; 3],
                attitude_rad: [0.0; 3],
                armed: false,
                on_ground: true,
            },
            sent: Vec::new(),
        }
    }
}

impl Vehicle for Teleport {
    fn state(&self) -> Result<VehicleState, VehicleError> {
        Ok(self.state)
    }
    fn command(&mut self, cmd: VehicleCommand) -> Result<(), VehicleError> {
        self.state.on_ground = matches!(cmd, VehicleCommand::Land);
        match cmd {
            VehicleCommand::Arm => self.state.armed = true,
            VehicleCommand::TakeOff { altitude_m } => self.state.position_m[2] = altitude_m,
            VehicleCommand::GoTo { position_m } => {
                self.sent.push(position_m);
                self.state.position_m = position_m;
            }
            VehicleCommand::FollowWaypoints { waypoints_m } => {
                self.sent.extend(&waypoints_m);
                self.state.position_m = *waypoints_m.last().expect("a route");
            }
            VehicleCommand::Yaw { yaw_rad } => self.state.attitude_rad[2] = yaw_rad,
            VehicleCommand::Land => self.state.position_m[2] = 0.0,
            _ => {}
        }
        Ok(())
    }
    fn advance(&mut self, dt_s: f64) -> Result<VehicleState, VehicleError> {
        self.state.time_s += dt_s;
        Ok(self.state)
    }
    fn capture_photo(&mut self) -> Result<Image, VehicleError> {
        Err(VehicleError::NoCamera("none".into()))
    }
}

#[test]
fn a_wgs84_plan_is_flown_in_metres_of_the_origin_frame_never_as_degrees() {
    let frame = EnuFrame::new([40.7510, -73.9880]);
    // 100 m east and 50 m north of the origin, at 30 m.
    let target = frame.to_wgs84([100.0, 50.0, 30.0]);
    let plan = Plan {
        frame: Frame::Wgs84,
        steps: vec![
            PlanStep::GoTo {
                position: [target[0], target[1], 30.0],
            },
            PlanStep::Face { heading_deg: 90.0 },
        ],
    };
    let mut v = Teleport::default();
    let e = Executive::new(ExecutiveConfig::outdoor(8.0))
        .with_origin(frame)
        .execute(&plan, 30.0, &mut v, &mut |_| {})
        .unwrap();
    assert!(e.succeeded(), "{:?}", e.failure);
    let [x, y, z] = v.sent[0];
    assert!(
        (x - 100.0).abs() < 0.01 && (y - 50.0).abs() < 0.01 && z == 30.0,
        "{:?}",
        v.sent
    );
    assert!(angle_between(e.plan_end_state.attitude_rad[2], 90f64.to_radians()) < 1e-9);
    // Without an origin the plan is refused before anything moves.
    let mut v = Teleport::default();
    let err = Executive::new(ExecutiveConfig::outdoor(8.0))
        .execute(&plan, 30.0, &mut v, &mut |_| {})
        .unwrap_err();
    assert!(matches!(err, ExecutiveError::NoOrigin), "{err}");
    assert!(!v.state.armed && v.sent.is_empty());
}

#[test]
fn timeouts_scale_with_the_leg() {
    let indoor = ExecutiveConfig::default();
    assert_eq!(indoor.timeout_for(400.0), indoor.step_timeout_s);
    let outdoor = ExecutiveConfig::outdoor(8.0);
    // A 400 m leg at 8 m/s takes 50 s; it is given 20 s + 100 s.
    assert!((outdoor.timeout_for(400.0) - 120.0).abs() < 1e-9);
}
