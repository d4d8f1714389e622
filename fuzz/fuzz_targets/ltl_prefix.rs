//! The prefix LTL parser on arbitrary text; what parses must print back to the same formula.
#![no_main]
use aerie_agent::ltl::parse_prefix;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(f) = parse_prefix(text) {
        let back = parse_prefix(&f.to_prefix()).expect("a parsed formula's prefix form parses");
        assert_eq!(back, f, "prefix round trip of {text:?}");
    }
});
