//! Outdoor language verbs: `ground --map`, `eval landmarks`, `eval cross-city`, `train ltl`,
//! `bench language`. Each is a thin shell over `aerie_agent::outdoor::language` (the
//! evaluation protocol in its `eval` and `train::cross_city`): parse, call, print.

use aerie_agent::io::cache_root;
use aerie_agent::io::Outputs;
use aerie_agent::outdoor::language::ablation::{ablate, ablation_table};
use aerie_agent::outdoor::language::encoder::embed::SentenceEncoder;
use aerie_agent::outdoor::language::eval::breakdown::evaluate_breakdown;
use aerie_agent::outdoor::language::eval::calibration::calibration_report;
use aerie_agent::outdoor::language::eval::validation::validate_lifted;
use aerie_agent::outdoor::language::eval::{read_eval_csv, MapCache};
use aerie_agent::outdoor::language::ground::ground as ground_command;
use aerie_agent::outdoor::language::ground::{prepare, JOINT};
use aerie_agent::outdoor::language::names::landmark_map::LandmarkMap;
use aerie_agent::outdoor::language::resolve::index::LandmarkIndex;
use aerie_agent::outdoor::language::resolve::ResolverKind;
use aerie_agent::outdoor::language::rules::{self, parse_families, Family};
use aerie_agent::outdoor::language::train::cross_city::CrossCity;
use aerie_agent::outdoor::language::train::dataset::{self, DatasetConfig};
use aerie_agent::outdoor::language::train::minilm_train;
use aerie_agent::outdoor::language::translate::{copynet, minilm, tagger};
use aerie_agent::outdoor::language::translate::{Translator, TranslatorKind};
use anyhow::{bail, Context, Result};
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
    /// Translation model for outdoor commands: minilm, tagger or copynet.
    #[arg(long, default_value = "minilm")]
    ltl_model: TranslatorKind,
    /// Folder of the translation model's weights (default: assets/models/ltl-<model>).
    #[arg(long)]
    ltl_model_dir: Option<PathBuf>,
    /// How referring expressions are matched to landmarks: hybrid, embedding, uniform,
    /// tfidf, name or lexical.
    #[arg(long, default_value = "hybrid")]
    resolver: ResolverKind,
    /// Also print every reading the joint grounder weighed, with each expression's best
    /// landmark.
    #[arg(long)]
    explain: bool,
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
    #[arg(long, value_delimiter = ',', default_value = "copynet,tagger,minilm")]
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
    /// Read the minilm heads from this folder instead of the shipped ones.
    #[arg(long)]
    minilm_dir: Option<PathBuf>,
    /// Instead of the report: accuracy and refusals of each model under a grid of the joint
    /// grounder's constants (weight, span baseline, threshold), for choosing them on a tuning
    /// set. Never run it on a blind set.
    #[arg(long)]
    calibrate: bool,
    /// Rule families to turn off (comma-separated: order, streets, splits, locators, namings,
    /// turns, restatements, idle-expressions, appositions, widening, idle-ties, hand-kinds,
    /// osm-kinds).
    #[arg(long, default_value = "")]
    rules_off: String,
    /// Instead of the report: the ablation table, the full system and then each rule family
    /// off alone, for the last model and resolver given.
    #[arg(long)]
    ablation: bool,
}

#[derive(clap::Args)]
pub struct EvalCrossCityArgs {
    /// Maps whose landmarks the heads are trained on.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "assets/maps/landmarks/sf-downtown.json,assets/maps/landmarks/manhattan-midtown.json"
    )]
    train_maps: Vec<PathBuf>,
    /// The unseen city: commands are generated about it (with every phrasing, a fifth of
    /// which training never draws) and grounded on it.
    #[arg(long, default_value = "assets/maps/landmarks/porto-centre.json")]
    test_map: PathBuf,
    /// Folder for the heads trained here and the generated commands; must not exist yet.
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 17)]
    seed: u64,
    /// Test commands per shape.
    #[arg(long, default_value_t = 100)]
    per_shape: usize,
    /// Generated training commands per shape.
    #[arg(long, default_value_t = 2500)]
    generated_per_shape: usize,
    /// Print up to this many failed rows.
    #[arg(long, default_value_t = 0)]
    show_failures: usize,
}

