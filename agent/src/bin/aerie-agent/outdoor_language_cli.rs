//! Outdoor language verbs: `ground --map`, `eval landmarks`, `train ltl`, `bench language`.
//! Each is a thin shell over `aerie_agent::outdoor::language`.

use aerie_agent::outdoor::language::augment::AugmentedExample;
use aerie_agent::outdoor::language::dataset::{self, DatasetConfig};
use aerie_agent::outdoor::language::embed::SentenceEncoder;
use aerie_agent::outdoor::language::eval::{evaluate, read_eval_csv, MapCache, Outcome};
use aerie_agent::outdoor::language::ground::ground as ground_command;
use aerie_agent::outdoor::language::index::{cache_root, LandmarkIndex};
use aerie_agent::outdoor::language::landmark_map::LandmarkMap;
use aerie_agent::outdoor::language::resolve::ResolverKind;
use aerie_agent::outdoor::language::translate::{Translator, TranslatorKind};
use aerie_agent::outdoor::language::{copynet, tagger};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The assets folder, found at run time (`$AERIE_ASSETS`, else beside the executable).
fn default_assets() -> Result<PathBuf> {
    Ok(aerie_agent::assets::assets_dir()?)
}

fn embedding_cache() -> PathBuf {
    cache_root().join("landmark-embeddings")
}

/// Options of `ground` that only apply with `--map`.
#[derive(clap::Args)]
pub struct OutdoorGroundArgs {
    /// Translation model for outdoor commands.
    #[arg(long, value_enum, default_value = "tagger")]
    ltl_model: TranslatorKind,
    /// Folder of the translation model's weights (default: assets/models/ltl-<model>).
    #[arg(long)]
    ltl_model_dir: Option<PathBuf>,
    /// How referring expressions are matched to landmarks.
    #[arg(long, value_enum, default_value = "hybrid")]
    resolver: ResolverKind,
}

#[derive(clap::Args)]
pub struct EvalLandmarksArgs {
    /// CSV with header nl_command,ltl,map_name.
    #[arg(long)]
    data: PathBuf,
    /// Folder of <map key>.json landmark maps.
    #[arg(long)]
    maps: PathBuf,
    /// Translation models to measure (the last one listed is reported in the final line).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "copynet,tagger"
    )]
    ltl_models: Vec<TranslatorKind>,
    /// Resolvers to measure; `all` is every resolver (the last one is the final line's).
    #[arg(long, value_delimiter = ',', default_value = "hybrid")]
    resolvers: Vec<String>,
    /// Repository assets folder (models).
    #[arg(long)]
    assets: Option<PathBuf>,
    /// Print up to this many failed rows per model and resolver.
    #[arg(long, default_value_t = 0)]
    show_failures: usize,
}

#[derive(clap::Args)]
pub struct TrainLtlArgs {
    /// Which model to train.
    #[arg(long, value_enum, default_value = "tagger")]
    ltl_model: TranslatorKind,
    /// Output folder (default: assets/models/ltl-<model>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Folder with cleanup_corlw.csv and lifted_batch12_noperm.csv (default: assets/corpora).
    #[arg(long)]
    corpora: Option<PathBuf>,
    /// Landmark maps whose names and descriptions fill the training sentences (default: the
    /// porto-centre, manhattan-midtown and sf-downtown exports; the dev set's maps are kept out).
    #[arg(long, value_delimiter = ',')]
    augment_maps: Vec<PathBuf>,
    #[arg(long, default_value_t = 17)]
    seed: u64,
    /// Optimiser steps (default: the model's own).
    #[arg(long)]
    steps: Option<usize>,
    /// Do not train: measure the model in this folder on the validation split instead.
    #[arg(long)]
    validate: Option<PathBuf>,
    /// Augmented copies of each CleanUp sentence (the thesis's shapes).
    #[arg(long, default_value_t = 20)]
    cleanup_copies: usize,
    /// Augmented copies of each lifted-corpus sentence.
    #[arg(long, default_value_t = 4)]
    lifted_copies: usize,
}

