//! The basic flight verbs, read by rule: take off, land, hover or wait N seconds, turn left
//! or right (by a number of degrees; 90 when none is given), come back to the start, stop.
//! The drone corpus has none of them, so the model cannot; a clause about a room, a box or a
//! move of some cells is left to the model.

use super::lexicon::{
    turn_of, FILLERS, HOME_WORDS, HOVER_VERBS, RETURN_VERBS, STOP_WORDS, TURN_VERBS,
};
use super::numbers::{Quantity, Unit};
use super::step::{Step, Turn};
use crate::indoor::world::is_colour_word;

/// A hover with no duration given lasts this long.
pub const DEFAULT_HOVER_S: f64 = 5.0;
/// A turn with no angle given is a quarter turn.
pub const DEFAULT_TURN_DEG: f64 = 90.0;

/// What the flight-verb rules made of a clause.
#[derive(Debug, Clone, PartialEq)]
pub enum VerbReading {
    Step(Step),
    /// "stop at the entryway", "stop after 2 squares": qualifies the move before it and adds
    /// no step.
    Qualifier,
}

fn has(words: &[String], w: &str) -> bool {
    words.iter().any(|x| x == w)
}

fn pair(words: &[String], a: &str, b: &str) -> bool {
    words.windows(2).any(|p| p[0] == a && p[1] == b)
}

/// Whether every word outside `skip` is a filler: nothing but the verb was said.
fn only_fillers(words: &[String], skip: &[&str]) -> bool {
    words
        .iter()
        .all(|w| skip.contains(&w.as_str()) || FILLERS.contains(&w.as_str()))
}

fn names_a_place(words: &[String]) -> bool {
    words.iter().any(|w| is_colour_word(w))
}

/// "set down", "set it down", "put her down": a landing, said with a verb that alone means
/// nothing to the drone ("go down" is a move, so only these verbs count).
fn sets_down(words: &[String]) -> bool {
    words.iter().enumerate().any(|(i, w)| {
        matches!(w.as_str(), "set" | "put" | "settle")
            && (is_at(words, i + 1, "down")
                || matches!(
                    words.get(i + 1).map(String::as_str),
                    Some("it" | "her" | "yourself")
                ) && is_at(words, i + 2, "down"))
    })
}

fn is_at(words: &[String], i: usize, w: &str) -> bool {
    words.get(i).is_some_and(|x| x == w)
}

