//! Landmark maps as the language side sees them: landmark name -> OSM tags, read from the JSON
//! that `aerie-agent landmarks` exports, plus the naming rules the evaluation contract fixes
//! (map file keys, formula atoms).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum LandmarkMapError {
    #[error("cannot read landmark map {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a landmark map (a JSON object of name -> {{tag: value}}): {detail}")]
    NotNameToTags { path: PathBuf, detail: String },
    #[error("landmark map {path} has no landmarks")]
    Empty { path: PathBuf },
}

/// One landmark: its name and its OSM tags (name excluded).
#[derive(Debug, Clone, PartialEq)]
pub struct TaggedLandmark {
    pub name: String,
    pub tags: BTreeMap<String, String>,
}

/// The landmarks of one map, sorted by name so every derived order is stable.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkMap {
    pub landmarks: Vec<TaggedLandmark>,
    /// Names that were one formula atom, and what became of them.
    pub reconciled: Reconciled,
}

/// Landmarks whose names are one formula atom ("Corner Deli" and "Corner DELI": the atom
/// folds case, spaces and apostrophes). Maps come as they come, so such a map is never refused:
/// names of one place are merged, names of different places are told apart.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reconciled {
    /// `(kept, dropped)`: two names of one place (no address tells them apart); the kept one
    /// carries the tags of both, its own first.
    pub merged: Vec<(String, String)>,
    /// `(as the map spells it, new name)`: different places (their addresses differ), each
    /// named by its street, or numbered where the street does not tell them apart.
    pub renamed: Vec<(String, String)>,
}

impl Reconciled {
    /// The atom a reference formula written against the map as it came uses for `atom`: a
    /// renamed landmark's atom goes back to the one its name had. Any other atom is itself.
    pub fn original_atom(&self, atom: &str) -> String {
        self.renamed
            .iter()
            .find(|(_, new)| crate::text::atom_name(new) == atom)
            .map(|(old, _)| crate::text::atom_name(old))
            .unwrap_or_else(|| atom.to_string())
    }
}

impl LandmarkMap {
    /// Reads a name -> tags JSON file; rejects anything else with the reason.
    pub fn load(path: &Path) -> Result<Self, LandmarkMapError> {
        let text = std::fs::read_to_string(path).map_err(|source| LandmarkMapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text).map_err(|e| match e {
            LandmarkMapError::NotNameToTags { detail, .. } => LandmarkMapError::NotNameToTags {
                path: path.to_path_buf(),
                detail,
            },
            LandmarkMapError::Empty { .. } => LandmarkMapError::Empty {
                path: path.to_path_buf(),
            },
            other => other,
        })
    }

    /// Parses name -> tags JSON. Tag values that are numbers or booleans are kept as text;
    /// nested objects or arrays mean the file is something else.
    pub fn from_json(text: &str) -> Result<Self, LandmarkMapError> {
        let bad = |detail: String| LandmarkMapError::NotNameToTags {
            path: PathBuf::from("<json>"),
            detail,
        };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("invalid JSON: {e}")))?;
        let object = value
            .as_object()
            .ok_or_else(|| bad("the top level is not an object".into()))?;
        let mut landmarks = Vec::with_capacity(object.len());
        for (name, tags) in object {
            let tags = tags
                .as_object()
                .ok_or_else(|| bad(format!("the value of {name:?} is not an object of tags")))?;
            let mut map = BTreeMap::new();
            for (key, value) in tags {
                let text = match value {
                    serde_json::Value::String(s) => s.clone(),
                    serde_json::Value::Number(n) => n.to_string(),
                    serde_json::Value::Bool(b) => b.to_string(),
                    _ => return Err(bad(format!("tag {key:?} of {name:?} is not a string"))),
                };
                map.insert(key.clone(), text);
            }
            if name.trim().is_empty() {
                return Err(bad("a landmark has an empty name".into()));
            }
            landmarks.push(TaggedLandmark {
                name: name.clone(),
                tags: map,
            });
        }
        if landmarks.is_empty() {
            return Err(LandmarkMapError::Empty {
                path: PathBuf::from("<json>"),
            });
        }
        landmarks.sort_by(|a, b| a.name.cmp(&b.name));
        let (landmarks, reconciled) = reconcile(landmarks);
        Ok(Self {
            landmarks,
            reconciled,
        })
    }

    pub fn len(&self) -> usize {
        self.landmarks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.landmarks.is_empty()
    }
}

