//! The words the front end itself reads, beside the model's vocabulary: verbs that start a
//! clause, direction words, what names a room or a box, and the flight verbs.

use super::step::{Direction, Turn};

/// Words that begin a new action: "and" before one of these starts a new clause.
pub const CLAUSE_VERBS: &[&str] = &[
    "go",
    "fly",
    "move",
    "head",
    "take",
    "photograph",
    "snap",
    "capture",
    "shoot",
    "turn",
    "rotate",
    "yaw",
    "spin",
    "pivot",
    "land",
    "hover",
    "wait",
    "pause",
    "hold",
    "stay",
    "remain",
    "return",
    "come",
    "stop",
    "halt",
    "freeze",
    "ascend",
    "descend",
    "rise",
    "climb",
    "drop",
    "lower",
    "raise",
    "proceed",
    "travel",
    "navigate",
    "enter",
    "visit",
    "get",
    "lift",
    "launch",
    "touch",
    "reach",
    "continue",
    "leave",
    "exit",
    "grab",
    "find",
    "elevate",
    "shift",
    "strafe",
    "make",
    "going",
    "flying",
    "moving",
    "taking",
    "heading",
    "then",
    "photographing",
    "snapping",
    "capturing",
    "returning",
    "coming",
    "landing",
    "hovering",
    "waiting",
    "turning",
    "rotating",
    "circle",
    "end",
    "finish",
    "picture",
    "photo",
    "set",
    "settle",
];

/// Direction words and the move they name.
pub const DIRECTION_WORDS: &[(&str, Direction)] = &[
    ("forward", Direction::Forward),
    ("forwards", Direction::Forward),
    ("ahead", Direction::Forward),
    ("north", Direction::Forward),
    ("back", Direction::Back),
    ("backward", Direction::Back),
    ("backwards", Direction::Back),
    ("south", Direction::Back),
    ("reverse", Direction::Back),
    ("left", Direction::Left),
    ("leftward", Direction::Left),
    ("west", Direction::Left),
    ("right", Direction::Right),
    ("rightward", Direction::Right),
    ("east", Direction::Right),
    ("up", Direction::Up),
    ("upward", Direction::Up),
    ("upwards", Direction::Up),
    ("ascend", Direction::Up),
    ("rise", Direction::Up),
    ("climb", Direction::Up),
    ("higher", Direction::Up),
    ("raise", Direction::Up),
    ("elevate", Direction::Up),
    ("down", Direction::Down),
    ("downward", Direction::Down),
    ("downwards", Direction::Down),
    ("descend", Direction::Down),
    ("lower", Direction::Down),
    ("drop", Direction::Down),
];

pub fn direction_of(word: &str) -> Option<Direction> {
    DIRECTION_WORDS
        .iter()
        .find(|(w, _)| *w == word)
        .map(|(_, d)| *d)
}

/// The directions a clause names, in order. The "back" of "come back down" or "go back up"
/// belongs to the verb (come back, return) when another direction follows it: the move is
/// the other one.
pub fn named_directions(words: &[String]) -> Vec<Direction> {
    words
        .iter()
        .enumerate()
        .filter(|&(i, w)| {
            let phrasal_back = w == "back"
                && i.checked_sub(1).is_some_and(|j| {
                    matches!(
                        words[j].as_str(),
                        "come" | "coming" | "go" | "going" | "get"
                    )
                })
                && words
                    .get(i + 1)
                    .is_some_and(|n| direction_of(n).is_some_and(|d| d != Direction::Back));
            !phrasal_back
        })
        .filter_map(|(_, w)| direction_of(w))
        .collect()
}

pub const ROOM_NOUNS: &[&str] = &["room", "rooms", "area", "zone"];
pub const BOX_NOUNS: &[&str] = &[
    "box", "boxes", "cube", "cubes", "crate", "object", "package",
];
/// Words that ask for a photo.
pub const PHOTO_WORDS: &[&str] = &[
    "photo",
    "photograph",
    "picture",
    "pic",
    "snapshot",
    "image",
    "shot",
    "snap",
    "capture",
];

/// Verbs of a turn on the spot.
pub const TURN_VERBS: &[&str] = &["turn", "rotate", "yaw", "spin", "pivot", "face"];
pub fn turn_of(word: &str) -> Option<Turn> {
    match word {
        "left" | "anticlockwise" | "counterclockwise" | "leftward" => Some(Turn::Left),
        "right" | "clockwise" | "rightward" => Some(Turn::Right),
        _ => None,
    }
}

