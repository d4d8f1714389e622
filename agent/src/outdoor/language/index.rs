//! Everything about a map that resolution needs, computed once: each landmark's category
//! texts, trigrams, tf-idf vectors and MiniLM vectors. The MiniLM vectors are the expensive
//! part (seconds per thousand landmarks), so they are cached on disk keyed by a hash of the
//! exact texts embedded; a map whose text changes gets new vectors.

use super::describe::Categories;
use super::embed::{normalise, EmbedError, SentenceEncoder, EMBEDDING_DIM};
use super::landmark_map::LandmarkMap;
use super::lexical::{TfIdf, Trigrams};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum IndexError {
    #[error(transparent)]
    Embed(#[from] EmbedError),
    #[error("embedding cache {path}: {source}")]
    Cache {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// MiniLM vectors of each landmark under each of the landmark-resolution study's schemes, unit length.
#[derive(Debug, Clone)]
struct Vectors {
    name: Vec<Vec<f32>>,
    uniform: Vec<Vec<f32>>,
    combination: Vec<Vec<f32>>,
}

#[derive(Debug, Clone)]
pub struct LandmarkIndex {
    pub map: LandmarkMap,
    pub categories: Vec<Categories>,
    /// Trigrams of each landmark's names (its `name`, then the other names OSM gives it:
    /// `name:en`, `alt_name`, `official_name`, `short_name`).
    pub name_trigrams: Vec<Vec<(String, Trigrams)>>,
    /// Trigrams of each landmark's address, where it has one, with its house numbers.
    pub address_trigrams: Vec<Option<(Trigrams, Option<HouseNumbers>)>>,
    pub tfidf: TfIdf,
    vectors: Option<Vectors>,
}

/// Where embedding caches live: `$AERIE_CACHE_DIR`, else `~/.cache/aerie`.
pub fn cache_root() -> PathBuf {
    if let Some(dir) = std::env::var_os("AERIE_CACHE_DIR") {
        return PathBuf::from(dir);
    }
    let home = std::env::var_os("HOME")
        .map(PathBuf::from)
        .unwrap_or_default();
    home.join(".cache/aerie")
}

impl LandmarkIndex {
    /// Indexes a map; with an encoder the MiniLM vectors too, read from or written to
    /// `cache_dir` when given.
    pub fn build(
        map: LandmarkMap,
        encoder: Option<&SentenceEncoder>,
        cache_dir: Option<&Path>,
    ) -> Result<Self, IndexError> {
        let categories: Vec<Categories> = map.landmarks.iter().map(Categories::of).collect();
        let name_trigrams = map
            .landmarks
            .iter()
            .map(|l| {
                let others = OTHER_NAME_KEYS
                    .iter()
                    .filter_map(|k| l.tags.get(*k))
                    .flat_map(|v| v.split(';'))
                    .map(str::trim)
                    .filter(|v| !v.is_empty() && *v != l.name);
                std::iter::once(l.name.as_str())
                    .chain(others)
                    .map(|n| (n.to_string(), Trigrams::of(n)))
                    .collect()
            })
            .collect();
        let address_trigrams = map
            .landmarks
            .iter()
            .zip(&categories)
            .map(|(l, c)| {
                let numbers = l
                    .tags
                    .get("addr:housenumber")
                    .and_then(|n| HouseNumbers::parse(n));
                c.address.as_ref().map(|a| (Trigrams::of(a), numbers))
            })
            .collect();
        let documents: Vec<String> = categories
            .iter()
            .map(|c| c.combinations().last().cloned().unwrap_or_default())
            .collect();
        let tfidf = TfIdf::fit(&documents);
        let vectors = match encoder {
            Some(encoder) => Some(embed_categories(&categories, encoder, cache_dir)?),
            None => None,
        };
        Ok(Self {
            map,
            categories,
            name_trigrams,
            address_trigrams,
            tfidf,
            vectors,
        })
    }

    pub fn has_vectors(&self) -> bool {
        self.vectors.is_some()
    }

    /// Name vectors; `None` when the index was built without the sentence encoder.
    pub fn name_vectors(&self) -> Option<&[Vec<f32>]> {
        self.vectors.as_ref().map(|v| v.name.as_slice())
    }

    /// Vectors of all category texts averaged; `None` without the encoder.
    pub fn uniform_vectors(&self) -> Option<&[Vec<f32>]> {
        self.vectors.as_ref().map(|v| v.uniform.as_slice())
    }

    /// Vectors of every category combination; `None` without the encoder.
    pub fn combination_vectors(&self) -> Option<&[Vec<f32>]> {
        self.vectors.as_ref().map(|v| v.combination.as_slice())
    }
}

/// Tags that name a place besides `name`: an English name on a map in another language
/// ("Port Hercules"), or the name people use ("MoMA").
const OTHER_NAME_KEYS: [&str; 4] = ["name:en", "alt_name", "official_name", "short_name"];

/// The house numbers an address covers: `97`, a range `75-91`, or the first of a list
/// (`10;12`), as an inclusive range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HouseNumbers {
    pub first: u32,
    pub last: u32,
}

impl HouseNumbers {
    pub fn parse(text: &str) -> Option<Self> {
        let first_item = text.split([';', ',']).next()?.trim();
        let digits = |s: &str| -> Option<u32> {
            let d: String = s.trim().chars().take_while(char::is_ascii_digit).collect();
            d.parse().ok()
        };
        match first_item.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (digits(a)?, digits(b)?);
                Some(Self {
                    first: a.min(b),
                    last: a.max(b),
                })
            }
            None => digits(first_item).map(|n| Self { first: n, last: n }),
        }
    }

    pub fn contains(self, n: u32) -> bool {
        (self.first..=self.last).contains(&n)
    }
}

