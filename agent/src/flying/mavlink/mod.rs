//! A real drone behind the `Vehicle` trait, over MAVLink (PX4 offboard, ArduPilot guided).
//!
//! - `link`: the connection string and the byte pipe (garbage counted on UDP);
//! - `telemetry`: the latest of each message, and which autopilot is ours;
//! - `frames`: ENU (the plan) <-> NED (MAVLink), in one place;
//! - `modes`: PX4 and ArduPilot custom modes;
//! - `guards`: the geofence and the battery level that lands;
//! - `camera`: photos named by CAMERA_IMAGE_CAPTURED's `file://` URI;
//! - `session`: the reading and writing threads (heartbeat 1 Hz, setpoints at >= 20 Hz);
//! - `vehicle`: `MavlinkVehicle`, the trait's implementation.

pub mod camera;
pub mod config;
pub mod frames;
pub mod guards;
pub mod link;
pub mod modes;
pub mod session;
pub mod telemetry;
pub mod vehicle;

pub use config::MavlinkConfig;
pub use frames::PlanFrame;
pub use guards::Geofence;
pub use link::{LinkAddress, LinkError};
pub use modes::AutopilotKind;
pub use vehicle::{ConnectError, MavlinkVehicle};
