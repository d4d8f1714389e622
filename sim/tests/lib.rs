//! The twin's flight tests and fly's judge: one binary, one module per concern. Nothing here
//! renders.

mod flight;
mod judge;
