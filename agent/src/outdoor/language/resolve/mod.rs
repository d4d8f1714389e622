//! Referring expression -> landmark: every landmark of the map is scored against the
//! expression and the best wins, unless even the best is below the resolver's threshold
//! (then the caller hears the closest candidates instead of being sent to a random place).
//!
//! Resolvers, selectable for comparison:
//! - `name`: MiniLM cosine to the name alone (the landmark-resolution study's baseline);
//! - `uniform`: to the mean of the name, address and description vectors (the landmark-resolution study's baseline);
//! - `tfidf`: word tf-idf over all the landmark's text (the landmark-resolution study's baseline);
//! - `embedding`: to the mean of the vectors of every combination of the categories (the landmark-resolution study);
//! - `lexical`: character trigrams against the name and the address;
//! - `hybrid` (default): `embedding` and `lexical` mixed, so proper nouns and misspellings
//!   resolve as well as descriptions.

pub mod index;

use crate::outdoor::language::encoder::embed::{dot, normalise, EmbedError, SentenceEncoder};
use crate::outdoor::language::names::everyday;
use crate::outdoor::language::names::lexical::{trim_expression, Trigrams};
use crate::outdoor::language::resolve::index::LandmarkIndex;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ResolverKind {
    Name,
    Uniform,
    Tfidf,
    Embedding,
    Lexical,
    Hybrid,
}

impl ResolverKind {
    pub const ALL: [ResolverKind; 6] = [
        ResolverKind::Name,
        ResolverKind::Uniform,
        ResolverKind::Tfidf,
        ResolverKind::Embedding,
        ResolverKind::Lexical,
        ResolverKind::Hybrid,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ResolverKind::Name => "name",
            ResolverKind::Uniform => "uniform",
            ResolverKind::Tfidf => "tfidf",
            ResolverKind::Embedding => "embedding",
            ResolverKind::Lexical => "lexical",
            ResolverKind::Hybrid => "hybrid",
        }
    }

    pub fn needs_encoder(self) -> bool {
        !matches!(self, ResolverKind::Tfidf | ResolverKind::Lexical)
    }

    /// Below this best score an expression is reported as matching nothing. Chosen on
    /// the augmentation maps' probe expressions (`tune`), not on the dev set.
    ///
    /// On the probes of `bench language --sweep-maps` the hybrid's right answers score above
    /// 0.58 in 95 % of cases and single non-place words ("then", "visit") 0.37-0.46 at their
    /// 95th percentile. 0.35 sits below nearly every right answer (loosely worded descriptions
    /// score lower than the probes), so it only refuses what resembles nothing; keeping
    /// non-place words out of expressions is the tagger's job, not the threshold's.
    pub fn threshold(self) -> f32 {
        match self {
            ResolverKind::Tfidf | ResolverKind::Lexical => 0.2,
            _ => 0.35,
        }
    }
}

impl std::str::FromStr for ResolverKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::text::by_label(&Self::ALL, Self::label, "resolver", s)
    }
}

/// Weight of the embedding score in `hybrid`; the rest goes to the trigram score. Chosen with
/// `aerie-agent bench language --sweep-maps` on the augmentation maps (sf-downtown,
/// manhattan-midtown, porto-centre), never on the dev set.
pub const HYBRID_EMBEDDING_WEIGHT: f32 = 0.8;

#[derive(Debug, thiserror::Error)]
pub enum ResolveError {
    #[error("the referring expression is empty")]
    EmptyExpression,
    #[error(
        "nothing on the map matches {expression:?} well enough (best score {best:.3} < \
         {threshold:.2}); closest: {closest}"
    )]
    NoGoodMatch {
        expression: String,
        best: f32,
        threshold: f32,
        closest: String,
    },
    #[error("resolver `{0}` needs the MiniLM sentence encoder")]
    NoEncoder(&'static str),
    #[error(transparent)]
    Embed(#[from] EmbedError),
}

/// One candidate landmark and its score.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub name: String,
    pub score: f32,
}

