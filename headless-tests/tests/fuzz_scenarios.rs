//! The scenario parser on mutated scenario files: seeded random edits (bytes replaced by RON's
//! own characters, spans cut or doubled, tokens inserted, files spliced) must each give a
//! scenario or an error, never a panic. Random rather than coverage-guided: the parser sits
//! behind bevy, too big to build instrumented; the coverage-guided targets live in `fuzz/`.

use aerie_headless_tests::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Inputs per run: a few seconds of a debug build.
const INPUTS: usize = 100_000;

const CHARS: &[u8] = b"(){}[]:,\"' \n0123456789.-+eE_abcxyzSomeNone";
const TOKENS: &[&str] = &[
    "Some(",
    "None",
    ")",
    "1e308",
    "-1e308",
    "inf",
    "NaN",
    "-0",
    "18446744073709551616",
    "-2147483649",
    "Failure(\"\")",
    "Success",
    "\"\\u{0}\"",
    "\"\\",
    "r#\"",
    "/*",
    "//",
    "#![enable(implicit_some)]",
    "(x: 0, y: 0, z: 0)",
    "world: \"\"",
    "expect: (outcome: Success, max_flight_time_s: inf)",
];

fn mutate(rng: &mut ChaCha8Rng, base: &[u8], other: &[u8]) -> Vec<u8> {
    let mut v = base.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let at = rng.random_range(0..=v.len());
        match rng.random_range(0..5) {
            0 if at < v.len() => v[at] = CHARS[rng.random_range(0..CHARS.len())],
            1 => {
                let end = (at + rng.random_range(0..16)).min(v.len());
                v.drain(at..end);
            }
            2 => {
                let end = (at + rng.random_range(0..32)).min(v.len());
                let span = v[at..end].to_vec();
                v.splice(at..at, span);
            }
            3 => {
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                v.splice(at..at, t.bytes());
            }
            _ => {
                let from = rng.random_range(0..=other.len());
                let end = (from + rng.random_range(0..64)).min(other.len());
                v.splice(at..at, other[from..end].iter().copied());
            }
        }
    }
    v
}

#[test]
fn mutated_scenario_files_parse_or_fail_without_panicking() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/indoor");
    let mut files: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .collect();
    files.sort();
    assert!(files.len() >= 2, "no scenario files in {}", dir.display());
    let mut rng = ChaCha8Rng::seed_from_u64(0x5CE7_A210);
    let mut parsed = 0;
    for _ in 0..INPUTS {
        let base = &files[rng.random_range(0..files.len())];
        let other = &files[rng.random_range(0..files.len())];
        let input = mutate(&mut rng, base, other);
        let text = String::from_utf8_lossy(&input);
        let result = std::panic::catch_unwind(|| ron::from_str::<Scenario>(&text).is_ok());
        match result {
            Ok(ok) => parsed += usize::from(ok),
            Err(_) => panic!("the scenario parser panicked on {text:?}"),
        }
    }
    // The mutations must leave some inputs valid, or they only ever test the first byte.
    assert!(parsed > 0 && parsed < INPUTS, "{parsed} of {INPUTS} parsed");
}
