//! Which words name an argument rather than a callable unit, found in the training rows.
//!
//! Measured with unit x argument pairs held out of training (`train drone --holdout-pairs`):
//! nearly every miss was the *unit* head's, not the argument head's — "fly right 3 cells"
//! read as `left 3` when `right 3` never occurred in training, because the unit head had
//! learnt that "3" goes with the other directions. A word like "3", "five" or "blue" says
//! which argument, never which unit, so the unit encoder reads each such word as `<unk>`, in
//! training and at inference alike: it still sees that a word stands there, not which one,
//! and an argument can then come with any unit whatever pairs training held.
//!
//! The words are chosen from the data, not listed by hand: a word is an argument word when,
//! in the training rows that contain it, one argument part (a number, a colour; `blue_red`
//! has the parts `blue` and `red`) is there at least [`ARGUMENT_SHARE`] of the time, that
//! part comes with more than one unit (so `take_photo`'s fixed `0` never counts), and the
//! word itself comes with more than one unit (a word only one unit ever has may be that
//! unit's word).

use super::drone_corpus::DroneExample;
use crate::indoor::CallableUnit;
use crate::text::tokenize;
use std::collections::{BTreeMap, BTreeSet};

/// Share of a word's rows one argument part must have for the word to name it.
pub const ARGUMENT_SHARE: f64 = 0.9;
/// Rows a word must occur in before it is judged.
pub const MIN_ROWS: usize = 5;

fn parts(argument: &str) -> impl Iterator<Item = &str> {
    argument.split('_')
}

/// The argument words of the training rows, sorted.
pub fn argument_words(rows: &[&DroneExample]) -> Vec<String> {
    // Argument parts that more than one unit takes: numbers (six directions), colours.
    let mut units_of_part: BTreeMap<&str, BTreeSet<CallableUnit>> = BTreeMap::new();
    for e in rows {
        for p in parts(&e.argument) {
            units_of_part.entry(p).or_default().insert(e.unit);
        }
    }
    let shared: BTreeSet<&str> = units_of_part
        .iter()
        .filter(|(_, units)| units.len() > 1)
        .map(|(p, _)| *p)
        .collect();
    #[derive(Default)]
    struct Seen<'a> {
        rows: usize,
        units: BTreeSet<CallableUnit>,
        parts: BTreeMap<&'a str, usize>,
    }
    let mut words: BTreeMap<String, Seen> = BTreeMap::new();
    for e in rows {
        let tokens: BTreeSet<String> = tokenize(&e.command).into_iter().collect();
        let row_parts: BTreeSet<&str> = parts(&e.argument).filter(|p| shared.contains(p)).collect();
        for t in tokens {
            let seen = words.entry(t).or_default();
            seen.rows += 1;
            seen.units.insert(e.unit);
            for p in &row_parts {
                *seen.parts.entry(p).or_default() += 1;
            }
        }
    }
    words
        .into_iter()
        .filter(|(_, s)| {
            let top = s.parts.values().copied().max().unwrap_or(0);
            s.rows >= MIN_ROWS && s.units.len() > 1 && top as f64 >= ARGUMENT_SHARE * s.rows as f64
        })
        .map(|(w, _)| w)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(spec: &[(&str, &str, &str)]) -> Vec<DroneExample> {
        spec.iter()
            .map(|(u, a, c)| DroneExample {
                unit: CallableUnit::from_name(u).unwrap(),
                argument: a.to_string(),
                command: c.to_string(),
            })
            .collect()
    }

    #[test]
    fn numbers_and_colours_are_argument_words_unit_words_are_not() {
        let mut spec = Vec::new();
        for _ in 0..3 {
            spec.extend([
                ("forward", "3", "fly forward three cells"),
                ("back", "3", "fly back 3 cells"),
                ("left", "3", "go left 3 cells"),
                ("forward", "2", "fly forward two cells"),
                ("back", "2", "go back 2 cells"),
                ("forward", "2", "fly forward 2 cells"),
                ("left", "2", "move left two cells"),
                ("agent_in_room", "blue", "go to the blue room"),
                ("agent_in_room", "red", "go to the red room"),
                ("photo_in_drone", "red", "take a photo of the red box"),
                ("photo_in_drone", "blue", "take a photo of the blue box"),
                (
                    "photo_in_drone_agent_in_room",
                    "red_blue",
                    "photo the red box then the blue room",
                ),
                ("take_photo", "0", "take a photo"),
            ]);
        }
        let rows = rows(&spec);
        let refs: Vec<&DroneExample> = rows.iter().collect();
        let words = argument_words(&refs);
        for w in ["2", "3", "two", "blue", "red"] {
            assert!(words.contains(&w.to_string()), "{w} missing from {words:?}");
        }
        // "three" comes only with forward here: it could be that unit's word.
        for w in [
            "fly", "forward", "back", "cells", "room", "photo", "take", "three",
        ] {
            assert!(!words.contains(&w.to_string()), "{w} in {words:?}");
        }
    }
}
