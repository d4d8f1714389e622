//! The PBF `PrimitiveBlock` decoder on its own, on arbitrary bytes: reaches the dense-node,
//! way and relation decoding that the frame level must first inflate its way to.
#![no_main]
use aerie_agent::outdoor::map::{decode_pbf_block, TagInterest};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = decode_pbf_block(data, &TagInterest::All);
});
