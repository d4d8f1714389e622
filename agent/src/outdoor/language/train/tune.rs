//! Choosing the resolver's constants (the hybrid weight, the no-match threshold) without the
//! dev set: probe expressions are made from the *augmentation* maps' own landmarks — the
//! name, a misspelling, the full description, the address, name plus kind — and each must
//! resolve to its landmark (or, for a description, to a landmark with the same description).

use crate::outdoor::language::encoder::embed::SentenceEncoder;
use crate::outdoor::language::names::lexical::words;
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::resolve::{components, mix_with, ResolveError, ResolverKind};
use crate::outdoor::language::train::augment::misspell;
use rand::seq::IndexedRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ProbeKind {
    Name,
    Misspelt,
    Description,
    Address,
    NameAndKind,
}

#[derive(Debug, Clone)]
pub struct Probe {
    pub kind: ProbeKind,
    pub expression: String,
    pub landmark: usize,
}

/// Up to `n` probes drawn from the index's landmarks with a fixed seed.
pub fn probes(index: &LandmarkIndex, n: usize, seed: u64) -> Vec<Probe> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    let ids: Vec<usize> = (0..index.categories.len()).collect();
    for _ in 0..n {
        let &i = ids.choose(&mut rng).expect("a non-empty map");
        let c = &index.categories[i];
        let name = words(&c.name);
        if name.is_empty() {
            continue;
        }
        let kind = *[
            ProbeKind::Name,
            ProbeKind::Misspelt,
            ProbeKind::Description,
            ProbeKind::Address,
            ProbeKind::NameAndKind,
        ]
        .choose(&mut rng)
        .expect("kinds");
        let expression = match kind {
            ProbeKind::Name => name.join(" "),
            ProbeKind::Misspelt => misspell(&mut rng, &name).join(" "),
            ProbeKind::Description => match &c.description {
                Some(d) => d.clone(),
                None => continue,
            },
            ProbeKind::Address => match &c.address {
                Some(a) => a.to_lowercase(),
                None => continue,
            },
            ProbeKind::NameAndKind => match c.description.as_deref().map(words) {
                Some(d) if !d.is_empty() => format!("{} {}", name.join(" "), d[d.len() - 1]),
                _ => continue,
            },
        };
        out.push(Probe {
            kind,
            expression,
            landmark: i,
        });
    }
    out
}

/// One setting's result: accuracy per probe kind, and the best scores of right answers and
/// of junk expressions (words that name no place), for placing the no-match threshold.
pub struct SweepRow {
    pub weight: f32,
    pub near_exact: f32,
    pub tally: BTreeMap<ProbeKind, (usize, usize)>,
    pub right_scores: Vec<f32>,
    pub junk_scores: Vec<f32>,
}

/// Accuracy per probe kind for each hybrid weight (1.0 = embedding alone, 0.0 = trigrams
/// alone) and near-exact floor.
pub fn sweep(
    index: &LandmarkIndex,
    encoder: &SentenceEncoder,
    probes: &[Probe],
    junk: &[String],
    settings: &[(f32, f32)],
) -> Result<Vec<SweepRow>, ResolveError> {
    let junk_components: Vec<_> = junk
        .iter()
        .map(|j| components(ResolverKind::Hybrid, index, Some(encoder), j))
        .collect::<Result<_, _>>()?;
    let all: Vec<_> = probes
        .iter()
        .map(|p| components(ResolverKind::Hybrid, index, Some(encoder), &p.expression))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    for &(w, near_exact) in settings {
        let mut tally: BTreeMap<ProbeKind, (usize, usize)> = BTreeMap::new();
        let mut right_scores = Vec::new();
        for (p, c) in probes.iter().zip(&all) {
            let scores = mix_with(c, w, near_exact);
            let best = (0..scores.len())
                .max_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(b.cmp(&a)))
                .expect("a non-empty map");
            let same = |a: usize, b: usize| {
                index.categories[a].combinations() == index.categories[b].combinations()
            };
            let right = best == p.landmark
                || same(best, p.landmark)
                || (p.kind == ProbeKind::Description
                    && index.categories[best].description
                        == index.categories[p.landmark].description)
                || (p.kind == ProbeKind::Address
                    && index.categories[best].address == index.categories[p.landmark].address);
            let t = tally.entry(p.kind).or_default();
            t.1 += 1;
            if right {
                t.0 += 1;
                right_scores.push(scores[best]);
            }
        }
        let mut junk_scores: Vec<f32> = junk_components
            .iter()
            .map(|c| {
                mix_with(c, w, near_exact)
                    .into_iter()
                    .fold(f32::MIN, f32::max)
            })
            .collect();
        right_scores.sort_by(f32::total_cmp);
        junk_scores.sort_by(f32::total_cmp);
        out.push(SweepRow {
            weight: w,
            near_exact,
            tally,
            right_scores,
            junk_scores,
        });
    }
    Ok(out)
}

/// The most frequent words of the training corpora that are not places (`n` of them, three
/// letters or more): expressions that should match nothing.
pub fn junk_words(
    corpora: &std::path::Path,
    n: usize,
) -> Result<Vec<String>, crate::outdoor::language::train::ltl_corpus::LtlCorpusError> {
    use crate::outdoor::language::train::ltl_corpus::{read_cleanup, read_lifted, Piece};
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let sentences = read_cleanup(&corpora.join("cleanup_corlw.csv"))?
        .into_iter()
        .chain(read_lifted(&corpora.join("lifted_batch12_noperm.csv"))?);
    for s in sentences {
        for p in s.pieces {
            if let Piece::Word(w) = p {
                *counts.entry(w).or_default() += 1;
            }
        }
    }
    let mut words: Vec<(String, usize)> =
        counts.into_iter().filter(|(w, _)| w.len() >= 3).collect();
    words.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    Ok(words.into_iter().take(n).map(|(w, _)| w).collect())
}

/// The `q` quantile of sorted scores (NaN when there are none).
pub fn quantile(sorted: &[f32], q: f64) -> f32 {
    if sorted.is_empty() {
        return f32::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// The grid `bench language --sweep-maps` walks: hybrid weights x near-exact floors.
pub fn default_settings() -> Vec<(f32, f32)> {
    let mut settings = Vec::new();
    for w in [0.0, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0] {
        for near_exact in [0.0, 0.6, 0.75, 0.9, 1.01] {
            settings.push((w, near_exact));
        }
    }
    settings
}
