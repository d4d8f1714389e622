//! Decoding the span head: the best B/I/O path as spans (never over punctuation), the
//! connectives cut from their edges, the gazetteer's names as spans, and the variants of the
//! best spans that the readings weigh.

use crate::outdoor::language::names::gazetteer::NameMark;
use crate::text::Break;

pub(super) const O: usize = 0;
pub(super) const B: usize = 1;
pub(super) const I: usize = 2;
/// The most distinct expressions a command may hold (4^n role assignments are tried).
pub const MAX_EXPRESSIONS: usize = 5;
/// How many words a span's variants may widen it by, after it and before it.
const WIDEST_RIGHT: usize = 4;
const WIDEST_LEFT: usize = 2;

/// Whether word `at` may continue the span of the word before it: no punctuation cut them
/// apart. `breaks` may be empty (nothing known of the punctuation).
pub(super) fn joined(breaks: &[Break], at: usize) -> bool {
    breaks.get(at).is_none_or(|b| *b == Break::None)
}

/// Whether no punctuation cuts the span `s..e`.
pub(super) fn uncut(breaks: &[Break], (s, e): (usize, usize)) -> bool {
    (s + 1..e).all(|at| joined(breaks, at))
}

/// The best B/I/O path (no I after O, at the start, or after a punctuation cut) as spans,
/// and its log-probability.
pub fn viterbi(log_probs: &[Vec<f32>], breaks: &[Break]) -> (Vec<(usize, usize)>, f32) {
    let n = log_probs.len();
    if n == 0 {
        return (Vec::new(), 0.0);
    }
    let allowed =
        |t: usize, from: usize, to: usize| !(to == I && (from == O || !joined(breaks, t)));
    let mut score = vec![[f32::NEG_INFINITY; 3]; n];
    let mut back = vec![[0usize; 3]; n];
    score[0][O] = log_probs[0][O];
    score[0][B] = log_probs[0][B];
    for t in 1..n {
        for to in 0..3 {
            for from in 0..3 {
                let s = score[t - 1][from] + log_probs[t][to];
                if allowed(t, from, to) && s > score[t][to] {
                    score[t][to] = s;
                    back[t][to] = from;
                }
            }
        }
    }
    let mut tag = (0..3)
        .max_by(|&a, &b| score[n - 1][a].total_cmp(&score[n - 1][b]))
        .expect("three tags");
    let best = score[n - 1][tag];
    let mut tags = vec![O; n];
    for t in (0..n).rev() {
        tags[t] = tag;
        tag = back[t][tag];
    }
    (spans_of(&tags), best)
}

fn spans_of(tags: &[usize]) -> Vec<(usize, usize)> {
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for (i, &t) in tags.iter().enumerate() {
        match t {
            B => spans.push((i, i + 1)),
            I => {
                if let Some(last) = spans.last_mut() {
                    last.1 = i + 1;
                }
            }
            _ => {}
        }
    }
    spans
}

/// log-probability of the tags that `spans` stand for.
pub fn path_log_prob(log_probs: &[Vec<f32>], spans: &[(usize, usize)]) -> f32 {
    let mut tags = vec![O; log_probs.len()];
    for &(s, e) in spans {
        tags[s] = B;
        tags[s + 1..e].iter_mut().for_each(|t| *t = I);
    }
    tags.iter().zip(log_probs).map(|(&t, lp)| lp[t]).sum()
}

/// Connectives that end no name: a span the head let run into one ("180 george then 333
/// brook", "pretty you pls") reads as the place it names once they are cut off.
const TRAILING_CONNECTIVES: [&str; 12] = [
    "then",
    "and",
    "but",
    "or",
    "pls",
    "plz",
    "please",
    "first",
    "next",
    "after",
    "before",
    "afterwards",
];

/// Connectives that begin no name ("and then quiet green").
const LEADING_CONNECTIVES: [&str; 7] = ["then", "and", "but", "or", "pls", "plz", "please"];

