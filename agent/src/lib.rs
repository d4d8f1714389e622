//! aerie's agent: grounds natural-language commands to tasks, plans them, and (through the
//! `Vehicle` trait) flies them. Nothing here depends on bevy or rapier; the twin in `aerie-sim`
//! is just another vehicle.
//!
//! Grouped by domain: [`indoor`] (the gridded room: its world, language, MDP and planner) and
//! [`outdoor`] (OSM cities: map, language, planner), with the machinery both share beside them
//! ([`ltl`], [`mdp`], [`geom`], [`text`], [`plan`], [`vehicle`], [`executive`]), and [`io`], which writes outputs without ever overwriting an input.

pub mod assets;
pub mod cpu_time;
pub mod executive;
pub mod geom;
pub mod indoor;
pub mod io;
pub mod localise;
pub mod localised_vehicle;
pub mod ltl;
#[cfg(feature = "mavlink")]
pub mod mavlink;
pub mod mdp;
pub mod outdoor;
pub mod picture;
pub mod plan;
pub mod seeded;
pub mod text;
pub mod vehicle;
