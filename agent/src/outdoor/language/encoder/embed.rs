//! The all-MiniLM-L6-v2 sentence encoder: BERT (`bert_forward`, the pass candle's
//! `BertModel` computes, laid out for a command's few word pieces), mean pooling over the
//! real tokens, L2 normalisation — what sentence-transformers does for this model, so
//! cosine similarity is a dot product.
//!
//! The weights are not in git (90 MB): `scripts/fetch-minilm.sh` caches them in
//! `$AERIE_MINILM_DIR` or `~/.cache/aerie/all-minilm-l6-v2/`, and every load checks them
//! against their pinned SHA-256 (`pinned`).

use crate::outdoor::language::encoder::bert_forward::{Batch, BertForward};
use crate::outdoor::language::encoder::pinned::{
    verify_minilm_dir, PinnedFileError, WEIGHTS_SHA256,
};
use crate::outdoor::language::names::gazetteer::{Gazetteer, NameMark};
use crate::text::Break;
use candle_core::{DType, Device, Tensor};
use candle_transformers::models::bert::Config;
use std::path::{Path, PathBuf};
use tokenizers::{PaddingParams, PaddingStrategy, Tokenizer, TruncationParams};

/// The environment variable that overrides where the model is looked for.
pub const MINILM_DIR_ENV: &str = "AERIE_MINILM_DIR";
/// What a user runs to obtain the model.
pub const FETCH_COMMAND: &str = "scripts/fetch-minilm.sh";
/// Width of a MiniLM sentence vector.
pub const EMBEDDING_DIM: usize = 384;
/// The version of the encoder's pass (tokenising, `bert_forward`, pooling): bump it whenever
/// a change there can change a text's vector, so warm embedding caches of the old pass are
/// never read (their key names it).
pub const ENCODER_VERSION: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum EmbedError {
    #[error(
        "the all-MiniLM-L6-v2 sentence encoder is missing: {missing} not found. Run \
         `{FETCH_COMMAND}` from the repository root to fetch and cache it (or set \
         {MINILM_DIR_ENV} to a folder holding config.json, model.safetensors and tokenizer.json)"
    )]
    Missing { missing: PathBuf },
    #[error(transparent)]
    NotPinned(#[from] PinnedFileError),
    #[error("cannot read {path}: {detail}")]
    Read { path: PathBuf, detail: String },
    #[error("tokenizer: {0}")]
    Tokenizer(String),
    #[error("model: {0}")]
    Candle(#[from] candle_core::Error),
}

/// The folder the model is read from: `$AERIE_MINILM_DIR`, else `~/.cache/aerie/all-minilm-l6-v2`.
pub fn minilm_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os(MINILM_DIR_ENV) {
        return PathBuf::from(dir);
    }
    let home = std::env::var_os("HOME")
        .map(PathBuf::from)
        .unwrap_or_default();
    home.join(".cache/aerie/all-minilm-l6-v2")
}

/// A loaded sentence encoder.
pub struct SentenceEncoder {
    model: BertForward,
    tokenizer: Tokenizer,
    device: Device,
}

impl SentenceEncoder {
    /// Loads the model from [`minilm_dir`].
    pub fn load_default() -> Result<Self, EmbedError> {
        Self::load(&minilm_dir())
    }

    pub fn load(dir: &Path) -> Result<Self, EmbedError> {
        let file = |name: &str| -> Result<PathBuf, EmbedError> {
            let path = dir.join(name);
            if path.is_file() {
                Ok(path)
            } else {
                Err(EmbedError::Missing { missing: path })
            }
        };
        let (config_path, weights_path, tokenizer_path) = (
            file("config.json")?,
            file("model.safetensors")?,
            file("tokenizer.json")?,
        );
        verify_minilm_dir(dir, FETCH_COMMAND)?;
        let read_err = |path: &Path, detail: String| EmbedError::Read {
            path: path.to_path_buf(),
            detail,
        };
        let config_text = std::fs::read_to_string(&config_path)
            .map_err(|e| read_err(&config_path, e.to_string()))?;
        let config: Config = serde_json::from_str(&config_text)
            .map_err(|e| read_err(&config_path, e.to_string()))?;
        let mut tokenizer = Tokenizer::from_file(&tokenizer_path)
            .map_err(|e| read_err(&tokenizer_path, e.to_string()))?;
        tokenizer.with_padding(Some(PaddingParams {
            strategy: PaddingStrategy::BatchLongest,
            ..Default::default()
        }));
        // sentence-transformers truncates this model at 256 word pieces.
        tokenizer
            .with_truncation(Some(TruncationParams {
                max_length: 256,
                ..Default::default()
            }))
            .map_err(|e| EmbedError::Tokenizer(e.to_string()))?;
        let device = Device::Cpu;
        let tensors = candle_core::safetensors::load(&weights_path, &device)
            .map_err(|e| read_err(&weights_path, e.to_string()))?;
        let model = BertForward::load(tensors, &config)
            .map_err(|e| read_err(&weights_path, e.to_string()))?;
        Ok(Self {
            model,
            tokenizer,
            device,
        })
    }

