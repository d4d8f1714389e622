//! The landmarks a command may name, and the ways of saying one: its name, misspelt or in
//! part, a description, its address, a street of the pool.

use crate::outdoor::language::names::describe::Categories;
use crate::outdoor::language::names::lexical::words;
use crate::outdoor::language::train::noise::slip;
use rand::seq::IndexedRandom;
use rand::Rng;
use std::collections::BTreeMap;

/// Everyday names for what OSM tags a place as, by the description's last words.
const SYNONYMS: [(&str, &[&str]); 14] = [
    (
        "pharmacy",
        &["drug store", "pharmacy", "medicine store", "chemist"],
    ),
    ("chemist shop", &["drug store", "chemist", "pharmacy"]),
    ("cafe", &["coffee shop", "cafe", "coffee place"]),
    (
        "fast food",
        &["fast food place", "burger joint", "fast food restaurant"],
    ),
    ("restaurant", &["restaurant", "place to eat", "eatery"]),
    ("bar", &["bar", "pub"]),
    ("pub", &["pub", "bar"]),
    ("bank", &["bank"]),
    ("supermarket shop", &["supermarket", "grocery store"]),
    ("convenience shop", &["convenience store", "corner store"]),
    ("place of worship", &["church", "place of worship"]),
    ("cinema", &["movie theater", "cinema"]),
    ("hotel", &["hotel"]),
    ("clothes shop", &["clothing store", "clothes shop"]),
];
const GENERIC_LAST: [&str; 14] = [
    "bakery",
    "cafe",
    "restaurant",
    "bar",
    "hotel",
    "pizza",
    "deli",
    "market",
    "store",
    "shop",
    "grill",
    "kitchen",
    "house",
    "coffee",
];

/// How a place was referred to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ExpressionKind {
    Name,
    Misspelt,
    Partial,
    Description,
    Address,
    NameAndKind,
}

/// The landmarks a generator may name, with what tells each apart.
pub struct Pool {
    pub landmarks: Vec<Categories>,
    /// How many landmarks share each description (a description names a place only when
    /// it is unique).
    description_counts: BTreeMap<String, usize>,
    /// How many landmark names contain each word.
    word_counts: BTreeMap<String, usize>,
    /// How many landmarks share each address.
    address_counts: BTreeMap<String, usize>,
    /// The streets of the landmarks' addresses, lowercased (for manoeuvres and locators).
    streets: Vec<String>,
}

impl Pool {
    pub fn new(landmarks: Vec<Categories>) -> Self {
        let mut description_counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut word_counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut address_counts: BTreeMap<String, usize> = BTreeMap::new();
        for c in &landmarks {
            if let Some(a) = &c.address {
                *address_counts.entry(a.to_lowercase()).or_default() += 1;
            }
            for d in descriptions(c) {
                *description_counts.entry(d).or_default() += 1;
            }
            let mut seen = words(&c.name);
            seen.sort();
            seen.dedup();
            for w in seen {
                *word_counts.entry(w).or_default() += 1;
            }
        }
        let mut streets: Vec<String> = landmarks
            .iter()
            .filter_map(|c| c.address.as_deref())
            .map(|a| {
                let w = words(a);
                let number = w
                    .first()
                    .is_some_and(|n| n.chars().any(|c| c.is_ascii_digit()));
                w[usize::from(number)..].join(" ")
            })
            .filter(|s| !s.is_empty())
            .collect();
        streets.sort();
        streets.dedup();
        Self {
            landmarks,
            description_counts,
            word_counts,
            address_counts,
            streets,
        }
    }
}

/// Street-kind words people drop or shorten ("thayer" for "Thayer Street").
const STREET_KINDS: [(&str, &str); 6] = [
    ("street", "st"),
    ("avenue", "ave"),
    ("boulevard", "blvd"),
    ("road", "rd"),
    ("place", "pl"),
    ("lane", "ln"),
];

/// A street as people say it: whole, its kind shortened, or the kind left off.
fn spoken_street(rng: &mut impl Rng, pool: &Pool) -> Option<String> {
    let street = pool.streets.choose(rng)?;
    let mut w: Vec<&str> = street.split(' ').collect();
    if let Some(&(kind, short)) = w
        .last()
        .and_then(|last| STREET_KINDS.iter().find(|(k, _)| k == last))
    {
        match rng.random_range(0..3) {
            0 if w.len() > 1 => {
                w.pop();
            }
            1 => {
                w.pop();
                w.push(short);
            }
            _ => debug_assert_eq!(w.last(), Some(&kind)),
        }
    }
    Some(w.join(" "))
}

