//! The default translator: all-MiniLM-L6-v2's contextual word vectors, frozen, under two small
//! heads trained here. The *span head* tags each word B/I/O (a word's vector is the mean of
//! its pieces', seen beside its neighbours'); decoding is Viterbi with I never after O, so
//! every expression is a contiguous span of the command. The *role head* reads each distinct
//! expression (its words, the words either side, the whole sentence) and says whether it is
//! visited first, second, third or avoided; the roles are chosen jointly so that the visits
//! form one order and at least one place is visited, and `structure::formula_of` builds the
//! formula, which therefore can only be one of the task family's shapes, each atom once.
//!
//! A pretrained encoder reads words the heads never saw in training ("pharmacy", "tealuxe")
//! much as it reads seen ones, which a vocabulary trained from scratch cannot.
//!
//! The rooms: `features` (what each head reads of a word or an expression), `heads` (the
//! span and role heads, their weights and the members' mean), `spans` (B/I/O decoding, the
//! connectives trimmed from spans and the spans' variants), `roles` (what the words say of a
//! place's turn and the joint choice of roles), `training` (the heads' training step and
//! saving); this file is the translator that runs them.

mod features;
mod heads;
mod roles;
mod spans;
mod training;

pub use heads::{Heads, MinilmMeta};
pub use roles::{assign_roles, assign_roles_with, Order};
pub use spans::{path_log_prob, span_variants, viterbi, MAX_EXPRESSIONS};
pub use training::{save, train, MinilmTraining, TrainingExample};

use crate::outdoor::language::encoder::embed::{
    minilm_dir, EmbedError, SentenceEncoder, WordStates, Words,
};
use crate::outdoor::language::rules::{self, Family};
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::translate::structure::{formula_of, Role};
use crate::outdoor::language::translate::tagger::LiftedTranslation;
use crate::text::Break;
use roles::{goes_around, order_said, AROUND_VISIT_COST};
use spans::{name_spans, without_connectives, B, I, O};
use std::path::Path;

/// One way to read a command: its expressions and formula, and how likely the heads find it.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    pub lifted: LiftedTranslation,
    /// Token span of each expression (the first mention).
    pub spans: Vec<(usize, usize)>,
    /// log P(tags) + log P(roles).
    pub log_prob: f32,
}

/// A command read once by the encoder; readings of any spans come from it cheaply.
pub struct Analysis {
    pub tokens: Vec<String>,
    /// The punctuation before each token (`Words::breaks`; empty when none is known).
    pub breaks: Vec<Break>,
    pub states: WordStates,
    pub tag_log_probs: Vec<Vec<f32>>,
}

pub struct MinilmTranslator {
    pub heads: Heads,
    encoder: SentenceEncoder,
}

impl MinilmTranslator {
    /// Heads from `dir`, the encoder from its cache (`embed::minilm_dir`).
    pub fn load(dir: &Path) -> Result<Self, LtlModelError> {
        let heads = Heads::load(dir)?;
        let encoder = SentenceEncoder::load(&minilm_dir()).map_err(encoder_error)?;
        Ok(Self { heads, encoder })
    }

    pub fn analyse(&self, words: &Words) -> Result<Analysis, LtlModelError> {
        let tokens = &words.tokens;
        let states = self
            .encoder
            .word_states(std::slice::from_ref(words))
            .map_err(encoder_error)?
            .remove(0);
        let tag_log_probs = self.heads.tag_log_probs(&states)?;
        Ok(Analysis {
            tokens: tokens.to_vec(),
            breaks: words.breaks.clone(),
            states,
            tag_log_probs,
        })
    }