    /// The SHA-256 of the weights it computes with (checked on load).
    pub fn weights_sha256(&self) -> &'static str {
        WEIGHTS_SHA256
    }

    /// The last layer's states of a padded batch, and its attention mask.
    fn forward(&self, encodings: &[tokenizers::Encoding]) -> Result<(Tensor, Tensor), EmbedError> {
        let rows = encodings.len();
        let cols = encodings[0].get_ids().len();
        let flat = |f: &dyn Fn(&tokenizers::Encoding) -> &[u32]| -> Vec<u32> {
            encodings.iter().flat_map(|e| f(e).to_vec()).collect()
        };
        let (ids, types, mask) = (
            flat(&|e| e.get_ids()),
            flat(&|e| e.get_type_ids()),
            flat(&|e| e.get_attention_mask()),
        );
        let hidden = self.model.forward(&Batch {
            ids: &ids,
            type_ids: &types,
            mask: &mask,
            rows,
            cols,
        });
        let hidden =
            Tensor::from_vec(hidden, (rows, cols, self.model.hidden_size()), &self.device)?;
        let mask = Tensor::from_vec(mask, (rows, cols), &self.device)?;
        Ok((hidden, mask))
    }

    /// Unit-length sentence vectors, one per text, in order.
    pub fn embed(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, EmbedError> {
        if texts.is_empty() {
            return Ok(Vec::new());
        }
        let encodings = self
            .tokenizer
            .encode_batch(texts.to_vec(), true)
            .map_err(|e| EmbedError::Tokenizer(e.to_string()))?;
        let (hidden, mask) = self.forward(&encodings)?;
        let mask = mask.to_dtype(DType::F32)?.unsqueeze(2)?;
        let summed = hidden.broadcast_mul(&mask)?.sum(1)?;
        let counts = mask.sum(1)?.clamp(1e-9, f64::MAX)?;
        let mean = summed.broadcast_div(&counts)?;
        let norms = mean.sqr()?.sum_keepdim(1)?.sqrt()?.clamp(1e-12, f64::MAX)?;
        Ok(mean.broadcast_div(&norms)?.to_vec2::<f32>()?)
    }

    /// Embeds many texts in batches of similar length (padding costs less that way).
    pub fn embed_many(&self, texts: &[String], batch: usize) -> Result<Vec<Vec<f32>>, EmbedError> {
        let mut order: Vec<usize> = (0..texts.len()).collect();
        order.sort_by_key(|&i| texts[i].len());
        let mut out = vec![Vec::new(); texts.len()];
        for chunk in order.chunks(batch.max(1)) {
            let slice: Vec<&str> = chunk.iter().map(|&i| texts[i].as_str()).collect();
            for (&i, v) in chunk.iter().zip(self.embed(&slice)?) {
                out[i] = v;
            }
        }
        Ok(out)
    }
}

/// Contextual vectors of one pre-split sentence, one per word: the mean of the last layer's
/// states over the word's pieces (the tokenizer may split a word into several).
#[derive(Debug, Clone, PartialEq)]
pub struct WordStates {
    /// `words x EMBEDDING_DIM`, row-major.
    pub vectors: Vec<f32>,
    pub words: usize,
    /// The mean over every piece of the sentence's words.
    pub sentence: Vec<f32>,
    /// Each word's punctuation cut from the word before it (`text::tokenize_with_breaks`),
    /// one per word.
    pub breaks: Vec<Break>,
    /// Which words spell a name of the map (`gazetteer`), one per word.
    pub names: Vec<NameMark>,
}

impl WordStates {
    pub fn word(&self, i: usize) -> &[f32] {
        &self.vectors[i * EMBEDDING_DIM..(i + 1) * EMBEDDING_DIM]
    }

    /// The cut before word `i` (none past either end).
    pub fn cut(&self, i: usize) -> Break {
        self.breaks.get(i).copied().unwrap_or_default()
    }

    /// Where word `i` stands in a name of the map (outside past either end).
    pub fn name_mark(&self, i: usize) -> NameMark {
        self.names.get(i).copied().unwrap_or_default()
    }
}