/// `t` with `{S}` a street and `{C}` some landmark's name; `None` when the pool has no street.
pub(super) fn locate(rng: &mut impl Rng, pool: &Pool, t: &str) -> Option<String> {
    let mut out = t.to_string();
    if out.contains("{S}") {
        out = out.replace("{S}", &spoken_street(rng, pool)?);
    }
    if out.contains("{C}") {
        let c = pool.landmarks.choose(rng)?;
        out = out.replace("{C}", &words(&c.name).join(" "));
    }
    Some(out)
}

/// The spoken descriptions of a landmark: its description's last one or two words and their
/// everyday synonyms, "the <cuisine> place".
fn descriptions(c: &Categories) -> Vec<String> {
    let Some(d) = c.description.as_deref() else {
        return Vec::new();
    };
    let w = words(d);
    let mut out = Vec::new();
    if let Some(last) = w.last() {
        out.push(last.clone());
    }
    if w.len() >= 2 {
        out.push(w[w.len() - 2..].join(" "));
    }
    for (key, syn) in SYNONYMS {
        if d.ends_with(key) {
            out.extend(syn.iter().map(|s| s.to_string()));
        }
    }
    out.sort();
    out.dedup();
    out
}

/// A referring expression for `c`. `unique` asks for one that names only this landmark of
/// the pool (for evaluation rows); training does not care.
pub(super) fn expression(
    rng: &mut impl Rng,
    pool: &Pool,
    c: &Categories,
    unique: bool,
) -> (String, ExpressionKind, bool) {
    let spoken = if c.name.contains('&') && rng.random_bool(0.5) {
        c.name.replace('&', " and ")
    } else {
        c.name.clone()
    };
    let name = words(&spoken);
    let raw_name = if rng.random_bool(0.5) {
        name.join(" ")
    } else {
        spoken.replace('\'', "")
    };
    for _ in 0..4 {
        let roll = rng.random_range(0..100);
        match roll {
            0..=17 => {
                let options: Vec<String> = descriptions(c)
                    .into_iter()
                    .filter(|d| !unique || pool.description_counts.get(d) == Some(&1))
                    .collect();
                if let Some(d) = options.choose(rng) {
                    return (d.clone(), ExpressionKind::Description, true);
                }
            }
            18..=24 => {
                let shared = |a: &String| pool.address_counts.get(&a.to_lowercase()) != Some(&1);
                if let Some(a) = c.address.as_ref().filter(|a| !unique || !shared(a)) {
                    let a = a.to_lowercase();
                    let text = if rng.random_bool(0.5) {
                        format!("building at {a}")
                    } else {
                        a
                    };
                    return (text, ExpressionKind::Address, rng.random_bool(0.7));
                }
            }
            25..=36 if name.len() >= 2 => {
                // A partial name: the distinctive words without the kind ("tai pan" for
                // "Tai Pan Bakery"), or the first word.
                let part = if GENERIC_LAST.contains(&name[name.len() - 1].as_str()) {
                    name[..name.len() - 1].to_vec()
                } else {
                    name[..1].to_vec()
                };
                let distinctive = part
                    .iter()
                    .all(|w| pool.word_counts.get(w).is_some_and(|&n| n == 1) && w.len() > 2);
                if !unique || distinctive {
                    return (
                        part.join(" "),
                        ExpressionKind::Partial,
                        rng.random_bool(0.3),
                    );
                }
            }
            37..=52 => {
                let misspelt: Vec<String> = name.iter().map(|w| w.to_string()).collect();
                let i = rng.random_range(0..misspelt.len().max(1));
                let mut misspelt = misspelt;
                if let Some(w) = misspelt.get_mut(i) {
                    if w.len() >= 4 {
                        *w = slip(rng, w);
                        return (
                            misspelt.join(" "),
                            ExpressionKind::Misspelt,
                            rng.random_bool(0.4),
                        );
                    }
                }
            }
            53..=60 => {
                if let Some(d) = c.description.as_deref().map(words) {
                    if let Some(kind) = d.last() {
                        return (
                            format!("{} {kind}", name.join(" ")),
                            ExpressionKind::NameAndKind,
                            rng.random_bool(0.6),
                        );
                    }
                }
            }
            _ => return (raw_name, ExpressionKind::Name, rng.random_bool(0.4)),
        }
    }
    (raw_name, ExpressionKind::Name, rng.random_bool(0.4))
}
