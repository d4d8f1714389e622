//! No LTL input crashes or hangs: regression tests named after what broke, and seeded
//! property tests of both parsers on random token soup and random nesting.

use aerie_agent::ltl::automaton::{Automaton, AutomatonError};
use aerie_agent::ltl::{self, trace, Formula, ParseError, MAX_DEPTH, MAX_TOKENS};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn too_deep(e: &ParseError) -> bool {
    match e {
        ParseError::TooDeep { limit, .. } => *limit == MAX_DEPTH,
        ParseError::Neither { prefix, infix } => too_deep(prefix) || too_deep(infix),
        _ => false,
    }
}

#[test]
fn thirty_thousand_nested_f_is_refused_not_planned_for_minutes() {
    let prefix = format!("{}a", "F ".repeat(30_000));
    let err = ltl::parse(&prefix).unwrap_err();
    assert!(matches!(err, ParseError::TooLong { .. }), "{err}");
    // Within the token limit, the depth limit answers.
    let prefix = format!("{}a", "F ".repeat(1_000));
    let err = ltl::parse(&prefix).unwrap_err();
    assert!(too_deep(&err), "{err}");
    assert!(err.to_string().contains("deeper than 256"), "{err}");
    let infix = format!("{}a{}", "F ( ".repeat(300), " )".repeat(300));
    assert!(too_deep(&ltl::parse_infix(&infix).unwrap_err()));
}

#[test]
fn deep_parentheses_and_long_chains_do_not_overflow_the_stack() {
    let parens = format!("{}a{}", "(".repeat(100_000), ")".repeat(100_000));
    assert!(ltl::parse_infix(&parens).is_err());
    let parens = format!("{}a{}", "( ".repeat(600), " )".repeat(600));
    assert!(too_deep(&ltl::parse_infix(&parens).unwrap_err()));
    // A left-nested chain is built by a loop, not recursion: its height is checked too.
    let chain = vec!["a"; 300].join(" & ");
    assert!(too_deep(&ltl::parse_infix(&chain).unwrap_err()));
    let arrows = vec!["a"; 300].join(" -> ");
    assert!(too_deep(&ltl::parse_infix(&arrows).unwrap_err()));
}

#[test]
fn a_formula_longer_than_the_token_limit_is_refused() {
    let wide = vec!["F a"; 2 * MAX_TOKENS].join(" | ");
    let err = ltl::parse(&wide).unwrap_err();
    assert!(
        matches!(err, ParseError::TooLong { limit, .. } if limit == MAX_TOKENS),
        "{err}"
    );
}

#[test]
fn the_depth_limit_is_exact() {
    // Height MAX_DEPTH reads; one more does not.
    let ok = format!("{}a", "F ".repeat(MAX_DEPTH - 1));
    assert_eq!(ltl::parse_prefix(&ok).unwrap().depth(), MAX_DEPTH);
    assert_eq!(ltl::parse_infix(&ok).unwrap().depth(), MAX_DEPTH);
    let deep = format!("{}a", "F ".repeat(MAX_DEPTH));
    assert!(too_deep(&ltl::parse_prefix(&deep).unwrap_err()));
    assert!(too_deep(&ltl::parse_infix(&deep).unwrap_err()));
}

/// A formula built in code, far deeper than any parser allows.
fn built_deep(n: usize) -> Formula {
    let mut f = Formula::atom("a");
    for i in 0..n {
        f = if i % 2 == 0 {
            Formula::Finally(Box::new(f))
        } else {
            Formula::And(Box::new(f), Box::new(Formula::atom("b")))
        };
    }
    f
}

#[test]
fn a_million_deep_formula_built_in_code_drops_prints_and_is_refused_by_the_automaton() {
    let f = built_deep(1_000_000);
    assert_eq!(f.depth(), 1_000_001);
    assert_eq!(f.atoms().len(), 2);
    let text = f.to_string();
    assert!(text.starts_with("F (F ("), "{}", &text[..20]);
    assert_eq!(f.to_prefix().split(' ').count(), f.size());
    assert_eq!(
        Automaton::new(&f).unwrap_err(),
        AutomatonError::TooDeep {
            depth: 1_000_001,
            limit: MAX_DEPTH
        }
    );
    let renamed = f.map_atoms(&mut |a| a.to_uppercase());
    assert_eq!(renamed.atoms().into_iter().collect::<Vec<_>>(), ["A", "B"]);
    let step = |names: &[&str]| -> trace::Step { names.iter().map(|s| s.to_string()).collect() };
    assert!(trace::satisfies(&f, &[step(&["a", "b"])]));
    assert!(!trace::satisfies(&f, &[step(&["a"])]));
    drop(renamed);
    drop(f);
}