#[derive(clap::Args)]
pub struct TrainLtlArgs {
    /// Which model to train.
    #[arg(long, default_value = "minilm")]
    ltl_model: TranslatorKind,
    /// Output folder; required (the shipped models in assets/models/ltl-<model> are replaced
    /// only when named here), and never one of the inputs.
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
    /// Augmented copies of each CleanUp sentence (the three task shapes).
    #[arg(long, default_value_t = 20)]
    cleanup_copies: usize,
    /// Augmented copies of each lifted-corpus sentence.
    #[arg(long, default_value_t = 4)]
    lifted_copies: usize,
    /// minilm: generated training commands per shape.
    #[arg(long, default_value_t = 3000)]
    generated_per_shape: usize,
    /// minilm: passes over the training words.
    #[arg(long)]
    epochs: Option<usize>,
    /// minilm: pairs of heads, each trained from its own seed, whose probabilities are
    /// averaged (default 6).
    #[arg(long)]
    members: Option<usize>,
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
    #[arg(long, default_value = "minilm")]
    ltl_model: TranslatorKind,
    #[arg(long, default_value = "hybrid")]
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
    let resolver = args.resolver;
    let translator = load_translator(args.ltl_model, args.ltl_model_dir.as_deref())?;
    let encoder = load_encoder(resolver.needs_encoder())?;
    let landmarks = LandmarkMap::load(map)?;
    let index = LandmarkIndex::build(landmarks, encoder.as_ref(), Some(&embedding_cache()))?;
    if args.explain {
        let prepared = prepare(
            &translator,
            resolver,
            &index,
            encoder.as_ref(),
            command,
            std::slice::from_ref(&JOINT),
        )?;
        outln!("readings (log P, lifted, best landmarks):");
        for line in prepared.explain() {
            outln!("  {line}");
        }
    }
    let g = ground_command(&translator, resolver, &index, encoder.as_ref(), command)?;
    outln!("lifted:   {}", g.lifted_text());
    for e in &g.expressions {
        outln!("  {:?}", e.expression);
        for c in &e.candidates {
            outln!("    {:.3}  {}", c.score, c.name);
        }
    }
    outln!("grounded: {}", g.grounded);
    Ok(())
}

fn parse_resolvers(names: &[String]) -> Result<Vec<ResolverKind>> {
    let mut out = Vec::new();
    for name in names {
        if name == "all" {
            out.extend(ResolverKind::ALL);
        } else {
            out.push(
                name.parse::<ResolverKind>()
                    .map_err(|e| anyhow::anyhow!(e))?,
            );
        }
    }
    Ok(out)
}

