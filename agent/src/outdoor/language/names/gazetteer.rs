//! The map's names as a gazetteer for the span head: which words of a command spell a
//! landmark's name as it is written (whole, without its article, or without its kind word:
//! "metcalf" for Metcalf Laboratory). The map is known when a command is grounded, so a name
//! the encoder has never seen ("soban", "pretty you") need not be recognised by its shape
//! alone. It is a hint, not a decision: the head is trained with it and learns when it
//! misleads ("turn right at wayland", "next to cipriani" name no task).

use crate::outdoor::language::names::lexical::words;
use crate::text::Break;
use std::collections::HashSet;

/// Where a word stands in a name the gazetteer matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NameMark {
    #[default]
    Outside,
    Begin,
    Inside,
}

/// Words that never make a one-word match: a landmark called "Go" or "The" must not mark
/// every command.
const NEVER_ALONE: [&str; 24] = [
    "the", "a", "an", "to", "at", "go", "fly", "then", "and", "first", "next", "stop", "there",
    "here", "home", "it", "me", "you", "up", "down", "on", "in", "of", "by",
];

/// Kind words a name may be said without ("tai pan" for Tai Pan Bakery). Not the generator's
/// `GENERIC_LAST`, which says how its commands shorten a name: this list also holds the
/// buildings' kinds of campus maps ("metcalf" for Metcalf Laboratory), and the shipped heads
/// were trained on the marks it makes, so the two change only with a retraining.
const KIND_WORDS: [&str; 20] = [
    "bakery",
    "cafe",
    "café",
    "restaurant",
    "bar",
    "hotel",
    "deli",
    "market",
    "store",
    "shop",
    "grill",
    "kitchen",
    "hall",
    "house",
    "laboratory",
    "lab",
    "library",
    "building",
    "center",
    "centre",
];

/// The longest name matched, in words.
const LONGEST: usize = 8;

#[derive(Debug, Clone, Default)]
pub struct Gazetteer {
    names: HashSet<Vec<String>>,
}

impl Gazetteer {
    pub fn of_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Self {
        let mut out = HashSet::new();
        for name in names {
            let w = words(&crate::text::fold_accents(name));
            let mut forms = vec![w.clone()];
            // "Barnes & Noble" is said "barnes and noble".
            if name.contains('&') {
                forms.push(words(&crate::text::fold_accents(
                    &name.replace('&', " and "),
                )));
            }
            if w.len() >= 2 && ["the", "a", "an"].contains(&w[0].as_str()) {
                forms.push(w[1..].to_vec());
            }
            for f in forms.clone() {
                if f.len() >= 2 && KIND_WORDS.contains(&f[f.len() - 1].as_str()) {
                    forms.push(f[..f.len() - 1].to_vec());
                }
            }
            for f in forms {
                let telling = match f.as_slice() {
                    [] => false,
                    [one] => one.chars().count() >= 3 && !NEVER_ALONE.contains(&one.as_str()),
                    _ => true,
                };
                if telling && f.len() <= LONGEST {
                    out.insert(f);
                }
            }
        }
        Self { names: out }
    }

    /// Marks the words of `tokens` that spell a name, the longest match first from the left;
    /// no match reaches over a punctuation cut (`breaks`, which may be empty).
    pub fn marks(&self, tokens: &[String], breaks: &[Break]) -> Vec<NameMark> {
        let folded: Vec<String> = tokens
            .iter()
            .map(|t| crate::text::fold_accents(t))
            .collect();
        let tokens = &folded[..];
        let mut out = vec![NameMark::Outside; tokens.len()];
        let cut = |at: usize| breaks.get(at).is_some_and(|b| *b != Break::None);
        let mut i = 0;
        while i < tokens.len() {
            let mut longest = (1..=LONGEST.min(tokens.len() - i))
                .take_while(|&n| n == 1 || !cut(i + n - 1))
                .filter(|&n| self.names.contains(&tokens[i..i + n]))
                .last();
            if let Some(n) = longest.take() {
                out[i] = NameMark::Begin;
                out[i + 1..i + n].fill(NameMark::Inside);
                i += n;
            } else {
                i += 1;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::tokenize_with_breaks;

    #[test]
    fn names_are_marked_whole_without_article_or_kind_and_never_over_a_cut() {
        let g = Gazetteer::of_names([
            "Pretty You",
            "Metcalf Laboratory",
            "The Hive",
            "Go",
            "Soban",
            "Meeting Street Cafe",
            "Marché U",
            "Barnes & Noble",
        ]);
        use NameMark::{Begin as B, Inside as I, Outside as O};
        for (text, want) in [
            (
                "pretty you but avoid the pet shop",
                vec![B, I, O, O, O, O, O],
            ),
            ("go to metcalf", vec![O, O, B]),
            ("hive then soban", vec![B, O, B]),
            (
                "soban 1st meeting street cafe 2nd",
                vec![B, O, O, B, I, I, O, O],
            ),
            ("pretty, you", vec![O, O]),
            ("marche u then barnes and noble", vec![B, I, O, B, I, I]),
        ] {
            let (tokens, breaks) = tokenize_with_breaks(text);
            assert_eq!(g.marks(&tokens, &breaks), want, "{text}");
        }
    }
}