/// The two ingredients of the scores, each per landmark in the index's order: MiniLM cosine
/// under `kind`'s scheme (when it uses one) and the trigram score against name and address.
pub struct Components {
    pub embedding: Option<Vec<f32>>,
    pub lexical: Vec<f32>,
}

/// An address said with a house number the landmark's address does not have ("97 Waterman
/// Street" for 75-91) keeps this share of its trigram score: the street alone is not the place.
const OTHER_NUMBER: f32 = 0.5;

/// A name matched only once accents are dropped from both it and the expression keeps this
/// share of its trigram score.
const UNACCENTED_SHARE: f32 = 0.98;

/// A name matched only once two swapped letters of a word are put back ("noov banco" for
/// Novo Banco, "taberna do larog") keeps this share of its trigram score: trigrams barely
/// survive a swap ("noov" and "novo" share one), though a swap is the commonest slip of a
/// typist.
const UNSWAPPED_SHARE: f32 = 0.95;

/// Words shorter than this are never unswapped: most short words are a swap away from
/// another.
const UNSWAP_MIN_LETTERS: usize = 4;

/// The expression (lowercased, without accents) with each word that is no word of the map's
/// names (`known`) but is one with two neighbouring letters swapped put back; `None` when no
/// word changes.
pub fn unswapped(expression: &str, known: &std::collections::HashSet<String>) -> Option<String> {
    let mut changed = false;
    let words: Vec<String> =
        crate::outdoor::language::names::lexical::words(&crate::text::fold_accents(expression))
            .into_iter()
            .map(|w| {
                let letters: Vec<char> = w.chars().collect();
                if letters.len() < UNSWAP_MIN_LETTERS || known.contains(&w) {
                    return w;
                }
                let fixed = (0..letters.len() - 1)
                    .filter(|&i| letters[i] != letters[i + 1])
                    .map(|i| {
                        let mut l = letters.clone();
                        l.swap(i, i + 1);
                        l.into_iter().collect::<String>()
                    })
                    .find(|candidate| known.contains(candidate));
                match fixed {
                    Some(f) => {
                        changed = true;
                        f
                    }
                    None => w,
                }
            })
            .collect();
    changed.then(|| words.join(" "))
}

/// An address said as written keeps this share of its trigram score, so a place named as
/// said beats a place that only stands at that address ("square beaumarchais" is the square,
/// not the hotel at Square Beaumarchais).
const ADDRESS_SHARE: f32 = 0.95;

/// A name that does not start with the expression's first letter keeps this share of its
/// trigram score. As in Jaro-Winkler, agreement at the start counts for more: people misspell
/// the middle of a name, and short names that only share an ending ("marina", "Czarina")
/// would otherwise pass for a misspelling.
const OTHER_INITIAL: f32 = 0.9;

fn initial(text: &str) -> Option<char> {
    text.chars()
        .find(|c| c.is_alphanumeric())
        .map(|c| c.to_ascii_lowercase())
}

/// What a one-word expression equal to a landmark's initials scores ("the uel"): below a
/// name said in full, so a place really called "Bar" beats the initials of "Baltimore Art
/// Reserve" for "bar".
const ACRONYM_SCORE: f32 = 0.85;

/// What a one-word expression equal to the initials of a name's first words scores ("jcb"):
/// less than the whole name's initials, since short initials collide more often.
const SHORT_ACRONYM_SCORE: f32 = 0.75;

/// How much of an address's spelling an expression must share for its house number to lift
/// the landmark (the street said, more or less: "97 waterman" of "97 Waterman Street").
const ADDRESS_SAID: f32 = 0.4;

/// The numbers said in a text ("355 brook" -> [355]).
fn numbers_in(text: &str) -> Vec<u32> {
    text.split(|c: char| !c.is_ascii_digit())
        .filter_map(|d| d.parse().ok())
        .collect()
}

