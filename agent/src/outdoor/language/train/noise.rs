//! How people's typing differs from clean text: letters dropped, doubled or swapped, words
//! swapped for their sound-alikes ("too" for "to"), odd capitals. Applied to generated
//! commands so the models meet at training time what users type.

use rand::seq::IndexedRandom;
use rand::Rng;

/// Sound-alike and slip replacements people type for short words.
const SLIPS: [(&str, &[&str]); 8] = [
    ("to", &["too", "t", "ot"]),
    ("the", &["teh", "th", "hte"]),
    ("then", &["than", "thn"]),
    ("and", &["adn", "an", "nad"]),
    ("avoid", &["aviod", "avoud", "avod"]),
    ("go", &["og", "goo"]),
    ("before", &["befor", "beofre"]),
    ("after", &["afer", "atfer"]),
];

/// One word with a typing slip: a dropped, doubled or swapped letter, or a known slip.
pub fn slip(rng: &mut impl Rng, word: &str) -> String {
    if let Some((_, options)) = SLIPS.iter().find(|(w, _)| *w == word) {
        if rng.random_bool(0.7) {
            return options.choose(rng).expect("slips").to_string();
        }
    }
    let mut chars: Vec<char> = word.chars().collect();
    if chars.len() < 3 {
        return word.to_string();
    }
    edit_letter(rng, &mut chars);
    chars.into_iter().collect()
}

/// Drops, doubles or swaps one inner letter of a word of three letters or more.
pub fn edit_letter(rng: &mut impl Rng, chars: &mut Vec<char>) {
    let j = rng.random_range(1..chars.len() - 1);
    match rng.random_range(0..3) {
        0 => {
            chars.remove(j);
        }
        1 => chars.insert(j, chars[j]),
        _ => chars.swap(j, j + 1),
    }
}

/// The words of `text` each slipped with chance `p`.
pub fn slip_words(rng: &mut impl Rng, text: &str, p: f64) -> String {
    text.split(' ')
        .map(|w| {
            if !w.is_empty() && rng.random_bool(p) {
                slip(rng, w)
            } else {
                w.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// How a whole command is capitalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Casing {
    Lower,
    Sentence,
    Shouting,
    Random,
}

pub fn draw_casing(rng: &mut impl Rng) -> Casing {
    match rng.random_range(0..100) {
        0..=54 => Casing::Lower,
        55..=89 => Casing::Sentence,
        90..=93 => Casing::Shouting,
        _ => Casing::Random,
    }
}

/// `text` recased; `first` says whether it opens the command (sentence case).
pub fn recase(rng: &mut impl Rng, text: &str, casing: Casing, first: bool) -> String {
    match casing {
        Casing::Lower => text.to_lowercase(),
        Casing::Shouting => text.to_uppercase(),
        Casing::Sentence if first => {
            let lower = text.to_lowercase();
            let mut chars = lower.chars();
            match chars.next() {
                Some(c) => c.to_uppercase().chain(chars).collect(),
                None => lower,
            }
        }
        Casing::Sentence => text.to_string(),
        Casing::Random => text
            .split(' ')
            .map(|w| {
                if rng.random_bool(0.3) {
                    w.to_uppercase()
                } else {
                    w.to_lowercase()
                }
            })
            .collect::<Vec<_>>()
            .join(" "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn slips_change_a_word_but_keep_it_near() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            let s = slip(&mut rng, "pharmacy");
            assert_ne!(s, "pharmacy");
            assert!((s.len() as i64 - 8).abs() <= 1, "{s}");
        }
        assert_eq!(slip(&mut rng, "at"), "at");
    }
}