#[test]
fn many_disjunctions_in_conjunction_are_refused_by_size_not_by_memory() {
    // (a0 | b0) & (a1 | b1) & ... multiplies out to 2^30 clauses.
    let f = (0..30)
        .map(|i| format!("( a{i} | b{i} )"))
        .collect::<Vec<_>>()
        .join(" & ");
    let f = ltl::parse_infix(&format!("X ( {f} )")).unwrap();
    let err = Automaton::new(&f)
        .and_then(|mut aut| aut.step(aut.initial(), 0).map(|_| aut))
        .unwrap_err();
    assert!(
        matches!(err, AutomatonError::TooManyClauses { .. }),
        "{err}"
    );
}

const SOUP: &[&str] = &[
    "F",
    "G",
    "X",
    "U",
    "W",
    "R",
    "M",
    "!",
    "~",
    "&",
    "&&",
    "|",
    "||",
    "->",
    "=>",
    "<->",
    "<=>",
    "i",
    "e",
    "(",
    ")",
    "a",
    "b",
    "true",
    "false",
    "central_library_(main)",
    "sushi&ramen",
    "b.b._king's",
    "F(a)",
    "(a",
    "a)",
    "x(y",
    ")(",
    "a->b",
    "G(a->X(b))",
    "$",
    "é",
    "<",
    "-",
    "=",
    "'",
];

fn random_text(rng: &mut ChaCha8Rng) -> String {
    let n = rng.random_range(0..25);
    let mut out = String::new();
    for _ in 0..n {
        if rng.random_bool(0.1) {
            // Raw characters, some outside every token.
            let c = [
                '(', ')', '&', '|', '~', '!', '<', '>', '-', ' ', 'F', 'a', '\u{2019}', '#',
            ][rng.random_range(0..14)];
            out.push(c);
        } else {
            out.push_str(SOUP[rng.random_range(0..SOUP.len())]);
        }
        if rng.random_bool(0.8) {
            out.push(' ');
        }
    }
    out
}

