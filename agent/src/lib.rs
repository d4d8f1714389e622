//! aerie's agent: grounds natural-language commands to tasks, plans them, and (through the
//! `Vehicle` trait) flies them. Nothing here depends on bevy or rapier; the twin in `aerie-sim`
//! is just another vehicle.
//!
//! Grouped by domain: [`indoor`] (the gridded room: its world, language, MDP and planner) and
//! [`outdoor`] (OSM cities: map, language, planner), with the machinery both share beside them
//! ([`ltl`], [`mdp`], [`geom`], [`text`], [`plan`], [`vehicle`], [`executive`]), [`io`], which
//! writes outputs without ever overwriting an input, [`cache_file`], the checksummed format of
//! the cache files, and [`hash`] (FNV-1a and SHA-256, one copy of each).

pub mod assets;
pub mod cache_file;
pub mod cpu_time;
pub mod flying;
pub mod geom;
pub mod hash;
pub mod indoor;
pub mod io;
pub mod ltl;
pub mod mdp;
pub mod outdoor;
pub mod picture;
pub mod seeded;
pub mod text;