pub fn eval(args: &EvalLandmarksArgs) -> Result<()> {
    let data = read_eval_csv(&args.data)?;
    outln!(
        "rows: {} read, {} unreadable",
        data.rows.len(),
        data.unreadable.len()
    );
    for (line, why) in &data.unreadable {
        outln!("  unreadable line {line}: {why}");
    }
    let resolvers = parse_resolvers(&args.resolvers)?;
    let encoder = load_encoder(resolvers.iter().any(|r| r.needs_encoder()))?;
    let mut maps = MapCache::new(&args.maps, encoder.as_ref(), Some(embedding_cache()));
    let assets = match &args.assets {
        Some(a) => a.clone(),
        None => default_assets()?,
    };
    let off = parse_families(&args.rules_off)?;
    if args.ablation {
        let kind = *args.ltl_models.last().context("no --ltl-models")?;
        let resolver = *resolvers.last().context("no --resolvers")?;
        let dir = match (&args.minilm_dir, kind) {
            (Some(dir), TranslatorKind::Minilm) => dir.clone(),
            _ => kind.default_dir(&assets),
        };
        let translator = load_translator(kind, Some(&dir))?;
        let rows = ablate(&data, &translator, resolver, &mut maps, &Family::ALL);
        outln!(
            "ablation: model {} / resolver {}",
            kind.label(),
            resolver.label()
        );
        out!("{}", ablation_table(&rows));
        return Ok(());
    }
    rules::set_off(&off);
    if !off.is_empty() {
        let labels: Vec<&str> = off.iter().map(|f| f.label()).collect();
        outln!("rule families off: {}", labels.join(", "));
    }
    let mut last = None;
    for &kind in &args.ltl_models {
        let dir = match (&args.minilm_dir, kind) {
            (Some(dir), TranslatorKind::Minilm) => dir.clone(),
            _ => kind.default_dir(&assets),
        };
        let translator = load_translator(kind, Some(&dir))?;
        if args.calibrate {
            for &resolver in &resolvers {
                let report =
                    calibration_report(&data, &translator, kind.label(), resolver, &mut maps);
                out!("{}", report.render());
            }
            continue;
        }
        for &resolver in &resolvers {
            let breakdown =
                evaluate_breakdown(&data, &translator, resolver, &mut maps, args.show_failures);
            let title = format!("model {} / resolver {}", kind.label(), resolver.label());
            out!("{}", breakdown.render(&title));
            last = Some(breakdown.report);
        }
    }
    if let Some(report) = last {
        for (map, (merged, renamed)) in &report.reconciled {
            outln!(
                "map {map}: {merged} landmark names merged as one place, {renamed} renamed apart"
            );
        }
        for (line, why) in &report.unreadable {
            outln!("FAIL line {line} [unreadable] {why}");
        }
        outln!("{}", report.accuracy_line());
    }
    Ok(())
}

/// Trains heads on some cities, generates commands about another and grounds them there.
pub fn cross_city(args: &EvalCrossCityArgs) -> Result<()> {
    let run = CrossCity {
        train_maps: args.train_maps.clone(),
        test_map: args.test_map.clone(),
        out: args.out.clone(),
        seed: args.seed,
        per_shape: args.per_shape,
        generated_per_shape: args.generated_per_shape,
        show_failures: args.show_failures,
    };
    run.check()?;
    let encoder = SentenceEncoder::load_default()?;
    let corpora = default_assets()?.join("corpora");
    let report = run.run(&encoder, &corpora, embedding_cache(), |line| {
        outln!("{line}")
    })?;
    out!("{}", report.render());
    Ok(())
}

pub fn train(args: &TrainLtlArgs) -> Result<()> {
    let assets = default_assets()?;
    let kind = args.ltl_model;
    let corpora = args
        .corpora
        .clone()
        .unwrap_or_else(|| assets.join("corpora"));
    let maps: Vec<PathBuf> = if args.augment_maps.is_empty() {
        ["porto-centre", "manhattan-midtown", "sf-downtown"]
            .iter()
            .map(|m| assets.join("maps/landmarks").join(format!("{m}.json")))
            .collect()
    } else {
        args.augment_maps.clone()
    };
    if kind == TranslatorKind::Minilm {
        return train_minilm(args, &corpora, maps);
    }
    let mut config = DatasetConfig::new(&corpora, maps.clone(), args.seed);
    config.cleanup_copies = args.cleanup_copies;
    config.lifted_copies = args.lifted_copies;
    let data = dataset::build(&config)?;
    outln!(
        "examples: {} train, {} validation",
        data.train.len(),
        data.validation.len()
    );
    if let Some(dir) = &args.validate {
        let translator = load_translator(kind, Some(dir))?;
        out!(
            "{}",
            validate_lifted(&translator, &data.validation).render()
        );
        return Ok(());
    }
    let out = checked_out(args, &corpora, &maps)?;
    let report = |step: usize, loss: f32| outln!("step {step:>5}  loss {loss:.4}");
    match kind {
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
            let translator = Translator::Tagger(model);
            out!(
                "{}",
                validate_lifted(&translator, &data.validation).render()
            );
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
            let translator = Translator::CopyNet(model);
            out!(
                "{}",
                validate_lifted(&translator, &data.validation).render()
            );
        }
        TranslatorKind::Minilm => unreachable!("trained above"),
    }
    outln!("saved to {}", out.display());
    Ok(())
}

