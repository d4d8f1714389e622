//! Expressions that name a street or the map's town rather than a place ("fly down
//! waterman street"), tested once per expression for all of a command's readings.

use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::translate::minilm::Reading;

/// Whether a reading's expressions name streets rather than places, each (expression, word
/// before it) tested once: the readings of one command share most of their spans, and the
/// test compares trigrams with every street and landmark name of the map.
pub(super) struct StreetTest<'a> {
    index: &'a LandmarkIndex,
    tokens: &'a [String],
    known: std::collections::BTreeMap<(String, Option<&'a str>), bool>,
}

impl<'a> StreetTest<'a> {
    pub(super) fn new(index: &'a LandmarkIndex, tokens: &'a [String]) -> Self {
        Self {
            index,
            tokens,
            known: Default::default(),
        }
    }

    /// Whether one of the reading's expressions names a street, or the map's town, rather
    /// than a place.
    pub(super) fn reading(&mut self, reading: &Reading) -> bool {
        !self.streets_in(reading).is_empty()
    }

    /// The reading's expressions that name a street or the map's town.
    /// (By the expressions' indices: the tagger's and CopyNet's readings hold no spans.)
    pub(super) fn streets_in(&mut self, reading: &Reading) -> Vec<usize> {
        let tokens = self.tokens;
        // A town's name alone is the one place of "lets go to porto." (a landmark called
        // "Porto."); beside another place it says where that one is.
        let several = reading.lifted.expressions.len() > 1;
        let mut out = Vec::new();
        for (k, e) in reading.lifted.expressions.iter().enumerate() {
            if several && self.index.names_the_city(e) {
                out.push(k);
                continue;
            }
            let before = reading
                .spans
                .get(k)
                .and_then(|&(start, _)| start.checked_sub(1))
                .and_then(|i| tokens.get(i))
                .map(String::as_str);
            let index = self.index;
            let street = *self.known.entry((e.clone(), before)).or_insert_with(|| {
                // A span run on over a connective ("rua das flores and i") names the
                // street its words before the connective name.
                let before_connective: Vec<&str> = e
                    .split(' ')
                    .take_while(|w| !STREET_RUN_ON.contains(w))
                    .collect();
                index.names_a_street(e, before)
                    || (!before_connective.is_empty()
                        && before_connective.len() < e.split(' ').count()
                        && index.names_a_street(&before_connective.join(" "), before))
            });
            if street {
                out.push(k);
            }
        }
        out
    }
}

/// Connectives that end a street's name when a span runs on over them.
const STREET_RUN_ON: [&str; 3] = ["and", "then", "but"];