/// Trigram cosine of the expression against each landmark's names and address, the best one.
fn lexical_scores(index: &LandmarkIndex, expression: &str) -> Vec<f32> {
    let q = Trigrams::of(expression);
    let q_unaccented = Trigrams::of(&crate::text::fold_accents(expression));
    let q_unswapped = unswapped(expression, &index.name_words).map(|e| Trigrams::of(&e));
    let first = initial(expression);
    let said = crate::outdoor::language::names::lexical::words(&trim_expression(expression));
    let one_word = Some(crate::outdoor::language::names::lexical::words(expression))
        .filter(|w| w.len() == 1)
        .map(|w| w.concat());
    let numbers = numbers_in(expression);
    index
        .name_trigrams
        .iter()
        .zip(&index.address_trigrams)
        .map(|(names, address)| {
            let name = names
                .iter()
                .map(|(text, g, unaccented)| {
                    // A name said without its accents ("marche u") nearly as well as with
                    // them: "Confeitaria dos Clérigos" and "... dos Clerigos" are both on
                    // Porto's map, and the spelling said tells them apart.
                    let score = q
                        .cosine(g)
                        .max(UNACCENTED_SHARE * q_unaccented.cosine(unaccented));
                    let score = q_unswapped
                        .as_ref()
                        .map_or(score, |u| score.max(UNSWAPPED_SHARE * u.cosine(unaccented)));
                    let score = if initial(text) == first {
                        score
                    } else {
                        score * OTHER_INITIAL
                    };
                    // "355 brook" is not "333 Brook": a name's number is part of the name.
                    let named = numbers_in(text);
                    if !numbers.is_empty()
                        && !named.is_empty()
                        && !named.iter().any(|n| numbers.contains(n))
                    {
                        score * OTHER_NUMBER
                    } else {
                        score
                    }
                })
                .fold(0.0, f32::max);
            let address = address.as_ref().map_or(0.0, |(grams, house)| {
                let score = q.cosine(grams);
                match house {
                    Some(h) if !numbers.is_empty() && !numbers.iter().any(|&n| h.contains(n)) => {
                        score * OTHER_NUMBER
                    }
                    _ => score,
                }
            });
            name.max(ADDRESS_SHARE * address)
        })
        .zip(index.acronyms.iter().zip(&index.short_acronyms))
        .zip(&index.map.landmarks)
        .map(|((score, (acronym, short)), landmark)| {
            let initials = |w: &String| acronym.as_ref() == Some(w) || short.contains(w);
            match (acronym, &one_word) {
                (Some(a), Some(w)) if a == w => score.max(ACRONYM_SCORE),
                (_, Some(w)) if short.contains(w) => score.max(SHORT_ACRONYM_SCORE),
                // "the jcb library": the initials, then words of the name itself.
                _ if said.len() >= 2
                    && initials(&said[0])
                    && said[1..].iter().all(|w| {
                        crate::outdoor::language::names::lexical::words(&landmark.name).contains(w)
                    }) =>
                {
                    score.max(SHORT_ACRONYM_SCORE)
                }
                _ => score,
            }
        })
        .collect()
}

/// MiniLM cosine of a unit query vector against each landmark under `kind`'s scheme.
fn embedding_scores(
    kind: ResolverKind,
    index: &LandmarkIndex,
    query: &[f32],
) -> Result<Vec<f32>, ResolveError> {
    let vectors = match kind {
        ResolverKind::Name => index.name_vectors(),
        ResolverKind::Uniform => index.uniform_vectors(),
        _ => index.combination_vectors(),
    }
    .ok_or(ResolveError::NoEncoder(kind.label()))?;
    Ok(vectors.iter().map(|v| dot(query, v)).collect())
}

