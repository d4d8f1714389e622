//! Tokenisation and vocabularies shared by the language models.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Lowercases and splits a command into word and number tokens. Digits are split from letters
/// ("3cells" -> "3", "cells") and punctuation is dropped, so the spelling of a number or a
/// trailing comma does not create a new word.
pub fn tokenize(text: &str) -> Vec<String> {
    tokenize_with_breaks(text).0
}

/// The punctuation that stood between a token and the word before it: where a person cut
/// the command ("ozra, fresh farms is off limits", "ruth's chris -> aquarium"). Dropping it
/// joined two places into one expression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum Break {
    #[default]
    None,
    /// `,` `:`, or a dash or arrow standing between words (`-` `->` `=>` `→`).
    Comma,
    /// `.` `!` `?` `;`, a period after a short abbreviation ("st.", "dr.") excepted.
    Stop,
}

/// Periods that end an abbreviation inside a name, not a sentence.
const ABBREVIATIONS: [&str; 12] = [
    "st", "mt", "dr", "ave", "jr", "sr", "ft", "no", "blvd", "rd", "mr", "mrs",
];

/// `tokenize`, with each token's `Break` from the word before it (the first token's is
/// always `Break::None`: punctuation before the first word cuts nothing).
pub fn tokenize_with_breaks(text: &str) -> (Vec<String>, Vec<Break>) {
    let mut tokens = Vec::new();
    let mut breaks = Vec::new();
    let mut pending = Break::None;
    let mut current = String::new();
    let mut current_is_digit = false;
    let chars: Vec<char> = text.chars().collect();
    for (at, &raw) in chars.iter().enumerate() {
        for ch in raw.to_lowercase() {
            // A typographic apostrophe is an apostrophe ("Steak’n Shake", "Miss’Opo").
            let ch = if matches!(ch, '\u{2019}' | '\u{2018}') {
                '\''
            } else {
                ch
            };
            let is_word = ch.is_alphanumeric() || ch == '\'';
            if !is_word {
                if flush(&mut current, &mut tokens) {
                    breaks.push(std::mem::take(&mut pending));
                }
                let word_left = at > 0 && chars[at - 1].is_alphanumeric();
                let word_right = chars.get(at + 1).is_some_and(|c| c.is_alphanumeric());
                let previous = tokens.last().map(String::as_str).unwrap_or_default();
                let cut = match ch {
                    '.' if word_left
                        && (ABBREVIATIONS.contains(&previous) || is_initial(previous)) =>
                    {
                        Break::None
                    }
                    // "3.5" and "www.x.com" end no sentence.
                    '.' if word_left && word_right => Break::None,
                    '.' | '!' | '?' | ';' => Break::Stop,
                    // Parentheses are left out: names hold them ("Igreja do Carmo (27A)").
                    ',' | ':' | '>' | '→' => Break::Comma,
                    '-' | '–' | '—' | '=' if !(word_left && word_right) => Break::Comma,
                    _ => Break::None,
                };
                if !tokens.is_empty() {
                    pending = pending.max(cut);
                }
                continue;
            }
            let is_digit = ch.is_ascii_digit();
            if !current.is_empty()
                && is_digit != current_is_digit
                && flush(&mut current, &mut tokens)
            {
                breaks.push(std::mem::take(&mut pending));
            }
            current_is_digit = is_digit;
            if ch != '\'' {
                current.push(ch);
            }
        }
    }
    if flush(&mut current, &mut tokens) {
        breaks.push(pending);
    }
    if let Some(first) = breaks.first_mut() {
        *first = Break::None;
    }
    (tokens, breaks)
}

/// `text` with every accent dropped from its Latin letters, the way people type names
/// without them ("marche u" for Marché U): each letter is transliterated by `deunicode`, so
/// the letters no accent strips fold too ("ß" -> "ss", "æ" -> "ae", "œ" -> "oe", "đ" -> "d",
/// "ł" -> "l"), capitals to capitals. Everything else is kept as it is: ASCII, digits,
/// punctuation, and other scripts (a Cyrillic or Chinese name is matched in its own
/// letters, not a romanisation that splits it into words).
pub fn fold_accents(text: &str) -> String {
    let mut folded = String::with_capacity(text.len());
    for c in text.chars() {
        match folded_latin_letter(c) {
            Some(ascii) => folded.push_str(ascii),
            None => folded.push(c),
        }
    }
    folded
}

/// The ASCII letters a non-ASCII Latin letter folds to (Latin-1, Extended-A and -B, and
/// Extended Additional, where Vietnamese lives), or `None` to keep `c`.
fn folded_latin_letter(c: char) -> Option<&'static str> {
    let latin = matches!(c, '\u{c0}'..='\u{24f}' | '\u{1e00}'..='\u{1eff}');
    if !latin || !c.is_alphabetic() {
        return None;
    }
    deunicode::deunicode_char(c)
        .filter(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphabetic()))
}

