//! The `.osm.pbf` reader at the frame level (length, blob header, blob, inflate, block) on
//! arbitrary bytes, and the map built from whatever it reads.
#![no_main]
use aerie_agent::outdoor::map::{read_osm_bytes, CityMap, LoadOptions, TagInterest};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let origin = Path::new("fuzz.osm.pbf");
    if let Ok(osm) = read_osm_bytes(data, origin, &TagInterest::All) {
        let _ = CityMap::from_osm(&osm, &LoadOptions::default());
    }
});
