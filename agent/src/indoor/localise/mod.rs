//! The agent-side localiser (issue 11): Monte Carlo localisation over ORB features the
//! downward camera sees on the textured floor, after PiDrone's, and far past it.
//!
//! A frame goes `gray` (luma) -> `ground_view` (resampled onto the floor with the range
//! finder's height and the tilt: a top-down image at the map's scale) -> `orb` (features)
//! -> `matching` (Hamming, ratio test) against the previous frame and the `floor_map` ->
//! `rigid` (RANSAC, least squares) -> `mcl` (the particle filter). `camera` is the pinhole
//! model of the twin's downward camera; `synthetic` draws what it sees on the CPU for the
//! tests and the bench; `flight` reads and writes recorded flights (`frames.csv`).

pub mod camera;
pub mod flight;
pub mod floor_map;
pub mod gray;
pub mod ground_view;
pub mod localised_vehicle;
pub mod matching;
pub mod mcl;
pub mod orb;
pub mod rigid;
pub mod synthetic;
#[cfg(test)]
mod tests;

pub use camera::CameraModel;
pub use floor_map::{FloorMap, MapError, MapParams};
pub use gray::GrayImage;
pub use mcl::{
    Estimate, LocaliseError, Localiser, LocaliserInput, MclConfig, Motion, MotionSource, Status,
};
