//! Indoor integration tests: the CLI contracts, bad input, and the shipped model's accuracy.

mod indoor {
    pub mod bad_input;
    pub mod cli;
    pub mod model;
}
