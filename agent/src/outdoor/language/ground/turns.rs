//! A landmark said only to say where to turn or which way to fly along ("take a left at
//! rua escura", "keep going up rua das flores"): no place of the task.

use crate::outdoor::language::translate::minilm::Reading;

/// Verbs of a turn ("take a left at", "bear right at", "go left at").
const TURN_VERBS: [&str; 11] = [
    "turn", "take", "make", "hang", "bear", "go", "veer", "swing", "hook", "keep", "head",
];
/// Words between a turn's verb and its direction ("take the second right", "make a sharp
/// left", "make a u turn").
const TURN_MODIFIERS: [&str; 11] = [
    "a", "the", "sharp", "hard", "slight", "quick", "first", "second", "third", "next", "u",
];
const TURN_DIRECTIONS: [&str; 4] = ["left", "right", "around", "turn"];
/// What joins a turn to the landmark it is made at ("turn right at", "take the second
/// right after", "turn left when you get to").
const TURN_PLACES: [&[&str]; 12] = [
    &["at"],
    &["on"],
    &["onto"],
    &["after"],
    &["by"],
    &["when", "you", "get", "to"],
    &["when", "you", "reach"],
    &["when", "you", "see"],
    &["once", "you", "reach"],
    &["once", "you", "get", "to"],
    &["once", "you", "see"],
    &["as", "you", "reach"],
];
/// Moves along a way ("fly down", "keep going up", "head west on"): the landmark after
/// them is the way flown, not a place to visit.
const ALONG_MOVES: [&[&str]; 16] = [
    &["fly", "down"],
    &["fly", "up"],
    &["fly", "along"],
    &["go", "down"],
    &["go", "up"],
    &["go", "along"],
    &["go", "straight", "up"],
    &["go", "straight", "down"],
    &["head", "down"],
    &["head", "up"],
    &["head", "along"],
    &["keep", "going", "up"],
    &["keep", "going", "down"],
    &["keep", "going", "along"],
    &["continue", "along"],
    &["follow"],
];
const COMPASS: [&str; 4] = ["north", "south", "east", "west"];

/// Whether one of the reading's expressions names a landmark only to say where to turn or
/// which way to fly along ("take a left at rua escura", "turn left when you get to escadas
/// da sé", "at the bank turn right", "keep going up rua das flores", "head west on
/// praça da liberdade"): such a landmark is no place of the task.
pub(super) fn turns_at(tokens: &[String], reading: &Reading) -> bool {
    !turned_at(tokens, reading).is_empty()
}

/// The spans of the expressions named only to turn at or fly along (`turns_at`).
pub(super) fn turned_at(tokens: &[String], reading: &Reading) -> Vec<(usize, usize)> {
    let t: Vec<&str> = tokens.iter().map(String::as_str).collect();
    reading
        .spans
        .iter()
        .copied()
        .filter(|&(start, end)| turn_before(&t[..start]) || turn_after(&t[..start], &t[end..]))
        .collect()
}

/// Whether `before` ends in a turn made at the words after it, or a move along them (an
/// article may stand last).
fn turn_before(before: &[&str]) -> bool {
    let before = match before.split_last() {
        Some((last, rest)) if ["the", "a"].contains(last) => rest,
        _ => before,
    };
    // "turn at the françois blanc plaque", "make a turn at x": a turn without its way.
    let turn = TURN_PLACES.iter().any(|place| {
        before
            .strip_suffix(*place)
            .is_some_and(|b| ends_in_turn(b) || b.last() == Some(&"turn"))
    });
    let along = ALONG_MOVES.iter().any(|m| before.ends_with(m))
        || COMPASS.iter().any(|c| {
            before.ends_with(&[c, "on"])
                || before.ends_with(&[c, "along"])
                || before.ends_with(&[c, "down"])
        });
    turn || along
}

/// "at the bank turn right": the landmark after "at", and a turn right after it.
fn turn_after(before: &[&str], after: &[&str]) -> bool {
    let at = match before.split_last() {
        Some((last, rest)) if ["the", "a"].contains(last) => rest.last(),
        other => other.map(|(last, _)| last),
    };
    at == Some(&"at")
        && after.first().is_some_and(|verb| TURN_VERBS.contains(verb))
        && (1..=after.len().min(4)).any(|n| ends_in_turn(&after[..n]))
}

/// Whether `words` end in a turn: a direction with a turn's verb before it, over at most
/// three modifiers ("take the second right", "turn left", "make a u turn").
fn ends_in_turn(words: &[&str]) -> bool {
    let Some((direction, rest)) = words.split_last() else {
        return false;
    };
    if !TURN_DIRECTIONS.contains(direction) || (*direction == "turn" && rest.last() != Some(&"u")) {
        return false;
    }
    let modifiers = rest
        .iter()
        .rev()
        .take_while(|w| TURN_MODIFIERS.contains(w))
        .take(3)
        .count();
    rest.len() > modifiers && TURN_VERBS.contains(&rest[rest.len() - 1 - modifiers])
}