fn mean(vectors: &[&Vec<f32>]) -> Vec<f32> {
    let mut out = vec![0.0; EMBEDDING_DIM];
    for v in vectors {
        out.iter_mut().zip(v.iter()).for_each(|(o, x)| *o += x);
    }
    normalise(&mut out);
    out
}

fn embed_categories(
    categories: &[Categories],
    encoder: &SentenceEncoder,
    cache_dir: Option<&Path>,
) -> Result<Vectors, IndexError> {
    let unique: BTreeSet<String> = categories
        .iter()
        .flat_map(Categories::combinations)
        .collect();
    let texts: Vec<String> = unique.into_iter().collect();
    let embedded = match cache_dir {
        Some(dir) => cached_embeddings(&texts, encoder, dir)?,
        None => encoder.embed_many(&texts, 64)?,
    };
    let table: BTreeMap<&str, &Vec<f32>> = texts
        .iter()
        .map(String::as_str)
        .zip(embedded.iter())
        .collect();
    let lookup = |t: &str| table[t];
    let mut name = Vec::new();
    let mut uniform = Vec::new();
    let mut combination = Vec::new();
    for c in categories {
        name.push(lookup(&c.name).clone());
        let singles: Vec<&Vec<f32>> = std::iter::once(&c.name)
            .chain(c.address.as_ref())
            .chain(c.description.as_ref())
            .map(|t| lookup(t))
            .collect();
        uniform.push(mean(&singles));
        let combos: Vec<&Vec<f32>> = c.combinations().iter().map(|t| lookup(t)).collect();
        combination.push(mean(&combos));
    }
    Ok(Vectors {
        name,
        uniform,
        combination,
    })
}

/// FNV-1a: a hash that is the same on every machine and Rust version, for cache file names.
fn fnv1a(bytes: impl Iterator<Item = u8>) -> u64 {
    bytes.fold(0xcbf29ce484222325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100000001b3)
    })
}

fn cached_embeddings(
    texts: &[String],
    encoder: &SentenceEncoder,
    dir: &Path,
) -> Result<Vec<Vec<f32>>, IndexError> {
    let key = fnv1a(
        "all-MiniLM-L6-v2\n".bytes().chain(
            texts
                .iter()
                .flat_map(|t| t.bytes().chain(std::iter::once(b'\n'))),
        ),
    );
    let path = dir.join(format!("{key:016x}.f32"));
    let cache_err = |source| IndexError::Cache {
        path: path.clone(),
        source,
    };
    if let Ok(bytes) = std::fs::read(&path) {
        if bytes.len() == texts.len() * EMBEDDING_DIM * 4 {
            let floats: Vec<f32> = bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect();
            return Ok(floats.chunks(EMBEDDING_DIM).map(<[f32]>::to_vec).collect());
        }
    }
    let vectors = encoder.embed_many(texts, 64)?;
    std::fs::create_dir_all(dir).map_err(cache_err)?;
    let bytes: Vec<u8> = vectors
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    // Write then rename, so a run cut short never leaves a truncated cache behind.
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(cache_err)?;
    std::fs::rename(&tmp, &path).map_err(cache_err)?;
    Ok(vectors)
}
