//! The headless suite, one binary: the scenario files, chained commands, and the twin's determinism, collisions,
//! bad input, photos and dependency rule. Tests that render need a Vulkan adapter (lavapipe
//! from mesa-vulkan-drivers on a machine without a GPU) and fail saying so without one.

mod bad_input;
mod chains;
mod collision;
mod dependencies;
mod determinism;
mod fuzz_scenarios;
mod invalid_files;
mod outdoor;
mod photos;
mod scenarios;
