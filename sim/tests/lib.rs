//! The twin's flight tests, fly's judge and the `aerie` CLI's refusals: one binary, one module
//! per concern. Nothing here renders.

mod cli;
mod flight;
mod judge;
mod sitl;
