//! Splits a command into the clauses it chains, in the order they are to be done: at
//! punctuation, at "then", "after that", "followed by", "finally", at "and" when a new
//! action follows (or when both sides name a colour), and reordered for "X after Y" and
//! "before Y, X". A clause with no verb of its own ("... and then the red room") borrows the
//! verb phrase of the clause before it.

use super::lexicon::{direction_of, CLAUSE_VERBS, HOVER_VERBS, OPENERS, STOP_WORDS, TURN_VERBS};
use super::words::BREAK;
use crate::indoor::world::is_colour_word;

type Words = Vec<String>;

fn is(words: &[String], i: usize, w: &str) -> bool {
    words.get(i).is_some_and(|x| x == w)
}

/// "after that", "after which", "after this": in order, unlike "after Y".
fn after_is_connective(words: &[String], i: usize) -> bool {
    is(words, i, "after")
        && (is(words, i + 1, "that")
            || is(words, i + 1, "which")
            || is(words, i + 1, "this")
            || is(words, i + 1, "it")
            || i + 1 == words.len())
}

/// Cuts at punctuation and at the connectives that always start a new clause.
fn segments(words: &[String]) -> Vec<Words> {
    let mut out = vec![Vec::new()];
    let mut i = 0;
    while i < words.len() {
        let w = words[i].as_str();
        let cut = match w {
            _ if w == BREAK => 1,
            "then" | "afterwards" | "afterward" | "finally" | "lastly" | "later" => 1,
            "after" if after_is_connective(words, i) => 2,
            "followed" if is(words, i + 1, "by") => 2,
            // "the next room" is a place; "next, go..." is a connective.
            "next" if i == 0 || !is(words, i - 1, "the") => 1,
            "right" if after_is_connective(words, i + 1) => 3,
            _ => 0,
        };
        if cut == 0 {
            out.last_mut().expect("never empty").push(words[i].clone());
            i += 1;
        } else {
            out.push(Vec::new());
            i += cut;
        }
    }
    out.into_iter().filter(|s| !s.is_empty()).collect()
}

fn has_colour(words: &[String]) -> bool {
    words.iter().any(|w| is_colour_word(w))
}

/// Whether a clause names an action itself (rather than only a place or an amount).
pub fn has_verb(words: &[String]) -> bool {
    words.iter().any(|w| {
        let w = w.as_str();
        CLAUSE_VERBS.contains(&w)
            || HOVER_VERBS.contains(&w)
            || STOP_WORDS.contains(&w)
            || TURN_VERBS.contains(&w)
            || direction_of(w).is_some()
            || matches!(w, "land" | "takeoff" | "liftoff")
    })
}

/// Splits at "and" where a new action follows, or where both sides name a colour ("the red
/// box and the blue box").
fn split_and(clause: Words) -> Vec<Words> {
    let mut out: Vec<Words> = vec![Vec::new()];
    for (i, w) in clause.iter().enumerate() {
        if w == "and" && i > 0 {
            let current = out.last().expect("never empty");
            let rest = &clause[i + 1..];
            let verb_follows = rest.first().is_some_and(|n| {
                CLAUSE_VERBS.contains(&n.as_str())
                    || HOVER_VERBS.contains(&n.as_str())
                    || STOP_WORDS.contains(&n.as_str())
                    || TURN_VERBS.contains(&n.as_str())
            });
            // "fly forward 2 and left 3": a second direction after a move is a second move.
            let has_direction = |w: &[String]| w.iter().any(|x| direction_of(x).is_some());
            let direction_follows =
                rest.first().is_some_and(|n| direction_of(n).is_some()) && has_direction(current);
            if verb_follows || direction_follows || (has_colour(current) && has_colour(rest)) {
                out.push(Vec::new());
                continue;
            }
        }
        out.last_mut().expect("never empty").push(w.clone());
    }
    out.into_iter().filter(|s| !s.is_empty()).collect()
}

