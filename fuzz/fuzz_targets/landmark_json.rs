//! The landmark map JSON reader on arbitrary text, and indexing whatever it reads.
#![no_main]
use aerie_agent::outdoor::language::names::landmark_map::LandmarkMap;
use aerie_agent::outdoor::language::resolve::index::LandmarkIndex;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(map) = LandmarkMap::from_json(text) {
        let _ = LandmarkIndex::build(map, None, None);
    }
});
