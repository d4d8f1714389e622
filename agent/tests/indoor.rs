//! Indoor integration tests: the CLI contracts, bad input, the shipped model's accuracy, and
//! commands the way people give them (chains, verbs, numbers, spelling, questions).

mod indoor {
    pub mod bad_input;
    pub mod cli;
    pub mod commands;
    pub mod model;
}