/// Shorthand and slips people type for a connective, and the words they stand for: "pier 5
/// w/o going over ruth's chris" would otherwise read "w", "o".
const SHORTHANDS: [(&str, &str); 10] = [
    ("w/o", "without"),
    ("w/out", "without"),
    ("b4", "before"),
    ("thru", "through"),
    ("aftr", "after"),
    ("befor", "before"),
    ("thn", "then"),
    ("afterwords", "afterwards"),
    // The commonest slips of the most common word, which the locators and connectives
    // around a place are read by ("up teh road from").
    ("teh", "the"),
    ("hte", "the"),
];

/// Arrows people type between the places of a route ("talara → starbucks", "a > b"): each
/// reads as ", then". Left as bare punctuation, an arrow is only a cut, and a cut alone
/// between two places reads as often as an avoidance ("zara, pretty you") as as an order.
/// Longest first, so "-->" is not read as "-" and "->".
const ARROWS: [&str; 7] = ["-->", "->", "=>", ">>", "→", "⟶", ">"];

/// Words that may open an item of a numbered route ("stop one", "step 2").
const ITEM_WORDS: [&str; 2] = ["stop", "step"];

/// The number of a list marker standing alone: "1." "2)" "(3)" "#1" "1:", or a number word
/// or digit after `ITEM_WORDS` (`after_item`).
fn marker_number(word: &str, after_item: bool) -> Option<u32> {
    let core = word.trim_start_matches(['(', '#']);
    let bare = core.trim_end_matches(['.', ')', ':', ',']);
    let marked = bare.len() < core.len() || core.len() < word.len();
    let number = match bare {
        "one" | "first" => Some(1),
        "two" | "second" => Some(2),
        "three" | "third" => Some(3),
        _ if bare.len() == 1 => bare.parse().ok().filter(|n| (1..=9).contains(n)),
        _ => None,
    }?;
    let digit = bare.chars().all(|c| c.is_ascii_digit());
    (after_item || (digit && marked)).then_some(number)
}

/// A numbered route ("1. caswell 2. littlefield", "stop one zara, stop two pretty you")
/// written as the words people say it with: "first caswell , then littlefield". Only a
/// run of markers numbered 1, 2, ... in order counts, so "pier 5." stays a name.
fn spell_out_numbered_route(text: &str) -> String {
    let words: Vec<&str> = text.split(' ').collect();
    // (index of the marker's first word, how many words it takes, its number)
    let mut markers: Vec<(usize, usize, u32)> = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let lower = words[i].to_lowercase();
        let item = ITEM_WORDS.contains(&lower.as_str());
        let found = match (item, words.get(i + 1)) {
            (true, Some(next)) => marker_number(&next.to_lowercase(), true).map(|n| (i, 2, n)),
            _ => marker_number(&lower, false).map(|n| (i, 1, n)),
        };
        match found {
            Some(m) if m.2 as usize == markers.len() + 1 => {
                markers.push(m);
                i += m.1;
            }
            _ => i += 1,
        }
    }
    if markers.len() < 2 {
        return text.to_string();
    }
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    let mut next = markers.iter().peekable();
    while i < words.len() {
        if let Some(&&(at, len, number)) = next.peek() {
            if at == i {
                out.push(if number == 1 { "first" } else { ", then" }.to_string());
                i += len;
                next.next();
                continue;
            }
        }
        out.push(words[i].to_string());
        i += 1;
    }
    out.join(" ")
}

/// `text` with typed shorthand (`SHORTHANDS`, whole words, any case), arrows (`ARROWS`) and
/// numbered routes (`spell_out_numbered_route`) spelt out.
pub fn spell_out_shorthand(text: &str) -> String {
    let mut spelt = spell_out_numbered_route(text);
    for arrow in ARROWS {
        if spelt.contains(arrow) {
            spelt = spelt.replace(arrow, " , then ");
        }
    }
    let text = spelt.as_str();
    let mut out = String::with_capacity(text.len() + 8);
    for (i, word) in text.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let lower = word.to_lowercase();
        let core = lower.trim_end_matches([',', '.', '!', '?', ';', ':']);
        match SHORTHANDS.iter().find(|(short, _)| *short == core) {
            Some((_, long)) => {
                out.push_str(long);
                out.push_str(&lower[core.len()..]);
            }
            None => out.push_str(word),
        }
    }
    out
}

/// One letter, as in "b.b. king's" or "j. smith".
fn is_initial(word: &str) -> bool {
    let mut chars = word.chars();
    chars.next().is_some_and(char::is_alphabetic) && chars.next().is_none()
}

