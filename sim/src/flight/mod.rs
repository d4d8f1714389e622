//! Flight dynamics: the rapier world stepped at a fixed rate (`physics`), the quadrotor's
//! rigid body and motors (`quad`), the cascaded controller (`controller`), the waypoint
//! autopilot on top (`autopilot`), seeded wind gusts (`wind`), the sensors (`sensors`), the onboard camera's trait (`camera`) and
//! the flight controller's own estimate when it flies on external vision (`estimator`).

pub mod airframe;
pub mod autopilot;
pub mod camera;
pub mod controller;
pub mod estimator;
pub mod physics;
pub mod quad;
pub mod sensors;
pub mod wind;
