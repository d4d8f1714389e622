//! How a translation model does on held-out training sentences (`train ltl`): a sentence
//! is right when both its lifted formula and its referring expressions come out exactly,
//! counted overall and per corpus (CleanUp holds the three task shapes).

use crate::outdoor::language::lifted::AugmentedExample;
use crate::outdoor::language::translate::tagger::LiftedTranslation;
use crate::outdoor::language::translate::Translator;
use std::collections::BTreeMap;

/// (right, sentences) overall (`all`) and per corpus (`cleanup`, `lifted corpus`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LiftedValidation {
    pub tally: BTreeMap<&'static str, (usize, usize)>,
}

/// The expressions a sentence's spans name, each once, in order of first appearance.
pub fn expected_expressions(example: &AugmentedExample) -> Vec<String> {
    let mut want: Vec<String> = Vec::new();
    for s in &example.spans {
        let text = example.tokens[s.start..s.end].join(" ");
        if !want.contains(&text) {
            want.push(text);
        }
    }
    want
}

/// Whether a translation is exactly the sentence's: its expressions and its lifted formula.
pub fn translation_is_exact(example: &AugmentedExample, got: &LiftedTranslation) -> bool {
    got.expressions == expected_expressions(example) && got.formula == example.lifted
}

/// Tallies the sentences `is_right` judges right.
pub fn tally_lifted(
    examples: &[AugmentedExample],
    mut is_right: impl FnMut(&AugmentedExample) -> bool,
) -> LiftedValidation {
    let mut tally: BTreeMap<&'static str, (usize, usize)> = BTreeMap::new();
    for ex in examples {
        let right = is_right(ex);
        let corpus = if ex.source == "cleanup" {
            "cleanup"
        } else {
            "lifted corpus"
        };
        for key in ["all", corpus] {
            let e = tally.entry(key).or_default();
            e.1 += 1;
            e.0 += usize::from(right);
        }
    }
    LiftedValidation { tally }
}

/// Translates every held-out sentence and tallies the exact ones.
pub fn validate_lifted(translator: &Translator, examples: &[AugmentedExample]) -> LiftedValidation {
    tally_lifted(examples, |ex| {
        translator
            .translate(&ex.tokens)
            .is_ok_and(|t| translation_is_exact(ex, &t))
    })
}

impl LiftedValidation {
    /// One `validation lifted accuracy (<key>): x (right/n)` line per key, in name order.
    pub fn render(&self) -> String {
        let mut out = String::new();
        for (key, (right, n)) in &self.tally {
            out += &format!(
                "validation lifted accuracy ({key}): {:.4} ({right}/{n})\n",
                *right as f64 / *n as f64
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;
    use crate::outdoor::language::lifted::Span;

    fn example(
        words: &str,
        spans: &[(usize, usize)],
        lifted: &str,
        source: &str,
    ) -> AugmentedExample {
        AugmentedExample {
            tokens: words.split(' ').map(str::to_string).collect(),
            spans: spans
                .iter()
                .enumerate()
                .map(|(slot, &(start, end))| Span { start, end, slot })
                .collect(),
            lifted: parse(lifted).unwrap(),
            source: source.into(),
        }
    }

    #[test]
    fn a_sentence_is_right_with_its_formula_and_its_expressions() {
        let ex = example(
            "go to the red bridge then the red bridge",
            &[(3, 5), (7, 9)],
            "F a",
            "cleanup",
        );
        assert_eq!(expected_expressions(&ex), ["red bridge"]);
        let exact = LiftedTranslation {
            expressions: vec!["red bridge".into()],
            formula: parse("F a").unwrap(),
        };
        assert!(translation_is_exact(&ex, &exact));
        let other_formula = LiftedTranslation {
            formula: parse("G a").unwrap(),
            ..exact.clone()
        };
        assert!(!translation_is_exact(&ex, &other_formula));
        let other_words = LiftedTranslation {
            expressions: vec!["bridge".into()],
            ..exact
        };
        assert!(!translation_is_exact(&ex, &other_words));
    }

    #[test]
    fn sentences_are_counted_overall_and_per_corpus() {
        let examples = [
            example("go to a", &[(2, 3)], "F a", "cleanup"),
            example("go to b", &[(2, 3)], "F a", "cleanup"),
            example("visit c", &[(1, 2)], "F a", "lifted"),
        ];
        let validation = tally_lifted(&examples, |ex| ex.tokens.last().unwrap() != "b");
        assert_eq!(validation.tally["all"], (2, 3));
        assert_eq!(validation.tally["cleanup"], (1, 2));
        assert_eq!(validation.tally["lifted corpus"], (1, 1));
        assert_eq!(
            validation.render(),
            "validation lifted accuracy (all): 0.6667 (2/3)\n\
             validation lifted accuracy (cleanup): 0.5000 (1/2)\n\
             validation lifted accuracy (lifted corpus): 1.0000 (1/1)\n"
        );
    }
}
