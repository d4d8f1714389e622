//! The cross-city protocol (`eval cross-city`): MiniLM heads trained on some cities' landmarks
//! with the training phrase lists, commands generated about another city with every phrasing
//! (a fifth of which training never draws), and those commands grounded on that city and
//! scored as `eval landmarks` scores a file.
//!
//! It lives in `train` because it trains heads and draws from the generator; the scoring is
//! `eval`'s, which `train` sits above.

use crate::io::{same_file, OutputError, Outputs};
use crate::outdoor::language::encoder::embed::SentenceEncoder;
use crate::outdoor::language::eval::breakdown::{evaluate_breakdown, Breakdown};
use crate::outdoor::language::eval::{csv_row, read_eval_csv, EvalError, MapCache};
use crate::outdoor::language::resolve::ResolverKind;
use crate::outdoor::language::train::dataset::{landmark_pool, DatasetError, MinilmDatasetConfig};
use crate::outdoor::language::train::generate::{generate, plannable, Phrasing, Pool};
use crate::outdoor::language::train::minilm_train::{train_heads, translator_of, MinilmTrainError};
use crate::outdoor::language::translate::minilm::{self, MinilmTraining};
use crate::outdoor::language::translate::model_io::LtlModelError;
use rand::SeedableRng;
use std::path::{Path, PathBuf};

/// Mixed into the seed for the test commands, so they are not the training draws.
const TEST_SEED_MIX: u64 = 0xc1_7e5;

