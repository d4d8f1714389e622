//! aerie's digital twin:
//! - [`flight`]: the physics (`physics`, `quad`, `controller`, `autopilot`, `wind`), rapier3d
//!   driven directly at a fixed 500 Hz with no bevy App in the loop, so it is fast and
//!   bit-deterministic;
//! - [`scene`]: what the world looks like (`layout` from the world file, the `indoor` bevy
//!   scene, the OSM `city`);
//! - [`render`]: a bevy App pumped by hand that draws the scene offscreen and copies the
//!   onboard camera's image back to the CPU (`renderer`), its matte shading (`lambert`), and
//!   what a photo shows (`photo`);
//! - [`verbs`]: the library side of the `aerie` binary's verbs (`fly`, `fly_city`, `bench`);
//! - [`live`]: the twin on its own thread in real time, for the desktop app ([`app`], feature
//!   `window`); [`sitl`]: the twin behind a PX4-like MAVLink face; [`scenario`]: the scenario
//!   file format.
//!
//! `SimVehicle` puts one drone behind the agent's `Vehicle` trait.

#[cfg(feature = "window")]
pub mod app;
pub mod flight;
pub mod live;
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