/// Reads a clause as a flight verb, if it is one.
pub fn read_flight_verb(words: &[String], quantities: &[Quantity]) -> Option<VerbReading> {
    let first = words.first()?.as_str();
    let place = names_a_place(words);
    let moves = quantities
        .iter()
        .any(|q| matches!(q.unit, Some(Unit::Cells | Unit::Metres | Unit::Times)));

    if has(words, "takeoff")
        || has(words, "liftoff")
        || pair(words, "take", "off")
        || pair(words, "lift", "off")
        || pair(words, "taking", "off")
        || (has(words, "airborne") && !place)
        || (first == "launch" && !place)
    {
        return Some(VerbReading::Step(Step::TakeOff));
    }
    if (has(words, "land")
        || has(words, "touchdown")
        || pair(words, "touch", "down")
        || sets_down(words))
        && !place
        || (has(words, "landing")
            && only_fillers(words, &["landing", "make", "a", "begin", "start"]))
    {
        return Some(VerbReading::Step(Step::Land));
    }

    let turn_verb = words.iter().any(|w| TURN_VERBS.contains(&w.as_str()));
    if turn_verb && !place && !moves {
        let degrees = quantities
            .iter()
            .find(|q| matches!(q.unit, Some(Unit::Degrees) | None))
            .map(|q| q.value);
        let around = has(words, "around") || pair(words, "half", "turn") || has(words, "about");
        let turn = words.iter().find_map(|w| turn_of(w));
        match (turn, degrees) {
            (Some(turn), d) => {
                let degrees = d.unwrap_or(if around { 180.0 } else { DEFAULT_TURN_DEG });
                return Some(VerbReading::Step(Step::Yaw { turn, degrees }));
            }
            (None, Some(degrees)) => {
                return Some(VerbReading::Step(Step::Yaw {
                    turn: Turn::Right,
                    degrees,
                }))
            }
            (None, None) if around => {
                return Some(VerbReading::Step(Step::Yaw {
                    turn: Turn::Right,
                    degrees: 180.0,
                }))
            }
            _ => {}
        }
    }

    let seconds = quantities
        .iter()
        .find(|q| q.unit == Some(Unit::Seconds))
        .map(|q| q.value);
    let hover_verb = words.iter().any(|w| HOVER_VERBS.contains(&w.as_str()));
    if hover_verb && !place && !moves {
        let bare = quantities
            .iter()
            .find(|q| q.unit.is_none())
            .map(|q| q.value);
        let direction = words
            .iter()
            .any(|w| super::lexicon::direction_of(w).is_some() && w != "down" && w != "up");
        if let Some(s) = seconds.or(bare.filter(|_| !direction)) {
            return Some(VerbReading::Step(Step::Hover { seconds: s }));
        }
        let quantity_words: Vec<&str> = quantities
            .iter()
            .flat_map(|q| words[q.start..q.end].iter().map(String::as_str))
            .collect();
        let mut skip: Vec<&str> = HOVER_VERBS.to_vec();
        skip.extend(quantity_words);
        if only_fillers(words, &skip) {
            return Some(VerbReading::Step(Step::Hover {
                seconds: DEFAULT_HOVER_S,
            }));
        }
    }
    if seconds.is_some() && !place && !moves {
        return Some(VerbReading::Step(Step::Hover {
            seconds: seconds.unwrap_or(DEFAULT_HOVER_S),
        }));
    }

    let home = words.iter().any(|w| HOME_WORDS.contains(&w.as_str()));
    let return_verb = words.iter().any(|w| RETURN_VERBS.contains(&w.as_str()));
    let come_back = pair(words, "come", "back") || pair(words, "coming", "back");
    let back_home = has(words, "back") && home;
    if !place && quantities.is_empty() {
        let skip = [
            "return",
            "returning",
            "come",
            "coming",
            "back",
            "go",
            "fly",
            "head",
            "get",
            "to",
            "where",
            "we",
            "you",
            "it",
            "i",
            "from",
            "point",
            "position",
            "spot",
            "location",
            "place",
            "started",
            "began",
            "took",
            "off",
            "cell",
            "your",
            "our",
            "the",
        ];
        let mut skip: Vec<&str> = skip.to_vec();
        skip.extend(HOME_WORDS);
        // "go home", "back to the start", "return": nothing said but the way back.
        if (return_verb || come_back || back_home || home) && only_fillers(words, &skip) {
            return Some(VerbReading::Step(Step::Return));
        }
    }

    if STOP_WORDS.contains(&first) {
        let rest = &words[1..];
        if only_fillers(
            rest,
            &["stop", "halt", "moving", "flying", "motion", "completely"],
        ) {
            return Some(VerbReading::Step(Step::Stop));
        }
        if rest.first().is_some_and(|w| {
            matches!(
                w.as_str(),
                "at" | "on" | "after" | "when" | "in" | "before" | "once" | "by" | "near" | "over"
            )
        }) {
            return Some(VerbReading::Qualifier);
        }
    }
    if words
        .iter()
        .all(|w| STOP_WORDS.contains(&w.as_str()) || FILLERS.contains(&w.as_str()))
        && words.iter().any(|w| STOP_WORDS.contains(&w.as_str()))
    {
        return Some(VerbReading::Step(Step::Stop));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::command::numbers::find_quantities;
    use crate::indoor::command::words::split_words;

    fn read(text: &str) -> Option<String> {
        let w = split_words(text);
        let q = find_quantities(&w);
        read_flight_verb(&w, &q).map(|r| match r {
            VerbReading::Step(s) => s.to_string(),
            VerbReading::Qualifier => "qualifier".into(),
        })
    }

    #[test]
    fn each_flight_verb_in_a_few_words() {
        let cases = [
            ("take off", "takeoff"),
            ("lift off now", "takeoff"),
            ("land", "land"),
            ("please land the drone", "land"),
            ("touch down", "land"),
            ("set down", "land"),
            ("set it down gently", "land"),
            ("put her down", "land"),
            ("hover for 5 seconds", "hover 5"),
            ("wait three seconds", "hover 3"),
            ("hover for half a minute", "hover 30"),
            ("turn left", "yaw left 90"),
            ("rotate right 45 degrees", "yaw right 45"),
            ("yaw 30 degrees to the left", "yaw left 30"),
            ("turn around", "yaw right 180"),
            ("return to start", "return"),
            ("come back", "return"),
            ("go back home", "return"),
            ("go home", "return"),
            ("fly back to where you took off", "return"),
            ("fly to the start", "return"),
            ("start by taking off", "takeoff"),
            ("return to where you started", "return"),
            ("stop", "stop"),
            ("stop right there", "stop"),
            ("stop at the entryway", "qualifier"),
        ];
        for (text, want) in cases {
            assert_eq!(read(text).as_deref(), Some(want), "{text}");
        }
    }

    #[test]
    fn clauses_about_rooms_boxes_and_moves_are_left_to_the_model() {
        for text in [
            "turn right five grids",
            "return to the red room",
            "come back to the red room",
            "hover over the blue box",
            "go back 2 cells",
            "fly forward 3",
            "take a photo",
        ] {
            assert_eq!(read(text), None, "{text}");
        }
    }
}
