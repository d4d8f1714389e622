//! Everything about a map that resolution needs, computed once: each landmark's category
//! texts, trigrams, tf-idf vectors and MiniLM vectors. The MiniLM vectors are the expensive
//! part (seconds per thousand landmarks), so they are cached on disk (`embedding_cache`)
//! keyed by a hash of the encoder's version, its weights and the exact texts embedded; a map
//! whose text changes gets new vectors.

mod embedding_cache;

use crate::io::OutputError;
use crate::outdoor::language::encoder::embed::{
    normalise, EmbedError, SentenceEncoder, EMBEDDING_DIM,
};
use crate::outdoor::language::names::describe::Categories;
use crate::outdoor::language::names::gazetteer::Gazetteer;
use crate::outdoor::language::names::landmark_map::{LandmarkMap, TaggedLandmark};
use crate::outdoor::language::names::lexical::{TfIdf, Trigrams};
use crate::text::fold_accents;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum IndexError {
    #[error(transparent)]
    Embed(#[from] EmbedError),
    #[error("cannot write the embedding cache: {0}")]
    Cache(#[from] OutputError),
}

/// MiniLM vectors of each landmark under each of the landmark-resolution study's schemes, unit length.
#[derive(Debug, Clone)]
struct Vectors {
    name: Vec<Vec<f32>>,
    uniform: Vec<Vec<f32>>,
    combination: Vec<Vec<f32>>,
}

#[derive(Debug, Clone)]
pub struct LandmarkIndex {
    pub map: LandmarkMap,
    pub categories: Vec<Categories>,
    /// Trigrams of each landmark's names (its `name`, then the other names OSM gives it:
    /// `name:en`, `alt_name`, `official_name`, `short_name`), as written and without accents.
    pub name_trigrams: Vec<Vec<(String, Trigrams, Trigrams)>>,
    /// Every word of those names, lowercased and without accents: a word said that is none
    /// of them may be one with two letters swapped (`resolve::unswapped`).
    pub name_words: std::collections::HashSet<String>,
    /// Trigrams of each landmark's address, where it has one, with its house numbers.
    pub address_trigrams: Vec<Option<(Trigrams, Option<HouseNumbers>)>>,
    /// The initials of each landmark's name, where it has three or more telling words
    /// ("uel" for Urban Environmental Lab).
    pub acronyms: Vec<Option<String>>,
    /// The initials of the name's first three or more telling words where the name has more
    /// ("jcb" for John Carter Brown Library, "bccc" for Baltimore City Community College-Harbor
    /// Campus): people drop the kind and the campus.
    pub short_acronyms: Vec<Vec<String>>,
    /// The streets of the map's addresses: a referring expression that names one of them
    /// ("down waterman street") says where to fly, not where to go.
    pub streets: Vec<Street>,
    /// The towns the map's addresses give (`addr:city` on at least `CITY_MIN_ADDRESSES`
    /// landmarks), lowercased and without accents: an expression that is only one of them
    /// ("4050-618 porto, portugal", "the museu do porto porto.") names where the map is, not a
    /// place in it.
    pub cities: Vec<String>,
    pub tfidf: TfIdf,
    /// The map's names, for marking them in commands.
    pub gazetteer: Gazetteer,
    vectors: Option<Vectors>,
}

impl LandmarkIndex {
    /// Indexes a map; with an encoder the MiniLM vectors too, read from or written to
    /// `cache_dir` when given.
    pub fn build(
        map: LandmarkMap,
        encoder: Option<&SentenceEncoder>,
        cache_dir: Option<&Path>,
    ) -> Result<Self, IndexError> {
        let categories: Vec<Categories> = map.landmarks.iter().map(Categories::of).collect();
        let name_trigrams: Vec<Vec<(String, Trigrams, Trigrams)>> = map
            .landmarks
            .iter()
            .map(|l| {
                let gloss = crate::outdoor::language::names::gloss::english_gloss(&l.name);
                let others = other_names(l).filter(|v| *v != l.name);
                let names: Vec<&str> = std::iter::once(l.name.as_str())
                    .chain(others)
                    .chain(gloss.as_deref())
                    .collect();
                // "The Power Plant" is said "the power plant", whose article the resolver
                // trims: the name without its own article must match that as well.
                let without_article = names.iter().filter_map(|n| {
                    let trimmed = crate::outdoor::language::names::lexical::trim_expression(n);
                    (trimmed.len() < n.len()).then_some(trimmed)
                });
                names
                    .iter()
                    .map(|n| n.to_string())
                    .chain(without_article.collect::<Vec<_>>())
                    .map(|n| {
                        let grams = Trigrams::of(&n);
                        let folded = Trigrams::of(&fold_accents(&n));
                        (n, grams, folded)
                    })
                    .collect()
            })
            .collect();
        let name_words = name_trigrams
            .iter()
            .flatten()
            .flat_map(|(n, _, _)| crate::outdoor::language::names::lexical::words(&fold_accents(n)))
            .collect();
        let acronyms = map.landmarks.iter().map(|l| acronym(&l.name)).collect();
        let short_acronyms = map
            .landmarks
            .iter()
            .map(|l| short_acronyms(&l.name))
            .collect();
        let streets = streets_of(&map);
        let cities = cities_of(&map);
        let address_trigrams = map
            .landmarks
            .iter()
            .zip(&categories)
            .map(|(l, c)| {
                let numbers = l
                    .tags
                    .get("addr:housenumber")
                    .and_then(|n| HouseNumbers::parse(n));
                c.address.as_ref().map(|a| (Trigrams::of(a), numbers))
            })
            .collect();
        let documents: Vec<String> = categories
            .iter()
            .map(|c| c.combinations().last().cloned().unwrap_or_default())
            .collect();
        let tfidf = TfIdf::fit(&documents);
        // Every name OSM gives a place, so "ysl" (short_name of Saint Laurent) is read too.
        let gazetteer = Gazetteer::of_names(
            map.landmarks
                .iter()
                .flat_map(|l| std::iter::once(l.name.as_str()).chain(other_names(l))),
        );
        let vectors = match encoder {
            Some(encoder) => Some(embed_categories(&categories, encoder, cache_dir)?),
            None => None,
        };
        Ok(Self {
            map,
            categories,
            name_trigrams,
            name_words,
            address_trigrams,
            acronyms,
            short_acronyms,
            streets,
            cities,
            tfidf,
            gazetteer,
            vectors,
        })
    }

    /// Whether a referring expression is only the name of the town the map is in (`cities`),
    /// an article and punctuation aside.
    pub fn names_the_city(&self, expression: &str) -> bool {
        let words = crate::outdoor::language::names::lexical::words(&fold_accents(
            &crate::outdoor::language::names::lexical::trim_expression(expression),
        ));
        !words.is_empty() && self.cities.contains(&words.join(" "))
    }

    /// Whether a referring expression names one of the map's streets rather than a place:
    /// it spells a street (whole, or without its kind word: "thayer") at least as well as any
    /// landmark's name, or it follows a word of moving along one ("down", "along", "up").
    pub fn names_a_street(&self, expression: &str, word_before: Option<&str>) -> bool {
        // "both on allee francois blanc": a street's kind word before the expression, and
        // together they spell a street (the statue François Blanc is not where they are).
        if let Some(kind) = word_before.filter(|w| STREET_KINDS.contains(&fold_accents(w).as_str()))
        {
            if self.names_a_street(&format!("{kind} {expression}"), None) {
                return true;
            }
        }
        let words = crate::outdoor::language::names::lexical::words(&fold_accents(expression));
        let skip = words
            .iter()
            .take_while(|w| {
                ALONG_WORDS.contains(&w.as_str()) || STREET_PREPOSITIONS.contains(&w.as_str())
            })
            .count();
        let after_along = words[..skip]
            .iter()
            .any(|w| ALONG_WORDS.contains(&w.as_str()))
            || word_before.is_some_and(|w| ALONG_WORDS.contains(&w));
        let rest = &words[skip.min(words.len())..];
        if rest.is_empty() {
            return false;
        }
        let said = Trigrams::of(&rest.join(" "));
        let core: Vec<&str> = rest
            .iter()
            .map(String::as_str)
            .filter(|w| !STREET_KINDS.contains(w))
            .collect();
        let said_core = (!core.is_empty()).then(|| Trigrams::of(&core.join(" ")));
        let street = self
            .streets
            .iter()
            .map(|s| {
                let core = match (&s.core, &said_core) {
                    (Some(a), Some(b)) => a.cosine(b),
                    _ => 0.0,
                };
                s.whole.cosine(&said).max(core)
            })
            .fold(0.0, f32::max);
        // A street the map's addresses never give still ends in a street's word
        // ("albemarle street"), unless it is some landmark's name.
        let says_street = rest
            .last()
            .is_some_and(|w| STREET_KINDS[..SPOKEN_STREET_KINDS].contains(&w.as_str()));
        if street < STREET_MATCH && !says_street {
            return false;
        }
        let street = street.max(if says_street { STREET_MATCH } else { 0.0 });
        let name = self
            .name_trigrams
            .iter()
            .flatten()
            .map(|(_, _, g)| g.cosine(&said))
            .fold(0.0, f32::max);
        after_along || street > name
    }

    pub fn has_vectors(&self) -> bool {
        self.vectors.is_some()
    }

    /// Name vectors; `None` when the index was built without the sentence encoder.
    pub fn name_vectors(&self) -> Option<&[Vec<f32>]> {
        self.vectors.as_ref().map(|v| v.name.as_slice())
    }

    /// Vectors of all category texts averaged; `None` without the encoder.
    pub fn uniform_vectors(&self) -> Option<&[Vec<f32>]> {
        self.vectors.as_ref().map(|v| v.uniform.as_slice())
    }

    /// Vectors of every category combination; `None` without the encoder.
    pub fn combination_vectors(&self) -> Option<&[Vec<f32>]> {
        self.vectors.as_ref().map(|v| v.combination.as_slice())
    }
}

/// Words an acronym skips ("Consulate of Belgium" -> "cb").
const ACRONYM_SKIPS: [&str; 12] = [
    "of", "the", "and", "for", "at", "in", "on", "de", "du", "des", "la", "le",
];

/// The initials of a name of three or more telling words, lowercased.
pub fn acronym(name: &str) -> Option<String> {
    let initials = initials(name);
    (initials.chars().count() >= 3 && initials.chars().all(char::is_alphabetic)).then_some(initials)
}

fn initials(name: &str) -> String {
    crate::outdoor::language::names::lexical::words(name)
        .iter()
        .filter(|w| !ACRONYM_SKIPS.contains(&w.as_str()))
        .filter_map(|w| w.chars().next())
        .collect()
}

/// The initials of each prefix of three or more telling words, shorter than the whole name's.
pub fn short_acronyms(name: &str) -> Vec<String> {
    let Some(whole) = acronym(name) else {
        return Vec::new();
    };
    let n = whole.chars().count();
    (3..n).map(|k| whole.chars().take(k).collect()).collect()
}

/// A street of the map, whole ("waterman street") and as people shorten it ("waterman").
#[derive(Debug, Clone)]
pub struct Street {
    pub name: String,
    pub whole: Trigrams,
    /// The name without its kind word ("street", "avenue", "boulevard", ...), if it has one.
    pub core: Option<Trigrams>,
}

/// Words of moving along a street ("fly down thayer", "head west along waterman street").
const ALONG_WORDS: [&str; 7] = ["down", "up", "along", "onto", "via", "across", "through"];

/// How many of `STREET_KINDS`, from the first, make an expression a street's name even where
/// no address of the map gives it ("place", "square" and "way" name landmarks too often).
const SPOKEN_STREET_KINDS: usize = 9;

/// Words before a street that say nothing of moving along it ("on thayer", "the waterman").
const STREET_PREPOSITIONS: [&str; 5] = ["on", "at", "in", "to", "the"];

/// Trigram cosine at or above which an expression spells a street.
const STREET_MATCH: f32 = 0.8;

/// The words that say a name is a street's, those people say of any street first.
pub const STREET_KINDS: [&str; 24] = [
    "street",
    "st",
    "avenue",
    "ave",
    "boulevard",
    "blvd",
    "road",
    "rd",
    "lane",
    "place",
    "drive",
    "way",
    "square",
    "rue",
    "avenida",
    "rua",
    "calle",
    "quai",
    "allee",
    "chemin",
    "impasse",
    "promenade",
    "travessa",
    "largo",
];

/// How many landmarks must give a town as their `addr:city` for it to be the map's town
/// (a stray address elsewhere does not make a town's name a non-place).
const CITY_MIN_ADDRESSES: usize = 3;

/// The towns of the map's addresses (`LandmarkIndex::cities`).
fn cities_of(map: &LandmarkMap) -> Vec<String> {
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    for l in &map.landmarks {
        if let Some(city) = l.tags.get("addr:city") {
            let words = crate::outdoor::language::names::lexical::words(&fold_accents(city));
            if !words.is_empty() {
                *counts.entry(words.join(" ")).or_default() += 1;
            }
        }
    }
    counts
        .into_iter()
        .filter(|&(_, n)| n >= CITY_MIN_ADDRESSES)
        .map(|(city, _)| city)
        .collect()
}

fn streets_of(map: &LandmarkMap) -> Vec<Street> {
    let names: BTreeSet<String> = map
        .landmarks
        .iter()
        .filter_map(|l| l.tags.get("addr:street"))
        .map(|s| s.trim().to_lowercase())
        .filter(|s| !s.is_empty())
        .collect();
    names
        .into_iter()
        .map(|name| {
            // Streets are told by their spelling without accents ("allee francois blanc").
            let name = fold_accents(&name);
            let words = crate::outdoor::language::names::lexical::words(&name);
            let core: Vec<&str> = words
                .iter()
                .map(String::as_str)
                .filter(|w| !STREET_KINDS.contains(w))
                .collect();
            let core = (!core.is_empty() && core.len() < words.len())
                .then(|| Trigrams::of(&core.join(" ")));
            Street {
                whole: Trigrams::of(&name),
                core,
                name,
            }
        })
        .collect()
}

/// Tags that name a place besides `name`: an English name on a map in another language
/// ("Port Hercules"), the name people use ("MoMA"), the name it had ("the old hunter lab"),
/// or its building's name ("Partridge Hall" for the Brown Center for Students of Color).
const OTHER_NAME_KEYS: [&str; 6] = [
    "name:en",
    "alt_name",
    "official_name",
    "short_name",
    "old_name",
    "addr:housename",
];

/// The names `OTHER_NAME_KEYS` give a landmark (a `;` list read as several), none empty.
fn other_names(landmark: &TaggedLandmark) -> impl Iterator<Item = &str> {
    OTHER_NAME_KEYS
        .iter()
        .filter_map(|k| landmark.tags.get(*k))
        .flat_map(|v| v.split(';'))
        .map(str::trim)
        .filter(|v| !v.is_empty())
}

/// The house numbers an address covers: `97`, a range `75-91`, or the first of a list
/// (`10;12`), as an inclusive range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HouseNumbers {
    pub first: u32,
    pub last: u32,
}

impl HouseNumbers {
    pub fn parse(text: &str) -> Option<Self> {
        let first_item = text.split([';', ',']).next()?.trim();
        let digits = |s: &str| -> Option<u32> {
            let d: String = s.trim().chars().take_while(char::is_ascii_digit).collect();
            d.parse().ok()
        };
        match first_item.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (digits(a)?, digits(b)?);
                Some(Self {
                    first: a.min(b),
                    last: a.max(b),
                })
            }
            None => digits(first_item).map(|n| Self { first: n, last: n }),
        }
    }

    pub fn contains(self, n: u32) -> bool {
        (self.first..=self.last).contains(&n)
    }
}

