//! The three categories of text a landmark offers a referring expression, following
//! the landmark-resolution study: its name, its address (`addr:housenumber` + `addr:street`) and a description made
//! from the tags that say what kind of place it is (amenity, shop, cuisine, ...).

use crate::outdoor::language::names::landmark_map::TaggedLandmark;

/// Tags whose values describe what a place is, in the order they are read out.
const DESCRIPTION_KEYS: [&str; 16] = [
    "cuisine",
    "amenity",
    "shop",
    "leisure",
    "tourism",
    // "the calder sculpture", "the vasarely mosaic": an artwork is known by its kind and
    // its artist.
    "artwork_type",
    "artist_name",
    "historic",
    "office",
    "craft",
    "sport",
    "religion",
    "denomination",
    "building",
    "designation",
    "brand",
];

/// Tags of free text about the place, read after the kinds.
const FREE_TEXT_KEYS: [&str; 2] = ["description", "note"];

/// How many words of a free-text tag are read.
const FREE_TEXT_WORDS: usize = 8;

/// Values that say nothing about the kind of place.
const EMPTY_VALUES: [&str; 4] = ["yes", "no", "true", "false"];

/// The text of each category, `None` where the landmark's tags are silent.
#[derive(Debug, Clone, PartialEq)]
pub struct Categories {
    pub name: String,
    pub address: Option<String>,
    pub description: Option<String>,
}

impl Categories {
    pub fn of(landmark: &TaggedLandmark) -> Self {
        let tag = |k: &str| {
            landmark
                .tags
                .get(k)
                .map(|v| v.trim())
                .filter(|v| !v.is_empty())
        };
        let address = match (tag("addr:housenumber"), tag("addr:street")) {
            (Some(n), Some(s)) => Some(format!("{n} {s}")),
            (None, Some(s)) => Some(s.to_string()),
            _ => None,
        };
        let mut words: Vec<String> = Vec::new();
        for key in DESCRIPTION_KEYS {
            let Some(value) = tag(key) else { continue };
            for part in value.split(';') {
                let part = part.trim().replace('_', " ").to_lowercase();
                let informative = !EMPTY_VALUES.contains(&part.as_str()) && !part.is_empty();
                // `shop=books` reads better as "books shop" than as "books".
                let text = match key {
                    "shop" if informative => format!("{part} shop"),
                    "building" if informative => format!("{part} building"),
                    "religion" if informative => format!("{part} place of worship"),
                    // `historic=ship` is a historic ship, `tourism=attraction` a tourist one.
                    "historic" if informative => format!("historic {part}"),
                    "tourism" if part == "attraction" => "tourist attraction".to_string(),
                    _ => part,
                };
                if informative && !words.contains(&text) {
                    words.push(text);
                }
            }
        }
        // A consulate or embassy is said by the country it serves ("the irish consulate").
        if tag("diplomatic").is_some() || tag("office") == Some("diplomatic") {
            if let Some(country) =
                tag("country").and_then(crate::outdoor::language::names::countries::spoken)
            {
                let text = format!("{} {country}", tag("diplomatic").unwrap_or("diplomatic"));
                if !words.contains(&text) {
                    words.push(text);
                }
            }
        }
        // A name in French or Portuguese read in English words ("gardens of the little
        // afrique"), for the encoder, which reads English.
        if let Some(gloss) = crate::outdoor::language::names::gloss::english_gloss(&landmark.name) {
            if !words.contains(&gloss) {
                words.push(gloss);
            }
        }
        // What a mapper wrote of the place in words ("Formerly the Third World Center",
        // "Korean hair salon"), its first words only: the rest is often opening times,
        // prices or the history of the building.
        for key in FREE_TEXT_KEYS {
            let Some(value) = tag(key) else { continue };
            let first: Vec<&str> = value.split_whitespace().take(FREE_TEXT_WORDS).collect();
            let text = first.join(" ").to_lowercase();
            if !text.is_empty() && !words.contains(&text) {
                words.push(text);
            }
        }
        Self {
            name: landmark.name.trim().to_string(),
            address,
            description: (!words.is_empty()).then(|| words.join(" ")),
        }
    }

    /// Texts of every non-empty combination of the categories present (name alone, name +
    /// address, ...): the landmark-resolution study averages the vectors of all of them.
    pub fn combinations(&self) -> Vec<String> {
        let parts: Vec<&str> = [
            Some(self.name.as_str()),
            self.address.as_deref(),
            self.description.as_deref(),
        ]
        .into_iter()
        .flatten()
        .collect();
        let mut out = Vec::new();
        for mask in 1..(1u32 << parts.len()) {
            let chosen: Vec<&str> = (0..parts.len())
                .filter(|i| mask & (1 << i) != 0)
                .map(|i| parts[i])
                .collect();
            out.push(chosen.join(" "));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn landmark(name: &str, tags: &[(&str, &str)]) -> TaggedLandmark {
        TaggedLandmark {
            name: name.into(),
            tags: tags
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect::<BTreeMap<_, _>>(),
        }
    }

    #[test]
    fn categories_read_name_address_and_kind() {
        let c = Categories::of(&landmark(
            "Taipan Bakery",
            &[
                ("shop", "bakery"),
                ("cuisine", "chinese"),
                ("building", "yes"),
                ("addr:housenumber", "194"),
                ("addr:street", "Canal Street"),
            ],
        ));
        assert_eq!(c.address.as_deref(), Some("194 Canal Street"));
        assert_eq!(c.description.as_deref(), Some("chinese bakery shop"));
        assert_eq!(c.combinations().len(), 7);
        assert!(c
            .combinations()
            .contains(&"Taipan Bakery 194 Canal Street chinese bakery shop".to_string()));
    }

    #[test]
    fn artworks_consulates_foreign_names_and_notes_are_described() {
        let described = |name: &str, tags: &[(&str, &str)]| {
            Categories::of(&landmark(name, tags))
                .description
                .unwrap_or_default()
        };
        assert_eq!(
            described(
                "Quatre Lances",
                &[
                    ("tourism", "artwork"),
                    ("artwork_type", "installation"),
                    ("artist_name", "Alexander Calder")
                ]
            ),
            "artwork installation alexander calder"
        );
        assert_eq!(
            described(
                "Consulat honoraire d'Irlande",
                &[
                    ("office", "diplomatic"),
                    ("diplomatic", "consulate"),
                    ("country", "IE")
                ]
            ),
            // office=diplomatic, then the country, then the name glossed.
            "diplomatic consulate ireland irish consulate honoraire dirlande"
        );
        assert_eq!(
            described(
                "BERT",
                &[(
                    "note",
                    "Formerly the Hunter lab, renamed in 2019 after a long debate"
                )]
            ),
            "formerly the hunter lab, renamed in 2019 after"
        );
    }

    #[test]
    fn a_bare_landmark_has_only_its_name() {
        let c = Categories::of(&landmark("Thayer Street", &[("building", "yes")]));
        assert_eq!(c.combinations(), vec!["Thayer Street".to_string()]);
    }
}