/// The output folder, refused when missing (the shipped models are replaced only when
/// named), when it is a file, or when it is one of the inputs or holds one.
fn checked_out(args: &TrainLtlArgs, corpora: &Path, maps: &[PathBuf]) -> Result<PathBuf> {
    let kind = args.ltl_model;
    let Some(out) = args.out.clone() else {
        bail!(
            "--out is required: name a new folder (to replace the shipped model, name {} \
             explicitly)",
            kind.default_dir(&default_assets()?).display()
        );
    };
    if out.is_file() {
        bail!("--out {} is a file, not a folder", out.display());
    }
    let inputs = std::iter::once(corpora).chain(maps.iter().map(PathBuf::as_path));
    for input in inputs.chain(args.validate.as_deref()) {
        let inside = match (input.canonicalize(), out.canonicalize()) {
            (Ok(i), Ok(o)) => i.starts_with(&o),
            _ => false,
        };
        if aerie_agent::io::same_file(input, &out) || inside {
            bail!(
                "--out {} would overwrite the input {}",
                out.display(),
                input.display()
            );
        }
    }
    Ok(out)
}

fn train_minilm(args: &TrainLtlArgs, corpora: &Path, maps: Vec<PathBuf>) -> Result<()> {
    use aerie_agent::outdoor::language::train::dataset::{build_minilm, MinilmDatasetConfig};
    let encoder = SentenceEncoder::load_default()?;
    let config = MinilmDatasetConfig {
        generated_per_shape: args.generated_per_shape,
        ..MinilmDatasetConfig::new(corpora, maps.clone(), args.seed)
    };
    let dir = match &args.validate {
        Some(dir) => dir.clone(),
        None => {
            let out = checked_out(args, corpora, &maps)?;
            let started = std::time::Instant::now();
            let mut settings = minilm::MinilmTraining {
                seed: args.seed,
                ..Default::default()
            };
            if let Some(e) = args.epochs {
                settings.epochs = e;
            }
            if let Some(m) = args.members {
                settings.members = m;
            }
            let (heads, varmap, _) =
                minilm_train::train_heads(&config, &settings, &encoder, |l| outln!("{l}"))?;
            minilm::save(&heads, &varmap, &out)?;
            let wall = started.elapsed().as_secs_f64();
            let command: Vec<String> = std::env::args().skip(1).collect();
            let record = format!(
                "aerie-agent {}\n(seed {}; {} generated commands per shape over {}, {} copies of each \
                 family sentence of assets/corpora; {} members of {} epochs, batch {}, lr {}, \
                 hidden {}; frozen all-MiniLM-L6-v2; {wall:.0} s wall on this machine)\n",
                command.join(" "),
                args.seed,
                config.generated_per_shape,
                heads.meta.trained_on,
                config.corpus_copies,
                settings.members,
                settings.epochs,
                settings.batch,
                settings.learning_rate,
                settings.hidden
            );
            Outputs::new(maps.iter().map(PathBuf::as_path).chain([corpora]))
                .write(&out.join("TRAINING.txt"), record.as_bytes())?;
            outln!("saved to {} in {wall:.0} s", out.display());
            out
        }
    };
    // Calibration: the joint grounder's constants on validation commands generated over
    // the training maps alone.
    let data = build_minilm(&config)?;
    let translator = minilm_train::translator_of(&dir)?;
    let report = minilm_train::validate_grounding(
        &translator,
        &encoder,
        &data.validation,
        Some(&embedding_cache()),
    )?;
    out!("{}", report.render());
    Ok(())
}