/// The resolver's final scores from its ingredients; `hybrid` also lifts the landmarks of a
/// kind the expression asks for in everyday words (`everyday`).
fn final_scores(
    kind: ResolverKind,
    index: &LandmarkIndex,
    expression: &str,
    c: Components,
) -> Vec<f32> {
    match kind {
        ResolverKind::Lexical => c.lexical,
        ResolverKind::Hybrid => {
            let mut scores = mix(&c, HYBRID_EMBEDDING_WEIGHT);
            // "the building at 97 waterman": MiniLM barely tells house numbers apart, so the
            // landmark whose address holds the number said, on the street said, is lifted
            // as a kind asked for is.
            let numbers = numbers_in(expression);
            if !numbers.is_empty() {
                let said = Trigrams::of(expression);
                for (score, address) in scores.iter_mut().zip(&index.address_trigrams) {
                    let numbered = address.as_ref().is_some_and(|(grams, house)| {
                        house.is_some_and(|h| numbers.iter().any(|&n| h.contains(n)))
                            && said.cosine(grams) >= ADDRESS_SAID
                    });
                    if numbered {
                        *score = everyday::lifted(*score);
                    }
                }
            }
            let kinds = everyday::kinds_asked(expression);
            if !kinds.is_empty() {
                for (score, landmark) in scores.iter_mut().zip(&index.map.landmarks) {
                    *score = everyday::lifted_by(*score, everyday::kind_fit(landmark, &kinds));
                }
            }
            scores
        }
        _ => c
            .embedding
            .expect("an embedding resolver has embedding scores"),
    }
}

pub fn components(
    kind: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    expression: &str,
) -> Result<Components, ResolveError> {
    let expression = trim_expression(expression);
    if expression.is_empty() {
        return Err(ResolveError::EmptyExpression);
    }
    let lexical = lexical_scores(index, &expression);
    let embedding = if kind.needs_encoder() {
        let encoder = encoder.ok_or(ResolveError::NoEncoder(kind.label()))?;
        let mut query = encoder.embed(&[expression.as_str()])?.remove(0);
        normalise(&mut query);
        Some(embedding_scores(kind, index, &query)?)
    } else {
        None
    };
    Ok(Components { embedding, lexical })
}

/// Trigram scores at or above this count as the name or address said as written.
pub const NEAR_EXACT: f32 = 0.6;

/// Mixes embedding and trigram scores with `weight` on the embedding; a near-exact spelling
/// match (a name or an address said as written) keeps its trigram score whatever the
/// embedding says, since MiniLM barely tells "97 Waterman Street" from "67 Waterman Street".
/// Partial spelling overlaps ("greek restaurant" and "Louis Family Restaurant") get no floor.
pub fn mix_with(components: &Components, weight: f32, near_exact: f32) -> Vec<f32> {
    match &components.embedding {
        Some(e) => e
            .iter()
            .zip(&components.lexical)
            .map(|(e, l)| {
                let mixed = weight * e + (1.0 - weight) * l;
                if *l >= near_exact {
                    mixed.max(*l)
                } else {
                    mixed
                }
            })
            .collect(),
        None => components.lexical.clone(),
    }
}

pub fn mix(components: &Components, weight: f32) -> Vec<f32> {
    mix_with(components, weight, NEAR_EXACT)
}

/// Scores of every landmark of the index for one expression, in the index's order.
pub fn score_all(
    kind: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    expression: &str,
) -> Result<Vec<f32>, ResolveError> {
    if kind == ResolverKind::Tfidf {
        let expression = trim_expression(expression);
        if expression.is_empty() {
            return Err(ResolveError::EmptyExpression);
        }
        return Ok(index.tfidf.scores(&expression));
    }
    let c = components(kind, index, encoder, expression)?;
    Ok(final_scores(kind, index, expression, c))
}

/// The `k` best landmarks, best first; ties broken by name so the order is stable.
pub fn top_k(index: &LandmarkIndex, scores: &[f32], k: usize) -> Vec<Candidate> {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    order
        .into_iter()
        .take(k)
        .map(|i| Candidate {
            name: index.map.landmarks[i].name.clone(),
            score: scores[i],
        })
        .collect()
}