/// `spans` with `LEADING_CONNECTIVES` cut from their starts and `TRAILING_CONNECTIVES` from
/// their ends; a span that held nothing else is dropped.
pub(super) fn without_connectives(
    tokens: &[String],
    spans: &[(usize, usize)],
) -> Vec<(usize, usize)> {
    spans
        .iter()
        .filter_map(|&span| trimmed_of_connectives(tokens, span))
        .collect()
}

/// `span` with its connectives cut off (`without_connectives`); `None` when nothing is left.
fn trimmed_of_connectives(
    tokens: &[String],
    (mut s, mut e): (usize, usize),
) -> Option<(usize, usize)> {
    while s < e && LEADING_CONNECTIVES.contains(&tokens[s].as_str()) {
        s += 1;
    }
    while s < e && TRAILING_CONNECTIVES.contains(&tokens[e - 1].as_str()) {
        e -= 1;
    }
    (s < e).then_some((s, e))
}

/// The spans the gazetteer marked, in order.
pub(super) fn name_spans(marks: &[NameMark]) -> Vec<(usize, usize)> {
    let tags: Vec<usize> = marks
        .iter()
        .map(|m| match m {
            NameMark::Begin => B,
            NameMark::Inside => I,
            NameMark::Outside => O,
        })
        .collect();
    spans_of(&tags)
}

/// The best spans, then their variants: each span trimmed by a word, widened by one to
/// `WIDEST_RIGHT` words after it and one to `WIDEST_LEFT` before it (never over another
/// span), two neighbours joined over the word between them, and any of them left out; none
/// reaches over a punctuation cut (`breaks`).
pub fn span_variants(
    tokens: &[String],
    breaks: &[Break],
    best: &[(usize, usize)],
) -> Vec<Vec<(usize, usize)>> {
    let mut variants = vec![best.to_vec()];
    let n = tokens.len();
    for k in 0..best.len() {
        let (s, e) = best[k];
        let lo = if k == 0 { 0 } else { best[k - 1].1 };
        let hi = if k + 1 == best.len() {
            n
        } else {
            best[k + 1].0
        };
        let mut with = |span: (usize, usize)| {
            let mut v = best.to_vec();
            v[k] = span;
            variants.push(v);
        };
        if e - s >= 2 {
            with((s + 1, e));
            with((s, e - 1));
        }
        if s > lo {
            with((s - 1, e));
        }
        if e < hi {
            with((s, e + 1));
        }
        // A name the head cut short ("rua" of "rua da bataria da vitória", "escola" of
        // "escola primária de são miguel") ties several landmarks; the grounder takes a
        // reading that only widens a tied span when it tells them apart, so the wider
        // spans must be among the readings.
        for w in 2..=WIDEST_RIGHT.min(hi - e) {
            with((s, e + w));
        }
        for w in 2..=WIDEST_LEFT.min(s - lo) {
            with((s - w, e));
        }
        if k + 1 < best.len() && best[k + 1].0 - e <= 1 {
            let mut v = best.to_vec();
            v[k] = (s, best[k + 1].1);
            v.remove(k + 1);
            variants.push(v);
        }
    }
    // Every non-empty subset of the spans (one left out, two, ...): a command may hold
    // several words that are no place ("pick up new cleats at city sports, then pembroke
    // field for a pickup game"), and only the resolver can tell which. Subsets reuse the
    // spans' texts, so they cost role-head passes, no new embeddings.
    if (2..=MAX_EXPRESSIONS).contains(&best.len()) {
        for mask in 1..(1u32 << best.len()) - 1 {
            let v: Vec<(usize, usize)> = best
                .iter()
                .enumerate()
                .filter(|(i, _)| mask & (1 << i) != 0)
                .map(|(_, s)| *s)
                .collect();
            variants.push(v);
        }
    }
    variants.retain(|v| {
        v.iter()
            .all(|&span| uncut(breaks, span) && trimmed_of_connectives(tokens, span) == Some(span))
    });
    variants
}