pub fn bench(args: &BenchLanguageArgs) -> Result<()> {
    if !args.sweep_maps.is_empty() {
        return sweep(&args.sweep_maps);
    }
    if args.repeat == 0 {
        bail!("--repeat 0 times nothing; give at least 1");
    }
    let resolver = args.resolver;
    let commands: Vec<String> = match &args.commands {
        Some(path) => std::fs::read_to_string(path)
            .with_context(|| format!("reading {}", path.display()))?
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
    if commands.is_empty() {
        bail!("--commands names a file with no commands in it");
    }
    let encoder = load_encoder(resolver.needs_encoder())?;
    let landmarks = LandmarkMap::load(&args.map)?;
    let n_landmarks = landmarks.len();
    let started = std::time::Instant::now();
    let index = LandmarkIndex::build(landmarks, encoder.as_ref(), Some(&embedding_cache()))?;
    outln!(
        "index of {n_landmarks} landmarks (cache read or built): {:.1} ms",
        started.elapsed().as_secs_f64() * 1e3
    );
    // The current tagger is timed in the same run, so the figure is a ratio on this machine.
    let mut kinds = vec![args.ltl_model];
    if kinds[0] != TranslatorKind::Tagger {
        kinds.push(TranslatorKind::Tagger);
    }
    let mut means = Vec::new();
    for kind in kinds {
        let translator = load_translator(kind, None)?;
        let mut times = Vec::new();
        let mut errors: std::collections::BTreeMap<&str, usize> = Default::default();
        let cpu_before = aerie_agent::cpu_time::process_cpu_s();
        for _ in 0..args.repeat {
            for c in &commands {
                let t = std::time::Instant::now();
                let result = ground_command(&translator, resolver, &index, encoder.as_ref(), c);
                times.push(t.elapsed().as_secs_f64() * 1e3);
                if let Err(e) = &result {
                    *errors.entry(e.refusal_kind()).or_default() += 1;
                }
            }
        }
        let cpu = aerie_agent::cpu_time::process_cpu_s()
            .zip(cpu_before)
            .map(|(after, before)| after - before);
        times.sort_by(f64::total_cmp);
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        if let Some(cpu) = cpu {
            // Wall time suffers when other processes share the cores; CPU time much less so.
            outln!(
                "{}: cpu time per command: {:.2} ms (all threads)",
                kind.label(),
                cpu * 1e3 / times.len() as f64
            );
        }
        outln!(
            "grounding ({} / {}): {} runs, mean {mean:.2} ms, median {:.2} ms, p95 {:.2} ms",
            kind.label(),
            resolver.label(),
            times.len(),
            times[times.len() / 2],
            times[(times.len() * 95 / 100).min(times.len() - 1)]
        );
        let failed: usize = errors.values().sum();
        let kinds: Vec<String> = errors.iter().map(|(k, c)| format!("{k} {c}")).collect();
        outln!(
            "  grounding errors: {failed} of {} ({})",
            times.len(),
            if kinds.is_empty() {
                "none".into()
            } else {
                kinds.join(", ")
            }
        );
        means.push((kind, mean));
    }
    if let [(new, a), (old, b)] = means[..] {
        outln!(
            "mean latency ratio {} / {}: {:.2}",
            new.label(),
            old.label(),
            a / b
        );
    }
    Ok(())
}

fn sweep(maps: &[PathBuf]) -> Result<()> {
    use aerie_agent::outdoor::language::train::tune::{self, quantile};
    let encoder = SentenceEncoder::load_default()?;
    let junk = tune::junk_words(&default_assets()?.join("corpora"), 60)?;
    let settings = tune::default_settings();
    for path in maps {
        let index = LandmarkIndex::build(
            LandmarkMap::load(path)?,
            Some(&encoder),
            Some(&embedding_cache()),
        )?;
        let probes = tune::probes(&index, 400, 5);
        outln!("== {} ({} probes, {} junk words; w = weight on the embedding, floor = near-exact trigram floor)", path.display(), probes.len(), junk.len());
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
            outln!(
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
