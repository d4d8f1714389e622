//! A landmark said only to say where another is ("x next to y", "x, the one near y"):
//! the phrases that place one landmark by another, and the words of a clause that end
//! such a phrase (`CLAUSE_WORDS`, which the other rules stop at too).

use crate::outdoor::language::names::lexical::{trim_expression, Trigrams};
use crate::outdoor::language::translate::minilm::Reading;

/// English phrases that place one landmark by another ("x next to y", "x, the one near y",
/// "x down on 27 rua y"): said right after an expression, the expression they lead to only
/// says which place the first one is, and is no part of the task.
const LOCATORS: [&[&str]; 23] = [
    &["next", "to"],
    &["by"],
    &["at"],
    &["in"],
    &["across", "from"],
    &["across", "the", "street", "from"],
    &["opposite"],
    &["behind"],
    &["beside"],
    &["inside"],
    &["near"],
    &["close", "to"],
    &["in", "front", "of"],
    &["around", "the", "corner", "from"],
    &["round", "the", "corner", "from"],
    &["up", "the", "road", "from"],
    &["down", "the", "road", "from"],
    &["down", "the", "street", "from"],
    &["on"],
    &["down", "on"],
    &["up", "on"],
    &["over", "on"],
    &["just", "off"],
];

/// Words that may stand between an expression and a locator after it ("its the one on",
/// "which is next to", "the one located near", "up by", "it's right beside").
const LOCATOR_FILLERS: [&str; 15] = [
    "the", "one", "its", "itts", "it", "is", "that", "thats", "which", "located", "right", "just",
    "up", "down", "over",
];

/// Words of a kind that may follow an article among the fillers ("emery & wooley, the dorm
/// next to alumnae hall", "barclays, the bank next to le saint-michel"), at most.
const LOCATOR_KIND_WORDS: usize = 2;

/// Words that are never a kind said before a locator: a negation keeps its place ("the
/// cafe, not the one near the bank").
const NOT_KIND_WORDS: [&str; 4] = ["not", "no", "never", "dont"];

/// Words after a locator that may still be the landmark it names, cut off by the span head
/// ("next to david rosas" read as "rosas"): at most this many, none of `CLAUSE_WORDS`, and
/// only after a locator that says nothing else (not the bare "on" or "near" of "on the way
/// to", "near the end").
const LOCATED_REST: usize = 2;

/// Words that begin a clause of the task or a route: after them an expression is a place
/// again.
pub(super) const CLAUSE_WORDS: [&str; 8] = ["and", "then", "but", "or", "so", "while", "to", "way"];

/// Whether one of the reading's expressions follows the one before it over nothing but a
/// locator (`LOCATORS`, with `LOCATOR_FILLERS` before it, an article and at most
/// `LOCATED_REST` words of the located landmark's name after it). `best_name` gives the
/// name of the landmark an expression (by its index in the reading) resolves to: words the
/// first span left out before the locator may be the rest of that name ("escola primária de
/// são" + "miguel up the road from em canto").
pub(super) fn locates_by_another<'a>(
    tokens: &[String],
    reading: &Reading,
    best_name: impl Fn(usize) -> Option<&'a str>,
) -> bool {
    !located_by_another(tokens, reading, best_name).is_empty()
}

/// The spans of the expressions that only say where the one before them is
/// (`locates_by_another`).
pub(super) fn located_by_another<'a>(
    tokens: &[String],
    reading: &Reading,
    best_name: impl Fn(usize) -> Option<&'a str>,
) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k]);
    let located = order.windows(2).filter(|w| {
        let ((start, end), (next, next_end)) = (reading.spans[w[0]], reading.spans[w[1]]);
        if next <= end {
            return false;
        }
        // The locator may straddle the spans' edges: the first span may have taken its first
        // words ("os meninos next" + "david rosas"), the second its last ("to david rosas").
        // Such a reading still only places one landmark by another. (A word left between a
        // name and its locator is not skipped unless it is more of the first place's name: it
        // may be a negation, "the cafe, not near the bank".)
        let swallowed = (end - start - 1).min(SWALLOWED);
        let rest = name_rest(tokens, (start, end), next, best_name(w[0]));
        let taken = usize::from(next_end - next > 1);
        (end - swallowed..=end + rest)
            .any(|from| (next..=next + taken).any(|to| locator_between(&tokens[from..to])))
    });
    located.map(|w| reading.spans[w[1]]).collect()
}

/// How many of the words after `span` (at most `LOCATED_REST`, none at or past `limit`)
/// continue the name `name` that the span resolves to: with them the span spells it closer
/// (trigram cosine). 0 when no name is known.
fn name_rest(
    tokens: &[String],
    (start, end): (usize, usize),
    limit: usize,
    name: Option<&str>,
) -> usize {
    let Some(name) = name else {
        return 0;
    };
    let name = Trigrams::of(&trim_expression(name));
    let closeness =
        |to: usize| Trigrams::of(&trim_expression(&tokens[start..to].join(" "))).cosine(&name);
    let mut best = (0, closeness(end));
    for extra in 1..=LOCATED_REST.min(limit.saturating_sub(end)) {
        let c = closeness(end + extra);
        if c > best.1 {
            best = (extra, c);
        }
    }
    best.0
}

/// Words of a locator that the span before it may have taken, at most.
const SWALLOWED: usize = 2;

/// Whether `gap` is a locator (`LOCATORS`, with `LOCATOR_FILLERS` before it, an article and at
/// most `LOCATED_REST` words of the located landmark's name after it).
fn locator_between(gap: &[String]) -> bool {
    let gap: Vec<&str> = gap.iter().map(String::as_str).collect();
    let fillers = gap
        .iter()
        .take_while(|t| LOCATOR_FILLERS.contains(t))
        .count();
    // "the one on" keeps its "the" among the fillers, so every split is tried; after an
    // article, a kind's words may stand before the locator ("the dorm next to").
    let mut starts = (0..=fillers).flat_map(|f| {
        let after_article = f > 0 && ["the", "a", "an"].contains(&gap[f - 1]);
        let kind = gap[f..]
            .iter()
            .take(LOCATOR_KIND_WORDS)
            .take_while(|w| !CLAUSE_WORDS.contains(w) && !NOT_KIND_WORDS.contains(w))
            .count();
        (0..=if after_article { kind } else { 0 }).map(move |k| f + k)
    });
    starts.any(|f| {
        LOCATORS.iter().any(|l| {
            let Some(rest) = gap[f..].strip_prefix(*l) else {
                return false;
            };
            let rest = match rest.split_first() {
                Some((first, more)) if ["the", "a", "an"].contains(first) => more,
                _ => rest,
            };
            let specific = l.len() > 1 || !["on", "near", "by", "at", "in"].contains(&l[0]);
            rest.is_empty()
                || (specific
                    && rest.len() <= LOCATED_REST
                    && !rest.iter().any(|t| CLAUSE_WORDS.contains(t)))
        })
    })
}
