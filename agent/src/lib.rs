//! aerie's agent: grounds natural-language commands to tasks, plans them, and (through the
//! `Vehicle` trait) flies them. Nothing here depends on bevy or rapier; the twin in `aerie-sim`
//! is just another vehicle.
//!
//! Grouped by domain: [`indoor`] (the gridded room: its world, language, MDP and planner) and
//! [`outdoor`] (OSM cities: map, language, planner), with the machinery both share beside them
//! ([`ltl`], [`mdp`], [`geom`], [`text`], [`plan`], [`vehicle`], [`executive`]), and [`io`], which writes outputs without ever overwriting an input.

pub mod assets;
pub mod cpu_time;
pub mod flying;
pub mod geom;
pub mod indoor;
pub mod io;
pub mod ltl;
pub mod mdp;
pub mod outdoor;
pub mod picture;
pub mod seeded;
pub mod text;
