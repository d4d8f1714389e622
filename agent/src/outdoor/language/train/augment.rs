//! Data augmentation, as the landmark-resolution study did with campus names: each place in a lifted training
//! sentence is replaced by a referring expression for a landmark of an OSM extract — its
//! name, a misspelling of it, its description ("the chinese restaurant"), its address, or
//! name and kind together. The result is a training example with the expression's token span
//! and the lifted formula over slots `a`, `b`, ... numbered by first mention.
//!
//! These generators are for *training only*; the dev set (`assets/devset/`) was written
//! separately, by hand.

use crate::outdoor::language::lifted::{AugmentedExample, Span, SLOTS};
use crate::outdoor::language::names::describe::Categories;
use crate::outdoor::language::train::ltl_corpus::{LiftedSentence, Piece};
use rand::seq::IndexedRandom;
use rand::Rng;
use std::collections::BTreeMap;

/// A random edit that people's typing makes: a dropped, doubled or swapped letter, or two
/// words run together.
pub fn misspell(rng: &mut impl Rng, words: &[String]) -> Vec<String> {
    let mut words = words.to_vec();
    if words.len() >= 2 && rng.random_bool(0.3) {
        let i = rng.random_range(0..words.len() - 1);
        let joined = format!("{}{}", words[i], words[i + 1]);
        words.splice(i..i + 2, [joined]);
        return words;
    }
    let i = rng.random_range(0..words.len());
    let mut chars: Vec<char> = words[i].chars().collect();
    if chars.len() >= 4 {
        crate::outdoor::language::train::noise::edit_letter(rng, &mut chars);
    }
    words[i] = chars.into_iter().collect();
    words
}

/// A referring expression for a landmark, as tokens, and whether to put "the" before it.
pub fn expression(rng: &mut impl Rng, categories: &Categories) -> (Vec<String>, bool) {
    // "Barnes & Noble" is said "barnes and noble" as often as not.
    let spoken = if categories.name.contains('&') && rng.random_bool(0.5) {
        categories.name.replace('&', " and ")
    } else {
        categories.name.clone()
    };
    let name = crate::outdoor::language::names::lexical::words(&spoken);
    let description = categories
        .description
        .as_deref()
        .map(crate::outdoor::language::names::lexical::words)
        .filter(|d| !d.is_empty());
    let address = categories
        .address
        .as_deref()
        .map(crate::outdoor::language::names::lexical::words);
    let roll = rng.random_range(0..100);
    match (roll, &description, &address) {
        (0..=24, Some(d), _) => {
            // One to three words of the description: "restaurant", "chinese restaurant".
            let take = rng.random_range(1..=d.len().min(3));
            let start = d.len() - take;
            (d[start..].to_vec(), true)
        }
        (25..=34, Some(d), _) => {
            let mut words = name.clone();
            words.push(d[d.len() - 1].clone());
            (words, rng.random_bool(0.6))
        }
        (35..=44, _, Some(a)) if !a.is_empty() => {
            if rng.random_bool(0.5) {
                let mut words = vec!["building".to_string(), "at".to_string()];
                words.extend(a.iter().cloned());
                (words, true)
            } else {
                (a.clone(), rng.random_bool(0.3))
            }
        }
        (45..=57, ..) if !name.is_empty() => (misspell(rng, &name), rng.random_bool(0.4)),
        _ => (name, rng.random_bool(0.4)),
    }
}

/// Fills a lifted sentence with expressions for randomly drawn landmarks (a different one per
/// atom; the same expression for repeated mentions of an atom, so they share a slot).
pub fn augment(
    rng: &mut impl Rng,
    sentence: &LiftedSentence,
    pool: &[Categories],
    keep_original: f64,
) -> AugmentedExample {
    let mut chosen: BTreeMap<String, (Vec<String>, bool)> = BTreeMap::new();
    let mut slots: BTreeMap<String, usize> = BTreeMap::new();
    let mut tokens = Vec::new();
    let mut spans = Vec::new();
    for piece in &sentence.pieces {
        match piece {
            Piece::Word(w) => tokens.push(w.clone()),
            Piece::Place { atom, original } => {
                let (words, article) = chosen
                    .entry(atom.clone())
                    .or_insert_with(|| {
                        let original_is_words = original.iter().any(|w| w.len() > 1);
                        if original_is_words && rng.random_bool(keep_original) {
                            (original.clone(), false)
                        } else {
                            let landmark = pool.choose(rng).expect("a non-empty landmark pool");
                            expression(rng, landmark)
                        }
                    })
                    .clone();
                let previous_is_article = tokens
                    .last()
                    .is_some_and(|t: &String| t == "the" || t == "a");
                if article && !previous_is_article {
                    tokens.push("the".into());
                }
                let next = slots.len();
                let slot = *slots.entry(atom.clone()).or_insert(next);
                let start = tokens.len();
                tokens.extend(words);
                spans.push(Span {
                    start,
                    end: tokens.len(),
                    slot,
                });
            }
        }
    }
    let lifted = sentence.formula.map_atoms(&mut |a| {
        slots
            .get(a)
            .map_or(a.to_string(), |&s| SLOTS[s].to_string())
    });
    AugmentedExample {
        tokens,
        spans,
        lifted,
        source: sentence.source.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse_prefix;
    use rand::SeedableRng;

    #[test]
    fn slots_follow_first_mention() {
        let sentence = LiftedSentence {
            pieces: vec![
                Piece::Word("go".into()),
                Piece::Word("to".into()),
                Piece::Place {
                    atom: "green_room".into(),
                    original: vec!["green".into(), "room".into()],
                },
                Piece::Word("via".into()),
                Piece::Place {
                    atom: "blue_room".into(),
                    original: vec!["blue".into(), "room".into()],
                },
            ],
            formula: parse_prefix("F & blue_room F green_room").unwrap(),
            source: "test".into(),
        };
        let pool = vec![Categories {
            name: "Taipan Bakery".into(),
            address: None,
            description: None,
        }];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let ex = augment(&mut rng, &sentence, &pool, 1.0);
        assert_eq!(ex.lifted.to_string(), "F (b & F a)");
        assert_eq!(ex.spans.len(), 2);
        assert_eq!(
            ex.tokens[ex.spans[0].start..ex.spans[0].end],
            ["green", "room"]
        );
    }
}
