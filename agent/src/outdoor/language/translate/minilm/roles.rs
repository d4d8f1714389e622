//! Choosing the expressions' roles: what the words around a place say of its turn among the
//! visits ("before x", "x last", "go around x"), and the best joint roles that form one order.

use super::features::ARTICLES;
use super::spans::{joined, uncut, MAX_EXPRESSIONS};
use crate::outdoor::language::translate::structure::Role;
use crate::text::Break;

/// The best joint roles for the distinct expressions: visits ranked 0..k without gaps, at
/// least one visit. Returns the roles and their summed log-probability.
pub fn assign_roles(log_probs: &[Vec<f32>]) -> Option<(Vec<Role>, f32)> {
    assign_roles_with(log_probs, &vec![Order::Free; log_probs.len()])
}

/// What the words before a place say of its turn among the visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    Free,
    /// "before x": another place is visited before x.
    NotFirst,
    /// "after x": another place is visited after x.
    NotLast,
}

/// What breaking an `Order` costs a reading, in nats of the role head: the head weighs the
/// words near each place and sometimes reads "before harkness house go to diman house" in
/// the words' order.
const ORDER_COST: f32 = 10.0;

/// Words right before a place (an article between aside) that say another place is visited
/// before it: "before the concert pavilion, check out the lighthouse", "stop at the 7-eleven
/// on your way to subway", "the last stop is faunce house", "and finally the bank".
const SAID_LATER: [&[&str]; 35] = [
    &["before"],
    &["before", "going", "to"],
    &["before", "heading", "to"],
    &["before", "flying", "to"],
    &["before", "visiting"],
    &["before", "stopping", "at"],
    &["before", "checking", "out"],
    &["before", "arriving", "at"],
    &["before", "landing", "at"],
    &["before", "ending", "up", "at"],
    &["before", "you", "go", "to"],
    &["before", "you", "head", "to"],
    &["before", "you", "fly", "to"],
    &["before", "you", "visit"],
    &["before", "you", "stop", "at"],
    &["before", "you", "check", "out"],
    &["before", "you", "get", "to"],
    &["before", "you", "reach"],
    &["before", "you", "arrive", "at"],
    &["before", "you", "land", "at"],
    &["before", "you", "end", "up", "at"],
    &["on", "the", "way", "to"],
    &["on", "your", "way", "to"],
    &["on", "my", "way", "to"],
    &["on", "our", "way", "to"],
    &["end", "at"],
    &["end", "with"],
    &["finish", "at"],
    &["finish", "with"],
    &["finally"],
    &["lastly"],
    &["last", "stop", "is"],
    &["final", "stop", "is"],
    &["final", "destination", "is"],
    &["last", "place", "is"],
];

/// Words right before a place that say another place is visited after it: "go to the cafe
/// after the museum", "after you check out the urban environmental lab, go to the john hay",
/// "leave from the fernol and go to correio azul". ("end up at" is not among the later
/// ones: "end up at the bar and after the gnr post" goes to the bar first.)
const SAID_EARLIER: [&[&str]; 38] = [
    &["after"],
    &["after", "visiting"],
    &["after", "seeing"],
    &["after", "stopping", "at"],
    &["after", "stopping", "by"],
    &["after", "going", "to"],
    &["after", "flying", "to"],
    &["after", "getting", "to"],
    &["after", "reaching"],
    &["after", "arriving", "at"],
    &["after", "landing", "at"],
    &["after", "checking", "out"],
    &["after", "leaving"],
    &["after", "you", "visit"],
    &["after", "you", "see"],
    &["after", "you", "check", "out"],
    &["after", "you", "go", "to"],
    &["after", "you", "fly", "to"],
    &["after", "you", "get", "to"],
    &["after", "you", "reach"],
    &["after", "you", "arrive", "at"],
    &["after", "you", "stop", "at"],
    &["after", "you", "leave"],
    &["after", "you", "have", "been", "to"],
    &["once", "you", "have", "been", "to"],
    &["once", "you", "are", "done", "at"],
    &["when", "you", "are", "done", "at"],
    &["start", "at"],
    &["start", "from"],
    &["start", "with"],
    &["starting", "at"],
    &["starting", "from"],
    &["begin", "at"],
    &["begin", "with"],
    &["leave", "from"],
    &["depart", "from"],
    &["take", "off", "from"],
    &["first", "stop", "is"],
];

