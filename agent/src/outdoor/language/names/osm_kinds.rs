//! OpenStreetMap's own words for kinds of place, as data: `assets/osm-kinds/kinds.tsv` (from the
//! iD editor's tagging schema: each preset's English name, aliases and search terms, its tag
//! values, the `cuisine` and `religion` options) and `assets/osm-kinds/brands.tsv` (brand names
//! from the name-suggestion-index with the tags of their kind). `scripts/build-osm-kinds.py`
//! builds both from pinned packages; see `assets/osm-kinds/SOURCES.md` for their licences.
//!
//! The tables are compiled in, so a kind word means the same in every city, in tests and in the
//! fuzzers, with no file to find at run time.

use std::collections::{HashMap, HashSet};
use std::sync::OnceLock;

const KINDS_TSV: &str = include_str!("../../../../../assets/osm-kinds/kinds.tsv");
const BRANDS_TSV: &str = include_str!("../../../../../assets/osm-kinds/brands.tsv");

/// A kind as tags: every tag of the conjunction must be on the landmark.
#[derive(Debug, Clone, PartialEq)]
pub struct Kind {
    pub tags: Vec<(String, String)>,
    /// 1 for a preset's name, alias, tag value or field option; less for a search term.
    pub strength: f32,
}

impl Kind {
    /// Whether a landmark with these tags is of this kind (`a;b` values read apart).
    pub fn fits(&self, tags: &dyn Fn(&str) -> Option<String>) -> bool {
        self.tags.iter().all(|(key, value)| {
            tags(key).is_some_and(|v| v.split(';').any(|part| part.trim() == value))
        })
    }
}

/// The two tables, read once.
#[derive(Debug, Default)]
pub struct OsmKinds {
    /// Phrase (words joined by single spaces) -> the kinds it may mean.
    phrases: HashMap<String, Vec<Kind>>,
    /// The most words in one phrase.
    longest: usize,
    /// Brand name (words joined by single spaces) -> the kinds of its shops.
    brands: HashMap<String, Vec<Kind>>,
    /// Words that end many presets' names ("store", "office"): they name no kind themselves,
    /// but may follow a kind word.
    generic: HashSet<String>,
}

fn parse_kinds(alternatives: &str) -> Vec<Kind> {
    alternatives
        .split('|')
        .filter_map(|alt| {
            let (tags, strength) = match alt.split_once('@') {
                Some((tags, s)) => (tags, s.parse().ok()?),
                None => (alt, 1.0),
            };
            let tags = tags
                .split('&')
                .map(|kv| {
                    kv.split_once('=')
                        .map(|(k, v)| (k.to_string(), v.to_string()))
                })
                .collect::<Option<Vec<_>>>()?;
            Some(Kind { tags, strength })
        })
        .collect()
}

fn parse_table(text: &str) -> HashMap<String, Vec<Kind>> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_once('\t'))
        .map(|(key, alts)| (key.to_string(), parse_kinds(alts)))
        .filter(|(_, kinds)| !kinds.is_empty())
        .collect()
}

impl OsmKinds {
    /// The shipped tables.
    pub fn shipped() -> &'static OsmKinds {
        static TABLES: OnceLock<OsmKinds> = OnceLock::new();
        TABLES.get_or_init(|| OsmKinds::from_tables(KINDS_TSV, BRANDS_TSV))
    }

    pub fn from_tables(kinds: &str, brands: &str) -> Self {
        let phrases = parse_table(kinds);
        let longest = phrases
            .keys()
            .map(|p| p.split(' ').count())
            .max()
            .unwrap_or(0);
        let generic = kinds
            .lines()
            .find_map(|l| l.strip_prefix("#generic\t"))
            .map(|w| w.split(' ').map(str::to_string).collect())
            .unwrap_or_default();
        Self {
            phrases,
            longest,
            brands: parse_table(brands),
            generic,
        }
    }

    /// Its phrases alone (for a lexicon in the same format).
    pub fn into_phrases(self) -> HashMap<String, Vec<Kind>> {
        self.phrases
    }

    /// Whether a word names no kind but may follow one ("store" in "medicine store").
    pub fn is_generic(&self, word: &str) -> bool {
        self.generic.contains(word)
    }

    /// The kinds a phrase (already in words) may mean.
    pub fn phrase(&self, words: &[String]) -> Option<&[Kind]> {
        if words.is_empty() || words.len() > self.longest {
            return None;
        }
        self.phrases.get(&words.join(" ")).map(Vec::as_slice)
    }

    pub fn longest_phrase(&self) -> usize {
        self.longest
    }

    /// The kinds of the brand a landmark is called by (its `brand` tag or its name).
    pub fn brand(&self, name_words: &[String]) -> Option<&[Kind]> {
        self.brands.get(&name_words.join(" ")).map(Vec::as_slice)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split(' ').map(str::to_string).collect()
    }

    #[test]
    fn the_shipped_table_knows_osms_words_for_a_pharmacy_and_a_cuisine() {
        let t = OsmKinds::shipped();
        let pharmacy = t.phrase(&words("pharmacy")).expect("pharmacy is a preset");
        let tags = |k: &str| (k == "amenity").then(|| "pharmacy".to_string());
        assert!(pharmacy.iter().any(|k| k.fits(&tags) && k.strength == 1.0));
        let chinese = t
            .phrase(&words("chinese"))
            .expect("chinese is a cuisine option");
        let tags = |k: &str| (k == "cuisine").then(|| "vietnamese;chinese".to_string());
        assert!(chinese.iter().any(|k| k.fits(&tags)));
        let drug_store = t
            .phrase(&words("drug store"))
            .expect("a search term of pharmacy");
        assert!(drug_store.iter().all(|k| k.strength < 1.0));
    }

    #[test]
    fn a_brand_has_the_kind_of_its_shops() {
        let t = OsmKinds::shipped();
        let walgreens = t.brand(&words("walgreens")).expect("a brand of the index");
        let tags = |k: &str| match k {
            "amenity" | "healthcare" => Some("pharmacy".to_string()),
            _ => None,
        };
        assert!(walgreens.iter().any(|k| k.fits(&tags)));
        assert!(t.brand(&words("no such brand here")).is_none());
    }

    #[test]
    fn a_conjunction_needs_every_tag() {
        let kinds = parse_kinds("amenity=restaurant&cuisine=chinese|cuisine=chinese@0.5");
        assert_eq!(kinds.len(), 2);
        assert_eq!(kinds[1].strength, 0.5);
        let restaurant = |k: &str| (k == "amenity").then(|| "restaurant".to_string());
        assert!(!kinds[0].fits(&restaurant));
        assert!(!kinds[1].fits(&restaurant));
        let both = |k: &str| match k {
            "amenity" => Some("restaurant".to_string()),
            "cuisine" => Some("chinese".to_string()),
            _ => None,
        };
        assert!(kinds[0].fits(&both));
    }
}