#[derive(clap::Args)]
pub struct BenchLanguageArgs {
    /// Landmark map to ground against.
    #[arg(long)]
    map: PathBuf,
    /// Instead of timing: resolution accuracy of probe expressions made from these maps'
    /// landmarks for a range of hybrid weights (how the shipped weight was chosen; use the
    /// augmentation maps, never the dev set's).
    #[arg(long, value_delimiter = ',')]
    sweep_maps: Vec<PathBuf>,
    /// Commands to time, one per line (default: a few built-in ones).
    #[arg(long)]
    commands: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "tagger")]
    ltl_model: TranslatorKind,
    #[arg(long, value_enum, default_value = "hybrid")]
    resolver: ResolverKind,
    /// Times each command is grounded.
    #[arg(long, default_value_t = 20)]
    repeat: usize,
}

fn load_translator(kind: TranslatorKind, dir: Option<&Path>) -> Result<Translator> {
    let dir = match dir {
        Some(d) => d.to_path_buf(),
        None => kind.default_dir(&default_assets()?),
    };
    Translator::load(kind, &dir).with_context(|| format!("loading the {} model", kind.label()))
}

fn load_encoder(needed: bool) -> Result<Option<SentenceEncoder>> {
    if !needed {
        return Ok(None);
    }
    Ok(Some(SentenceEncoder::load_default()?))
}

pub fn ground(command: &str, map: &Path, args: &OutdoorGroundArgs) -> Result<()> {
    let translator = load_translator(args.ltl_model, args.ltl_model_dir.as_deref())?;
    let encoder = load_encoder(args.resolver.needs_encoder())?;
    let landmarks = LandmarkMap::load(map)?;
    let index = LandmarkIndex::build(landmarks, encoder.as_ref(), Some(&embedding_cache()))?;
    let g = ground_command(
        &translator,
        args.resolver,
        &index,
        encoder.as_ref(),
        command,
    )?;
    println!("lifted:   {}", g.lifted_text());
    for e in &g.expressions {
        println!("  {:?}", e.expression);
        for c in &e.candidates {
            println!("    {:.3}  {}", c.score, c.name);
        }
    }
    println!("grounded: {}", g.grounded);
    Ok(())
}

fn parse_resolvers(names: &[String]) -> Result<Vec<ResolverKind>> {
    use clap::ValueEnum;
    let mut out = Vec::new();
    for name in names {
        if name == "all" {
            out.extend(ResolverKind::ALL);
        } else {
            out.push(ResolverKind::from_str(name, true).map_err(|e| anyhow::anyhow!(e))?);
        }
    }
    Ok(out)
}

pub fn eval(args: &EvalLandmarksArgs) -> Result<()> {
    let data = read_eval_csv(&args.data)?;
    println!(
        "rows: {} read, {} unreadable",
        data.rows.len(),
        data.unreadable.len()
    );
    for (line, why) in &data.unreadable {
        println!("  unreadable line {line}: {why}");
    }
    let resolvers = parse_resolvers(&args.resolvers)?;
    let encoder = load_encoder(resolvers.iter().any(|r| r.needs_encoder()))?;
    let mut maps = MapCache::new(&args.maps, encoder.as_ref(), Some(embedding_cache()));
    let assets = match &args.assets {
        Some(a) => a.clone(),
        None => default_assets()?,
    };
    let mut last = None;
    for &kind in &args.ltl_models {
        let translator = load_translator(kind, Some(&kind.default_dir(&assets)))?;
        for &resolver in &resolvers {
            let mut shown = 0;
            let report = evaluate(
                &data,
                &translator,
                resolver,
                &mut maps,
                |row, outcome, result| {
                    if outcome != Outcome::Correct && shown < args.show_failures {
                        shown += 1;
                        let got = match result {
                            Ok(f) => f.to_string(),
                            Err(e) => format!("error: {e}"),
                        };
                        println!(
                            "  FAIL line {} [{}] {:?}\n       want {}\n       got  {got}",
                            row.line,
                            outcome.label(),
                            row.command,
                            row.reference
                        );
                    }
                },
            );
            println!(
                "== model {} / resolver {} ==",
                kind.label(),
                resolver.label()
            );
            for (shape, (correct, n)) in &report.per_shape {
                println!(
                    "  shape {shape:<28} {:.4} ({correct}/{n})",
                    *correct as f64 / *n as f64
                );
            }
            for (outcome, count) in &report.outcomes {
                println!("  {:<36} {count}", outcome.label());
            }
            for (category, count) in report.categories() {
                println!("  = {:<34} {count}", category.label());
            }
            for (key, e) in &report.map_errors {
                println!("  map {key}: {e}");
            }
            println!("  {}", report.accuracy_line());
            last = Some(report);
        }
    }
    if let Some(report) = last {
        for (line, why) in &report.unreadable {
            println!("FAIL line {line} [unreadable] {why}");
        }
        println!("{}", report.accuracy_line());
    }
    Ok(())
}

