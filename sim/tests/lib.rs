//! The twin's flight tests: one binary, one module per concern. Nothing here renders.

mod flight;
