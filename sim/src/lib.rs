//! aerie's digital twin, in layers from the bottom up (each uses only those above it in this
//! list; `scripts/check-module-cycles.py` holds them to it):
//! - [`model`]: what the world file implies before anything flies or is drawn (`layout`: the
//!   solid parts of a room, shared by the physics and the renderer; `colour`); [`gpu`]: the
//!   adapter bevy will pick, asked before bevy starts;
//! - [`flight`]: the physics (`physics`, `quad`, `controller`, `autopilot`, `wind`, `sensors`),
//!   rapier3d driven directly at a fixed 500 Hz with no bevy App in the loop, so it is fast and
//!   bit-deterministic; the onboard camera's trait (`camera`);
//! - [`scene`]: what the world looks like (the `indoor` bevy scene and its matte `lambert`
//!   shading, the OSM `city`);
//! - [`render`]: a bevy App pumped by hand that draws the scene offscreen and copies the
//!   onboard camera's image back to the CPU (`renderer`), and what a photo shows (`photo`);
//! - [`vehicle`]: `SimVehicle`, one drone behind the agent's `Vehicle` trait; [`scenario`]: the
//!   scenario file format;
//! - [`verbs`]: the library side of the `aerie` binary's verbs (`fly`, `fly_city`, `bench`);
//! - [`live`]: the twin on its own thread in real time, for the desktop app ([`app`], feature
//!   `window`); [`sitl`]: the twin behind a PX4-like MAVLink face.

#[cfg(feature = "window")]
pub mod app;
pub mod flight;
pub mod gpu;
pub mod live;
pub mod model;
pub mod render;
pub mod scenario;
pub mod scene;
pub mod sitl;
pub mod vehicle;
pub mod verbs;
#[cfg(feature = "window")]
pub mod window;

pub use render::{RenderConfig, RenderError, Renderer};
pub use vehicle::SimVehicle;
