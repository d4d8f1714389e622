//! Kind words: people ask for "the drug store", "the Chinese restaurant" or "the gas station",
//! and the map says `amenity=pharmacy`, `cuisine=chinese`, `amenity=fuel`. MiniLM puts some of
//! these pairs far apart ("sweet shop" is nearer "jewelry shop" than "confectionery shop"), so
//! the phrases of an expression that name a kind in OpenStreetMap's own vocabulary
//! ([`osm_kinds`]: the iD editor's presets, field options and the name-suggestion-index's
//! brands) are read as tags, and every landmark of that kind is lifted by `KIND_LIFT` times
//! how well it fits (to at least `KIND_FLOOR` times that): the tag match is scored jointly
//! with name similarity, so an address or a name said beside the kind word still tells two of
//! the kind apart, and two that stay close tie and are asked about, never chosen between
//! silently (`ground::ties`).
//!
//! Words the schema lacks or files only as a weak search term come from one lexicon file,
//! `assets/lexicon/everyday-kinds.tsv`, in the same format; it is the rule family
//! `hand-kinds`, switched off to measure what it adds (`rules`).
//!
//! [`osm_kinds`]: super::osm_kinds

use super::landmark_map::TaggedLandmark;
use super::lexical::words;
use super::osm_kinds::{Kind, OsmKinds};
use crate::outdoor::language::rules::{self, Family};
use std::collections::HashMap;
use std::sync::OnceLock;

/// What a landmark that fits the kind an expression asks for gains under `hybrid`, and the
/// least it then scores: above the refusal threshold and what loosely related descriptions
/// reach. Set on the hand-written tuning set (`assets/devset-crowd`), never on a blind set.
pub const KIND_LIFT: f32 = 0.2;
pub const KIND_FLOOR: f32 = 0.55;

/// A landmark's score once lifted for fitting the kind asked for by `fit` (0 to 1).
pub fn lifted_by(score: f32, fit: f32) -> f32 {
    if fit <= 0.0 {
        return score;
    }
    (score + KIND_LIFT * fit).clamp(KIND_FLOOR * fit, 1.0)
}

/// A landmark's score once lifted for being fully of the kind asked for.
pub fn lifted(score: f32) -> f32 {
    lifted_by(score, 1.0)
}

const HAND_LEXICON_TSV: &str = include_str!("../../../../../assets/lexicon/everyday-kinds.tsv");

fn hand_lexicon() -> &'static HashMap<String, Vec<Kind>> {
    static TABLE: OnceLock<HashMap<String, Vec<Kind>>> = OnceLock::new();
    TABLE.get_or_init(|| OsmKinds::from_tables(HAND_LEXICON_TSV, "").into_phrases())
}

/// Words that may follow the kind word of an expression, opening what qualifies it ("the
/// church on george street", "the diner, the american one").
const QUALIFIERS: [&str; 16] = [
    "on", "at", "in", "near", "by", "across", "next", "off", "along", "inside", "behind",
    "opposite", "with", "of", "from", "the",
];

/// The kinds an expression asks for by kind words: each phrase said, and the kinds it may
/// mean.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KindsAsked {
    pub phrases: Vec<String>,
    kinds: Vec<Vec<Kind>>,
}

impl KindsAsked {
    pub fn is_empty(&self) -> bool {
        self.phrases.is_empty()
    }
}

/// The kinds a phrase may mean, in the OSM table and, when it is on, the hand lexicon. A
/// word that ends many presets' names ("hall", "building") asks only for the kinds it is the
/// name or tag value of ("park" is `leisure=park`), never for those its search terms reach.
fn kinds_of(table: &OsmKinds, phrase: &[String], osm: bool) -> Vec<Kind> {
    let mut kinds: Vec<Kind> = Vec::new();
    if osm && rules::on(Family::OsmKinds) {
        let generic = matches!(phrase, [word] if table.is_generic(word));
        kinds.extend(
            table
                .phrase(phrase)
                .into_iter()
                .flatten()
                .filter(|k| !generic || k.strength >= 1.0)
                .cloned(),
        );
    }
    if rules::on(Family::HandKinds) {
        if let Some(more) = hand_lexicon().get(&phrase.join(" ")) {
            kinds.extend(more.iter().cloned());
        }
    }
    kinds
}

