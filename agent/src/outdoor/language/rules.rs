//! The hand-written rule families of outdoor grounding, each one a switch, so that what each
//! adds can be measured (`aerie-agent eval landmarks --rules-off FAMILY,...`, the ablation
//! table in `docs/evaluation.md`). Every family is on unless the evaluation turns it off.
//!
//! The switches are process-wide: a rule sits deep in the translator or the grounder, and
//! threading a flag through every call for an ablation would touch every signature for a
//! measurement. Only `eval landmarks` sets them, once, before it reads anything; nothing else
//! (no test, no library call) changes them.

use std::sync::atomic::{AtomicU32, Ordering};

/// A family of rules written from English phrasing rather than learned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// "before x", "after x", "first x": phrases that fix a place's turn, charged against the
    /// role head (`translate::minilm::roles`), and "around x" read as no visit.
    Order,
    /// A reading that makes a street or the town a place loses to one that does not
    /// (`ground::streets`).
    Streets,
    /// A reading that cuts one name in two loses (`ground::spelling`).
    Splits,
    /// A landmark said only to say where another is, "x next to y" (`ground::locators`).
    Locators,
    /// A kind said only to give another place's other name (`ground::naming`).
    Namings,
    /// A landmark said only to turn at or fly along (`ground::turns`).
    Turns,
    /// A reading that names one landmark twice gives way to the one that names it once.
    Restatements,
    /// A reading whose only fault is an expression that is no place of the task gives way to
    /// the reading without it.
    IdleExpressions,
    /// An expression that describes again the landmark beside it over a comma is dropped
    /// (`ground::apposition`).
    Appositions,
    /// A tied or cut-short expression is widened to a span that tells it apart
    /// (`ground::widen`).
    Widening,
    /// A tied expression that only restates another place, or fits nothing well, is dropped.
    IdleTies,
    /// Everyday kind words beyond OSM's own tagging schema (`assets/lexicon/everyday-kinds.tsv`).
    HandKinds,
    /// Not hand-written, but switchable to measure it: kind words and brands read through
    /// OSM's own tagging model (`names::osm_kinds`).
    OsmKinds,
}

impl Family {
    pub const ALL: [Family; 13] = [
        Family::Order,
        Family::Streets,
        Family::Splits,
        Family::Locators,
        Family::Namings,
        Family::Turns,
        Family::Restatements,
        Family::IdleExpressions,
        Family::Appositions,
        Family::Widening,
        Family::IdleTies,
        Family::HandKinds,
        Family::OsmKinds,
    ];

    /// The name `--rules-off` takes.
    pub fn label(self) -> &'static str {
        match self {
            Family::Order => "order",
            Family::Streets => "streets",
            Family::Splits => "splits",
            Family::Locators => "locators",
            Family::Namings => "namings",
            Family::Turns => "turns",
            Family::Restatements => "restatements",
            Family::IdleExpressions => "idle-expressions",
            Family::Appositions => "appositions",
            Family::Widening => "widening",
            Family::IdleTies => "idle-ties",
            Family::HandKinds => "hand-kinds",
            Family::OsmKinds => "osm-kinds",
        }
    }

    fn bit(self) -> u32 {
        1 << Family::ALL.iter().position(|f| *f == self).expect("in ALL")
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no rule family {given:?}; the families are {}", Family::ALL.map(Family::label).join(", "))]
pub struct UnknownFamily {
    pub given: String,
}

/// Families by their labels, comma-separated ("" is none).
pub fn parse_families(text: &str) -> Result<Vec<Family>, UnknownFamily> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            Family::ALL
                .into_iter()
                .find(|f| f.label() == s)
                .ok_or_else(|| UnknownFamily { given: s.into() })
        })
        .collect()
}

static OFF: AtomicU32 = AtomicU32::new(0);

/// Whether a family's rules apply (all do, unless an evaluation turned some off).
pub fn on(family: Family) -> bool {
    OFF.load(Ordering::Relaxed) & family.bit() == 0
}

/// Turns exactly `off` off and every other family on, for the whole process.
pub fn set_off(off: &[Family]) {
    OFF.store(off.iter().fold(0, |m, f| m | f.bit()), Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_parse_by_label_and_a_wrong_one_is_named() {
        assert_eq!(
            parse_families("order, turns").unwrap(),
            [Family::Order, Family::Turns]
        );
        assert_eq!(parse_families("").unwrap(), []);
        for f in Family::ALL {
            assert_eq!(parse_families(f.label()).unwrap(), [f]);
        }
        let err = parse_families("order,locator").unwrap_err();
        assert_eq!(err.given, "locator");
        assert!(err.to_string().contains("locators"), "{err}");
    }

    #[test]
    fn every_family_is_on_by_default() {
        // Nothing in the library's tests turns a family off.
        assert!(Family::ALL.into_iter().all(on));
    }
}