/// Address tags that, when two same-named landmarks both carry them with different values,
/// say they are different places.
const PLACE_KEYS: [&str; 2] = ["addr:street", "addr:housenumber"];

/// Merges the names of one place and tells different places apart, so that every landmark
/// has its own atom. `landmarks` is sorted by name; so is the result.
fn reconcile(landmarks: Vec<TaggedLandmark>) -> (Vec<TaggedLandmark>, Reconciled) {
    let mut by_atom: BTreeMap<String, Vec<TaggedLandmark>> = BTreeMap::new();
    for l in landmarks {
        by_atom
            .entry(crate::text::atom_name(&l.name))
            .or_default()
            .push(l);
    }
    let taken: std::collections::BTreeSet<String> = by_atom.keys().cloned().collect();
    let mut reconciled = Reconciled::default();
    let mut out = Vec::new();
    for (_, group) in by_atom {
        let mut places: Vec<TaggedLandmark> = Vec::new();
        for l in group {
            match places.iter_mut().find(|p| same_place(p, &l)) {
                Some(place) => {
                    reconciled.merged.push((place.name.clone(), l.name.clone()));
                    for (k, v) in l.tags {
                        place.tags.entry(k).or_insert(v);
                    }
                }
                None => places.push(l),
            }
        }
        if places.len() == 1 {
            out.extend(places);
            continue;
        }
        let streets: Vec<Option<&String>> =
            places.iter().map(|p| p.tags.get("addr:street")).collect();
        let mut renamed: Vec<TaggedLandmark> = Vec::new();
        for (i, place) in places.iter().enumerate() {
            let street_tells =
                streets[i].is_some_and(|s| streets.iter().filter(|t| **t == Some(s)).count() == 1);
            let mut name = match streets[i] {
                Some(street) if street_tells => format!("{} on {street}", place.name),
                _ => format!("{} {}", place.name, i + 1),
            };
            let mut n = i + 1;
            while taken.contains(&crate::text::atom_name(&name))
                || renamed
                    .iter()
                    .any(|r| crate::text::atom_name(&r.name) == crate::text::atom_name(&name))
            {
                n += places.len();
                name = format!("{} {n}", place.name);
            }
            reconciled.renamed.push((place.name.clone(), name.clone()));
            renamed.push(TaggedLandmark {
                name,
                tags: place.tags.clone(),
            });
        }
        out.extend(renamed);
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    (out, reconciled)
}

/// Two landmarks of one atom are one place unless an address tag both carry differs.
fn same_place(a: &TaggedLandmark, b: &TaggedLandmark) -> bool {
    PLACE_KEYS
        .iter()
        .all(|k| match (a.tags.get(*k), b.tags.get(*k)) {
            (Some(x), Some(y)) => x.trim().eq_ignore_ascii_case(y.trim()),
            _ => true,
        })
}

/// The file stem a `map_name` column names: lowercased, ` #` -> `_`, spaces -> `_`
/// (`New York #1` -> `new_york_1`).
pub fn map_key(map_name: &str) -> String {
    map_name
        .trim()
        .to_lowercase()
        .replace(" #", "_")
        .replace(' ', "_")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_keys_follow_the_contract() {
        assert_eq!(map_key("New York #1"), "new_york_1");
        assert_eq!(map_key("Boston"), "boston");
        assert_eq!(map_key("San Francisco #2"), "san_francisco_2");
    }

    #[test]
    fn rejects_files_that_are_not_name_to_tags() {
        assert!(matches!(
            LandmarkMap::from_json("[1, 2]"),
            Err(LandmarkMapError::NotNameToTags { .. })
        ));
        assert!(matches!(
            LandmarkMap::from_json(r#"{"CVS": "pharmacy"}"#),
            Err(LandmarkMapError::NotNameToTags { .. })
        ));
        assert!(matches!(
            LandmarkMap::from_json(r#"{"CVS": {"shop": {"x": 1}}}"#),
            Err(LandmarkMapError::NotNameToTags { .. })
        ));
        assert!(matches!(
            LandmarkMap::from_json("{}"),
            Err(LandmarkMapError::Empty { .. })
        ));
    }

    #[test]
    fn two_names_of_one_atom_without_addresses_are_one_place() {
        let map = LandmarkMap::from_json(
            r#"{"Gregory's Coffee": {}, "Gregory\u2019s coffee": {"amenity": "cafe"}, "CVS": {}}"#,
        )
        .unwrap();
        assert_eq!(map.len(), 2);
        assert_eq!(map.reconciled.merged.len(), 1);
        assert!(map.reconciled.renamed.is_empty());
        let coffee = map
            .landmarks
            .iter()
            .find(|l| l.name.starts_with("Gregory"))
            .unwrap();
        assert_eq!(coffee.tags["amenity"], "cafe");
    }

    #[test]
    fn every_shipped_map_loads_without_a_clash() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut loaded = 0;
        for dir in ["assets/maps/landmarks", "assets/devset/maps"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_some_and(|e| e == "json") {
                    let map = LandmarkMap::load(&path).unwrap_or_else(|e| panic!("{e}"));
                    assert_eq!(map.reconciled, Reconciled::default(), "{}", path.display());
                    loaded += 1;
                }
            }
        }
        assert!(loaded >= 9, "only {loaded} maps");
    }

    #[test]
    fn reads_tags_sorted_by_name() {
        let map = LandmarkMap::from_json(r#"{"Zeta": {"amenity": "cafe"}, "Alpha": {"ele": 12}}"#)
            .unwrap();
        assert_eq!(map.landmarks[0].name, "Alpha");
        assert_eq!(map.landmarks[0].tags["ele"], "12");
        assert_eq!(map.landmarks[1].tags["amenity"], "cafe");
    }

    #[test]
    fn names_of_one_place_merge_and_different_places_are_told_apart() {
        let map = LandmarkMap::from_json(
            r#"{"Corner Deli": {"amenity": "restaurant"},
                "Corner DELI": {"cuisine": "deli", "amenity": "fast_food"},
                "Joe's Pizza": {"addr:street": "Main Street", "addr:housenumber": "1"},
                "joe's pizza": {"addr:street": "Elm Street", "addr:housenumber": "9"},
                "Bank": {"addr:street": "Elm Street", "addr:housenumber": "2"},
                "BANK": {"addr:street": "Elm Street", "addr:housenumber": "4"}}"#,
        )
        .unwrap();
        let names: Vec<&str> = map.landmarks.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "BANK 1",
                "Bank 2",
                "Corner DELI",
                "Joe's Pizza on Main Street",
                "joe's pizza on Elm Street"
            ]
        );
        assert_eq!(
            map.reconciled.merged,
            [("Corner DELI".to_string(), "Corner Deli".to_string())]
        );
        let deli = &map.landmarks[2];
        assert_eq!(
            deli.tags["amenity"], "fast_food",
            "the kept name's own tags come first"
        );
        assert_eq!(deli.tags["cuisine"], "deli");
        assert_eq!(map.reconciled.renamed.len(), 4);
        assert_eq!(
            map.reconciled.original_atom("joe's_pizza_on_elm_street"),
            "joe's_pizza"
        );
        assert_eq!(map.reconciled.original_atom("corner_deli"), "corner_deli");
    }
}
