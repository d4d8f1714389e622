//! Words said around the task rather than in it, tidied before the command is cut into
//! clauses: politeness ("could you ...", "... for me"), "right" as in "right here", and a
//! colour given by its first letter ("cube g").

use super::lexicon::{BOX_NOUNS, ROOM_NOUNS, TURN_VERBS};
use super::words::BREAK;
use crate::indoor::world::is_colour_word;

/// "could you ...", "i want you to ...", "... for me": said to be polite, and no part of
/// the task; the model never saw them.
pub(super) fn strip_politeness(words: Vec<String>) -> Vec<String> {
    const OPENINGS: [&[&str]; 8] = [
        &["could", "you"],
        &["can", "you"],
        &["would", "you"],
        &["will", "you"],
        &["i", "want", "you", "to"],
        &["i", "would", "like", "you", "to"],
        &["id", "like", "you", "to"],
        &["i", "need", "you", "to"],
    ];
    const ENDINGS: [&[&str]; 3] = [&["for", "me"], &["thanks"], &["thank", "you"]];
    let mut out: Vec<String> = Vec::with_capacity(words.len());
    let mut i = 0;
    'outer: while i < words.len() {
        let clause_start = out
            .last()
            .is_none_or(|w| w == BREAK || w == "then" || w == "and");
        if clause_start {
            for o in OPENINGS {
                if words[i..].starts_with_words(o) {
                    i += o.len();
                    continue 'outer;
                }
            }
        }
        for e in ENDINGS {
            let ends_clause = words
                .get(i + e.len())
                .is_none_or(|w| w == BREAK || w == "and" || w == "then");
            if words[i..].starts_with_words(e) && ends_clause {
                i += e.len();
                continue 'outer;
            }
        }
        out.push(words[i].clone());
        i += 1;
    }
    out
}

trait StartsWithWords {
    fn starts_with_words(&self, prefix: &[&str]) -> bool;
}

impl StartsWithWords for [String] {
    fn starts_with_words(&self, prefix: &[&str]) -> bool {
        self.len() >= prefix.len() && self.iter().zip(prefix).all(|(a, b)| a == b)
    }
}

/// "cube g", "the r box": a colour's first letter next to a box or room word is the colour.
pub(super) fn expand_colour_letters(words: &mut [String]) {
    let noun = |w: Option<&String>| {
        w.is_some_and(|w| BOX_NOUNS.contains(&w.as_str()) || ROOM_NOUNS.contains(&w.as_str()))
    };
    for i in 0..words.len() {
        let colour = match words[i].as_str() {
            "r" => "red",
            "g" => "green",
            "b" => "blue",
            _ => continue,
        };
        let next_to_noun =
            noun(i.checked_sub(1).and_then(|j| words.get(j))) || noun(words.get(i + 1));
        if next_to_noun {
            words[i] = colour.to_string();
        }
    }
}

/// "the blue block": a block right after a colour is a box ("3 blocks" stays a count).
pub(super) fn coloured_block_is_a_box(words: &mut [String]) {
    for i in 1..words.len() {
        if matches!(words[i].as_str(), "block" | "blocks") && is_colour_word(&words[i - 1]) {
            words[i] = if words[i] == "block" { "box" } else { "boxes" }.to_string();
        }
    }
}

/// Verbs after which "right" is the way to go or turn ("go right now" is a move).
const MOVE_VERBS: &[&str] = &[
    "go", "fly", "move", "head", "shift", "strafe", "step", "veer", "drift", "slide", "steer",
];

/// "right here", "right now", "right away", "right there": "right" only stresses the word
/// after it, and names no direction, unless a verb of moving or turning comes just before.
pub(super) fn drop_emphatic_right(words: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(words.len());
    for (i, w) in words.iter().enumerate() {
        let emphatic = w == "right"
            && words
                .get(i + 1)
                .is_some_and(|n| matches!(n.as_str(), "here" | "there" | "now" | "away"))
            && out.last().is_none_or(|p| {
                !MOVE_VERBS.contains(&p.as_str()) && !TURN_VERBS.contains(&p.as_str())
            });
        if !emphatic {
            out.push(w.clone());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::command::words::split_words;

    fn tidy(text: &str) -> String {
        let mut words = split_words(text);
        expand_colour_letters(&mut words);
        coloured_block_is_a_box(&mut words);
        drop_emphatic_right(strip_politeness(words)).join(" ")
    }

    #[test]
    fn politeness_and_emphasis_go_directions_stay() {
        assert_eq!(
            tidy("could you take a photo right here"),
            "take a photo here"
        );
        assert_eq!(tidy("land right now please"), "land now please");
        assert_eq!(tidy("stop right there"), "stop there");
        assert_eq!(tidy("turn right now"), "turn right now");
        assert_eq!(tidy("go right now"), "go right now");
        assert_eq!(tidy("fly right 2 cells for me"), "fly right 2 cells");
        assert_eq!(tidy("photograph cube g"), "photograph cube green");
        assert_eq!(tidy("fly above the blue block"), "fly above the blue box");
        assert_eq!(tidy("fly 3 blocks left"), "fly 3 blocks left");
    }
}
