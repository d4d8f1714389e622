//! The reading grounded under the joint settings (`Prepared::choose`): the best reading
//! whose every expression resolves, then the passes that let another reading stand in for
//! it (one that names each landmark once, drops a landmark that only locates another or a
//! restating description, widens a tied span), and the question or refusal when nothing
//! grounds. Also what `ground --explain` prints of the readings.

use crate::outdoor::language::ground::apposition::{appositions, says_the_kind_of};
use crate::outdoor::language::ground::overrides::{
    best_holding, idle_tied_spans, reads_all_of, restated_once, same_spans,
};
use crate::outdoor::language::ground::prepare::score_in;
use crate::outdoor::language::ground::spelling::spells;
use crate::outdoor::language::ground::ties::ties;
use crate::outdoor::language::ground::widen::{widen_cut_short, widen_tied};
use crate::outdoor::language::ground::{
    lifted_text, slot_index, JointSettings, OutdoorGrounding, OutdoorGroundingError, Prepared,
    ResolvedExpression,
};
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::no_good_match;
use crate::outdoor::language::rules::{on, Family};
use crate::outdoor::language::translate::minilm::Reading;
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::text::atom_name;

impl Prepared {
    /// Every reading considered, likeliest first, with each expression's best landmark: what
    /// `ground --explain` prints.
    pub fn explain(&self) -> Vec<String> {
        self.readings
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let places: Vec<String> = r
                    .lifted
                    .expressions
                    .iter()
                    .map(|e| {
                        let top = self
                            .texts
                            .iter()
                            .position(|t| t == e)
                            .and_then(|i| self.tops[i].first());
                        match top {
                            Some(c) => format!("{e:?} -> {} ({:.3})", c.name, c.score),
                            None => format!("{e:?} -> nothing"),
                        }
                    })
                    .collect();
                let flags = [
                    (self.streets[i], "names a street or the town"),
                    (self.splits[i], "splits a name"),
                    (self.locators[i], "locates by another"),
                    (self.turns[i], "turns at a landmark"),
                ];
                let street: String = flags
                    .iter()
                    .filter(|(on, _)| *on)
                    .map(|(_, what)| format!("  [{what}]"))
                    .collect();
                format!(
                    "{:8.3}  {}  {}{street}",
                    r.log_prob,
                    lifted_text(&r.lifted),
                    places.join(", ")
                )
            })
            .collect()
    }

    /// The score of `landmark` (by name) for the expression `text`, when both are known.
    fn score_for(&self, index: &LandmarkIndex, text: &str, landmark: &str) -> Option<f32> {
        score_in(&self.texts, &self.scores, index, text, landmark)
    }

    /// The best reading whose every expression resolves under `settings`, grounded.
    pub fn choose(
        &self,
        index: &LandmarkIndex,
        settings: &JointSettings,
    ) -> Result<OutdoorGrounding, OutdoorGroundingError> {
        let JointSettings {
            joint_weight,
            span_baseline,
            tie_margin,
            ..
        } = *settings;
        let (readings, texts, tops, resolver) =
            (&self.readings, &self.texts, &self.tops, self.resolver);
        let top_of = |e: &String| &tops[texts.iter().position(|t| t == e).expect("resolved")];
        let threshold = settings.threshold.unwrap_or(resolver.threshold());
        let mut best: Option<(f32, &Reading)> = None;
        // Every reading good in the pass that found one, with its total.
        let mut goods: Vec<(f32, &Reading)> = Vec::new();
        // Readings of that pass that would be good but name one landmark twice.
        let mut restating: Vec<(f32, &Reading)> = Vec::new();
        // Readings that would be good but for expressions that are no place of the task (a
        // landmark that locates another, one turned at), with their index.
        let mut idling: Vec<(f32, &Reading, usize)> = Vec::new();
        // A reading that makes a street a place ("fly down waterman street to norwood
        // house"), cuts one name in two, or makes a place of a landmark named only to say
        // where another is ("x next to y") or where to turn ("take a left at y") loses to
        // one that does not; only when every reading does is it taken.
        for allow_streets in [false, true] {
            restating.clear();
            for (i, r) in readings.iter().enumerate() {
                let mut total = r.log_prob;
                let suspect =
                    self.streets[i] || self.splits[i] || self.locators[i] || self.turns[i];
                let mut good = allow_streets || !suspect;
                let mut repeats = false;
                let mut places: Vec<&str> = Vec::new();
                for e in &r.lifted.expressions {
                    let best = top_of(e).first();
                    let score = best.map_or(f32::MIN, |c| c.score);
                    good &= score >= threshold;
                    total += joint_weight * (score - span_baseline);
                    // Two expressions on one landmark would repeat an atom ("i want pizza, go
                    // to nice slice"): some other reading says it better.
                    if let Some(c) = best {
                        repeats |= places.contains(&c.name.as_str());
                        places.push(&c.name);
                    }
                }
                if good && repeats {
                    restating.push((total, r));
                }
                if !allow_streets
                    && suspect
                    && !self.splits[i]
                    && !repeats
                    && !self.idle[i].is_empty()
                {
                    let fits = r
                        .lifted
                        .expressions
                        .iter()
                        .all(|e| top_of(e).first().is_some_and(|c| c.score >= threshold));
                    if fits {
                        idling.push((total, r, i));
                    }
                }
                let good = good && !repeats;
                if good {
                    goods.push((total, r));
                }
                if good && best.as_ref().is_none_or(|b| total > b.0) {
                    best = Some((total, r));
                }
            }
            if best.is_some() {
                break;
            }
        }
        // A reading that names one landmark twice, and is likelier than any good one, names
        // it once more to say which it is ("robinson hall, 64 waterman", "i want pizza, go to
        // nice slice"): the reading without the restatements (each landmark kept at its
        // best-resolving expression) says the task, when it is good, and when the restating
        // reading reads every word the good one reads as a place (a reading that left a
        // place out, "metcalf then bert, the old hunter lab" read as "bert" and "old hunter
        // lab", is not the task restated).
        restating.sort_by(|a, b| b.0.total_cmp(&a.0));
        let beaten = best;
        for &(total, restated) in restating.iter().filter(|_| on(Family::Restatements)) {
            if beaten.is_some_and(|b| total <= b.0) {
                break;
            }
            // The tagger's and CopyNet's readings hold no spans to keep.
            if restated.spans.len() != restated.lifted.expressions.len() {
                continue;
            }
            let covers = beaten.is_none_or(|(_, b)| reads_all_of(&self.tokens, restated, b));
            let kept = restated_once(restated, |e| top_of(e).first());
            if let (true, Some(once)) = (covers, best_holding(&goods, &kept)) {
                best = Some(once);
                break;
            }
        }
        // A reading whose only fault is an expression that is no place of the task ("the
        // school next to isabella's brick oven", "fly to the whitaker building at hamilton
        // school") means the reading without it, which wins as likely as it is, when it is
        // good and the faulty reading reads every place the best good one reads: the place a
        // locator names must not win for having been named.
        if best.is_some() && on(Family::IdleExpressions) {
            idling.sort_by(|a, b| b.0.total_cmp(&a.0));
            let beaten = best;
            for &(total, r, i) in &idling {
                if beaten.is_some_and(|b| total <= b.0) {
                    break;
                }
                if !beaten.is_none_or(|(_, b)| reads_all_of(&self.tokens, r, b)) {
                    continue;
                }
                let kept: Vec<(usize, usize)> = r
                    .spans
                    .iter()
                    .copied()
                    .filter(|span| !self.idle[i].contains(span))
                    .collect();
                if let Some(without) = best_holding(&goods, &kept) {
                    best = Some(without);
                    break;
                }
            }
        }
        // An expression said right after another over a comma that the other's landmark
        // fits about as well as its own best ("angel cakes, the cafe", "the park, le parc
        // spélugues") describes that landmark again: the reading without it says the task,
        // when it is good.
        if let Some((_, chosen)) = best.filter(|_| on(Family::Appositions)) {
            let again = appositions(
                &self.tokens,
                &self.breaks,
                chosen,
                |e| top_of(e).first(),
                |e, landmark| self.score_for(index, e, landmark),
                |e, landmark| says_the_kind_of(index, e, landmark),
            );
            if !again.is_empty() {
                let rest: Vec<(usize, usize)> = chosen
                    .spans
                    .iter()
                    .copied()
                    .filter(|span| !again.contains(span))
                    .collect();
                if let Some(fewer) = best_holding(&goods, &rest) {
                    best = Some(fewer);
                }
            }
        }
        // An expression that ties ("escola" with two schools on the map) may be a name the
        // span head cut short ("escola primária de são miguel"): a reading that only widens
        // such spans, and whose expressions then tie no more, says what the user said.
        let is_tied = |e: &String| ties(index, e, top_of(e), tie_margin).len() > 1;
        if let Some((_, chosen)) = best.filter(|_| on(Family::Widening)) {
            if chosen.lifted.expressions.iter().any(is_tied) {
                let widens = |r: &Reading| {
                    r.spans.len() == chosen.spans.len()
                        && r.spans != chosen.spans
                        && r.spans
                            .iter()
                            .zip(&chosen.spans)
                            .zip(&chosen.lifted.expressions)
                            .all(|((&(s, e), &(cs, ce)), expression)| {
                                (s, e) == (cs, ce) || (s <= cs && e >= ce && is_tied(expression))
                            })
                };
                if let Some(wider) = goods
                    .iter()
                    .filter(|(_, r)| widens(r) && !r.lifted.expressions.iter().any(is_tied))
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                {
                    best = Some(*wider);
                }
            }
        }
        // A tied expression that only restates a place another expression names ("the ice
        // cream place la vita e stracciatella", "my hotel is the fairfield inn": the tie holds
        // that place), or that fits nothing well ("to compare watch prices" -> Chopard 0.37,
        // tied), is no place of the task: the reading without it says the task, when it is
        // good and ties nowhere.
        if let Some((_, chosen)) = best.filter(|_| on(Family::IdleTies)) {
            let idle = idle_tied_spans(
                chosen,
                |e| top_of(e).first().map(|c| c.name.as_str()),
                |e| ties(index, e, top_of(e), tie_margin),
                span_baseline,
            );
            if !idle.is_empty() {
                let rest: Vec<(usize, usize)> = chosen
                    .spans
                    .iter()
                    .copied()
                    .filter(|span| !idle.contains(span))
                    .collect();
                let without = |r: &Reading| same_spans(&r.spans, &rest);
                if let Some(fewer) = goods
                    .iter()
                    .filter(|(_, r)| without(r) && !r.lifted.expressions.iter().any(is_tied))
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                {
                    best = Some(*fewer);
                }
            }
        }
        let Some((_, reading)) = best else {
            // Say why the most likely reading failed: an expression that matches nothing
            // well, else two expressions on one landmark.
            let Some(first) = readings.first() else {
                return Err(LtlModelError::NoExpression.into());
            };
            let expressions = &first.lifted.expressions;
            if let Some(failed) = expressions
                .iter()
                .find(|e| top_of(e).first().is_none_or(|c| c.score < threshold))
            {
                return Err(no_good_match(failed, threshold, top_of(failed)).into());
            }
            let best_name = |e: &String| top_of(e).first().map(|c| c.name.clone());
            for (i, a) in expressions.iter().enumerate() {
                if let Some(b) = expressions[i + 1..]
                    .iter()
                    .find(|b| best_name(b) == best_name(a))
                {
                    return Err(OutdoorGroundingError::OneLandmarkTwice {
                        first: a.clone(),
                        second: b.clone(),
                        landmark: best_name(a).unwrap_or_default(),
                    });
                }
            }
            // Scores that compare with nothing (NaN) are the one way left to get here.
            let e = expressions.first().ok_or(LtlModelError::NoExpression)?;
            return Err(no_good_match(e, threshold, top_of(e)).into());
        };
        let best_of = |e: &String| top_of(e).first().map(|c| (c.name.clone(), c.score));
        let widening = on(Family::Widening);
        let widened = widening
            .then(|| widen_tied(reading, readings, is_tied, best_of, threshold))
            .flatten();
        let reading = widened.as_ref().unwrap_or(reading);
        let spells_best = |e: &String| top_of(e).first().is_some_and(|c| spells(index, e, &c.name));
        let lengthened = widening
            .then(|| widen_cut_short(reading, readings, is_tied, best_of, spells_best))
            .flatten();
        let reading = lengthened.as_ref().unwrap_or(reading);
        let mut expressions = Vec::new();
        for e in &reading.lifted.expressions {
            let mut candidates = top_of(e).clone();
            let tied = ties(index, e, &candidates, tie_margin);
            if let [chosen] = &tied[..] {
                // A notable place may have won a tie from behind: it is the one meant.
                if let Some(at) = candidates.iter().position(|c| c.name == chosen.name) {
                    let c = candidates.remove(at);
                    candidates.insert(0, c);
                }
            }
            if tied.len() > 1 {
                return Err(OutdoorGroundingError::Ambiguous {
                    expression: e.clone(),
                    candidates: tied,
                });
            }
            expressions.push(ResolvedExpression {
                expression: e.clone(),
                candidates,
            });
        }
        let lifted = reading.lifted.clone();
        let grounded = lifted.formula.map_atoms(&mut |slot| {
            slot_index(slot)
                .and_then(|i| expressions.get(i))
                .map_or(slot.to_string(), |e| atom_name(&e.candidates[0].name))
        });
        Ok(OutdoorGrounding {
            lifted,
            expressions,
            grounded,
        })
    }
}
