//! What the fuzz targets share: the repository's assets, loaded once per process.

use aerie_agent::indoor::command::CommandReader;
use aerie_agent::indoor::language::grounder::Grounder;
use aerie_agent::outdoor::language::names::landmark_map::LandmarkMap;
use aerie_agent::outdoor::language::resolve::index::LandmarkIndex;
use aerie_agent::outdoor::language::translate::{Translator, TranslatorKind};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

/// The shipped indoor grounding model.
pub fn grounder() -> &'static Grounder {
    static G: OnceLock<Grounder> = OnceLock::new();
    G.get_or_init(|| Grounder::builtin().expect("the built-in drone grounding model loads"))
}

/// The indoor front end (clauses, verbs, amounts, spelling) around the shipped model.
pub fn command_reader() -> &'static CommandReader {
    static R: OnceLock<CommandReader> = OnceLock::new();
    R.get_or_init(|| {
        CommandReader::new(Grounder::builtin().expect("the built-in drone grounding model loads"))
    })
}

/// The tagger translator and a development-set map to resolve against. The tagger runs
/// thousands of times faster than the default MiniLM translator, so many more inputs reach
/// the joint grounder that both share after translation.
pub fn outdoor() -> &'static (Translator, LandmarkIndex) {
    static O: OnceLock<(Translator, LandmarkIndex)> = OnceLock::new();
    O.get_or_init(|| {
        let kind = TranslatorKind::Tagger;
        let translator = Translator::load(kind, &kind.default_dir(&assets()))
            .expect("the shipped translation model loads");
        let map = LandmarkMap::load(&assets().join("devset/maps/providence.json"))
            .expect("the development-set map loads");
        let index = LandmarkIndex::build(map, None, None).expect("the map indexes");
        (translator, index)
    })
}

/// Whether a formula can be written in prefix notation, whose operators `i` and `e` are also
/// valid atom names in infix.
pub fn prefix_writable(f: &aerie_agent::ltl::Formula) -> bool {
    f.atoms().iter().all(|a| a != "i" && a != "e")
}