/// A sentence as the translator reads it: words, the punctuation between them, and which
/// words spell a name of the map. `breaks` and `names` may be empty (none known).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Words {
    pub tokens: Vec<String>,
    pub breaks: Vec<Break>,
    pub names: Vec<NameMark>,
}

impl Words {
    /// The words of a command (typed shorthand spelt out: "w/o" is "without"), with its
    /// punctuation, and its names marked by `gazetteer`.
    pub fn of(text: &str, gazetteer: Option<&Gazetteer>) -> Self {
        let text = crate::text::spell_out_shorthand(text);
        let (tokens, breaks) = crate::text::tokenize_with_breaks(&text);
        let names = gazetteer.map_or_else(Vec::new, |g| g.marks(&tokens, &breaks));
        Self {
            tokens,
            breaks,
            names,
        }
    }

    /// Only the words (no punctuation or names known).
    pub fn bare(tokens: &[String]) -> Self {
        Self {
            tokens: tokens.to_vec(),
            ..Self::default()
        }
    }

    /// The words with a `,` or `.` put back where a cut was, and for each of those the
    /// word it is (`None` for a mark): what the encoder reads.
    fn marked(&self) -> (Vec<String>, Vec<Option<usize>>) {
        let mut out = Vec::with_capacity(self.tokens.len() + 4);
        let mut of = Vec::with_capacity(self.tokens.len() + 4);
        for (i, t) in self.tokens.iter().enumerate() {
            let mark = match self.breaks.get(i) {
                Some(Break::Comma) => Some(","),
                Some(Break::Stop) => Some("."),
                _ => None,
            };
            if let Some(m) = mark {
                out.push(m.to_string());
                of.push(None);
            }
            out.push(t.clone());
            of.push(Some(i));
        }
        (out, of)
    }
}

impl SentenceEncoder {
    /// Per-word contextual vectors of sentences given as words (`text::tokenize`'s output),
    /// read with their punctuation put back, so "ozra , fresh farms" reads as two names.
    /// A word the truncation cut off gets the sentence vector.
    pub fn word_states(&self, sentences: &[Words]) -> Result<Vec<WordStates>, EmbedError> {
        if sentences.is_empty() {
            return Ok(Vec::new());
        }
        let (marked, word_of): (Vec<Vec<String>>, Vec<Vec<Option<usize>>>) =
            sentences.iter().map(Words::marked).unzip();
        let encodings = self
            .tokenizer
            .encode_batch(marked, true)
            .map_err(|e| EmbedError::Tokenizer(e.to_string()))?;
        let hidden: Vec<Vec<Vec<f32>>> = self.forward(&encodings)?.0.to_vec3()?;
        let mut out = Vec::with_capacity(encodings.len());
        for (((encoding, states), words), word_of) in
            encodings.iter().zip(hidden).zip(sentences).zip(&word_of)
        {
            let n = words.tokens.len();
            let mut sums = vec![0f32; n * EMBEDDING_DIM];
            let mut counts = vec![0usize; n];
            let mut sentence = vec![0f32; EMBEDDING_DIM];
            let mut pieces = 0usize;
            for (piece, word) in encoding.get_word_ids().iter().enumerate() {
                let Some(w) = word
                    .and_then(|w| word_of.get(w as usize).copied().flatten())
                    .filter(|&w| w < n)
                else {
                    continue;
                };
                let v = &states[piece];
                for (s, x) in sums[w * EMBEDDING_DIM..(w + 1) * EMBEDDING_DIM]
                    .iter_mut()
                    .zip(v)
                {
                    *s += x;
                }
                sentence.iter_mut().zip(v).for_each(|(s, x)| *s += x);
                counts[w] += 1;
                pieces += 1;
            }
            sentence.iter_mut().for_each(|s| *s /= pieces.max(1) as f32);
            for (w, &c) in counts.iter().enumerate() {
                let row = &mut sums[w * EMBEDDING_DIM..(w + 1) * EMBEDDING_DIM];
                if c == 0 {
                    row.copy_from_slice(&sentence);
                } else {
                    row.iter_mut().for_each(|s| *s /= c as f32);
                }
            }
            let mut breaks = words.breaks.clone();
            breaks.resize(n, Break::None);
            let mut names = words.names.clone();
            names.resize(n, NameMark::Outside);
            out.push(WordStates {
                vectors: sums,
                words: n,
                sentence,
                breaks,
                names,
            });
        }
        Ok(out)
    }
}

/// Dot product; equals cosine similarity for unit vectors.
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Scales a vector to unit length (left alone when it is zero).
pub fn normalise(v: &mut [f32]) {
    let norm = dot(v, v).sqrt();
    if norm > 0.0 {
        v.iter_mut().for_each(|x| *x /= norm);
    }
}
