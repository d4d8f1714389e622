//! Offscreen rendering: the hand-pumped bevy renderer and its cameras (`renderer`; it draws
//! the indoor room or a city), the cameras that start it on their first photo (`cameras`), how a photo is judged by its pixels (`photo`), and the poses render benches
//! move the camera along (`tour`).

mod cameras;
pub mod photo;
mod renderer;
pub mod tour;

pub use cameras::{CityCamera, LazyCamera};
pub use renderer::{RenderConfig, RenderError, Renderer, Shading, View};
