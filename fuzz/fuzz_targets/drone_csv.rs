//! The drone corpus CSV reader on arbitrary text.
#![no_main]
use aerie_agent::indoor::language::drone_corpus::parse_corpus;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = parse_corpus(text, "<fuzz>");
});
