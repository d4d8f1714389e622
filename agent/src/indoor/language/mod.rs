//! Indoor grounding: a command -> callable unit + argument (a reward function or a primitive
//! action), checked against the world before anything is planned.

pub mod argument_words;
pub mod drone_corpus;
pub mod fast;
pub mod grounder;
pub mod model;
pub mod predictor;
pub mod splits;
pub mod train;

pub use grounder::{Grounder, IndoorGrounding, IndoorGroundingError};
