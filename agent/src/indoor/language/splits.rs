//! The one rule that splits the drone corpus into training, validation and test rows, used by
//! `train drone`, `bench indoor` and the accuracy gate alike.
//!
//! Test rows are chosen by the command alone — a row is a test row when a stable hash of its
//! tokenised command falls in the lowest [`TEST_SHARE_PER_MILLE`] of the range — so they do not
//! depend on the training seed, the file order or the held-out pairs, and a command that occurs
//! several times (a third of the corpus's rows are repeats) is on one side only: nothing in
//! training, epoch selection included, ever sees a test command. Validation rows, which choose
//! each member's best epoch, are drawn from the rest by a seeded shuffle.

use super::drone_corpus::{read_corpus, DroneCorpusError, DroneExample};
use super::train::{split, Split};
use crate::hash::fnv1a;
use crate::text::tokenize;
use std::path::PathBuf;

/// Test rows per thousand distinct commands.
pub const TEST_SHARE_PER_MILLE: u64 = 100;

/// Whether a command belongs to the test split, by FNV-1a: stable across platforms and Rust
/// versions, unlike `DefaultHasher`.
pub fn is_test_command(command: &str) -> bool {
    fnv1a(tokenize(command).join(" ").as_bytes()) % 1000 < TEST_SHARE_PER_MILLE
}

/// A corpus file's rows, split three ways, plus the rows of held-out pairs.
#[derive(Debug, Clone)]
pub struct CorpusSplits {
    /// Per file: training rows and the validation rows that choose the best epoch.
    pub splits: Vec<Split>,
    /// Per file (by name): the test rows, which training never sees.
    pub test: Vec<(String, Vec<DroneExample>)>,
    /// Rows of held-out `(unit, argument)` pairs, taken out of training and validation.
    pub held_out: Vec<DroneExample>,
}

/// Reads each file and splits it: test rows out first (by [`is_test_command`]), then the
/// held-out pairs' rows, then `validation_fraction` of the rest for validation, shuffled by
/// `seed + i` for the `i`th file. A file is named by its stem.
pub fn corpus_splits(
    files: &[PathBuf],
    validation_fraction: f64,
    seed: u64,
    holdout: &[(String, String)],
) -> Result<CorpusSplits, DroneCorpusError> {
    let is_held_out = |e: &DroneExample| {
        holdout
            .iter()
            .any(|(u, a)| e.unit.name() == u && &e.argument == a)
    };
    let mut out = CorpusSplits {
        splits: Vec::new(),
        test: Vec::new(),
        held_out: Vec::new(),
    };
    for (i, file) in files.iter().enumerate() {
        let name = file
            .file_stem()
            .map_or_else(|| format!("file{i}"), |s| s.to_string_lossy().into_owned());
        let (test, rest): (Vec<_>, Vec<_>) = read_corpus(file)?
            .into_iter()
            .partition(|e| is_test_command(&e.command));
        let (held, kept): (Vec<_>, Vec<_>) = rest.into_iter().partition(|e| is_held_out(e));
        out.held_out.extend(held);
        out.splits.push(split(
            &name,
            kept,
            validation_fraction,
            seed.wrapping_add(i as u64),
        ));
        out.test.push((name, test));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn write_corpus(dir: &std::path::Path, name: &str, commands: &[String]) -> PathBuf {
        let path = dir.join(name);
        let text: String = commands
            .iter()
            .map(|c| format!("forward 1,{c}\n"))
            .collect();
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn test_rows_never_reach_training_or_validation_whatever_the_seed() {
        let d = tempfile::tempdir().unwrap();
        // Every command twice, as the corpus repeats commands.
        let commands: Vec<String> = (0..400)
            .map(|i| format!("fly forward {} cells now {i}", i % 7))
            .flat_map(|c| [c.clone(), c.to_uppercase()])
            .collect();
        let file = write_corpus(d.path(), "a.csv", &commands);
        let mut tests = Vec::new();
        for seed in [0, 1, 7] {
            let s = corpus_splits(std::slice::from_ref(&file), 0.1, seed, &[]).unwrap();
            let test: BTreeSet<String> = s.test[0]
                .1
                .iter()
                .map(|e| tokenize(&e.command).join(" "))
                .collect();
            assert!(!test.is_empty());
            for e in s.splits[0].train.iter().chain(&s.splits[0].validation) {
                assert!(
                    !test.contains(&tokenize(&e.command).join(" ")),
                    "{}",
                    e.command
                );
            }
            let total = s.test[0].1.len() + s.splits[0].train.len() + s.splits[0].validation.len();
            assert_eq!(total, commands.len());
            tests.push(test);
        }
        assert!(
            tests.windows(2).all(|w| w[0] == w[1]),
            "the test split follows the seed"
        );
        // About a tenth of the distinct commands.
        let share = tests[0].len() as f64 / 400.0;
        assert!((0.05..0.15).contains(&share), "{share}");
    }

    #[test]
    fn held_out_pairs_leave_the_test_split_unchanged() {
        let d = tempfile::tempdir().unwrap();
        let commands: Vec<String> = (0..300).map(|i| format!("go forward {i}")).collect();
        let file = write_corpus(d.path(), "b.csv", &commands);
        let plain = corpus_splits(std::slice::from_ref(&file), 0.1, 0, &[]).unwrap();
        let holdout = [("forward".to_string(), "1".to_string())];
        let held = corpus_splits(std::slice::from_ref(&file), 0.1, 0, &holdout).unwrap();
        assert_eq!(plain.test[0].1, held.test[0].1);
        assert!(held.splits[0].train.is_empty());
        assert_eq!(held.held_out.len() + held.test[0].1.len(), commands.len());
    }
}