pub fn train(args: &TrainLtlArgs) -> Result<()> {
    let assets = default_assets()?;
    let corpora = args
        .corpora
        .clone()
        .unwrap_or_else(|| assets.join("corpora"));
    let maps = if args.augment_maps.is_empty() {
        ["porto-centre", "manhattan-midtown", "sf-downtown"]
            .iter()
            .map(|m| assets.join("maps/landmarks").join(format!("{m}.json")))
            .collect()
    } else {
        args.augment_maps.clone()
    };
    let mut config = DatasetConfig::new(&corpora, maps, args.seed);
    config.cleanup_copies = args.cleanup_copies;
    config.lifted_copies = args.lifted_copies;
    let data = dataset::build(&config)?;
    println!(
        "examples: {} train, {} validation",
        data.train.len(),
        data.validation.len()
    );
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.ltl_model.default_dir(&assets));
    if let Some(dir) = &args.validate {
        report_validation(
            &load_translator(args.ltl_model, Some(dir))?,
            &data.validation,
        );
        return Ok(());
    }
    let report = |step: usize, loss: f32| println!("step {step:>5}  loss {loss:.4}");
    match args.ltl_model {
        TranslatorKind::Tagger => {
            let mut settings = tagger::TaggerTraining {
                seed: args.seed,
                ..Default::default()
            };
            if let Some(s) = args.steps {
                settings.steps = s;
            }
            let (model, varmap) = tagger::train(&data.train, &settings, report)?;
            tagger::save(&model, &varmap, &out)?;
            report_validation(&Translator::Tagger(model), &data.validation);
        }
        TranslatorKind::Copynet => {
            let mut settings = copynet::CopyNetTraining {
                seed: args.seed,
                ..Default::default()
            };
            if let Some(s) = args.steps {
                settings.steps = s;
            }
            let (model, varmap) = copynet::train(&data.train, &settings, report)?;
            copynet::save(&model, &varmap, &out)?;
            report_validation(&Translator::CopyNet(model), &data.validation);
        }
    }
    println!("saved to {}", out.display());
    Ok(())
}