/// Orders the segments for "before" and "after": "X after Y" and "after Y, X" are Y then X;
/// "X before Y" and "before Y, X" are X then Y.
fn order(segments: Vec<Words>) -> Vec<Words> {
    let mut out = Vec::new();
    let mut deferred: Option<Words> = None;
    for seg in segments {
        let mut pushed = Vec::new();
        if seg[0] == "before" {
            // Done after the next segment.
            if let Some(d) = deferred.take() {
                out.push(d);
            }
            deferred = Some(seg[1..].to_vec());
            continue;
        }
        let body = if seg[0] == "after" && !after_is_connective(&seg, 0) {
            seg[1..].to_vec()
        } else {
            seg
        };
        match body
            .iter()
            .skip(1)
            .position(|w| w == "before" || w == "after")
        {
            Some(p) => {
                let k = p + 1;
                let (head, tail) = (body[..k].to_vec(), body[k + 1..].to_vec());
                if body[k] == "before" {
                    pushed.extend([head, tail]);
                } else {
                    pushed.extend([tail, head]);
                }
            }
            None => pushed.push(body),
        }
        out.extend(pushed);
        if let Some(d) = deferred.take() {
            out.push(d);
        }
    }
    out.extend(deferred);
    out
}

fn strip_openers(mut clause: Words) -> Words {
    while clause
        .first()
        .is_some_and(|w| OPENERS.contains(&w.as_str()))
        && clause.len() > 1
    {
        // "first" and its kin open a clause; "stop" after "then" is the clause itself.
        clause.remove(0);
    }
    // "go to the green room and, then ...": a connective left at the end belongs to neither.
    while clause.len() > 1 && clause.last().is_some_and(|w| w == "and" || w == "then") {
        clause.pop();
    }
    clause
}

/// The clauses of a command, in the order to do them.
pub fn split_clauses(words: &[String]) -> Vec<Words> {
    let ordered = order(segments(words));
    let mut clauses: Vec<Words> = Vec::new();
    for seg in ordered {
        for clause in split_and(seg) {
            let clause = strip_openers(clause);
            if clause.len() == 1 && OPENERS.contains(&clause[0].as_str()) {
                continue;
            }
            // "fly up, 2 cells", "go to the blue room, please": a fragment with neither a
            // verb nor a colour finishes the clause before it.
            if !has_verb(&clause) && !has_colour(&clause) {
                if let Some(prev) = clauses.last_mut() {
                    prev.extend(clause);
                    continue;
                }
            }
            let clause = match clauses.last() {
                Some(prev) if !has_verb(&clause) && has_colour(&clause) => {
                    borrow_verb(prev, clause)
                }
                _ => clause,
            };
            clauses.push(clause);
        }
    }
    clauses
}

/// "go to the green room and then the red room": the second clause is "go to" + "the red
/// room" — the words of the clause before up to its first colour, without a trailing article.
fn borrow_verb(prev: &[String], clause: Words) -> Words {
    let Some(colour_at) = prev.iter().position(|w| is_colour_word(w)) else {
        return clause;
    };
    let mut prefix: Words = prev[..colour_at].to_vec();
    while prefix.last().is_some_and(|w| w == "the" || w == "a") {
        prefix.pop();
    }
    if !has_verb(&prefix) {
        return clause;
    }
    prefix.extend(clause);
    prefix
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::command::words::split_words;

    fn clauses(text: &str) -> Vec<String> {
        split_clauses(&split_words(text))
            .into_iter()
            .map(|c| c.join(" "))
            .collect()
    }

    #[test]
    fn chains_split_at_punctuation_connectives_and_verbs() {
        assert_eq!(
            clauses(
                "Take a photo of the red box, then go to the blue room and photograph the green \
                 box, and come back to the red room"
            ),
            [
                "take a photo of the red box",
                "go to the blue room",
                "photograph the green box",
                "come back to the red room"
            ]
        );
        assert_eq!(
            clauses("go to the green room and then the red room"),
            ["go to the green room", "go to the red room"]
        );
        assert_eq!(clauses("fly up, 2 cells"), ["fly up 2 cells"]);
        assert_eq!(
            clauses("fly forward 2 and left 3"),
            ["fly forward 2", "left 3"]
        );
        assert_eq!(
            clauses("fly up one and a half metres and land"),
            ["fly up one and a half metres", "land"]
        );
    }

    #[test]
    fn before_and_after_put_the_clauses_in_order() {
        assert_eq!(
            clauses("go to the green room after you photograph the red box"),
            ["you photograph the red box", "go to the green room"]
        );
        assert_eq!(
            clauses("before going to the blue room, take a photo of the red box"),
            ["take a photo of the red box", "going to the blue room"]
        );
        assert_eq!(
            clauses("take a picture of the red box before going to the blue room"),
            ["take a picture of the red box", "going to the blue room"]
        );
        assert_eq!(clauses("land after that take off"), ["land", "take off"]);
    }
}
