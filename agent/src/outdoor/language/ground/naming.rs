//! A kind said only to give another place's other name ("the building that used to be
//! the hunter lab", "a residential building called castellara").

use crate::outdoor::language::translate::minilm::Reading;

/// Phrases that give a landmark's other name ("the building that used to be the hunter
/// lab", "a residential building called castellara"), after words of `NAMING_FILLERS`, with
/// an article after them.
const NAMINGS: [&[&str]; 11] = [
    &["used", "to", "be"],
    &["once"],
    &["formerly"],
    &["once", "called"],
    &["formerly", "called"],
    &["formerly", "known", "as"],
    &["also", "known", "as"],
    &["known", "as"],
    &["aka"],
    &["called"],
    &["named"],
];

const NAMING_FILLERS: [&str; 7] = ["that", "which", "it", "its", "is", "was", "thats"];

/// The spans of the expressions that only say what kind of place the expression beside them
/// is, under another name (`NAMINGS` between the two): of such a pair, the one that resolves
/// worse (`best_score`), "building" of "the building that used to be the hunter lab".
pub(super) fn renamed_by_another(
    tokens: &[String],
    reading: &Reading,
    best_score: impl Fn(usize) -> Option<f32>,
) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k]);
    order
        .windows(2)
        .filter(|w| {
            let ((_, end), (next, _)) = (reading.spans[w[0]], reading.spans[w[1]]);
            if next <= end {
                return false;
            }
            let gap: Vec<&str> = tokens[end..next].iter().map(String::as_str).collect();
            let fillers = gap
                .iter()
                .take_while(|t| NAMING_FILLERS.contains(t))
                .count();
            let rest = &gap[fillers..];
            NAMINGS.iter().any(|n| {
                rest.strip_prefix(*n)
                    .is_some_and(|after| after.is_empty() || matches!(after, ["the" | "a" | "an"]))
            })
        })
        .map(|w| {
            let (a, b) = (best_score(w[0]), best_score(w[1]));
            if a.unwrap_or(f32::MIN) < b.unwrap_or(f32::MIN) {
                reading.spans[w[0]]
            } else {
                reading.spans[w[1]]
            }
        })
        .collect()
}
