//! aerie's digital twin. The physics (`physics`, `quad`, `controller`, `autopilot`, `wind`) is
//! rapier3d driven directly at a fixed 500 Hz, with no bevy App in the loop, so it is fast and
//! bit-deterministic; the renderer (`render`, `scene`) is a bevy App pumped by hand that draws
//! the same world (`layout`) offscreen and copies the onboard camera's image back to the CPU.
//! `SimVehicle` puts one drone behind the agent's `Vehicle` trait; `fly` and `bench` are the
//! library side of the `aerie` binary's verbs.

pub mod autopilot;
pub mod bench;
pub mod controller;
pub mod fly;
pub mod grounding;
pub mod lambert;
pub mod layout;
pub mod photo;
pub mod physics;
pub mod quad;
pub mod render;
pub mod scene;
pub mod vehicle;
pub mod wind;
#[cfg(feature = "window")]
pub mod window;

pub use render::{RenderConfig, RenderError, Renderer};
pub use vehicle::SimVehicle;
