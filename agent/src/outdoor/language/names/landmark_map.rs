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
    #[error(
        "landmark map {path}: {first:?} and {second:?} are the same formula atom `{atom}`, \
         so a formula could not tell them apart; export the map again with \
         `aerie-agent landmarks`, which names each by its street"
    )]
    Clash {
        path: PathBuf,
        first: String,
        second: String,
        atom: String,
    },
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
            LandmarkMapError::Clash {
                first,
                second,
                atom,
                ..
            } => LandmarkMapError::Clash {
                path: path.to_path_buf(),
                first,
                second,
                atom,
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
        // Two names that are one atom would make grounding ambiguous: refuse, naming both.
        let mut seen: BTreeMap<String, &str> = BTreeMap::new();
        for l in &landmarks {
            let atom = crate::text::atom_name(&l.name);
            if let Some(first) = seen.insert(atom.clone(), &l.name) {
                return Err(LandmarkMapError::Clash {
                    path: PathBuf::from("<json>"),
                    first: first.to_string(),
                    second: l.name.clone(),
                    atom,
                });
            }
        }
        Ok(Self { landmarks })
    }

    pub fn len(&self) -> usize {
        self.landmarks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.landmarks.is_empty()
    }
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
    fn two_names_that_are_one_atom_are_refused_naming_both() {
        let err = LandmarkMap::from_json(
            r#"{"Gregory's Coffee": {}, "Gregory\u2019s coffee": {}, "CVS": {}}"#,
        )
        .unwrap_err();
        assert!(
            matches!(&err, LandmarkMapError::Clash { atom, .. } if atom == "gregory's_coffee"),
            "{err}"
        );
        let text = err.to_string();
        assert!(text.contains("Gregory's Coffee") && text.contains("Gregory\u{2019}s coffee"));
    }

    #[test]
    fn every_shipped_map_loads_without_a_clash() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut loaded = 0;
        for dir in ["assets/maps/landmarks", "assets/devset/maps"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_some_and(|e| e == "json") {
                    LandmarkMap::load(&path).unwrap_or_else(|e| panic!("{e}"));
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
}