/// Words right after a place that say another place is visited after it: "visit the marques
/// beforehand", "millennium is the first stop, then viela", "quiet green first", "the
/// watson institute is the first".
const FIRST_SAID_AFTER: [&[&str]; 11] = [
    &["first"],
    &["1st"],
    &["beforehand"],
    &["before", "anything", "else"],
    &["is", "first"],
    &["is", "the", "first"],
    &["is", "the", "first", "stop"],
    &["is", "your", "first", "stop"],
    &["as", "the", "first", "stop"],
    &["as", "your", "first", "stop"],
    &["to", "start", "with"],
];

/// Words right after a place that say another place is visited before it: "ri hall second",
/// "missopo last", "faunce house is the last stop", "kassar house is the second stop".
const LAST_SAID_AFTER: [&[&str]; 16] = [
    &["last"],
    &["second"],
    &["2nd"],
    &["third"],
    &["3rd"],
    &["is", "last"],
    &["is", "second"],
    &["is", "the", "last"],
    &["is", "the", "second"],
    &["at", "the", "end"],
    &["to", "finish"],
    &["is", "the", "last", "stop"],
    &["is", "your", "last", "stop"],
    &["is", "the", "final", "stop"],
    &["is", "the", "final", "destination"],
    &["is", "your", "final", "destination"],
];

/// Words that put the visit said a few words after them first: "go to b and on the way
/// stop at a", "go to b, but before that check out a", "go to b, first though get to a",
/// "the last stop is b. before it, go to a". ("a first and then b" puts b last: "first"
/// must open the clause, "but first".) A comma may follow them ("before that, a").
const EARLIER_AFTER: [&[&str]; 13] = [
    &["on", "the", "way"],
    &["along", "the", "way"],
    &["before", "that"],
    &["before", "it"],
    &["before", "then"],
    &["beforehand"],
    &["prior", "to", "that"],
    &["before", "you", "do", "that"],
    &["before", "you", "get", "there"],
    &["before", "you", "go", "there"],
    &["before", "going", "there"],
    &["but", "first"],
    &["first", "though"],
];

/// Words that put the visit said a few words after them after another: "terrazino. after
/// that, l'imperator", "go to the bank and afterwards fly over to the park".
const LATER_AFTER: [&[&str]; 5] = [
    &["after", "that"],
    &["after", "this"],
    &["afterwards"],
    &["afterward"],
    &["then"],
];

/// How many words (a verb of visiting: "stop at", "take off for") may stand between an
/// `EARLIER_AFTER` or `LATER_AFTER` phrase and the place.
const EARLIER_GAP: usize = 4;

/// The order a place's words around it give it (`SAID_LATER`, `SAID_EARLIER`,
/// `EARLIER_AFTER`, `LATER_AFTER` before it, with an article before the place and no
/// punctuation inside; `FIRST_SAID_AFTER`, `LAST_SAID_AFTER` right after it). "after you get
/// there go to x" and "go to park palace. after, la costa properties" say no place's turn. A
/// `LATER_AFTER` phrase only puts a place after another of `others` (the command's other
/// places) said before the phrase: "turn left then reach x" says no turn.
pub(super) fn order_said(
    tokens: &[String],
    breaks: &[Break],
    (start, end): (usize, usize),
    others: &[(usize, usize)],
) -> Order {
    let mut at = start;
    if at > 0 && ARTICLES.contains(&tokens[at - 1].as_str()) && joined(breaks, at) {
        at -= 1;
    }
    let said = |phrase: &[&str]| phrase_ends_at(tokens, breaks, at, phrase);
    // "end up at a and after the b": a bare "after" after "and" is "and afterwards".
    let afterwards = |phrase: &[&str]| {
        phrase == ["after"] && at >= 2 && ["and", "then"].contains(&tokens[at - 2].as_str())
    };
    // "on the way fly out to a" but not "on the way to b": a "to" only ends a longer verb.
    let said_before = |phrases: &[&[&str]], place_before: bool| {
        (0..=EARLIER_GAP.min(at)).any(|gap| {
            let verb = &tokens[at - gap..at];
            let lone_to = verb.len() == 1 && verb[0] == "to";
            // "on the way back stop at b" is after.
            let back = verb
                .first()
                .is_some_and(|w| ["back", "home"].contains(&w.as_str()));
            !lone_to
                && !back
                && !verb[..gap.saturating_sub(1)].iter().any(|w| w == "to")
                && (at - gap + 1..=at).all(|i| joined(breaks, i))
                && phrases.iter().any(|phrase| {
                    (phrase_ends_at(tokens, breaks, at - gap, phrase)
                        || phrase_then_comma(tokens, breaks, at - gap, phrase))
                        && (!place_before
                            || others.iter().any(|&(_, e)| e + phrase.len() <= at - gap))
                })
        })
    };
    let earlier_after = said_before(&EARLIER_AFTER, false);
    let after = |phrase: &[&str]| phrase_starts_at(tokens, breaks, end, phrase);
    if SAID_LATER.iter().any(|p| said(p)) || LAST_SAID_AFTER.iter().any(|p| after(p)) {
        Order::NotFirst
    } else if SAID_EARLIER.iter().any(|p| said(p) && !afterwards(p))
        || earlier_after
        || FIRST_SAID_AFTER.iter().any(|p| after(p))
    {
        Order::NotLast
    } else if said_before(&LATER_AFTER, true) {
        Order::NotFirst
    } else {
        Order::Free
    }
}