/// Every parser, on every input, answers Ok or Err: no panic. What parses prints back.
#[test]
fn parsers_never_panic_on_token_soup() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut parsed = 0;
    for _ in 0..20_000 {
        let text = random_text(&mut rng);
        for result in [
            ltl::parse(&text),
            ltl::parse_infix(&text),
            ltl::parse_prefix(&text),
        ] {
            match result {
                Ok(f) => {
                    parsed += 1;
                    // Printing and the automaton must not panic either.
                    let _ = f.to_string();
                    let _ = f.to_prefix();
                    let _ = Automaton::new(&f);
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
        if let Ok(f) = ltl::parse_infix(&text) {
            assert_eq!(ltl::parse_infix(&f.to_string()).as_ref(), Ok(&f), "{text}");
        }
    }
    assert!(parsed > 1_000, "only {parsed} inputs parsed");
}

/// Random nesting right up to the limit and past it.
#[test]
fn parsers_never_panic_on_random_nesting() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..300 {
        let depth = rng.random_range(1..(3 * MAX_DEPTH));
        let mut text = String::new();
        let mut open = 0;
        for _ in 0..depth {
            match rng.random_range(0..4) {
                0 => text.push_str("F "),
                1 => text.push_str("~ "),
                2 => {
                    text.push_str("( ");
                    open += 1;
                }
                _ => text.push_str("a & "),
            }
        }
        text.push('a');
        // Sometimes balanced, sometimes not.
        let close = if rng.random_bool(0.7) {
            open
        } else {
            rng.random_range(0..=open + 1)
        };
        text.push_str(&" )".repeat(close));
        let _ = ltl::parse(&text);
        let _ = ltl::parse_prefix(&text);
        if let Ok(f) = ltl::parse_infix(&text) {
            assert!(f.depth() <= MAX_DEPTH);
            assert_eq!(ltl::parse_infix(&f.to_string()).unwrap(), f);
        }
    }
}

const ATOMS: &[&str] = &[
    "a",
    "b",
    "central_library_(main)",
    "sushi&ramen",
    "b.b._king's",
    "Empire_State_Building",
    "x-y",
];

fn random_formula(rng: &mut ChaCha8Rng, depth: usize) -> Formula {
    use Formula as F;
    let atom = |rng: &mut ChaCha8Rng| F::atom(ATOMS[rng.random_range(0..ATOMS.len())]);
    if depth <= 1 || rng.random_bool(0.1) {
        return match rng.random_range(0..12) {
            0 => F::True,
            1 => F::False,
            _ => atom(rng),
        };
    }
    let sub = |rng: &mut ChaCha8Rng| Box::new(random_formula(rng, depth - 1));
    match rng.random_range(0..13) {
        0 => F::Not(sub(rng)),
        1 => F::Next(sub(rng)),
        2 => F::Finally(sub(rng)),
        3 => F::Globally(sub(rng)),
        4 => F::And(sub(rng), sub(rng)),
        5 => F::Or(sub(rng), sub(rng)),
        6 => F::Implies(sub(rng), sub(rng)),
        7 => F::Iff(sub(rng), sub(rng)),
        8 => F::Until(sub(rng), sub(rng)),
        9 => F::WeakUntil(sub(rng), sub(rng)),
        10 => F::Release(sub(rng), sub(rng)),
        11 => F::StrongRelease(sub(rng), sub(rng)),
        _ => atom(rng),
    }
}

/// A long thin formula: one operand of each binary operator is an atom.
fn random_spine(rng: &mut ChaCha8Rng, height: usize) -> Formula {
    let mut f = Formula::atom("a");
    for _ in 1..height {
        let b = Box::new(Formula::atom(ATOMS[rng.random_range(0..ATOMS.len())]));
        let a = Box::new(f);
        f = match rng.random_range(0..6) {
            0 => Formula::Not(a),
            1 => Formula::Finally(a),
            2 => Formula::And(a, b),
            3 => Formula::Until(b, a),
            4 => Formula::Implies(a, b),
            _ => Formula::Or(b, a),
        };
    }
    f
}

#[test]
fn display_and_prefix_round_trip_for_generated_formulas() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..3_000 {
        let height = rng.random_range(1..7);
        let f = random_formula(&mut rng, height);
        assert_eq!(ltl::parse_infix(&f.to_string()).unwrap(), f, "{f}");
        assert_eq!(ltl::parse_prefix(&f.to_prefix()).unwrap(), f, "{f}");
        assert_eq!(ltl::parse(&f.to_prefix()).unwrap(), f, "{f}");
    }
    // Every formula the parsers allow prints back, right up to the height limit.
    for height in [MAX_DEPTH - 1, MAX_DEPTH] {
        for _ in 0..20 {
            let f = random_spine(&mut rng, height);
            assert_eq!(f.depth(), height);
            assert_eq!(ltl::parse_infix(&f.to_string()).unwrap(), f);
            assert_eq!(ltl::parse_prefix(&f.to_prefix()).unwrap(), f);
        }
    }
}

/// The two reports from the robustness list, through the command line as they were found.
#[test]
fn plan_verb_refuses_thirty_thousand_nested_f_and_a_one_node_extract_with_one_line_each() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = tempfile::tempdir().unwrap();
    let run = |osm: &std::path::Path, ltl: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_aerie-agent"))
            .arg("plan")
            .arg("--osm")
            .arg(osm)
            .arg("--ltl")
            .arg(ltl)
            .arg("--out")
            .arg(dir.path().join("plan.geojson"))
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    let monaco = root.join("assets/maps/monaco.osm.pbf");
    let err = run(&monaco, &format!("{}a", "F ".repeat(30_000)));
    assert!(err.contains("at most 1024 are accepted"), "{err}");
    assert!(
        err.len() < 400,
        "the error echoes the whole formula: {} bytes",
        err.len()
    );
    let err = run(&monaco, &format!("{}a", "F ".repeat(300)));
    assert!(err.contains("nests deeper than 256"), "{err}");
    let one = dir.path().join("one.osm");
    std::fs::write(
        &one,
        r#"<osm version="0.6"><node id="1" lat="43.7" lon="7.4"><tag k="name" v="Kiosk"/></node></osm>"#,
    )
    .unwrap();
    let err = run(&one, "F kiosk");
    assert!(err.contains("no area to plan over"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !dir.path().join("plan.geojson").exists(),
        "no output on an error"
    );
}
