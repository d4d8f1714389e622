//! Offscreen rendering: the hand-pumped bevy renderer and its cameras (`renderer`), the
//! adapter check made before bevy starts (`adapter`), the matte shading it uses by default
//! (`lambert`), and how a photo is judged by its pixels (`photo`).

pub mod adapter;
pub mod lambert;
pub mod photo;
mod renderer;

pub use renderer::{LazyCamera, RenderConfig, RenderError, Renderer, Shading, View};
