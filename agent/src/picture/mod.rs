//! Pictures where people would rather look than read numbers: a top-down map of an indoor
//! flight (`indoor`) and of an outdoor plan (`outdoor`), drawn on a small canvas of our own
//! (`canvas`, with the bundled typeface in `font`) and written as PNG.

pub mod canvas;
pub mod font;
pub mod series;

pub use canvas::{Canvas, Rgb};