/// The kinds an expression asks for (none for a name alone). A phrase counts only where it
/// heads the expression: it ends it, or what follows is a qualifier or words that name no
/// kind but follow kind words ("store", "restaurant") and then the end or a qualifier.
/// "school groups all" asks for no school; "the school on hope street" and "the chinese
/// place" do.
///
/// OSM's vocabulary is wide ("brook", "library", "tower" are all presets), so its phrases
/// count only where the expression is a description and nothing else: every word before
/// the first qualifier, articles and generic words aside, is a kind phrase ("the chinese
/// restaurant on main street", "the drug store"). Where a name is said with the kind word
/// ("the sears building", "the sciences library"), the name decides, and only the hand
/// lexicon's everyday words lift.
pub fn kinds_asked(expression: &str) -> KindsAsked {
    let described = kinds_asked_with(expression, true);
    if described.covers_head(expression) {
        described
    } else {
        kinds_asked_with(expression, false)
    }
}

impl KindsAsked {
    /// Whether the phrases found are all the expression says before its first qualifier
    /// (articles and generic words aside).
    fn covers_head(&self, expression: &str) -> bool {
        let table = OsmKinds::shipped();
        let words = words(expression);
        let head: Vec<&String> = words
            .iter()
            // "the" opens a qualifier after a kind word ("the diner, the american one"), not
            // before it.
            .take_while(|w| w.as_str() == "the" || !QUALIFIERS.contains(&w.as_str()))
            .filter(|w| !ARTICLES.contains(&w.as_str()) && !table.is_generic(w))
            .collect();
        let said: Vec<String> = self
            .phrases
            .iter()
            .flat_map(|p| p.split(' ').map(str::to_string))
            .collect();
        !self.is_empty() && head.iter().all(|w| said.contains(w))
    }
}

/// Words that say no more than that a place is meant.
const ARTICLES: [&str; 4] = ["the", "a", "an", "that"];

fn kinds_asked_with(expression: &str, osm: bool) -> KindsAsked {
    let table = OsmKinds::shipped();
    let words = words(expression);
    let longest = table.longest_phrase().max(4);
    // The longest phrase starting at each word.
    let mut found: Vec<Option<(usize, Vec<Kind>)>> = vec![None; words.len()];
    for (at, slot) in found.iter_mut().enumerate() {
        for n in (1..=longest.min(words.len() - at)).rev() {
            let kinds = kinds_of(table, &words[at..at + n], osm);
            if !kinds.is_empty() {
                *slot = Some((n, kinds));
                break;
            }
        }
    }
    // From the right: whether what starts at each word may follow a phrase that heads.
    let mut heads_from = vec![false; words.len() + 1];
    heads_from[words.len()] = true;
    for at in (0..words.len()).rev() {
        let w = words[at].as_str();
        heads_from[at] = QUALIFIERS.contains(&w) || (table.is_generic(w) && heads_from[at + 1]);
    }
    let mut asked = KindsAsked::default();
    let mut at = 0;
    while at < words.len() {
        match &found[at] {
            Some((n, kinds)) if heads_from[at + n] => {
                asked.phrases.push(words[at..at + n].join(" "));
                asked.kinds.push(kinds.clone());
                at += n;
            }
            _ => at += 1,
        }
    }
    asked
}

