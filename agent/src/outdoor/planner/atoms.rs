//! Atoms to landmarks: an atom names every landmark whose name matches it ignoring case and
//! with spaces as `_` (`empire_state_building` is the Empire State Building; `Starbucks` is
//! every Starbucks). A landmark whose spelling clashes with another's also answers to the
//! name the export gave it (`gregory's_coffee_(5th_avenue)`). An unknown atom is an error
//! that lists the closest names.

use super::scene::Scene;
use crate::text::atom_name;
use std::collections::BTreeMap;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no landmark is called `{atom}`; the closest names are: {}", closest.join(", "))]
pub struct UnknownLandmark {
    pub atom: String,
    pub closest: Vec<String>,
}

/// Landmark indices by normalised name.
#[derive(Debug, Clone)]
pub struct NameIndex {
    by_name: BTreeMap<String, Vec<usize>>,
    display: BTreeMap<String, String>,
}

impl NameIndex {
    pub fn new(scene: &Scene) -> Self {
        let mut by_name: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        let mut display = BTreeMap::new();
        for (i, l) in scene.landmarks.iter().enumerate() {
            for name in std::iter::once(&l.name).chain(&l.alias) {
                let key = atom_name(name);
                display
                    .entry(key.clone())
                    .or_insert_with(|| name.replace(' ', "_"));
                by_name.entry(key).or_default().push(i);
            }
        }
        NameIndex { by_name, display }
    }

    /// Every landmark an atom names.
    pub fn resolve(&self, atom: &str) -> Result<&[usize], UnknownLandmark> {
        let key = atom_name(atom);
        self.by_name.get(&key).map(Vec::as_slice).ok_or_else(|| {
            let mut scored: Vec<(usize, &String)> = self
                .display
                .iter()
                .map(|(k, shown)| {
                    // A name that contains the atom (or vice versa) is a strong hint, unless
                    // the shorter is too short to mean anything (`a` is in everything).
                    let d = strsim::levenshtein(&key, k);
                    let (short, long) = if k.len() < key.len() {
                        (k.as_str(), key.as_str())
                    } else {
                        (key.as_str(), k.as_str())
                    };
                    let contained = short.chars().count() >= 4 && long.contains(short);
                    let d = if contained { d.min(2) } else { d };
                    (d, shown)
                })
                .collect();
            scored.sort();
            UnknownLandmark {
                atom: atom.to_string(),
                closest: scored.into_iter().take(5).map(|(_, s)| s.clone()).collect(),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outdoor::planner::scene::{SceneLandmark, Shape};

    fn scene(names: &[&str]) -> Scene {
        Scene {
            bounds: [[0.0, 0.0], [10.0, 10.0]],
            landmarks: names
                .iter()
                .map(|n| SceneLandmark {
                    name: n.to_string(),
                    alias: None,
                    shape: Shape::Point([1.0, 1.0]),
                })
                .collect(),
        }
    }

    #[test]
    fn case_and_spaces_do_not_matter_and_chains_resolve_to_all() {
        let idx = NameIndex::new(&scene(&[
            "Empire State Building",
            "Starbucks",
            "Starbucks",
            "Macy's",
        ]));
        assert_eq!(idx.resolve("empire_state_building").unwrap(), &[0]);
        assert_eq!(idx.resolve("STARBUCKS").unwrap(), &[1, 2]);
        assert_eq!(idx.resolve("Macy's").unwrap(), &[3]);
    }

    #[test]
    fn a_typographic_apostrophe_plans_as_it_grounds() {
        // The language side writes atoms with `text::atom_name`; the planner must read them
        // the same way, whichever apostrophe the map or the atom uses.
        let idx = NameIndex::new(&scene(&["McDonald\u{2019}s", "Joe's Diner"]));
        assert_eq!(idx.resolve(&atom_name("McDonald\u{2019}s")).unwrap(), &[0]);
        assert_eq!(idx.resolve("mcdonald's").unwrap(), &[0]);
        assert_eq!(idx.resolve("Joe\u{2019}s_Diner").unwrap(), &[1]);
    }

    #[test]
    fn an_exported_alias_names_one_landmark_and_the_plain_name_all() {
        let mut s = scene(&["Gregory's Coffee", "Gregory\u{2019}s coffee"]);
        s.landmarks[0].alias = Some("Gregory's Coffee (5th Avenue)".into());
        s.landmarks[1].alias = Some("Gregory\u{2019}s coffee (Broadway)".into());
        let idx = NameIndex::new(&s);
        assert_eq!(idx.resolve("gregory's_coffee_(5th_avenue)").unwrap(), &[0]);
        assert_eq!(idx.resolve("gregory's_coffee_(broadway)").unwrap(), &[1]);
        assert_eq!(idx.resolve("gregory's_coffee").unwrap(), &[0, 1]);
    }

    #[test]
    fn unknown_atom_lists_close_names() {
        let idx = NameIndex::new(&scene(&["Empire State Building", "Starbucks", "Macy's"]));
        let err = idx.resolve("Starbuck").unwrap_err();
        assert_eq!(err.closest[0], "Starbucks");
        assert!(err.to_string().contains("Starbucks"));
    }
}