    /// The reading of `spans`: equal expressions share one atom, roles chosen jointly.
    pub fn read(&self, a: &Analysis, spans: &[(usize, usize)]) -> Result<Reading, LtlModelError> {
        if spans.is_empty() {
            return Err(LtlModelError::NoExpression);
        }
        let mut expressions: Vec<String> = Vec::new();
        let mut firsts = Vec::new();
        for &(s, e) in spans {
            let text = a.tokens[s..e].join(" ");
            if !expressions.contains(&text) {
                expressions.push(text);
                firsts.push((s, e));
            }
        }
        if expressions.len() > MAX_EXPRESSIONS {
            return Err(LtlModelError::TooManyExpressions(MAX_EXPRESSIONS));
        }
        let mut role_lp = self.heads.role_log_probs(&a.tokens, &a.states, &firsts)?;
        let order_rules = rules::on(Family::Order);
        if firsts.len() > 1 && order_rules {
            for (lp, &(s, _)) in role_lp.iter_mut().zip(&firsts) {
                if goes_around(&a.tokens[..s]) {
                    for visit in [Role::First, Role::Second, Role::Third] {
                        lp[visit.index()] -= AROUND_VISIT_COST;
                    }
                }
            }
        }
        // "before x" and "after x" say x's turn outright, when another place is visited.
        let orders: Vec<Order> = if firsts.len() > 1 && order_rules {
            firsts
                .iter()
                .map(|&span| {
                    let others: Vec<(usize, usize)> =
                        firsts.iter().copied().filter(|&o| o != span).collect();
                    order_said(&a.tokens, &a.breaks, span, &others)
                })
                .collect()
        } else {
            vec![Order::Free; firsts.len()]
        };
        let (roles, role_score) = assign_roles_with(&role_lp, &orders)
            .ok_or(LtlModelError::NoTemplate(expressions.len()))?;
        let slots: Vec<(String, Role)> = roles
            .iter()
            .enumerate()
            .map(|(i, &r)| (crate::outdoor::language::lifted::SLOTS[i].to_string(), r))
            .collect();
        let formula = formula_of(&slots).ok_or(LtlModelError::NoTemplate(expressions.len()))?;
        Ok(Reading {
            lifted: LiftedTranslation {
                expressions,
                formula,
            },
            spans: firsts,
            log_prob: path_log_prob(&a.tag_log_probs, spans) + role_score,
        })
    }

    /// The best reading, then readings of its spans' variants (`span_variants`), best first.
    /// The punctuation (`words.breaks`) keeps every span inside one stretch of words
    /// between cuts; where none is known, it constrains nothing.
    pub fn readings(&self, words: &Words) -> Result<Vec<Reading>, LtlModelError> {
        let (tokens, breaks) = (&words.tokens, &words.breaks);
        let mut a = self.analyse(words)?;
        let mut best = without_connectives(tokens, &viterbi(&a.tag_log_probs, breaks).0);
        // The map's names the head left out ("land on college green, keep clear of quiet
        // green": the head read one place): readings with them are weighed too, each such
        // name costing `UNREAD_NAME_COST` nats whatever the head said of its words, so that
        // only the resolver and the roles decide whether it is a place of the task.
        let unread: Vec<(usize, usize)> = name_spans(&words.names)
            .into_iter()
            .filter(|&(s, e)| best.iter().all(|&(bs, be)| e <= bs || be <= s))
            .collect();
        if !unread.is_empty() && best.len() + unread.len() <= MAX_EXPRESSIONS {
            for &(s, e) in &unread {
                for (i, lp) in a.tag_log_probs[s..e].iter_mut().enumerate() {
                    let (tag, cost) = if i == 0 {
                        (B, UNREAD_NAME_COST)
                    } else {
                        (I, 0.0)
                    };
                    lp[tag] = lp[tag].max(lp[O] - cost);
                }
            }
            best.extend(&unread);
            best.sort_unstable();
        }
        let mut variants = span_variants(tokens, breaks, &best);
        // An unread name is a name as the map writes it: its reading is weighed whole or not
        // at all, never widened or trimmed (each new span's text costs an embedding).
        variants.retain(|v| {
            v.iter().all(|&(s, e)| {
                unread.contains(&(s, e)) || unread.iter().all(|&(us, ue)| e <= us || ue <= s)
            })
        });
        let mut out = Vec::new();
        for v in variants {
            match self.read(&a, &v) {
                Ok(r) => out.push(r),
                Err(e) if out.is_empty() && v == best => return Err(e),
                Err(_) => {}
            }
        }
        out.sort_by(|x, y| y.log_prob.total_cmp(&x.log_prob));
        out.dedup_by(|x, y| x.spans == y.spans && x.lifted == y.lifted);
        Ok(out)
    }

    pub fn translate(&self, tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
        let a = self.analyse(&Words::bare(tokens))?;
        let (best, _) = viterbi(&a.tag_log_probs, &[]);
        Ok(self.read(&a, &best)?.lifted)
    }

    /// The encoder the translator runs, for precomputing training features.
    pub fn encoder(&self) -> &SentenceEncoder {
        &self.encoder
    }
}

/// What a name of the map that the span head did not read costs a reading that reads it, in
/// nats of the tag path: the head's own doubt is not counted, since it has never met most of
/// a new city's names. Chosen on the tuning sets (`eval landmarks` over `assets/blindset-v3`
/// to `-v5` and `assets/devset-crowd`).
const UNREAD_NAME_COST: f32 = 2.0;

fn encoder_error(e: EmbedError) -> LtlModelError {
    LtlModelError::Meta(format!("the MiniLM encoder: {e}"))
}

#[cfg(test)]
mod tests;
