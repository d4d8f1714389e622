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

/// The agent's outdoor language side with the shipped weights: the MiniLM translator and the
/// all-MiniLM-L6-v2 encoder (set-up caches it) under the hybrid resolver.
pub struct OutdoorModels {
    translator: aerie_agent::outdoor::language::translate::Translator,
    encoder: aerie_agent::outdoor::language::encoder::embed::SentenceEncoder,
}

/// A city's landmarks as the resolver reads them, their embeddings cached on disk.
pub type LandmarkIndex = aerie_agent::outdoor::language::resolve::index::LandmarkIndex;

impl OutdoorModels {
    pub fn load() -> Result<Self, String> {
        use aerie_agent::outdoor::language::encoder::embed::SentenceEncoder;
        use aerie_agent::outdoor::language::translate::{Translator, TranslatorKind};
        let assets = aerie_agent::assets::assets_dir().map_err(|e| e.to_string())?;
        let kind = TranslatorKind::Minilm;
        let translator = Translator::load(kind, &kind.default_dir(&assets))
            .map_err(|e| format!("cannot load the {} translator: {e}", kind.label()))?;
        let encoder = SentenceEncoder::load_default()
            .map_err(|e| format!("cannot load the sentence encoder: {e}"))?;
        Ok(Self {
            translator,
            encoder,
        })
    }

    /// The landmarks of `city` for the resolver (their embeddings from the disk cache when
    /// this map was seen before).
    pub fn index(
        &self,
        city: &aerie_agent::outdoor::map::CityMap,
    ) -> Result<LandmarkIndex, String> {
        use aerie_agent::io::cache_root;
        use aerie_agent::outdoor::language::names::landmark_map::LandmarkMap;
        let tags = aerie_agent::outdoor::map::export::name_to_tags(city);
        let json = serde_json::to_string(&tags).map_err(|e| e.to_string())?;
        let map = LandmarkMap::from_json(&json).map_err(|e| e.to_string())?;
        LandmarkIndex::build(
            map,
            Some(&self.encoder),
            Some(&cache_root().join("landmark-embeddings")),
        )
        .map_err(|e| e.to_string())
    }

    /// The whole reading: the lifted formula, each expression's candidates, the grounded
    /// formula; or why not (a refusal, or two landmarks that fit one expression).
    pub fn ground(
        &self,
        index: &LandmarkIndex,
        command: &str,
    ) -> Result<
        aerie_agent::outdoor::language::ground::OutdoorGrounding,
        aerie_agent::outdoor::language::ground::OutdoorGroundingError,
    > {
        use aerie_agent::outdoor::language::resolve::ResolverKind;
        aerie_agent::outdoor::language::ground::ground(
            &self.translator,
            ResolverKind::Hybrid,
            index,
            Some(&self.encoder),
            command,
        )
    }
}

/// [`OutdoorModels`] as a plain function over any map (the index built for each call): a
/// refusal or an ambiguity is reported as why it cannot fly.
pub fn outdoor() -> Result<
    impl Fn(&str, &aerie_agent::outdoor::map::CityMap) -> Result<aerie_agent::ltl::Formula, String>,
    String,
> {
    let models = OutdoorModels::load()?;
    Ok(
        move |command: &str, city: &aerie_agent::outdoor::map::CityMap| {
            let index = models.index(city)?;
            let g = models.ground(&index, command).map_err(|e| e.to_string())?;
            Ok(g.grounded)
        },
    )
}
