//! The infix LTL parser on arbitrary text; what parses must print back to the same formula,
//! in infix and in prefix notation.
#![no_main]
use aerie_agent::ltl::{parse_infix, parse_prefix};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(f) = parse_infix(text) else {
        return;
    };
    let back = parse_infix(&f.to_string()).expect("a parsed formula's infix form parses");
    assert_eq!(back, f, "infix round trip of {text:?}");
    // Prefix notation spells implies and iff `i` and `e`, so atoms of those names cannot be
    // written in it (`to_prefix` does not escape them; found by this target).
    if aerie_fuzz::prefix_writable(&f) {
        let back = parse_prefix(&f.to_prefix()).expect("a parsed formula's prefix form parses");
        assert_eq!(back, f, "prefix round trip of {text:?}");
    }
});
