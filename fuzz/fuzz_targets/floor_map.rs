//! Floor map files (the localiser's map, `aerie-agent localise map`) from arbitrary bytes:
//! read against a one-cell world, they load or fail with a named error, never panic or
//! allocate without bound. The seeds are the start of that world's real map.
#![no_main]
use aerie_agent::indoor::localise::FloorMap;
use aerie_agent::indoor::world::World;
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::OnceLock;

const TINY_WORLD: &str = r#"(
    name: "fuzz-tiny",
    size: (x: 1, y: 1, z: 1),
    rooms: [(colour: "red", cells: [(min: (x: 0, y: 0), max: (x: 0, y: 0))])],
    doors: [],
    boxes: [],
    start: (x: 0, y: 0, z: 0),
    floor_texture_seed: 3,
)"#;

fn world() -> &'static World {
    static WORLD: OnceLock<World> = OnceLock::new();
    WORLD
        .get_or_init(|| World::from_ron_str(TINY_WORLD, "<fuzz>").expect("the fuzz world is valid"))
}

fuzz_target!(|data: &[u8]| {
    if let Ok(map) = FloorMap::from_bytes(data, world(), Path::new("<fuzz>")) {
        // A map that loads answers queries anywhere without a panic.
        let _ = map.within([0.25, 0.25], 0.5);
        let _ = map.surface_height_m([-1.0, 9.0]);
    }
});
