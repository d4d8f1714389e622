//! An expression that only describes again the landmark beside it over a comma ("angel
//! cakes, the cafe", "the park, le parc spélugues"), and whether an expression says only
//! what kind of place a landmark is.

use crate::outdoor::language::ground::locators::CLAUSE_WORDS;
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::Candidate;
use crate::outdoor::language::translate::minilm::Reading;
use crate::text::Break;

/// Words of a kind that say nothing of which kind ("the watch shop", "the sushi place").
const KIND_HEADS: [&str; 6] = ["shop", "store", "place", "spot", "joint", "one"];

/// Whether `expression` says only what kind of place `landmark` (by name) is: the everyday
/// words for its kind (`everyday::kinds_asked`), or words of its description tags
/// ("cafe" for `amenity=cafe`, "watch shop" for `shop=watches`), an article and
/// `KIND_HEADS` aside.
pub(super) fn says_the_kind_of(index: &LandmarkIndex, expression: &str, landmark: &str) -> bool {
    let Some(at) = index.map.landmarks.iter().position(|l| l.name == landmark) else {
        return false;
    };
    let asked = crate::outdoor::language::names::everyday::kinds_asked(expression);
    if !asked.is_empty()
        && crate::outdoor::language::names::everyday::is_of_kind(&index.map.landmarks[at], &asked)
    {
        return true;
    }
    // "watches" and "watch", "cafes" and "cafe".
    let stem = |w: &str| {
        let w = w.strip_suffix('s').unwrap_or(w);
        match w.strip_suffix('e') {
            Some(base)
                if ["ch", "sh", "x", "ss", "z"]
                    .iter()
                    .any(|e| base.ends_with(e)) =>
            {
                base.to_string()
            }
            _ => w.to_string(),
        }
    };
    let described: Vec<String> = index.categories[at]
        .description
        .as_deref()
        .map(|d| crate::outdoor::language::names::lexical::words(&crate::text::fold_accents(d)))
        .unwrap_or_default()
        .iter()
        .map(|w| stem(w))
        .collect();
    let said: Vec<String> =
        crate::outdoor::language::names::lexical::words(&crate::text::fold_accents(expression))
            .into_iter()
            .filter(|w| !["the", "a", "an"].contains(&w.as_str()))
            .collect();
    let telling: Vec<&String> = said
        .iter()
        .filter(|w| !KIND_HEADS.contains(&w.as_str()))
        .collect();
    !telling.is_empty() && telling.iter().all(|w| described.contains(&stem(w)))
}

/// How close to an expression's own best score another expression's landmark must come for
/// the expression to be taken for that landmark described again (`appositions`).
const APPOSITION_MARGIN: f32 = 0.1;

/// The spans of `reading`'s expressions that only describe again the landmark of the
/// expression right before or after them: the two stand over a comma with at most an article
/// between ("angel cakes, the cafe", "the park, le parc spélugues"), and the other's landmark
/// (`best`) scores for this one (`score_of`) within `APPOSITION_MARGIN` of this one's own
/// best, or this one only says the kind the other landmark is (`kind_of`: "the cafe" of a
/// cafe whose name says no "café"). When both fit, the later is the description; the
/// earlier is ("the park, le parc spélugues", "the main green, the college green i mean")
/// unless it runs over a connective ("metcalf then bert, the old hunter lab": the span that
/// holds two places fits any of them loosely).
pub(super) fn appositions<'a>(
    tokens: &[String],
    breaks: &[Break],
    reading: &Reading,
    best: impl Fn(&String) -> Option<&'a Candidate>,
    score_of: impl Fn(&String, &str) -> Option<f32>,
    kind_of: impl Fn(&String, &str) -> bool,
) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k]);
    let mut out = Vec::new();
    for w in order.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ((_, a_end), (b_start, _)) = (reading.spans[a], reading.spans[b]);
        if b_start < a_end {
            continue;
        }
        let gap = &tokens[a_end..b_start];
        let article_only =
            gap.len() <= 1 && gap.iter().all(|t| ["the", "a", "an"].contains(&t.as_str()));
        let over_comma = breaks.get(a_end) == Some(&Break::Comma)
            && (a_end + 1..=b_start).all(|i| breaks.get(i).is_none_or(|b| *b == Break::None));
        if !article_only || !over_comma {
            continue;
        }
        let (ea, eb) = (
            &reading.lifted.expressions[a],
            &reading.lifted.expressions[b],
        );
        let (Some(la), Some(lb)) = (best(ea), best(eb)) else {
            continue;
        };
        if la.name == lb.name {
            continue;
        }
        let describes = |e: &String, own: &Candidate, other: &Candidate| {
            kind_of(e, &other.name)
                || score_of(e, &other.name).is_some_and(|s| s >= own.score - APPOSITION_MARGIN)
        };
        if describes(eb, lb, la) {
            out.push(reading.spans[b]);
        } else if describes(ea, la, lb) && !ea.split(' ').any(|w| CLAUSE_WORDS.contains(&w)) {
            out.push(reading.spans[a]);
        }
    }
    out
}
