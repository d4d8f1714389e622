//! Spelling-level similarity, for what embeddings of word pieces miss: proper nouns and
//! misspellings ("Tai Pan Bakery" for "Taipan Bakery", "Dunkin Donuts" for "Dunkin'").
//! Character trigrams over the letters with spaces removed, so a split or joined word costs
//! little; plus word tf-idf, the landmark-resolution study's lexical baseline.

use std::collections::{BTreeMap, HashMap};

/// Lowercased words of letters and digits; apostrophes vanish inside words ("joe's" -> "joes").
pub fn words(text: &str) -> Vec<String> {
    crate::text::tokenize(&text.replace(['\u{2019}', '\u{2018}'], "'"))
}

/// Counts of character trigrams of a text, spaces removed and the ends marked.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trigrams {
    counts: HashMap<[char; 3], f32>,
    norm: f32,
}

impl Trigrams {
    pub fn of(text: &str) -> Self {
        let letters: Vec<char> = std::iter::once('^')
            .chain(words(text).concat().chars())
            .chain(std::iter::once('$'))
            .collect();
        let mut counts: HashMap<[char; 3], f32> = HashMap::new();
        for w in letters.windows(3) {
            *counts.entry([w[0], w[1], w[2]]).or_default() += 1.0;
        }
        let norm = counts.values().map(|c| c * c).sum::<f32>().sqrt();
        Self { counts, norm }
    }

    /// Cosine of the trigram count vectors, in [0, 1].
    pub fn cosine(&self, other: &Self) -> f32 {
        if self.norm == 0.0 || other.norm == 0.0 {
            return 0.0;
        }
        let (small, large) = if self.counts.len() <= other.counts.len() {
            (self, other)
        } else {
            (other, self)
        };
        let dot: f32 = small
            .counts
            .iter()
            .filter_map(|(g, c)| large.counts.get(g).map(|d| c * d))
            .sum();
        dot / (self.norm * other.norm)
    }
}

/// Word tf-idf vectors over a set of documents (one per landmark), compared by cosine.
#[derive(Debug, Clone)]
pub struct TfIdf {
    idf: BTreeMap<String, f32>,
    documents: Vec<BTreeMap<String, f32>>,
}

impl TfIdf {
    pub fn fit(documents: &[String]) -> Self {
        let tokenised: Vec<Vec<String>> = documents.iter().map(|d| words(d)).collect();
        let mut df: BTreeMap<String, f32> = BTreeMap::new();
        for doc in &tokenised {
            let mut seen: Vec<&String> = doc.iter().collect();
            seen.sort();
            seen.dedup();
            for w in seen {
                *df.entry(w.clone()).or_default() += 1.0;
            }
        }
        let n = documents.len() as f32;
        let idf: BTreeMap<String, f32> = df
            .into_iter()
            .map(|(w, d)| (w, ((1.0 + n) / (1.0 + d)).ln() + 1.0))
            .collect();
        let mut out = Self {
            idf,
            documents: Vec::new(),
        };
        out.documents = tokenised.iter().map(|d| out.vector(d)).collect();
        out
    }

    fn vector(&self, tokens: &[String]) -> BTreeMap<String, f32> {
        let mut v: BTreeMap<String, f32> = BTreeMap::new();
        for t in tokens {
            if let Some(idf) = self.idf.get(t) {
                *v.entry(t.clone()).or_default() += idf;
            }
        }
        let norm = v.values().map(|x| x * x).sum::<f32>().sqrt();
        if norm > 0.0 {
            v.values_mut().for_each(|x| *x /= norm);
        }
        v
    }

    /// Cosine of the query against every document, in document order.
    pub fn scores(&self, query: &str) -> Vec<f32> {
        let q = self.vector(&words(query));
        self.documents
            .iter()
            .map(|d| q.iter().filter_map(|(w, x)| d.get(w).map(|y| x * y)).sum())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_and_misspelt_names_stay_close() {
        let taipan = Trigrams::of("Taipan Bakery");
        assert!(taipan.cosine(&Trigrams::of("tai pan bakery")) > 0.99);
        assert!(taipan.cosine(&Trigrams::of("tipan bakry")) > 0.5);
        assert!(taipan.cosine(&Trigrams::of("Grand Central Station")) < 0.2);
    }

    #[test]
    fn tfidf_prefers_the_rare_shared_word() {
        let docs = vec![
            "Blue Bottle Coffee cafe".to_string(),
            "Starbucks cafe".to_string(),
            "City Hall townhall".to_string(),
        ];
        let t = TfIdf::fit(&docs);
        let s = t.scores("the starbucks");
        assert!(s[1] > s[0] && s[1] > s[2]);
    }
}

/// Words that open a referring expression without telling landmarks apart.
const LEADING_FILLERS: [&str; 6] = ["the", "a", "an", "that", "this", "some"];

/// The expression without a leading article ("the red bridge" -> "red bridge").
pub fn trim_expression(expression: &str) -> String {
    let mut words: Vec<&str> = expression.split_whitespace().collect();
    while words.len() > 1 && LEADING_FILLERS.contains(&words[0].to_lowercase().as_str()) {
        words.remove(0);
    }
    words.join(" ")
}