/// Verbs of staying in place for a while.
pub const HOVER_VERBS: &[&str] = &[
    "hover", "wait", "hold", "pause", "stay", "remain", "hang", "loiter", "idle", "linger",
    "float", "hovering", "waiting",
];
/// Verbs of coming back to where the command started.
pub const RETURN_VERBS: &[&str] = &["return", "returning"];
/// Words that name the start ("go back home", "back to the start").
pub const HOME_WORDS: &[&str] = &[
    "home",
    "start",
    "starting",
    "beginning",
    "origin",
    "base",
    "began",
    "started",
    "launch",
    "takeoff",
    "initial",
    "original",
    "took",
    "launched",
];
pub const STOP_WORDS: &[&str] = &["stop", "halt", "freeze", "abort", "cancel"];

/// Words that carry nothing once the verb is known ("stop right there", "land now please").
pub const FILLERS: &[&str] = &[
    "please",
    "now",
    "there",
    "here",
    "right",
    "immediately",
    "the",
    "drone",
    "and",
    "then",
    "a",
    "an",
    "just",
    "it",
    "you",
    "yourself",
    "for",
    "moment",
    "bit",
    "little",
    "while",
    "again",
    "ok",
    "okay",
    "in",
    "place",
    "position",
    "your",
    "at",
    "where",
    "are",
    "all",
    "everything",
    "moving",
    "flying",
    "safely",
    "quickly",
    "slowly",
    "gently",
    "down",
    "on",
    "spot",
    "same",
    "still",
    "where",
    "current",
    "location",
    "hey",
    "finally",
    "of",
    "me",
    "to",
    "that",
    "this",
    "is",
    "be",
    "go",
    "come",
    "back",
    "first",
    "next",
    "last",
    "lastly",
    "straight",
    "up",
    "motion",
    "air",
    "mid",
    "midair",
    "hovering",
    "ground",
    "floor",
    "copter",
    "quadcopter",
    "vehicle",
    "aircraft",
    "thanks",
    "thank",
    "once",
    // Spoken hedges ("hover for like 4 seconds", "kind of slowly"): common words a speller
    // must not read as a nearby command word ("like" is one edit from "lime").
    "like",
    "maybe",
    "kind",
    "sort",
    "um",
    "uh",
    "really",
    "actually",
    "basically",
];

/// Words that open a clause without adding to it ("first", "then", "after that").
pub const OPENERS: &[&str] = &[
    "first",
    "firstly",
    "second",
    "secondly",
    "third",
    "thirdly",
    "then",
    "and",
    "next",
    "finally",
    "lastly",
    "also",
    "afterwards",
    "later",
    "now",
    "please",
    "so",
    "ok",
    "okay",
    "after",
    "that",
    "last",
];

/// Every word the front end reads, for the spelling corrector.
pub fn all_words() -> impl Iterator<Item = &'static str> {
    CLAUSE_VERBS
        .iter()
        .chain(DIRECTION_WORDS.iter().map(|(w, _)| w))
        .chain(ROOM_NOUNS)
        .chain(BOX_NOUNS)
        .chain(PHOTO_WORDS)
        .chain(TURN_VERBS)
        .chain(HOVER_VERBS)
        .chain(RETURN_VERBS)
        .chain(HOME_WORDS)
        .chain(STOP_WORDS)
        .chain(FILLERS)
        .chain(OPENERS)
        .chain(OTHER_COLOUR_WORDS)
        .chain(&[
            "off",
            "takeoff",
            "liftoff",
            "airborne",
            "touchdown",
            "around",
            "clockwise",
            "anticlockwise",
            "counterclockwise",
            "counter",
            "degrees",
            "before",
            "after",
            "followed",
            "by",
            "more",
            "extra",
            "quarter",
            "full",
            "circle",
            "which",
            "over",
            "put",
            "her",
        ])
        .copied()
}

/// Colour words beyond the palette and the unpaintable ones: no world has them, so a command
/// naming one is about something absent (rather than a misspelling of a nearby word).
pub const OTHER_COLOUR_WORDS: &[&str] = &[
    "magenta",
    "gold",
    "golden",
    "silver",
    "beige",
    "teal",
    "turquoise",
    "indigo",
    "maroon",
    "navy",
    "lime",
    "crimson",
    "amber",
    "lavender",
    "olive",
    "tan",
    "ivory",
    "scarlet",
    "aqua",
    "fuchsia",
    "bronze",
    "copper",
    "khaki",
    "lilac",
    "mauve",
    "peach",
    "rose",
    "ruby",
    "emerald",
    "sapphire",
    "cream",
    "charcoal",
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::command::words::split_words;

    #[test]
    fn the_back_of_come_back_down_is_the_verb_s() {
        let dirs = |t: &str| named_directions(&split_words(t));
        assert_eq!(dirs("come back down 1 level"), [Direction::Down]);
        assert_eq!(dirs("go back up"), [Direction::Up]);
        assert_eq!(dirs("go back 2 cells"), [Direction::Back]);
        assert_eq!(
            dirs("fly back and down"),
            [Direction::Back, Direction::Down]
        );
    }
}