/// Share of held-out examples whose lifted formula and expressions both come out exactly,
/// overall and per corpus (CleanUp holds the thesis's shapes).
fn report_validation(translator: &Translator, examples: &[AugmentedExample]) {
    let mut tally: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
    for ex in examples {
        let right = translator.translate(&ex.tokens).is_ok_and(|t| {
            let mut want: Vec<String> = Vec::new();
            for s in &ex.spans {
                let text = ex.tokens[s.start..s.end].join(" ");
                if !want.contains(&text) {
                    want.push(text);
                }
            }
            t.expressions == want && t.formula == ex.lifted
        });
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
    for (key, (right, n)) in tally {
        println!(
            "validation lifted accuracy ({key}): {:.4} ({right}/{n})",
            right as f64 / n as f64
        );
    }
}

pub fn bench(args: &BenchLanguageArgs) -> Result<()> {
    if !args.sweep_maps.is_empty() {
        return sweep(&args.sweep_maps);
    }
    let translator = load_translator(args.ltl_model, None)?;
    let encoder = load_encoder(args.resolver.needs_encoder())?;
    let landmarks = LandmarkMap::load(&args.map)?;
    let n_landmarks = landmarks.len();
    let started = std::time::Instant::now();
    let index = LandmarkIndex::build(landmarks, encoder.as_ref(), Some(&embedding_cache()))?;
    println!(
        "index of {n_landmarks} landmarks (cache read or built): {:.1} ms",
        started.elapsed().as_secs_f64() * 1e3
    );
    let commands: Vec<String> = match &args.commands {
        Some(path) => std::fs::read_to_string(path)?
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(str::to_string)
            .collect(),
        None => vec![
            "go to the pharmacy".into(),
            "fly to the bakery and then to the church".into(),
            "go to the library but avoid the parking garage".into(),
        ],
    };
    let mut times = Vec::new();
    let cpu_before = aerie_agent::cpu_time::process_cpu_s();
    for _ in 0..args.repeat {
        for c in &commands {
            let t = std::time::Instant::now();
            let _ = ground_command(&translator, args.resolver, &index, encoder.as_ref(), c);
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let cpu = aerie_agent::cpu_time::process_cpu_s()
        .zip(cpu_before)
        .map(|(after, before)| after - before);
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    if let Some(cpu) = cpu {
        // Wall time suffers when other processes share the cores; CPU time much less so.
        println!(
            "cpu time per command: {:.2} ms (all threads)",
            cpu * 1e3 / times.len() as f64
        );
    }
    println!(
        "grounding ({} / {}): {} runs, mean {mean:.2} ms, median {:.2} ms, p95 {:.2} ms",
        args.ltl_model.label(),
        args.resolver.label(),
        times.len(),
        times[times.len() / 2],
        times[(times.len() * 95 / 100).min(times.len() - 1)]
    );
    Ok(())
}

/// The most frequent words of the training corpora that are not places: expressions that
/// should match nothing.
fn junk_words(corpora: &Path) -> Result<Vec<String>> {
    use aerie_agent::outdoor::language::ltl_corpus::{read_cleanup, read_lifted, Piece};
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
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
    Ok(words.into_iter().take(60).map(|(w, _)| w).collect())
}

fn quantile(sorted: &[f32], q: f64) -> f32 {
    if sorted.is_empty() {
        return f32::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn sweep(maps: &[PathBuf]) -> Result<()> {
    use aerie_agent::outdoor::language::tune;
    let encoder = SentenceEncoder::load_default()?;
    let junk = junk_words(&default_assets()?.join("corpora"))?;
    let mut settings = Vec::new();
    for w in [0.0, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0] {
        for near_exact in [0.0, 0.6, 0.75, 0.9, 1.01] {
            settings.push((w, near_exact));
        }
    }
    for path in maps {
        let index = LandmarkIndex::build(
            LandmarkMap::load(path)?,
            Some(&encoder),
            Some(&embedding_cache()),
        )?;
        let probes = tune::probes(&index, 400, 5);
        println!("== {} ({} probes, {} junk words; w = weight on the embedding, floor = near-exact trigram floor)", path.display(), probes.len(), junk.len());
        for row in tune::sweep(&index, &encoder, &probes, &junk, &settings)? {
            let (right, n) = row
                .tally
                .values()
                .fold((0, 0), |a, t| (a.0 + t.0, a.1 + t.1));
            let parts: Vec<String> = row
                .tally
                .iter()
                .map(|(k, (r, n))| format!("{k:?} {:.2}", *r as f64 / *n as f64))
                .collect();
            println!(
                "  w={:.1} floor={:.2}  all {:.3}  {}  | right p05 {:.3}  junk p95 {:.3} max {:.3}",
                row.weight,
                row.near_exact,
                right as f64 / n as f64,
                parts.join("  "),
                quantile(&row.right_scores, 0.05),
                quantile(&row.junk_scores, 0.95),
                quantile(&row.junk_scores, 1.0)
            );
        }
    }
    Ok(())
}
