//! Whether an expression spells a landmark's name (trigrams against every name OSM gives
//! it), and whether two neighbouring expressions are pieces of one name.

use crate::outdoor::language::names::lexical::{trim_expression, Trigrams};
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::{Candidate, NEAR_EXACT};
use crate::outdoor::language::translate::minilm::Reading;

/// How closely two neighbouring expressions joined over the words between them must spell a
/// landmark's name (trigram cosine) to be taken for that one name cut in two.
const JOINED_SPELLING: f32 = 0.8;

/// Whether two neighbouring expressions of the reading, at most one word apart, are pieces of
/// one name: joined with the word between them they spell a landmark that one of them
/// resolves to, closer than either spells it alone ("galilé da sé" + "porto" in "galilé da
/// sé do porto", where a landmark is called "Porto."; "all in" + "porto"). A head that has
/// not met a city's names cuts them at words it knows ("do", "in"), and the piece that is
/// another place's whole name then pays for its reading; the joined variant says it better.
pub(super) fn splits_a_name<'a>(
    tokens: &[String],
    reading: &Reading,
    top_of: impl Fn(&String) -> &'a Vec<Candidate>,
) -> bool {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k].0);
    order.windows(2).any(|w| {
        let ((s, e), (s2, e2)) = (reading.spans[w[0]], reading.spans[w[1]]);
        if s2 < e || s2 - e > 1 {
            return false;
        }
        let [first, second] = [w[0], w[1]].map(|k| &reading.lifted.expressions[k]);
        let joined = Trigrams::of(&trim_expression(&tokens[s..e2].join(" ")));
        let parts = [first, second].map(|x| Trigrams::of(&trim_expression(x)));
        top_of(first).iter().chain(top_of(second)).any(|c| {
            let name = Trigrams::of(&c.name);
            let together = joined.cosine(&name);
            together >= JOINED_SPELLING && parts.iter().all(|p| p.cosine(&name) < together)
        })
    })
}

/// Kind words people say after a name ("the coffee room cafe", "dot club nightclub").
const KIND_AFTER_NAME: [&str; 10] = [
    "cafe",
    "café",
    "shop",
    "store",
    "restaurant",
    "bar",
    "hotel",
    "place",
    "pub",
    "nightclub",
];

/// Whether `expression` spells one of the landmark's names (any name OSM gives it, with or
/// without its article) as written, a kind word said after it aside.
pub(super) fn spells(index: &LandmarkIndex, expression: &str, name: &str) -> bool {
    let Some(at) = index.map.landmarks.iter().position(|l| l.name == name) else {
        return false;
    };
    Spelling::of(expression).spells(index, at)
}

/// Whether `expression` spells any landmark's name as `spells` reads it.
pub(super) fn spells_some_name(index: &LandmarkIndex, expression: &str) -> bool {
    let spelling = Spelling::of(expression);
    (0..index.map.landmarks.len()).any(|at| spelling.spells(index, at))
}

/// An expression's trigrams as `spells` compares them with names.
struct Spelling {
    /// As said, and without a kind word said after the name.
    forms: Vec<Trigrams>,
    unaccented: Trigrams,
}

impl Spelling {
    fn of(expression: &str) -> Self {
        let said = trim_expression(expression);
        let mut forms = vec![Trigrams::of(&said)];
        if let Some((head, last)) = said.rsplit_once(' ') {
            if KIND_AFTER_NAME.contains(&last) {
                forms.push(Trigrams::of(head));
            }
        }
        let unaccented = Trigrams::of(&crate::text::fold_accents(&said));
        Self { forms, unaccented }
    }

    /// Whether it spells a name of the landmark at `at`.
    fn spells(&self, index: &LandmarkIndex, at: usize) -> bool {
        index.name_trigrams[at].iter().any(|(_, g, plain)| {
            self.forms.iter().any(|f| f.cosine(g) >= NEAR_EXACT)
                || self.unaccented.cosine(plain) >= NEAR_EXACT
        })
    }
}