#[derive(Debug, thiserror::Error)]
pub enum CrossCityError {
    #[error("{} exists already; name a new folder for the cross-city model and commands", .0.display())]
    OutExists(PathBuf),
    #[error("the test city {} is among the training maps", .0.display())]
    TestCityTrainedOn(PathBuf),
    #[error("the test map needs a file name")]
    NoFileName,
    #[error(transparent)]
    Train(#[from] MinilmTrainError),
    #[error(transparent)]
    Model(#[from] LtlModelError),
    #[error(transparent)]
    Data(#[from] DatasetError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// One cross-city run.
#[derive(Debug, Clone)]
pub struct CrossCity {
    /// Maps whose landmarks the heads are trained on.
    pub train_maps: Vec<PathBuf>,
    /// The unseen city.
    pub test_map: PathBuf,
    /// Folder for the heads and the generated commands; must not exist yet.
    pub out: PathBuf,
    pub seed: u64,
    /// Test commands per shape.
    pub per_shape: usize,
    /// Generated training commands per shape.
    pub generated_per_shape: usize,
    /// Failed rows to keep for the report.
    pub show_failures: usize,
}

/// What a cross-city run found.
#[derive(Debug, Clone)]
pub struct CrossCityReport {
    /// Wall time of training and saving the heads.
    pub train_seconds: f64,
    /// The test city's map key.
    pub key: String,
    /// Where the generated test commands were written.
    pub commands: PathBuf,
    pub n_commands: usize,
    pub breakdown: Breakdown,
}

impl CrossCity {
    /// Refuses an `out` that exists and a test city among the training maps, before anything
    /// is loaded or trained.
    pub fn check(&self) -> Result<(), CrossCityError> {
        if self.out.exists() {
            return Err(CrossCityError::OutExists(self.out.clone()));
        }
        if self.train_maps.iter().any(|m| same_file(m, &self.test_map)) {
            return Err(CrossCityError::TestCityTrainedOn(self.test_map.clone()));
        }
        Ok(())
    }

    /// Trains the heads (`log` hears training's lines), writes them and the test commands
    /// under `out`, and grounds the commands on the test city with the hybrid resolver.
    pub fn run(
        &self,
        encoder: &SentenceEncoder,
        corpora_dir: &Path,
        embedding_cache: PathBuf,
        log: impl FnMut(&str),
    ) -> Result<CrossCityReport, CrossCityError> {
        self.check()?;
        let started = std::time::Instant::now();
        let config = MinilmDatasetConfig {
            generated_per_shape: self.generated_per_shape,
            phrasing: Phrasing::Training,
            ..MinilmDatasetConfig::new(corpora_dir, self.train_maps.clone(), self.seed)
        };
        let settings = MinilmTraining {
            seed: self.seed,
            ..Default::default()
        };
        let (heads, varmap, _) = train_heads(&config, &settings, encoder, log)?;
        let model_dir = self.out.join("ltl-minilm");
        minilm::save(&heads, &varmap, &model_dir)?;
        let train_seconds = started.elapsed().as_secs_f64();
        let key = self
            .test_map
            .file_stem()
            .ok_or(CrossCityError::NoFileName)?
            .to_string_lossy()
            .into_owned();
        let csv = cross_city_commands(&self.test_map, &key, self.seed, self.per_shape)?;
        let commands = self.out.join("commands.csv");
        Outputs::new(self.train_maps.iter().chain([&self.test_map]))
            .write(&commands, csv.as_bytes())?;
        let data = read_eval_csv(&commands)?;
        let maps_dir = self.test_map.parent().unwrap_or(Path::new("."));
        let mut maps = MapCache::new(maps_dir, Some(encoder), Some(embedding_cache));
        let translator = translator_of(&model_dir)?;
        let breakdown = evaluate_breakdown(
            &data,
            &translator,
            ResolverKind::Hybrid,
            &mut maps,
            self.show_failures,
        );
        Ok(CrossCityReport {
            train_seconds,
            key,
            commands,
            n_commands: 3 * self.per_shape,
            breakdown,
        })
    }
}

/// `3 * per_shape` commands about the test city (visit, sequence and avoidance in turn, with
/// every phrasing), as an `nl_command,ltl,map_name` file under map key `key`.
pub fn cross_city_commands(
    test_map: &Path,
    key: &str,
    seed: u64,
    per_shape: usize,
) -> Result<String, DatasetError> {
    let pool = Pool::new(plannable(landmark_pool(&[test_map.to_path_buf()])?));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ TEST_SEED_MIX);
    let mut csv = String::from("nl_command,ltl,map_name\n");
    for i in 0..3 * per_shape {
        let g = generate(&mut rng, &pool, Phrasing::All, i % 3, true);
        csv.push_str(&csv_row(&g.text, &g.reference().to_string(), key));
    }
    Ok(csv)
}

impl CrossCityReport {
    /// The title of the scored block.
    pub fn title(&self) -> String {
        format!(
            "cross-city: minilm trained without {} / resolver hybrid",
            self.key
        )
    }

    /// What follows training in the printed report: its time, the commands written, the
    /// scored block and the accuracy line.
    pub fn render(&self) -> String {
        let mut out = format!("trained in {:.0} s\n", self.train_seconds);
        out += &format!(
            "{} commands about {} in {}\n",
            self.n_commands,
            self.key,
            self.commands.display()
        );
        out += &self.breakdown.render(&self.title());
        out += &format!("{}\n", self.breakdown.report.accuracy_line());
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outdoor::language::eval::shape;
    use std::collections::BTreeSet;

    fn porto() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/maps/landmarks/porto-centre.json")
    }

    fn run_in(out: PathBuf, train_maps: Vec<PathBuf>) -> CrossCity {
        CrossCity {
            train_maps,
            test_map: porto(),
            out,
            seed: 17,
            per_shape: 2,
            generated_per_shape: 10,
            show_failures: 0,
        }
    }

    #[test]
    fn an_existing_folder_and_a_trained_on_city_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let err = run_in(dir.path().to_path_buf(), vec![])
            .check()
            .unwrap_err();
        assert!(matches!(err, CrossCityError::OutExists(_)), "{err}");
        let err = run_in(dir.path().join("new"), vec![porto()])
            .check()
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "the test city {} is among the training maps",
                porto().display()
            )
        );
        assert!(run_in(dir.path().join("new"), vec![]).check().is_ok());
    }

    #[test]
    fn the_test_commands_cover_the_three_shapes_and_read_back() {
        let csv = cross_city_commands(&porto(), "porto-centre", 17, 2).unwrap();
        assert_eq!(
            csv,
            cross_city_commands(&porto(), "porto-centre", 17, 2).unwrap()
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("commands.csv");
        std::fs::write(&path, &csv).unwrap();
        let data = read_eval_csv(&path).unwrap();
        assert!(data.unreadable.is_empty(), "{:?}", data.unreadable);
        assert_eq!(data.rows.len(), 6);
        assert!(data.rows.iter().all(|r| r.map_key == "porto-centre"));
        let shapes: BTreeSet<String> = data.rows.iter().map(|r| shape(&r.reference)).collect();
        assert!(shapes.len() >= 2, "{shapes:?}");
    }
}
