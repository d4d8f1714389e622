//! Flight dynamics: the rapier world stepped at a fixed rate (`physics`), the quadrotor's
//! rigid body and motors (`quad`), the cascaded controller (`controller`), the waypoint
//! autopilot on top (`autopilot`), and seeded wind gusts (`wind`).

pub mod autopilot;
pub mod controller;
pub mod physics;
pub mod quad;
pub mod wind;