/// How well a landmark fits the kinds asked for, 0 to 1: for each phrase the strength of the
/// best kind its tags (`a;b` lists read apart), its brand's tags or its name show, averaged over
/// the phrases. "Baltimore Civil War Museum" is a museum whatever its tags; a "Walgreens" with
/// no tags is a pharmacy by its brand.
pub fn kind_fit(landmark: &TaggedLandmark, asked: &KindsAsked) -> f32 {
    if asked.is_empty() {
        return 0.0;
    }
    let table = OsmKinds::shipped();
    let name = words(&landmark.name);
    let brands = rules::on(Family::OsmKinds);
    let brand_kinds: Vec<&Kind> = [
        landmark.tags.get("brand").map(|b| words(b)),
        Some(name.clone()),
    ]
    .into_iter()
    .flatten()
    .filter(|_| brands)
    .filter_map(|w| table.brand(&w))
    .flatten()
    .collect();
    let own = |key: &str| landmark.tags.get(key).cloned();
    let total: f32 = asked
        .phrases
        .iter()
        .zip(&asked.kinds)
        .map(|(phrase, kinds)| {
            if contains_phrase(&name, phrase) {
                return 1.0;
            }
            kinds
                .iter()
                .filter(|k| {
                    k.fits(&own)
                        || brand_kinds.iter().any(|b| {
                            k.fits(&|key: &str| {
                                b.tags
                                    .iter()
                                    .find(|(k2, _)| k2 == key)
                                    .map(|(_, v)| v.clone())
                            })
                        })
                })
                .map(|k| k.strength)
                .fold(0.0, f32::max)
        })
        .sum();
    total / asked.phrases.len() as f32
}

/// Whether a landmark is of a kind asked for at all.
pub fn is_of_kind(landmark: &TaggedLandmark, asked: &KindsAsked) -> bool {
    kind_fit(landmark, asked) > 0.0
}

/// Whether `phrase`'s words occur in `words`, together and in order.
fn contains_phrase(words: &[String], phrase: &str) -> bool {
    let phrase: Vec<&str> = phrase.split(' ').collect();
    words
        .windows(phrase.len())
        .any(|w| w.iter().zip(&phrase).all(|(a, b)| a == b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn landmark(tags: &[(&str, &str)]) -> TaggedLandmark {
        TaggedLandmark {
            name: "x".into(),
            tags: tags
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        }
    }

    #[test]
    fn everyday_words_name_osm_kinds() {
        let sweets = kinds_asked("the sweet shop");
        assert!(is_of_kind(&landmark(&[("shop", "confectionery")]), &sweets));
        assert!(!is_of_kind(&landmark(&[("shop", "jewelry")]), &sweets));
        let subs = kinds_asked("go to the sub place");
        assert!(is_of_kind(
            &landmark(&[("amenity", "fast_food"), ("cuisine", "burger;sandwich")]),
            &subs
        ));
    }

    #[test]
    fn osms_words_count_only_for_a_description_with_no_name_in_it() {
        let pharmacy = landmark(&[("amenity", "pharmacy")]);
        assert!(is_of_kind(&pharmacy, &kinds_asked("the apothecary")));
        assert!(is_of_kind(
            &pharmacy,
            &kinds_asked("the apothecary on hope street")
        ));
        // A name beside the kind word decides: "hope" is no kind.
        assert!(!is_of_kind(&pharmacy, &kinds_asked("the hope apothecary")));
    }

    #[test]
    fn a_name_that_says_the_kind_is_of_it() {
        let museums = kinds_asked("the civil war museum");
        let named = TaggedLandmark {
            name: "Baltimore Civil War Museum".into(),
            tags: [("historic".to_string(), "building".to_string())].into(),
        };
        assert!(is_of_kind(&named, &museums));
    }

    #[test]
    fn a_name_asks_for_no_kind_and_words_match_whole() {
        assert!(kinds_asked("tealuxe").is_empty());
        // "subway" is not "sub" (OSM's own word for a subway station, not a sandwich shop);
        // "gasoline" is not "gas".
        let sandwiches = landmark(&[("amenity", "fast_food"), ("cuisine", "sandwich")]);
        assert!(!is_of_kind(&sandwiches, &kinds_asked("subway")));
        assert!(is_of_kind(&sandwiches, &kinds_asked("the sub place")));
        let fuel = landmark(&[("amenity", "fuel")]);
        assert!(!is_of_kind(&fuel, &kinds_asked("gasoline alley")));
        assert!(is_of_kind(
            &fuel,
            &kinds_asked("the gas station on main street")
        ));
        // The kind word must head the expression.
        assert!(kinds_asked("school groups all").is_empty());
        assert!(!kinds_asked("the school on hope street").is_empty());
    }
}