fn mean(vectors: &[&Vec<f32>]) -> Vec<f32> {
    let mut out = vec![0.0; EMBEDDING_DIM];
    for v in vectors {
        out.iter_mut().zip(v.iter()).for_each(|(o, x)| *o += x);
    }
    normalise(&mut out);
    out
}

fn embed_categories(
    categories: &[Categories],
    encoder: &SentenceEncoder,
    cache_dir: Option<&Path>,
) -> Result<Vectors, IndexError> {
    let unique: BTreeSet<String> = categories
        .iter()
        .flat_map(Categories::combinations)
        .collect();
    let texts: Vec<String> = unique.into_iter().collect();
    let embedded = match cache_dir {
        Some(dir) => embedding_cache::cached_embeddings(&texts, encoder, dir)?,
        None => encoder.embed_many(&texts, 64)?,
    };
    let table: BTreeMap<&str, &Vec<f32>> = texts
        .iter()
        .map(String::as_str)
        .zip(embedded.iter())
        .collect();
    let lookup = |t: &str| table[t];
    let mut name = Vec::new();
    let mut uniform = Vec::new();
    let mut combination = Vec::new();
    for c in categories {
        name.push(lookup(&c.name).clone());
        let singles: Vec<&Vec<f32>> = std::iter::once(&c.name)
            .chain(c.address.as_ref())
            .chain(c.description.as_ref())
            .map(|t| lookup(t))
            .collect();
        uniform.push(mean(&singles));
        let combos: Vec<&Vec<f32>> = c.combinations().iter().map(|t| lookup(t)).collect();
        combination.push(mean(&combos));
    }
    Ok(Vectors {
        name,
        uniform,
        combination,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn index_of(json: &str) -> LandmarkIndex {
        LandmarkIndex::build(LandmarkMap::from_json(json).unwrap(), None, None).unwrap()
    }

    #[test]
    fn initials_of_long_names_only() {
        assert_eq!(acronym("Urban Environmental Lab").as_deref(), Some("uel"));
        assert_eq!(
            acronym("Consulate of the Republic of Belgium").as_deref(),
            Some("crb")
        );
        assert_eq!(acronym("Nice Slice"), None);
        assert_eq!(acronym("Pier 4 Building"), None);
    }

    #[test]
    fn streets_are_told_from_places() {
        let index = index_of(
            r#"{
            "Norwood House": {"addr:street": "Waterman Street"},
            "Boulevard des Moulins": {"place": "square", "addr:street": "Boulevard des Moulins"},
            "Keeney Quad": {"building": "dormitory"}
        }"#,
        );
        assert!(index.names_a_street("waterman street", None));
        assert!(index.names_a_street("down waterman", None));
        assert!(index.names_a_street("waterman st", Some("along")));
        assert!(
            index.names_a_street("albemarle street", None),
            "a street's word"
        );
        assert!(!index.names_a_street("norwood house", None));
        assert!(!index.names_a_street("keeney quad", Some("down")));
        // A landmark named like its street is a place, unless flown along.
        assert!(!index.names_a_street("boulevard des moulins", None));
        assert!(index.names_a_street("boulevard des moulins", Some("up")));
    }

    #[test]
    fn the_town_of_the_maps_addresses_names_no_place_in_it() {
        let index = index_of(
            r#"{
            "Dot Club": {"addr:city": "Porto", "amenity": "nightclub"},
            "Base": {"addr:city": "Porto", "amenity": "bar"},
            "Café Luso": {"addr:city": "Pórto", "amenity": "cafe"},
            "Casa": {"addr:city": "Gaia", "amenity": "cafe"},
            "Porto.": {"tourism": "attraction"}
        }"#,
        );
        assert_eq!(index.cities, ["porto"]);
        assert!(index.names_the_city("porto"));
        assert!(index.names_the_city("Porto."));
        assert!(!index.names_the_city("porto downtown"));
        assert!(!index.names_the_city("gaia"), "one address makes no town");
    }
}
