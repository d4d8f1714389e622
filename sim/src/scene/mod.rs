//! Scenes: the geometry the world file implies (`layout`: walls, boxes, floor, shared by the
//! physics and the renderer) and the indoor bevy scene built from it (`indoor`); the
//! outdoor city built from an OSM extract (`city`).

pub mod city;
pub mod indoor;
pub mod layout;
