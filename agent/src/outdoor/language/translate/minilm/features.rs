//! What the heads read: a word's features for the span head, an expression's for the role
//! head, both built from the encoder's word states.

use crate::outdoor::language::encoder::embed::{WordStates, EMBEDDING_DIM};
use crate::outdoor::language::names::gazetteer::NameMark;
use crate::text::Break;

/// A word's vector and its neighbours', the punctuation cut before and after it, and where
/// it stands in a name of the map.
pub(super) const TAG_INPUT: usize = 3 * EMBEDDING_DIM + 6;
const ROLE_EXTRA: usize = 14;
/// Words read one by one on each side of an expression, articles skipped.
const BEFORE_WORDS: usize = 3;
const AFTER_WORDS: usize = 2;
pub(super) const ROLE_INPUT: usize = (8 + BEFORE_WORDS + AFTER_WORDS) * EMBEDDING_DIM + ROLE_EXTRA;

fn push_mean(out: &mut Vec<f32>, states: &WordStates, from: usize, to: usize) {
    let start = out.len();
    out.resize(start + EMBEDDING_DIM, 0.0);
    if to <= from {
        return;
    }
    for w in from..to {
        for (o, x) in out[start..].iter_mut().zip(states.word(w)) {
            *o += x;
        }
    }
    let n = (to - from) as f32;
    out[start..].iter_mut().for_each(|o| *o /= n);
}

/// Two flags for a cut: a comma (or dash, arrow, colon), a sentence's end.
fn push_cut(out: &mut Vec<f32>, cut: Break) {
    out.extend_from_slice(&[
        f32::from(cut == Break::Comma),
        f32::from(cut == Break::Stop),
    ]);
}

/// A word's vector beside its neighbours' (zeros past either end), the punctuation before
/// and after it, and the gazetteer's mark.
pub(super) fn tag_features(states: &WordStates, i: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(TAG_INPUT);
    push_mean(&mut out, states, i, i + 1);
    push_mean(&mut out, states, i.saturating_sub(1), i);
    push_mean(&mut out, states, i + 1, (i + 2).min(states.words));
    push_cut(&mut out, states.cut(i));
    push_cut(&mut out, states.cut(i + 1));
    let mark = states.name_mark(i);
    out.extend_from_slice(&[
        f32::from(mark == NameMark::Begin),
        f32::from(mark == NameMark::Inside),
    ]);
    out
}

/// Articles, skipped when the words beside an expression are read one by one: "go around
/// the X" and "go around X" say the same.
pub(super) const ARTICLES: [&str; 3] = ["the", "a", "an"];

/// An expression's words, up to three words either side (as means, and the nearest ones one
/// by one, articles skipped: "around", "go" for "go around the X"), the words between it and
/// the expressions beside it (the connectives: "but before that", "on your way to"), the
/// rest of its sentence either side, the command, and where it sits: its place among the
/// expressions, the punctuation right before and after it, whether a sentence ends between
/// it and its neighbours, and whether it is in the command's first or last sentence ("hope
/// club. wayland is off limits").
pub(super) fn role_features(
    tokens: &[String],
    states: &WordStates,
    spans: &[(usize, usize)],
    k: usize,
) -> Vec<f32> {
    let (start, end) = spans[k];
    let n = states.words.max(1) as f32;
    let before = if k == 0 { 0 } else { spans[k - 1].1.min(start) };
    let after = spans.get(k + 1).map_or(states.words, |s| s.0.max(end));
    let telling = |i: &usize| {
        tokens
            .get(*i)
            .is_none_or(|t| !ARTICLES.contains(&t.as_str()))
    };
    let mut out = Vec::with_capacity(ROLE_INPUT);
    push_mean(&mut out, states, start, end);
    push_mean(&mut out, states, start.saturating_sub(3), start);
    push_mean(&mut out, states, end, (end + 3).min(states.words));
    push_mean(&mut out, states, before, start);
    push_mean(&mut out, states, end, after);
    // The rest of the expression's sentence either side: "buddha bar. nikki beach has a
    // private party tonight so stay well away from it" says what nikki beach is for words
    // after it, past the nearest ones.
    let sentence_start = (1..=start)
        .rev()
        .find(|&i| states.cut(i) == Break::Stop)
        .unwrap_or(0);
    let sentence_end = (end..states.words)
        .find(|&i| states.cut(i) == Break::Stop)
        .unwrap_or(states.words);
    push_mean(&mut out, states, sentence_start, start);
    push_mean(&mut out, states, end, sentence_end);
    let nearest_before: Vec<usize> = (0..start)
        .rev()
        .filter(telling)
        .take(BEFORE_WORDS)
        .collect();
    let nearest_after: Vec<usize> = (end..states.words)
        .filter(telling)
        .take(AFTER_WORDS)
        .collect();
    for slot in 0..BEFORE_WORDS {
        match nearest_before.get(slot) {
            Some(&w) => push_mean(&mut out, states, w, w + 1),
            None => out.resize(out.len() + EMBEDDING_DIM, 0.0),
        }
    }
    for slot in 0..AFTER_WORDS {
        match nearest_after.get(slot) {
            Some(&w) => push_mean(&mut out, states, w, w + 1),
            None => out.resize(out.len() + EMBEDDING_DIM, 0.0),
        }
    }
    out.extend_from_slice(&states.sentence);
    out.extend_from_slice(&[
        start as f32 / n,
        end as f32 / n,
        k as f32 / spans.len() as f32,
        f32::from(spans.len() == 1),
        f32::from(spans.len() == 2),
        f32::from(spans.len() >= 3),
    ]);
    push_cut(&mut out, states.cut(start));
    push_cut(&mut out, states.cut(end));
    let stop_in = |from: usize, to: usize| (from + 1..to).any(|i| states.cut(i) == Break::Stop);
    out.extend_from_slice(&[
        f32::from(k > 0 && stop_in(spans[k - 1].1.saturating_sub(1), start + 1)),
        f32::from(k + 1 < spans.len() && stop_in(end - 1, after + 1)),
        f32::from(!stop_in(0, start + 1)),
        f32::from(!stop_in(end - 1, states.words)),
    ]);
    out
}
