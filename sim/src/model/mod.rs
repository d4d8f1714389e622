//! The bottom layer of the twin: what the world file implies before anything flies or is
//! drawn — the solid parts of an indoor world (`layout`, shared by the physics and the
//! renderer) and colour arithmetic (`colour`). Everything else in the crate may use it; it uses
//! nothing of the crate.

pub mod colour;
pub mod layout;
