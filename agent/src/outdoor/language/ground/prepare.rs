//! The part of grounding that does not depend on the joint settings: the command's
//! readings, each expression of them resolved once, and each reading flagged by the rules
//! that say an expression is no place of the task (streets, locators, namings, turns).

use crate::outdoor::language::encoder::embed::{SentenceEncoder, Words};
use crate::outdoor::language::ground::apposition::{appositions, says_the_kind_of};
use crate::outdoor::language::ground::locators::{located_by_another, locates_by_another};
use crate::outdoor::language::ground::naming::renamed_by_another;
use crate::outdoor::language::ground::spelling::{spells_some_name, splits_a_name};
use crate::outdoor::language::ground::streets::StreetTest;
use crate::outdoor::language::ground::ties::ties;
use crate::outdoor::language::ground::turns::{turned_at, turns_at};
use crate::outdoor::language::ground::{JointSettings, OutdoorGroundingError, Prepared};
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::{score_many, top_k, Candidate, ResolverKind};
use crate::outdoor::language::rules::{on, Family};
use crate::outdoor::language::translate::minilm::Reading;
use crate::outdoor::language::translate::Translator;

/// Resolves the readings `choose` may pick under any of `settings`. The most likely reading
/// is resolved first; when it is acceptable (and none of its expressions ties, so no wider
/// reading may stand in for it), a reading that could not beat it even if every one of its
/// expressions scored 1 (no score is higher) is dropped unresolved. It saves the MiniLM work
/// of embedding span variants that cannot win; the result is the same as resolving every
/// reading unless a less likely reading wins with a tie that a dropped wider one resolves.
pub fn prepare(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
    settings: &[JointSettings],
) -> Result<Prepared, OutdoorGroundingError> {
    let words = Words::of(command, Some(&index.gazetteer));
    let tokens = &words.tokens;
    if tokens.is_empty() {
        return Err(OutdoorGroundingError::EmptyCommand);
    }
    let mut readings = translator.readings(&words)?;
    let mut street_test = StreetTest::new(index, tokens);
    // Stable: readings of equal probability keep the translator's order.
    readings.sort_by(|a, b| b.log_prob.total_cmp(&a.log_prob));
    let mut texts: Vec<String> = Vec::new();
    let mut tops: Vec<Vec<Candidate>> = Vec::new();
    let mut all_scores: Vec<Vec<f32>> = Vec::new();
    let resolve = |readings: &[Reading],
                   texts: &mut Vec<String>,
                   tops: &mut Vec<Vec<Candidate>>,
                   all_scores: &mut Vec<Vec<f32>>|
     -> Result<(), OutdoorGroundingError> {
        let mut new: Vec<String> = Vec::new();
        for r in readings {
            for e in &r.lifted.expressions {
                if !texts.contains(e) && !new.contains(e) {
                    new.push(e.clone());
                }
            }
        }
        let scores = score_many(resolver, index, encoder, &new)?;
        tops.extend(scores.iter().map(|s| top_k(index, s, 3)));
        all_scores.extend(scores);
        texts.extend(new);
        Ok(())
    };
    if let Some((first, rest)) = readings.split_first() {
        resolve(
            std::slice::from_ref(first),
            &mut texts,
            &mut tops,
            &mut all_scores,
        )?;
        let best: Vec<Option<&Candidate>> = first
            .lifted
            .expressions
            .iter()
            .map(|e| tops[texts.iter().position(|t| t == e).expect("resolved")].first())
            .collect();
        let strictest = settings
            .iter()
            .map(|s| s.threshold.unwrap_or(resolver.threshold()))
            .fold(f32::MIN, f32::max);
        let widest_tie = settings
            .iter()
            .map(|s| s.tie_margin)
            .fold(f32::MIN, f32::max);
        let mut names: Vec<&str> = best.iter().flatten().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        let acceptable = !best.is_empty()
            && !(on(Family::Streets) && street_test.reading(first))
            && !(on(Family::Locators)
                && locates_by_another(tokens, first, |k| best[k].map(|c| c.name.as_str())))
            && !(on(Family::Turns) && turns_at(tokens, first))
            && !(on(Family::Namings)
                && !renamed_by_another(tokens, first, |k| best[k].map(|c| c.score)).is_empty())
            && !(on(Family::Splits)
                && splits_a_name(tokens, first, |e| {
                    &tops[texts.iter().position(|t| t == e).expect("resolved")]
                }))
            && names.windows(2).all(|w| w[0] != w[1])
            && !(on(Family::Appositions)
                && !appositions(
                    tokens,
                    &words.breaks,
                    first,
                    |e| tops[texts.iter().position(|t| t == e).expect("resolved")].first(),
                    |e, landmark| score_in(&texts, &all_scores, index, e, landmark),
                    |e, landmark| says_the_kind_of(index, e, landmark),
                )
                .is_empty())
            && best.iter().all(|c| c.is_some_and(|c| c.score >= strictest))
            && !first.lifted.expressions.iter().any(|e| {
                let top = &tops[texts.iter().position(|t| t == e).expect("resolved")];
                ties(index, e, top, widest_tie).len() > 1
            });
        let mut keep: Vec<bool> = vec![true; rest.len()];
        if acceptable {
            let first_sum: f32 = best.iter().flatten().map(|c| c.score).sum();
            let first_n = best.len() as f32;
            // A little slack, so rounding never drops a reading that could tie.
            const SLACK: f32 = 1e-3;
            // A span that widens one of the first reading's expressions that is no
            // near-exact name may be the name the head cut short (`widen_cut_short`): it is
            // resolved whatever its reading's chances, when it spells some name (only such a
            // span can pass `widen_cut_short`, and the trigram test is cheap beside the
            // embedding each new span's text costs).
            let cut_short = |(s, e): (usize, usize)| {
                first.spans.iter().zip(&best).any(|(&(fs, fe), b)| {
                    s <= fs
                        && e >= fe
                        && (s, e) != (fs, fe)
                        && b.is_some_and(|b| b.score < NEAR_NAME)
                }) && spells_some_name(index, &tokens[s..e].join(" "))
            };
            for (k, r) in keep.iter_mut().zip(rest) {
                let n = r.lifted.expressions.len() as f32;
                *k = r.spans.iter().any(|&span| cut_short(span))
                    || settings.iter().any(|s| {
                        r.log_prob + s.joint_weight * n * (1.0 - s.span_baseline) + SLACK
                            >= first.log_prob
                                + s.joint_weight * (first_sum - first_n * s.span_baseline)
                    });
            }
        }
        let mut flags = std::iter::once(true).chain(keep);
        readings.retain(|_| flags.next().unwrap_or(true));
        if readings.len() > 1 {
            resolve(&readings[1..], &mut texts, &mut tops, &mut all_scores)?;
        }
    }
    let streets: Vec<bool> = readings
        .iter()
        .map(|r| on(Family::Streets) && !street_test.streets_in(r).is_empty())
        .collect();
    let splits = readings
        .iter()
        .map(|r| {
            on(Family::Splits)
                && splits_a_name(tokens, r, |e| {
                    &tops[texts.iter().position(|t| t == e).expect("resolved")]
                })
        })
        .collect();
    // A landmark said only to locate another and a kind said only to name another are one
    // flag: each says which place another is.
    let located: Vec<Vec<(usize, usize)>> = readings
        .iter()
        .map(|r| {
            let best = |k: usize| {
                let e = &r.lifted.expressions[k];
                tops[texts.iter().position(|t| t == e).expect("resolved")].first()
            };
            let mut spans = Vec::new();
            if on(Family::Locators) {
                spans.extend(located_by_another(tokens, r, |k| {
                    best(k).map(|c| c.name.as_str())
                }));
            }
            if on(Family::Namings) {
                spans.extend(renamed_by_another(tokens, r, |k| best(k).map(|c| c.score)));
            }
            spans
        })
        .collect();
    let turned: Vec<Vec<(usize, usize)>> = readings
        .iter()
        .map(|r| {
            if on(Family::Turns) {
                turned_at(tokens, r)
            } else {
                Vec::new()
            }
        })
        .collect();
    let idle = (0..readings.len())
        .map(|i| {
            // Not the streets: a street said with its number is an address, a place ("go to
            // 67 george street"), and the street test only breaks ties.
            let mut spans: Vec<(usize, usize)> = [&located[i], &turned[i]]
                .into_iter()
                .flatten()
                .copied()
                .collect();
            spans.sort_unstable();
            spans.dedup();
            spans
        })
        .collect();
    Ok(Prepared {
        resolver,
        readings,
        streets,
        splits,
        locators: located.iter().map(|s| !s.is_empty()).collect(),
        turns: turned.iter().map(|s| !s.is_empty()).collect(),
        idle,
        texts,
        tops,
        scores: all_scores,
        tokens: words.tokens.clone(),
        breaks: words.breaks.clone(),
    })
}

/// The score of `landmark` (by name) for `text` among resolved `texts` and their `scores`.
pub(super) fn score_in(
    texts: &[String],
    scores: &[Vec<f32>],
    index: &LandmarkIndex,
    text: &str,
    landmark: &str,
) -> Option<f32> {
    let t = texts.iter().position(|x| x == text)?;
    let l = index
        .map
        .landmarks
        .iter()
        .position(|l| l.name == landmark)?;
    scores.get(t)?.get(l).copied()
}

/// A resolution score at or above which an expression is taken to say its landmark's name
/// in full, so no wider span is sought for it.
const NEAR_NAME: f32 = 0.9;
