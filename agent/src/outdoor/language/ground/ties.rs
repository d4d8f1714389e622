//! The candidates an expression's best one cannot be told from: a tie the user must
//! settle, unless one of them is notable or they are one place that OSM holds twice.

use crate::outdoor::language::ground::spelling::spells;
use crate::outdoor::language::names::lexical::{trim_expression, Trigrams};
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::Candidate;

/// A description shared by landmarks ("bakery") ties them within this margin when the
/// expression does not spell the best one's name.
pub const DESCRIPTION_TIE: f32 = 0.05;

/// Whether OSM links a landmark to Wikipedia or Wikidata: the casino of Monte Carlo, not the
/// hotel's gaming room. Geocoders rank by the same signal (Nominatim's importance).
fn notable(index: &LandmarkIndex, name: &str) -> bool {
    index
        .map
        .landmarks
        .iter()
        .find(|l| l.name == name)
        .is_some_and(|l| l.tags.contains_key("wikidata") || l.tags.contains_key("wikipedia"))
}

/// The candidates the best one cannot be told from: any within `tie_margin`, and, when the
/// expression does not spell the best one's name, those within `DESCRIPTION_TIE` that share
/// its description (two bakeries for "the bakery"). When a description ties several and just
/// one of them is notable, that one is meant ("the marina" of Monaco is Port Hercule).
pub(super) fn ties(
    index: &LandmarkIndex,
    expression: &str,
    candidates: &[Candidate],
    tie_margin: f32,
) -> Vec<Candidate> {
    let Some(best) = candidates.first() else {
        return Vec::new();
    };
    let categories = |name: &str| {
        index
            .map
            .landmarks
            .iter()
            .position(|l| l.name == name)
            .map(|i| &index.categories[i])
    };
    let best_categories = categories(&best.name);
    let spelt = spells(index, expression, &best.name);
    let tied = candidates
        .iter()
        .filter(|c| {
            let gap = best.score - c.score;
            let same_kind = !spelt
                && gap <= DESCRIPTION_TIE
                && best_categories.is_some_and(|b| {
                    b.description.is_some()
                        && categories(&c.name).is_some_and(|o| o.description == b.description)
                });
            gap <= tie_margin || same_kind
        })
        .cloned()
        .collect::<Vec<_>>();
    if tied.len() > 1 && !spelt {
        let mut notables = tied.iter().filter(|c| notable(index, &c.name));
        if let (Some(one), None) = (notables.next(), notables.next()) {
            return vec![one.clone()];
        }
    }
    if let Some(one) = one_place_twice(expression, &tied, categories) {
        return vec![one];
    }
    tied
}

/// A name's letters and digits alone, lowercased: "Miss'Opo" and "Miss Opo" are one spelling.
fn letters(name: &str) -> String {
    name.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// When every tied candidate is one spelling of one name (letters and digits equal, the same
/// description or none), they are one place that OSM holds twice (a node and its building,
/// "Miss Opo" and "Miss'Opo"); no word of the user's can tell them apart, and either is the
/// place meant. The one whose name the expression spells closest is taken (the better score
/// when that ties too).
pub(super) fn one_place_twice<'a>(
    expression: &str,
    tied: &[Candidate],
    categories: impl Fn(&str) -> Option<&'a crate::outdoor::language::names::describe::Categories>,
) -> Option<Candidate> {
    let (first, rest) = tied.split_first()?;
    if rest.is_empty() {
        return None;
    }
    let spelling = letters(&first.name);
    let description = categories(&first.name).map(|c| &c.description);
    let same = |c: &Candidate| {
        letters(&c.name) == spelling && categories(&c.name).map(|o| &o.description) == description
    };
    if spelling.is_empty() || !rest.iter().all(same) {
        return None;
    }
    let said = Trigrams::of(&trim_expression(expression));
    let closeness = |c: &Candidate| said.cosine(&Trigrams::of(&c.name));
    tied.iter()
        .enumerate()
        .max_by(|(i, a), (j, b)| {
            closeness(a)
                .total_cmp(&closeness(b))
                .then(a.score.total_cmp(&b.score))
                .then(j.cmp(i))
        })
        .map(|(_, c)| c.clone())
}
