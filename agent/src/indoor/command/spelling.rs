//! Character-level repair of misspelt words ("bleu", "foward", "gren"): an unknown word is
//! read as the known word fewest edits away (optimal string alignment: insertions,
//! deletions, substitutions and swaps of neighbours), when that is close enough for the
//! word's length. What was repaired, and what matched nothing, is reported to the user.

use std::collections::HashSet;

/// How a word of the command was read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Spelling {
    Known,
    /// Read as this known word.
    Corrected(String),
    /// Like no known word: left for the model as an unknown word.
    Unknown,
}

pub struct Speller {
    known: HashSet<String>,
    /// The preferred words themselves.
    preferred: HashSet<String>,
    /// Words the front end reads by rule (directions): a word known only to the model that is
    /// one slip from one of these is read as it ("foward", a typo the corpus itself has).
    rule_words: Vec<String>,
    /// Candidates in order of preference: a tie between two equally close words goes to the
    /// earlier one (the words commands are about come first).
    candidates: Vec<String>,
}

impl Speller {
    /// `preferred` words win ties over `others`; a one-letter word is never a target.
    pub fn new<'a>(
        preferred: impl IntoIterator<Item = &'a str>,
        others: impl IntoIterator<Item = &'a str>,
    ) -> Self {
        let mut known = HashSet::new();
        let mut candidates = Vec::new();
        let ordered: Vec<&str> = preferred.into_iter().collect();
        let preferred: HashSet<String> = ordered.iter().map(|w| w.to_string()).collect();
        for w in ordered.into_iter().chain(others) {
            if known.insert(w.to_string()) && w.chars().count() > 1 {
                candidates.push(w.to_string());
            }
        }
        Self {
            known,
            preferred,
            rule_words: Vec::new(),
            candidates,
        }
    }

    /// See [`Speller::rule_words`]: only words of four letters or more, one edit away with the
    /// same start, so "lift" (a word of its own) is never "left".
    pub fn with_rule_words<'a>(mut self, words: impl IntoIterator<Item = &'a str>) -> Self {
        self.rule_words = words.into_iter().map(str::to_string).collect();
        self
    }

    pub fn is_known(&self, word: &str) -> bool {
        self.known.contains(word)
    }

    pub fn read(&self, word: &str) -> Spelling {
        if self.known.contains(word) && !self.preferred.contains(word) && word.chars().count() >= 4
        {
            let slip = self
                .rule_words
                .iter()
                .find(|r| same_start(word, r) && edit_distance(word, r) == 1);
            if let Some(r) = slip {
                return Spelling::Corrected(r.clone());
            }
        }
        if self.known.contains(word) || word.bytes().any(|b| b.is_ascii_digit()) {
            return Spelling::Known;
        }
        let len = word.chars().count();
        // One edit in a short word, two from eight letters: "photgrph" is still "photograph",
        // while a three-letter word with two edits could be almost anything.
        let allowed = match len {
            0..=2 => return Spelling::Unknown,
            3..=7 => 1,
            _ => 2,
        };
        let mut best: Option<(usize, &str)> = None;
        for c in &self.candidates {
            let clen = c.chars().count();
            if clen.abs_diff(len) > allowed {
                continue;
            }
            // A two-letter word is only reached from its own first letter ("upp" -> "up"):
            // too many short words are one edit from it otherwise.
            if clen == 2 && !word.starts_with(c.as_str()) {
                continue;
            }
            // Typing slips keep the first letter, or swap the first two ("tkae"): without
            // that, "moon" would be "room" and "gold" "hold".
            if !same_start(word, c) {
                continue;
            }
            let d = edit_distance(word, c);
            if d <= allowed && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, c));
            }
        }
        match best {
            Some((_, c)) => Spelling::Corrected(c.to_string()),
            None => Spelling::Unknown,
        }
    }
}

fn same_start(word: &str, candidate: &str) -> bool {
    let mut w = word.chars();
    let mut c = candidate.chars();
    match (w.next(), w.next(), c.next(), c.next()) {
        (Some(a), _, Some(b), _) if a == b => true,
        (Some(a), Some(b), Some(x), Some(y)) => a == y && b == x,
        _ => false,
    }
}

/// Optimal string alignment distance (Damerau-Levenshtein without repeated edits of one
/// substring), over characters: a swap of two neighbours is one edit ("bleu", "blue").
pub fn edit_distance(a: &str, b: &str) -> usize {
    strsim::osa_distance(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_count_swaps_as_one_edit() {
        assert_eq!(edit_distance("bleu", "blue"), 1);
        assert_eq!(edit_distance("foward", "forward"), 1);
        assert_eq!(edit_distance("gren", "green"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn unknown_words_are_read_as_the_nearest_known_word_or_left_alone() {
        let s = Speller::new(
            [
                "blue",
                "green",
                "red",
                "room",
                "forward",
                "left",
                "photograph",
            ],
            ["lift", "box"],
        );
        assert_eq!(s.read("bleu"), Spelling::Corrected("blue".into()));
        assert_eq!(s.read("gren"), Spelling::Corrected("green".into()));
        assert_eq!(s.read("foward"), Spelling::Corrected("forward".into()));
        assert_eq!(s.read("photgrph"), Spelling::Corrected("photograph".into()));
        // Equally close to "left" and "lift": the preferred word wins.
        assert_eq!(s.read("lft"), Spelling::Corrected("left".into()));
        assert_eq!(s.read("sandwich"), Spelling::Unknown);
        // A different first letter is another word, not a slip.
        assert_eq!(s.read("moon"), Spelling::Unknown);
        assert_eq!(s.read("breen"), Spelling::Unknown);
        assert_eq!(s.read("rgeen"), Spelling::Corrected("green".into()));
        assert_eq!(s.read("rde"), Spelling::Corrected("red".into()));
        assert_eq!(s.read("xo"), Spelling::Unknown);
        let short = Speller::new(["up", "to"], []);
        assert_eq!(short.read("upp"), Spelling::Corrected("up".into()));
        assert_eq!(short.read("ot"), Spelling::Unknown);
        assert_eq!(short.read("tho"), Spelling::Unknown);
        assert_eq!(s.read("room"), Spelling::Known);
        assert_eq!(s.read("12"), Spelling::Known);
        // A typo the model's own vocabulary holds is still read as the direction it means.
        let rules = Speller::new(["forward", "left", "lift"], ["foward", "fork", "lefts"])
            .with_rule_words(["forward", "left"]);
        assert_eq!(rules.read("foward"), Spelling::Corrected("forward".into()));
        assert_eq!(rules.read("lift"), Spelling::Known);
        assert_eq!(rules.read("fork"), Spelling::Known);
        assert_eq!(rules.read("lefts"), Spelling::Corrected("left".into()));
    }
}
