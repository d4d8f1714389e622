//! aerie's agent: grounds natural-language commands to tasks, plans them, and (through the
//! `Vehicle` trait) flies them. Nothing here depends on bevy or rapier; the twin in `aerie-sim`
//! is just another vehicle.

pub mod executive;
pub mod indoor;
pub mod language;
pub mod ltl;
pub mod map;
pub mod mdp;
pub mod outdoor;
pub mod plan;
pub mod vehicle;
pub mod world;