/// Whether `phrase` is said right before word `end`, with no punctuation inside it or between
/// it and that word.
fn phrase_ends_at(tokens: &[String], breaks: &[Break], end: usize, phrase: &[&str]) -> bool {
    end >= phrase.len()
        && (end - phrase.len() + 1..=end).all(|i| joined(breaks, i))
        && tokens[end - phrase.len()..end]
            .iter()
            .zip(phrase)
            .all(|(t, p)| t == p)
}

/// Whether `phrase` is said right before word `end` with a comma between them and none
/// inside it ("before that, stop at the bank").
fn phrase_then_comma(tokens: &[String], breaks: &[Break], end: usize, phrase: &[&str]) -> bool {
    end >= phrase.len()
        && breaks.get(end) == Some(&Break::Comma)
        && uncut(breaks, (end - phrase.len(), end))
        && tokens[end - phrase.len()..end]
            .iter()
            .zip(phrase)
            .all(|(t, p)| t == p)
}

/// Whether `phrase` is said from word `start` on, with no punctuation inside it or between
/// the word before and it.
fn phrase_starts_at(tokens: &[String], breaks: &[Break], start: usize, phrase: &[&str]) -> bool {
    start + phrase.len() <= tokens.len()
        && (start..start + phrase.len()).all(|i| joined(breaks, i))
        && tokens[start..start + phrase.len()]
            .iter()
            .zip(phrase)
            .all(|(t, p)| t == p)
}

/// `assign_roles` with each expression's `Order` weighed: a visit that breaks it costs
/// `ORDER_COST`.
pub fn assign_roles_with(log_probs: &[Vec<f32>], orders: &[Order]) -> Option<(Vec<Role>, f32)> {
    let n = log_probs.len();
    if n == 0 || n > MAX_EXPRESSIONS {
        return None;
    }
    let mut best: Option<(Vec<Role>, f32)> = None;
    let mut roles = vec![Role::First; n];
    for code in 0..Role::ALL.len().pow(n as u32) {
        let mut c = code;
        for r in roles.iter_mut() {
            *r = Role::ALL[c % Role::ALL.len()];
            c /= Role::ALL.len();
        }
        let mut ranks: Vec<usize> = roles.iter().filter_map(|r| r.rank()).collect();
        ranks.sort();
        if ranks.is_empty() || ranks.iter().enumerate().any(|(i, &r)| i != r) {
            continue;
        }
        let last = ranks.last().copied();
        let broken = roles
            .iter()
            .zip(orders)
            .filter(|(r, o)| match (r.rank(), o) {
                (Some(k), Order::NotFirst) => k == 0,
                (Some(k), Order::NotLast) => Some(k) == last,
                _ => false,
            })
            .count();
        let score: f32 = roles
            .iter()
            .zip(log_probs)
            .map(|(r, lp)| lp[r.index()])
            .sum::<f32>()
            - ORDER_COST * broken as f32;
        if best.as_ref().is_none_or(|b| score > b.1) {
            best = Some((roles.clone(), score));
        }
    }
    best
}

/// What reading a place said right after "around" as a visit costs, in nats of the role
/// head, when the command names another place: "go around x to get to y", "swing around x
/// to reach y" and "make a loop around x before heading to y" keep away from x, and the role
/// head, which weighs the words near each place, reads the order of the words instead.
pub(super) const AROUND_VISIT_COST: f32 = 5.0;

/// Whether `before` (the words before a place) ends in "around", with an article after it
/// ("go around the ratty"); "around the corner from" and "turn around at" end otherwise.
pub(super) fn goes_around(before: &[String]) -> bool {
    let before = match before.split_last() {
        Some((last, rest)) if ARTICLES.contains(&last.as_str()) => rest,
        _ => before,
    };
    before.last().is_some_and(|w| w == "around")
}
