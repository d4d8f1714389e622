//! A training or translated sentence in lifted form: its tokens, the token spans of its
//! referring expressions, and the formula over slot names `a`, `b`, ... numbered by first
//! mention. Shared by the translators (which produce it) and the training side (which makes
//! it), so neither has to reach into the other.

use crate::ltl::Formula;

/// Slot names, in order of first mention.
pub const SLOTS: [&str; 6] = ["a", "b", "c", "d", "e", "f"];

/// One referring expression in a sentence: tokens `start..end`, naming slot `slot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    pub start: usize,
    pub end: usize,
    pub slot: usize,
}

/// One sentence with its expressions' spans and its formula over slots.
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedExample {
    pub tokens: Vec<String>,
    pub spans: Vec<Span>,
    /// The formula over slot names.
    pub lifted: Formula,
    pub source: String,
}