/// `score_all` for several expressions, the MiniLM queries embedded in one batch.
pub fn score_many(
    kind: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    expressions: &[String],
) -> Result<Vec<Vec<f32>>, ResolveError> {
    if !kind.needs_encoder() || expressions.len() <= 1 {
        return expressions
            .iter()
            .map(|e| score_all(kind, index, encoder, e))
            .collect();
    }
    let trimmed: Vec<String> = expressions.iter().map(|e| trim_expression(e)).collect();
    if trimmed.iter().any(String::is_empty) {
        return Err(ResolveError::EmptyExpression);
    }
    let encoder = encoder.ok_or(ResolveError::NoEncoder(kind.label()))?;
    let queries = encoder.embed(&trimmed.iter().map(String::as_str).collect::<Vec<_>>())?;
    trimmed
        .iter()
        .zip(queries)
        .map(|(expression, mut query)| {
            normalise(&mut query);
            let c = Components {
                embedding: Some(embedding_scores(kind, index, &query)?),
                lexical: lexical_scores(index, expression),
            };
            Ok(final_scores(kind, index, expression, c))
        })
        .collect()
}

/// The error for an expression whose best candidate is below the threshold.
pub fn no_good_match(expression: &str, threshold: f32, top: &[Candidate]) -> ResolveError {
    ResolveError::NoGoodMatch {
        expression: expression.to_string(),
        best: top.first().map_or(f32::MIN, |c| c.score),
        threshold,
        closest: top
            .iter()
            .map(|c| format!("{} ({:.3})", c.name, c.score))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The best landmark for an expression, or why there is none.
pub fn resolve(
    kind: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    expression: &str,
) -> Result<Vec<Candidate>, ResolveError> {
    let scores = score_all(kind, index, encoder, expression)?;
    let top = top_k(index, &scores, 3);
    let best = top.first().map_or(f32::MIN, |c| c.score);
    if best < kind.threshold() {
        return Err(no_good_match(expression, kind.threshold(), &top));
    }
    Ok(top)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outdoor::language::names::landmark_map::LandmarkMap;
    use crate::outdoor::language::resolve::index::HouseNumbers;

    fn index(json: &str) -> LandmarkIndex {
        LandmarkIndex::build(LandmarkMap::from_json(json).unwrap(), None, None).unwrap()
    }

    #[test]
    fn house_numbers_read_single_ranges_and_lists() {
        let one = HouseNumbers::parse("97").unwrap();
        assert!(one.contains(97) && !one.contains(96));
        let range = HouseNumbers::parse("91-75").unwrap();
        assert!(range.contains(75) && range.contains(91) && !range.contains(97));
        assert_eq!(HouseNumbers::parse("10;12").unwrap().last, 10);
        assert_eq!(HouseNumbers::parse("12a").unwrap().first, 12);
        assert_eq!(HouseNumbers::parse("unknown"), None);
    }

    #[test]
    fn a_house_number_tells_two_buildings_on_one_street_apart() {
        let index = index(
            r#"{"Arnold Laboratory": {"addr:housenumber": "97", "addr:street": "Waterman Street"},
                "Wilson Hall": {"addr:housenumber": "75-91", "addr:street": "Waterman Street"}}"#,
        );
        for (said, want) in [
            ("the building at 97 waterman street", "Arnold Laboratory"),
            ("80 waterman street", "Wilson Hall"),
        ] {
            let top = resolve(ResolverKind::Lexical, &index, None, said).unwrap();
            assert_eq!(top[0].name, want, "{said}");
            assert!(top[0].score > top[1].score + 0.1, "{said}: {top:?}");
        }
    }

    #[test]
    fn two_swapped_letters_are_put_back_when_the_map_has_the_word() {
        let index = index(
            r#"{"Novo Banco": {"amenity": "bank"}, "Banco Popular": {"amenity": "bank"},
                "Taberna do Largo": {"amenity": "restaurant"}, "Taberna d'Avó": {"amenity": "restaurant"}}"#,
        );
        assert_eq!(
            unswapped("noov banco", &index.name_words).as_deref(),
            Some("novo banco")
        );
        // Known words, short words and words no swap makes known stay as said.
        assert_eq!(unswapped("novo banco", &index.name_words), None);
        assert_eq!(unswapped("teh bnak", &index.name_words), None);
        for (said, want) in [
            ("noov banco", "Novo Banco"),
            ("taberna do larog", "Taberna do Largo"),
        ] {
            let top = resolve(ResolverKind::Lexical, &index, None, said).unwrap();
            assert_eq!(top[0].name, want, "{said}: {top:?}");
            assert!(top[0].score > top[1].score + 0.1, "{said}: {top:?}");
        }
    }

    #[test]
    fn a_number_in_a_name_must_be_the_number_said() {
        let index = index(
            r#"{"333 Brook": {"addr:housenumber": "333", "addr:street": "Brook Street"},
                "Prince Lab": {"addr:housenumber": "355-359", "addr:street": "Brook Street"},
                "86 Waterman": {"building": "yes"},
                "Arnold Laboratory": {"addr:housenumber": "97", "addr:street": "Waterman Street"}}"#,
        );
        for (said, want) in [
            ("355 brook", "Prince Lab"),
            ("333 brook", "333 Brook"),
            ("97 waterman", "Arnold Laboratory"),
        ] {
            let top = resolve(ResolverKind::Lexical, &index, None, said).unwrap();
            assert_eq!(top[0].name, want, "{said}: {top:?}");
        }
    }

    #[test]
    fn the_house_number_said_lifts_the_landmark_at_it() {
        let index = index(
            r#"{"Arnold Laboratory": {"addr:housenumber": "97", "addr:street": "Waterman Street"},
                "Wilson Hall": {"addr:housenumber": "75-91", "addr:street": "Waterman Street", "building": "university"}}"#,
        );
        // Embedding scores that prefer the wrong building, as MiniLM's do.
        let c = Components {
            embedding: Some(vec![0.40, 0.60]),
            lexical: components(
                ResolverKind::Lexical,
                &index,
                None,
                "building at 97 waterman",
            )
            .unwrap()
            .lexical,
        };
        let scores = final_scores(ResolverKind::Hybrid, &index, "building at 97 waterman", c);
        assert!(scores[0] > scores[1], "{scores:?}");
    }

    #[test]
    fn the_initials_of_a_names_first_words_name_it() {
        let index = index(
            r#"{"John Carter Brown Library": {"amenity": "library"},
                "John Hay Library": {"amenity": "library"},
                "Baltimore City Community College-Harbor Campus": {"amenity": "college"}}"#,
        );
        for (said, want) in [
            ("the jcb", "John Carter Brown Library"),
            ("the jcb library", "John Carter Brown Library"),
            ("bccc", "Baltimore City Community College-Harbor Campus"),
        ] {
            let top = resolve(ResolverKind::Lexical, &index, None, said).unwrap();
            assert_eq!(top[0].name, want, "{said}: {top:?}");
            assert!(top[0].score >= 0.7, "{said}: {top:?}");
        }
    }

    #[test]
    fn an_english_name_resolves_a_landmark_named_in_another_language() {
        let index = index(
            r#"{"Port Hercule de Monaco": {"name:en": "Port Hercules", "leisure": "marina"},
                "Hercule Bakery": {"shop": "bakery"}}"#,
        );
        let top = resolve(ResolverKind::Lexical, &index, None, "port hercules").unwrap();
        assert_eq!(top[0].name, "Port Hercule de Monaco");
    }

    #[test]
    fn a_shared_ending_is_no_misspelling() {
        let index = index(
            r#"{"Czarina": {"shop": "antiques"}, "Marinara Grill": {"amenity": "restaurant"}}"#,
        );
        let c = components(ResolverKind::Lexical, &index, None, "the marina").unwrap();
        assert!(c.lexical[0] < NEAR_EXACT, "{:?}", c.lexical);
    }
}
