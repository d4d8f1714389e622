//! The grounders the twin flies with: the agent's neural indoor grounder (shipped weights)
//! alone, and the agent's front end around it (chains, verbs, amounts, spelling), behind the
//! plain function types `fly` and `fly_steps` take, so tests can pass their own.

use aerie_agent::indoor::command::{CommandReader, Outcome, Step};
use aerie_agent::indoor::language::{Grounder, IndoorGrounding};
use aerie_agent::indoor::world::World;

/// Loads the shipped grounder; its errors become the failure text `fly` reports.
pub fn neural() -> Result<impl Fn(&str, &World) -> Result<IndoorGrounding, String>, String> {
    let grounder = Grounder::builtin().map_err(|e| format!("cannot load the grounder: {e}"))?;
    Ok(move |command: &str, world: &World| {
        grounder
            .ground(command, world)
            .map_err(|e| format!("cannot ground {command:?}: {e}"))
    })
}

/// The agent's front end around the same grounder: a command -> the steps it chains. A
/// question back ("which room: red, green or blue?") is reported as why it cannot fly.
pub fn front_end() -> Result<impl Fn(&str, &World) -> Result<Vec<Step>, String>, String> {
    let grounder = Grounder::builtin().map_err(|e| format!("cannot load the grounder: {e}"))?;
    let reader = CommandReader::new(grounder);
    Ok(move |command: &str, world: &World| {
        let reading = reader
            .read(command, world)
            .map_err(|e| format!("cannot ground {command:?}: {e}"))?;
        match reading.outcome {
            Outcome::Steps(steps) => Ok(steps.into_iter().map(|r| r.step).collect()),
            Outcome::Ask(q) => Err(format!("{command:?} leaves it open: {q}")),
        }
    })
}

/// The agent's outdoor language side with the shipped weights: the MiniLM translator, the
/// hybrid resolver (the all-MiniLM-L6-v2 encoder set-up caches), and each map's landmark
/// embeddings cached on disk. A refusal or an ambiguity is reported as why it cannot fly.
pub fn outdoor() -> Result<
    impl Fn(&str, &aerie_agent::outdoor::map::CityMap) -> Result<aerie_agent::ltl::Formula, String>,
    String,
> {
    use aerie_agent::outdoor::language::embed::SentenceEncoder;
    use aerie_agent::outdoor::language::ground::ground;
    use aerie_agent::outdoor::language::index::{cache_root, LandmarkIndex};
    use aerie_agent::outdoor::language::landmark_map::LandmarkMap;
    use aerie_agent::outdoor::language::resolve::ResolverKind;
    use aerie_agent::outdoor::language::translate::{Translator, TranslatorKind};
    let assets = aerie_agent::assets::assets_dir().map_err(|e| e.to_string())?;
    let kind = TranslatorKind::Minilm;
    let translator = Translator::load(kind, &kind.default_dir(&assets))
        .map_err(|e| format!("cannot load the {} translator: {e}", kind.label()))?;
    let encoder = SentenceEncoder::load_default()
        .map_err(|e| format!("cannot load the sentence encoder: {e}"))?;
    Ok(
        move |command: &str, city: &aerie_agent::outdoor::map::CityMap| {
            let tags = aerie_agent::outdoor::map::export::name_to_tags(city);
            let json = serde_json::to_string(&tags).map_err(|e| e.to_string())?;
            let map = LandmarkMap::from_json(&json).map_err(|e| e.to_string())?;
            let index = LandmarkIndex::build(
                map,
                Some(&encoder),
                Some(&cache_root().join("landmark-embeddings")),
            )
            .map_err(|e| e.to_string())?;
            let g = ground(
                &translator,
                ResolverKind::Hybrid,
                &index,
                Some(&encoder),
                command,
            )
            .map_err(|e| e.to_string())?;
            Ok(g.grounded)
        },
    )
}
