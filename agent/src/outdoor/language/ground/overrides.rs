//! What `choose`'s passes use to find the reading that stands in for the one chosen: the
//! spans kept when each landmark is named once, whether one reading reads every place
//! another does, the best good reading over given spans, and the tied spans that are no
//! place of the task.

use crate::outdoor::language::ground::locators::CLAUSE_WORDS;
use crate::outdoor::language::resolve::Candidate;
use crate::outdoor::language::translate::minilm::Reading;

/// The spans of `reading` with each landmark kept once: at the expression that resolves to it
/// best (the first of equals), the others dropped.
pub(super) fn restated_once<'a>(
    reading: &Reading,
    best: impl Fn(&String) -> Option<&'a Candidate>,
) -> Vec<(usize, usize)> {
    let tops: Vec<Option<&Candidate>> = reading.lifted.expressions.iter().map(best).collect();
    reading
        .spans
        .iter()
        .enumerate()
        .filter(|&(i, _)| {
            let Some(mine) = tops[i] else {
                return true;
            };
            !tops.iter().enumerate().any(|(k, other)| {
                other.is_some_and(|o| {
                    k != i
                        && o.name == mine.name
                        && (o.score > mine.score || (o.score == mine.score && k < i))
                })
            })
        })
        .map(|(_, &span)| span)
        .collect()
}

/// Whether `reading` reads every place `other` reads: each of `other`'s spans overlaps one
/// of its own, and the words of `other`'s spans it leaves out hold no connective ("metcalf
/// then bert" read as "bert" alone leaves a place out).
pub(super) fn reads_all_of(tokens: &[String], reading: &Reading, other: &Reading) -> bool {
    let inside = |w: usize| reading.spans.iter().any(|&(s, e)| (s..e).contains(&w));
    other.spans.iter().all(|&(s, e)| {
        (s..e).any(inside)
            && (s..e)
                .filter(|&w| !inside(w))
                .all(|w| !CLAUSE_WORDS.contains(&tokens[w].as_str()))
    })
}

/// The best of `goods` (readings with their totals) that holds just `spans`, in any order.
pub(super) fn best_holding<'a>(
    goods: &[(f32, &'a Reading)],
    spans: &[(usize, usize)],
) -> Option<(f32, &'a Reading)> {
    goods
        .iter()
        .filter(|(_, r)| same_spans(&r.spans, spans))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .copied()
}

/// Whether two readings hold the same spans, in any order.
pub(super) fn same_spans(a: &[(usize, usize)], b: &[(usize, usize)]) -> bool {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    a.sort_unstable();
    b.sort_unstable();
    a == b
}

/// The spans of `chosen`'s tied expressions (`tied_of` gives more than one candidate) that
/// are no place of the task: the tie holds a landmark another of its expressions resolves to
/// (`best_name`), or its best candidate scores below `loose`.
pub(super) fn idle_tied_spans<'a>(
    chosen: &Reading,
    best_name: impl Fn(&String) -> Option<&'a str>,
    tied_of: impl Fn(&String) -> Vec<Candidate>,
    loose: f32,
) -> Vec<(usize, usize)> {
    let names: Vec<Option<&str>> = chosen.lifted.expressions.iter().map(&best_name).collect();
    chosen
        .lifted
        .expressions
        .iter()
        .zip(&chosen.spans)
        .enumerate()
        .filter_map(|(i, (e, &span))| {
            let tied = tied_of(e);
            if tied.len() < 2 {
                return None;
            }
            let restates = tied.iter().any(|c| {
                names
                    .iter()
                    .enumerate()
                    .any(|(k, n)| k != i && *n == Some(c.name.as_str()))
            });
            (restates || tied[0].score < loose).then_some(span)
        })
        .collect()
}
