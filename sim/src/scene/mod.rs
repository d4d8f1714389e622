//! Scenes: the indoor bevy scene built from the world's solid parts (`indoor`, from
//! `crate::model::layout`) and its matte shading (`lambert`, the renderer's default); the
//! outdoor city built from an OSM extract (`city`).

pub mod city;
pub mod indoor;
pub mod lambert;
