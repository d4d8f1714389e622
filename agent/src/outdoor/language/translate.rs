//! The selectable translation models behind one call.

use super::copynet::CopyNet;
use super::model_io::LtlModelError;
use super::tagger::{LiftedTranslation, Tagger};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, clap::ValueEnum)]
pub enum TranslatorKind {
    /// Referring-expression tagger + lifted-formula classifier (default).
    Tagger,
    /// CopyNet-style GRU sequence-to-sequence with attention and copying (the thesis's).
    Copynet,
}

impl TranslatorKind {
    pub const ALL: [TranslatorKind; 2] = [TranslatorKind::Copynet, TranslatorKind::Tagger];

    pub fn label(self) -> &'static str {
        match self {
            TranslatorKind::Tagger => "tagger",
            TranslatorKind::Copynet => "copynet",
        }
    }

    /// Where the shipped weights live, under the repository's `assets/models/`.
    pub fn default_dir(self, assets: &Path) -> PathBuf {
        assets.join("models").join(format!("ltl-{}", self.label()))
    }
}

pub enum Translator {
    Tagger(Tagger),
    CopyNet(CopyNet),
}

impl Translator {
    pub fn load(kind: TranslatorKind, dir: &Path) -> Result<Self, LtlModelError> {
        Ok(match kind {
            TranslatorKind::Tagger => Translator::Tagger(Tagger::load(dir)?),
            TranslatorKind::Copynet => Translator::CopyNet(CopyNet::load(dir)?),
        })
    }

    pub fn translate(&self, tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
        match self {
            Translator::Tagger(t) => t.translate(tokens),
            Translator::CopyNet(c) => c.translate(tokens),
        }
    }
}
