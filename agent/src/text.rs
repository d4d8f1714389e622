//! Tokenisation and vocabularies shared by the language models.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Lowercases and splits a command into word and number tokens. Digits are split from letters
/// ("3cells" -> "3", "cells") and punctuation is dropped, so the spelling of a number or a
/// trailing comma does not create a new word.
pub fn tokenize(text: &str) -> Vec<String> {
    let mut tokens = Vec::new();
    let mut current = String::new();
    let mut current_is_digit = false;
    for ch in text.chars().flat_map(char::to_lowercase) {
        let is_word = ch.is_alphanumeric() || ch == '\'';
        if !is_word {
            flush(&mut current, &mut tokens);
            continue;
        }
        let is_digit = ch.is_ascii_digit();
        if !current.is_empty() && is_digit != current_is_digit {
            flush(&mut current, &mut tokens);
        }
        current_is_digit = is_digit;
        if ch != '\'' {
            current.push(ch);
        }
    }
    flush(&mut current, &mut tokens);
    tokens
}

fn flush(current: &mut String, tokens: &mut Vec<String>) {
    if !current.is_empty() {
        tokens.push(std::mem::take(current));
    }
}

pub const PAD: &str = "<pad>";
pub const UNK: &str = "<unk>";

/// A word -> id table; id 0 is padding and id 1 stands for every unknown word.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vocab {
    tokens: Vec<String>,
    #[serde(skip)]
    index: HashMap<String, u32>,
}

impl Vocab {
    /// Builds a vocabulary of the words seen at least `min_count` times, in a stable order.
    pub fn build<'a>(sentences: impl IntoIterator<Item = &'a [String]>, min_count: usize) -> Self {
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for s in sentences {
            for t in s {
                *counts.entry(t.as_str()).or_default() += 1;
            }
        }
        let tokens = [PAD, UNK]
            .into_iter()
            .map(str::to_string)
            .chain(
                counts
                    .into_iter()
                    .filter(|(_, c)| *c >= min_count)
                    .map(|(t, _)| t.to_string()),
            )
            .collect();
        Self::from_tokens(tokens)
    }

    pub fn from_tokens(tokens: Vec<String>) -> Self {
        let index = tokens
            .iter()
            .enumerate()
            .map(|(i, t)| (t.clone(), i as u32))
            .collect();
        Self { tokens, index }
    }

    pub fn len(&self) -> usize {
        self.tokens.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tokens.is_empty()
    }

    pub fn id(&self, token: &str) -> Option<u32> {
        self.index.get(token).copied()
    }

    /// Ids of tokens, unknown words mapped to the `<unk>` id.
    pub fn encode(&self, tokens: &[String]) -> Vec<u32> {
        tokens.iter().map(|t| self.id(t).unwrap_or(1)).collect()
    }

    pub fn tokens(&self) -> &[String] {
        &self.tokens
    }

    /// Restores the lookup index after deserialising.
    pub fn reindexed(self) -> Self {
        Self::from_tokens(self.tokens)
    }
}

/// The one name normaliser: the formula atom of a landmark name, and the form in which the
/// planner compares atoms with map names: lowercased, typographic apostrophes made plain, runs
/// of whitespace replaced by `_` (`Tai Pan  Bakery` -> `tai_pan_bakery`).
pub fn atom_name(name: &str) -> String {
    name.to_lowercase()
        .replace(['\u{2019}', '\u{2018}', '`', '\u{b4}'], "'")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join("_")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atoms_fold_case_whitespace_and_apostrophes() {
        assert_eq!(atom_name("Tai Pan  Bakery"), "tai_pan_bakery");
        assert_eq!(atom_name("Joe\u{2019}s Diner"), "joe's_diner");
        assert_eq!(atom_name(" CVS "), "cvs");
    }

    #[test]
    fn tokenize_splits_digits_and_drops_punctuation() {
        assert_eq!(
            tokenize("Fly UP 3cells, then  stop!"),
            ["fly", "up", "3", "cells", "then", "stop"]
        );
        assert_eq!(tokenize("don't"), ["dont"]);
        assert!(tokenize("  ,,, ").is_empty());
    }

    #[test]
    fn unknown_words_map_to_unk() {
        let s: Vec<Vec<String>> = vec![tokenize("go up"), tokenize("go down")];
        let v = Vocab::build(s.iter().map(|x| x.as_slice()), 1);
        assert_eq!(
            v.encode(&tokenize("go sideways")),
            vec![v.id("go").unwrap(), 1]
        );
    }
}