/// Pushes the word being read, if any; says whether it did.
fn flush(current: &mut String, tokens: &mut Vec<String>) -> bool {
    if current.is_empty() {
        return false;
    }
    tokens.push(std::mem::take(current));
    true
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
    fn a_typographic_apostrophe_is_an_apostrophe() {
        // Apostrophes leave no trace in a word ("don't" is "dont"): with either one "Steak’n
        // Shake" is said as the map writes it, apart from a "Steak n Shake".
        assert_eq!(tokenize("Steak’n Shake"), ["steakn", "shake"]);
        assert_eq!(tokenize("Steak'n Shake"), ["steakn", "shake"]);
        assert_eq!(tokenize("Steak n Shake"), ["steak", "n", "shake"]);
    }

    #[test]
    fn shorthand_is_spelt_out_as_whole_words_only() {
        assert_eq!(
            spell_out_shorthand("pier 5 W/O going over ruth's chris, b4 noon."),
            "pier 5 without going over ruth's chris, before noon."
        );
        assert_eq!(spell_out_shorthand("the b4x thrush"), "the b4x thrush");
        assert_eq!(
            spell_out_shorthand("up teh road from hte bank"),
            "up the road from the bank"
        );
    }

    #[test]
    fn accents_fold_to_their_letters() {
        assert_eq!(
            fold_accents("marché u, société nautique, ça"),
            "marche u, societe nautique, ca"
        );
        // Letters that are not a base letter and an accent fold too, and capitals stay
        // capitals.
        assert_eq!(
            fold_accents("Straße, Æble, Œuvre, Đakovo, Praça"),
            "Strasse, AEble, OEuvre, Dakovo, Praca"
        );
        assert_eq!(
            fold_accents("łódź, þing, Ærø, phở"),
            "lodz, thing, AEro, pho"
        );
        // Other scripts, punctuation and signs are left as they are.
        assert_eq!(fold_accents("Москва 東京 ’×÷ 5°"), "Москва 東京 ’×÷ 5°");
    }

    #[test]
    fn numbered_routes_read_as_first_and_then() {
        for (text, want) in [
            (
                "1. caswell 2. littlefield",
                "first caswell , then littlefield",
            ),
            (
                "1) caswell 2) littlefield",
                "first caswell , then littlefield",
            ),
            (
                "stop one the brown center, stop two the memorial",
                "first the brown center, , then the memorial",
            ),
            (
                "Stop 1: zara stop 2: pretty you",
                "first zara , then pretty you",
            ),
            ("pier 5. the pier itself", "pier 5. the pier itself"),
            ("go to pier 2. then 1. x", "go to pier 2. then 1. x"),
            ("stop one zara", "stop one zara"),
        ] {
            assert_eq!(spell_out_numbered_route(text), want, "{text}");
        }
    }

    #[test]
    fn arrows_read_as_then() {
        for text in [
            "talara → starbucks",
            "talara->starbucks",
            "talara --> starbucks",
            "talara > starbucks",
        ] {
            assert_eq!(
                tokenize_with_breaks(&spell_out_shorthand(text)),
                (
                    vec!["talara".to_string(), "then".into(), "starbucks".into()],
                    vec![Break::None, Break::Comma, Break::None]
                ),
                "{text}"
            );
        }
    }

    #[test]
    fn breaks_mark_where_punctuation_cut_the_command() {
        use Break::{Comma, None as No, Stop};
        let cases: [(&str, &[Break]); 7] = [
            (
                "ozra, fresh farms is off limits",
                &[No, Comma, No, No, No, No],
            ),
            ("ruth's chris -> aquarium", &[No, No, Comma]),
            ("pier 5. the pier itself", &[No, No, Stop, No, No]),
            // Abbreviations, initials, hyphens and numbers inside a name cut nothing.
            (
                "st. paul st. and b.b. king's",
                &[No, No, No, No, No, No, No],
            ),
            ("college-harbor campus 3.5", &[No, No, No, No, No]),
            ("walter hall - avoid", &[No, No, Comma]),
            ("the igreja do carmo (27a).", &[No, No, No, No, No, No]),
        ];
        for (text, want) in cases {
            let (tokens, breaks) = tokenize_with_breaks(text);
            assert_eq!(tokens, tokenize(text), "{text}");
            assert_eq!(breaks, want, "{text}");
        }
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

/// The one of `all` whose label is `s` (any case), or an error listing the labels.
pub fn by_label<T: Copy>(
    all: &[T],
    label: fn(T) -> &'static str,
    what: &str,
    s: &str,
) -> Result<T, String> {
    all.iter()
        .copied()
        .find(|k| label(*k).eq_ignore_ascii_case(s.trim()))
        .ok_or_else(|| {
            let known: Vec<&str> = all.iter().map(|k| label(*k)).collect();
            format!("unknown {what} {s:?} (known: {})", known.join(", "))
        })
}
