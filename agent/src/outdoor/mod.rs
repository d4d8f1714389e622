//! The outdoor domain: OSM extracts become landmarks, buildings and a local frame (`map`);
//! commands about landmarks never seen in training become grounded LTL (`language`); the
//! formula is planned over a partition of the free map (`planner`).

pub mod language;
pub mod map;
pub mod picture;
pub mod planner;
