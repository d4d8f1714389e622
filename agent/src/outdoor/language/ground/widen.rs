//! An expression replaced by a wider span over the same words that another reading
//! resolved: for a tie (often a name the head cut short), or for a name cut short at a
//! word the head did not know.

use crate::outdoor::language::translate::minilm::Reading;

/// `chosen` with each tied expression replaced by the wider span over the same words, held by
/// any reading weighed, that resolves best, better than the tied one and to one landmark
/// alone ("banco" of "the banco de portugal" when the reading that holds the whole name
/// also cut another name in two). A tie is often a name the head cut short, and the
/// readings' single variants widen only the likeliest spans; the wider span keeps the
/// expression's role. `None` when no tied expression has such a span, or when the result
/// would name one landmark twice.
pub(super) fn widen_tied(
    chosen: &Reading,
    readings: &[Reading],
    is_tied: impl Fn(&String) -> bool,
    best_of: impl Fn(&String) -> Option<(String, f32)>,
    threshold: f32,
) -> Option<Reading> {
    widen(
        chosen,
        readings,
        &is_tied,
        |narrow, wider, score| score >= threshold && score > narrow && !is_tied(wider),
        best_of,
    )
}

/// How much better a wider span over a name the head cut short must resolve than the cut
/// one ("le" -> Le Labor 0.55, "le regina" -> Le Régina 1.0; "college" -> College Green
/// 0.66, "hope college" -> Hope College 1.0).
const CUT_SHORT_GAIN: f32 = 0.15;

/// `chosen` with each untied expression replaced by a wider span over the same words that
/// spells the name of the landmark it resolves to (`spells`) and resolves at least
/// `CUT_SHORT_GAIN` better: the head cut the name short at a word it did not know, and the
/// piece it kept ("le", "college") is a worse fit for another place. Keeps each role; `None`
/// when nothing widens.
pub(super) fn widen_cut_short(
    chosen: &Reading,
    readings: &[Reading],
    is_tied: impl Fn(&String) -> bool,
    best_of: impl Fn(&String) -> Option<(String, f32)>,
    spells_best: impl Fn(&String) -> bool,
) -> Option<Reading> {
    widen(
        chosen,
        readings,
        |e| !is_tied(e),
        |narrow, wider, score| {
            score >= narrow + CUT_SHORT_GAIN && !is_tied(wider) && spells_best(wider)
        },
        best_of,
    )
}

/// `chosen` with each expression that `needs` widening replaced by the best-resolving wider
/// span over the same words, from any reading weighed, that `accepts` (the narrow score, the
/// wider text, its score). `None` when none changes, or when the result would name one
/// landmark twice.
fn widen(
    chosen: &Reading,
    readings: &[Reading],
    needs: impl Fn(&String) -> bool,
    accepts: impl Fn(f32, &String, f32) -> bool,
    best_of: impl Fn(&String) -> Option<(String, f32)>,
) -> Option<Reading> {
    let mut out = chosen.clone();
    let mut changed = false;
    for (i, expression) in chosen.lifted.expressions.iter().enumerate() {
        if !needs(expression) {
            continue;
        }
        // Readings of the tagger and CopyNet carry no spans: nothing to widen.
        let Some(&(cs, ce)) = chosen.spans.get(i) else {
            continue;
        };
        let narrow = best_of(expression).map_or(f32::MIN, |b| b.1);
        let overlaps_another = |(s, e): (usize, usize)| {
            chosen
                .spans
                .iter()
                .enumerate()
                .any(|(k, &(os, oe))| k != i && os < e && s < oe)
        };
        let mut wider: Option<((usize, usize), &String, f32)> = None;
        for r in readings {
            for (&span, text) in r.spans.iter().zip(&r.lifted.expressions) {
                let covers = span.0 <= cs && span.1 >= ce && span != (cs, ce);
                if !covers || overlaps_another(span) {
                    continue;
                }
                let Some((_, score)) = best_of(text) else {
                    continue;
                };
                let better = wider.is_none_or(|(w, _, ws)| {
                    score > ws || (score == ws && span.1 - span.0 < w.1 - w.0)
                });
                if better && accepts(narrow, text, score) {
                    wider = Some((span, text, score));
                }
            }
        }
        if let Some((span, text, _)) = wider {
            out.spans[i] = span;
            out.lifted.expressions[i] = text.clone();
            changed = true;
        }
    }
    let mut names: Vec<String> = out
        .lifted
        .expressions
        .iter()
        .filter_map(|e| best_of(e).map(|b| b.0))
        .collect();
    names.sort_unstable();
    let distinct = names.windows(2).all(|w| w[0] != w[1]);
    let mut texts = out.lifted.expressions.clone();
    texts.sort_unstable();
    (changed && distinct && texts.windows(2).all(|w| w[0] != w[1])).then_some(out)
}
