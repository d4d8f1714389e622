//! The selectable translation models behind one call.

pub mod bigru;
pub mod copynet;
pub mod minilm;
pub mod model_io;
pub mod structure;
pub mod tagger;

use crate::outdoor::language::encoder::embed::Words;
use crate::outdoor::language::translate::copynet::CopyNet;
use crate::outdoor::language::translate::minilm::{MinilmTranslator, Reading};
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::translate::tagger::{LiftedTranslation, Tagger};
use crate::text::by_label;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum TranslatorKind {
    /// Frozen MiniLM word vectors + span and role heads (default).
    Minilm,
    /// BiGRU referring-expression tagger + lifted-formula classifier, trained from scratch.
    Tagger,
    /// CopyNet-style GRU sequence-to-sequence with attention and copying (the landmark-resolution study's).
    Copynet,
}

impl TranslatorKind {
    pub const ALL: [TranslatorKind; 3] = [
        TranslatorKind::Copynet,
        TranslatorKind::Tagger,
        TranslatorKind::Minilm,
    ];

    pub fn label(self) -> &'static str {
        match self {
            TranslatorKind::Minilm => "minilm",
            TranslatorKind::Tagger => "tagger",
            TranslatorKind::Copynet => "copynet",
        }
    }

    /// Where the shipped weights live, under the repository's `assets/models/`.
    pub fn default_dir(self, assets: &Path) -> PathBuf {
        assets.join("models").join(format!("ltl-{}", self.label()))
    }
}

impl std::str::FromStr for TranslatorKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        by_label(&Self::ALL, Self::label, "translator", s)
    }
}

pub enum Translator {
    Minilm(Box<MinilmTranslator>),
    Tagger(Tagger),
    CopyNet(CopyNet),
}

impl Translator {
    pub fn load(kind: TranslatorKind, dir: &Path) -> Result<Self, LtlModelError> {
        Ok(match kind {
            TranslatorKind::Minilm => Translator::Minilm(Box::new(MinilmTranslator::load(dir)?)),
            TranslatorKind::Tagger => Translator::Tagger(Tagger::load(dir)?),
            TranslatorKind::Copynet => Translator::CopyNet(CopyNet::load(dir)?),
        })
    }

    pub fn translate(&self, tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
        match self {
            Translator::Minilm(m) => m.translate(tokens),
            Translator::Tagger(t) => t.translate(tokens),
            Translator::CopyNet(c) => c.translate(tokens),
        }
    }

    /// Candidate readings, likeliest first: several for `minilm`, the one translation for
    /// the others (they have no cheap way to propose alternatives). Only `minilm` reads the
    /// punctuation and the gazetteer's marks.
    pub fn readings(&self, words: &Words) -> Result<Vec<Reading>, LtlModelError> {
        match self {
            Translator::Minilm(m) => m.readings(words),
            other => Ok(vec![Reading {
                lifted: other.translate(&words.tokens)?,
                spans: Vec::new(),
                log_prob: 0.0,
            }]),
        }
    }
}
