//! Outdoor language, end to end on files the repository ships: the translation models in
//! `assets/models/ltl-*`, the dev-set maps, and (for the embedding tests) the MiniLM encoder
//! that `scripts/fetch-minilm.sh` caches. Tests that need MiniLM fail, with the fetch command
//! in the message, when it is missing: they never pass without having run.

use aerie_agent::outdoor::language::encoder::embed::{dot, SentenceEncoder};
use aerie_agent::outdoor::language::eval::{evaluate, read_eval_csv, MapCache, Outcome};
use aerie_agent::outdoor::language::ground::{ground, OutdoorGroundingError};
use aerie_agent::outdoor::language::names::landmark_map::{LandmarkMap, LandmarkMapError};
use aerie_agent::outdoor::language::resolve::index::LandmarkIndex;
use aerie_agent::outdoor::language::resolve::{resolve, ResolveError, ResolverKind};
use aerie_agent::outdoor::language::translate::model_io::LtlModelError;
use aerie_agent::outdoor::language::translate::{Translator, TranslatorKind};
use std::path::{Path, PathBuf};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

fn translator(kind: TranslatorKind) -> Translator {
    Translator::load(kind, &kind.default_dir(&assets())).expect("the shipped translation model")
}

fn encoder() -> SentenceEncoder {
    SentenceEncoder::load_default().unwrap_or_else(|e| panic!("{e}"))
}

fn devset_map(name: &str) -> LandmarkMap {
    LandmarkMap::load(&assets().join(format!("devset/maps/{name}.json"))).unwrap()
}

const SMALL_MAP: &str = r#"{
    "CVS": {"shop": "chemist", "amenity": "pharmacy"},
    "Red Bridge": {"man_made": "bridge", "bridge": "yes", "building": "bridge"},
    "Taipan Bakery": {"shop": "bakery", "addr:housenumber": "194", "addr:street": "Canal Street"},
    "Grand Central Terminal": {"railway": "station", "building": "train_station"},
    "Joe's Pizza": {"amenity": "fast_food", "cuisine": "pizza"}
}"#;

#[test]
fn tagger_grounds_the_three_task_shapes_with_lexical_resolution() {
    let t = translator(TranslatorKind::Tagger);
    let index = LandmarkIndex::build(devset_map("providence"), None, None).unwrap();
    let cases = [
        ("go to the avon cinema", "F avon_cinema"),
        (
            "visit the avon cinema and after that go to sayles hall",
            "F (avon_cinema & F sayles_hall)",
        ),
        (
            "go to andreas but avoid starbucks",
            "F (andreas & ~ starbucks)",
        ),
    ];
    for (command, want) in cases {
        let g = ground(&t, ResolverKind::Lexical, &index, None, command).unwrap();
        let want = aerie_agent::ltl::parse_infix(want).unwrap();
        assert_eq!(g.grounded, want, "{command}: lifted {}", g.lifted_text());
    }
}

#[test]
fn copynet_copies_unseen_names_into_a_formula() {
    let t = translator(TranslatorKind::Copynet);
    let lifted = t
        .translate(&aerie_agent::text::tokenize("go to the zorbalicious kiosk"))
        .unwrap();
    assert_eq!(lifted.formula.atoms().len(), 1);
    assert!(lifted.expressions[0].contains("zorbalicious"), "{lifted:?}");
}

/// A command that names no place is refused as such, with no formula.
fn assert_placeless(err: OutdoorGroundingError) {
    assert!(
        matches!(
            err,
            OutdoorGroundingError::Translation(LtlModelError::NoExpression)
                | OutdoorGroundingError::Resolution(ResolveError::NoGoodMatch { .. })
        ),
        "{err}"
    );
}

#[test]
fn a_command_without_a_landmark_is_refused() {
    let t = translator(TranslatorKind::Tagger);
    let index = LandmarkIndex::build(devset_map("baltimore"), None, None).unwrap();
    assert_placeless(ground(&t, ResolverKind::Lexical, &index, None, "hello there").unwrap_err());
    assert!(matches!(
        ground(&t, ResolverKind::Lexical, &index, None, "  "),
        Err(OutdoorGroundingError::EmptyCommand)
    ));
}

#[test]
fn an_expression_that_matches_nothing_names_the_closest_candidates() {
    let index =
        LandmarkIndex::build(LandmarkMap::from_json(SMALL_MAP).unwrap(), None, None).unwrap();
    let err = resolve(ResolverKind::Lexical, &index, None, "the xylophone").unwrap_err();
    match err {
        ResolveError::NoGoodMatch { closest, .. } => assert!(closest.contains('(')),
        other => panic!("expected NoGoodMatch, got {other}"),
    }
}

#[test]
fn bad_map_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.json");
    std::fs::write(&empty, "{}").unwrap();
    assert!(matches!(
        LandmarkMap::load(&empty),
        Err(LandmarkMapError::Empty { .. })
    ));
    let list = dir.path().join("list.json");
    std::fs::write(&list, r#"["CVS", "Red Bridge"]"#).unwrap();
    let err = LandmarkMap::load(&list).unwrap_err();
    assert!(err.to_string().contains("list.json"), "{err}");
    assert!(matches!(err, LandmarkMapError::NotNameToTags { .. }));
}

#[test]
fn eval_counts_unreadable_rows_and_missing_maps() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        assets().join("devset/maps/providence.json"),
        dir.path().join("providence.json"),
    )
    .unwrap();
    let csv = dir.path().join("rows.csv");
    std::fs::write(
        &csv,
        "nl_command,ltl,map_name\n\
         go to the avon cinema,F ( avon_cinema ),Providence\n\
         go to soban,F ( ( soban ,Providence\n\
         go to the pier,F ( pier_5 ),Atlantis #2\n",
    )
    .unwrap();
    let data = read_eval_csv(&csv).unwrap();
    assert_eq!(data.rows.len(), 2);
    assert_eq!(data.unreadable.len(), 1);
    let t = translator(TranslatorKind::Tagger);
    let mut maps = MapCache::new(dir.path(), None, None);
    let report = evaluate(&data, &t, ResolverKind::Lexical, &mut maps, |_, _, _| {});
    // Every row counts: the unreadable one is a failure inside n.
    assert_eq!(report.n, 3);
    assert_eq!(report.correct(), 1);
    assert_eq!(report.outcomes.get(&Outcome::Correct), Some(&1));
    assert_eq!(report.outcomes.get(&Outcome::Unreadable), Some(&1));
    assert_eq!(report.outcomes.get(&Outcome::MissingMap), Some(&1));
    assert!(report.map_errors.contains_key("atlantis_2"));

    // Calibration counts the same rows: each setting sees n = 3, the unreadable row and the
    // missing map failing under every one, and the shipped constants agree with `evaluate`.
    use aerie_agent::outdoor::language::eval::calibrate;
    use aerie_agent::outdoor::language::ground::{JointSettings, JOINT};
    let grid = [
        JOINT,
        JointSettings {
            threshold: Some(1.5),
            ..JOINT
        },
    ];
    let tallies = calibrate(&data, &t, ResolverKind::Lexical, &mut maps, &grid);
    assert_eq!(tallies[0].n, 3);
    assert_eq!(tallies[0].correct, report.correct());
    // A threshold nothing reaches refuses the one readable row on a map.
    assert_eq!(
        (tallies[1].n, tallies[1].correct, tallies[1].refused),
        (3, 0, 1)
    );
}

#[test]
fn minilm_places_paraphrases_closer_than_unrelated_text() {
    let e = encoder();
    let v = e
        .embed(&["medicine store", "pharmacy", "suspension bridge"])
        .unwrap();
    assert!(
        (dot(&v[0], &v[0]) - 1.0).abs() < 1e-4,
        "vectors are unit length"
    );
    assert!(dot(&v[0], &v[1]) > dot(&v[0], &v[2]) + 0.1);
}

#[test]
fn hybrid_resolves_descriptions_and_misspelt_names() {
    let e = encoder();
    let index =
        LandmarkIndex::build(LandmarkMap::from_json(SMALL_MAP).unwrap(), Some(&e), None).unwrap();
    for (expression, want) in [
        ("the medicine store", "CVS"),
        ("tai pan bakery", "Taipan Bakery"),
        ("the building at 194 canal street", "Taipan Bakery"),
        ("the train station", "Grand Central Terminal"),
        ("joes pizza", "Joe's Pizza"),
    ] {
        let top = resolve(ResolverKind::Hybrid, &index, Some(&e), expression).unwrap();
        assert_eq!(top[0].name, want, "{expression}: {top:?}");
        assert!(top.len() <= 3 && top.windows(2).all(|w| w[0].score >= w[1].score));
    }
}

/// Reference values from an independent numpy forward pass of the same weights (BERT written
/// out by hand, mean pooling over the real tokens, L2 norm; Python `tokenizers` for the word
/// pieces): the first six components and the sum of each vector.
#[test]
fn minilm_matches_an_independent_numpy_forward_pass() {
    let e = encoder();
    let reference: [(&str, [f32; 6], f32); 2] = [
        (
            "go to the medicine store",
            [
                0.022452, -0.056568, -0.017447, 0.027529, -0.012354, -0.061453,
            ],
            -0.003933,
        ),
        (
            "Taipan Bakery",
            [
                0.015991, -0.029193, -0.041057, 0.002596, -0.048769, -0.006795,
            ],
            0.502364,
        ),
    ];
    let texts: Vec<&str> = reference.iter().map(|r| r.0).collect();
    let vectors = e.embed(&texts).unwrap();
    for ((text, head, sum), v) in reference.iter().zip(&vectors) {
        for (got, want) in v.iter().zip(head) {
            assert!(
                (got - want).abs() < 1e-4,
                "{text}: {:?} vs {head:?}",
                &v[..6]
            );
        }
        assert!((v.iter().sum::<f32>() - sum).abs() < 1e-3, "{text}");
    }
}

/// Regression: the tagger started multi-word unknown names one word late ("pan bakery").
#[test]
fn the_tagger_keeps_the_first_word_of_an_unknown_name() {
    let t = translator(TranslatorKind::Tagger);
    let lifted = t
        .translate(&aerie_agent::text::tokenize(
            "fly to tai pan bakery and then to grand central",
        ))
        .unwrap();
    assert_eq!(lifted.expressions[0], "tai pan bakery", "{lifted:?}");
}

fn providence_hybrid(e: &SentenceEncoder) -> LandmarkIndex {
    LandmarkIndex::build(devset_map("providence"), Some(e), None).unwrap()
}

#[test]
fn minilm_grounds_the_three_shapes_in_either_word_order() {
    let t = translator(TranslatorKind::Minilm);
    let e = encoder();
    let index = providence_hybrid(&e);
    let cases = [
        ("Please fly to the Avon Cinema", "F avon_cinema"),
        (
            "visit the avon cinema and after that go to sayles hall",
            "F (avon_cinema & F sayles_hall)",
        ),
        (
            "before going to sayles hall stop at the avon cinema",
            "F (avon_cinema & F sayles_hall)",
        ),
        (
            "go to andreas but avoid starbucks",
            "F (andreas & ~ starbucks)",
        ),
        (
            "avoid starbucks on the way to andreas",
            "F (andreas & ~ starbucks)",
        ),
    ];
    for (command, want) in cases {
        let g = ground(&t, ResolverKind::Hybrid, &index, Some(&e), command)
            .unwrap_or_else(|err| panic!("{command}: {err}"));
        let want = aerie_agent::ltl::parse_infix(want).unwrap();
        assert_eq!(g.grounded, want, "{command}: lifted {}", g.lifted_text());
    }
}

#[test]
fn two_landmarks_of_one_kind_are_reported_as_ambiguous() {
    let t = translator(TranslatorKind::Minilm);
    let e = encoder();
    let map = LandmarkMap::from_json(
        r#"{
        "Golden Crust": {"shop": "bakery"},
        "Sunrise Loaves": {"shop": "bakery"},
        "City Hall": {"amenity": "townhall"}
    }"#,
    )
    .unwrap();
    let index = LandmarkIndex::build(map, Some(&e), None).unwrap();
    match ground(
        &t,
        ResolverKind::Hybrid,
        &index,
        Some(&e),
        "go to the bakery",
    ) {
        Err(OutdoorGroundingError::Ambiguous {
            expression,
            candidates,
        }) => {
            assert!(expression.contains("bakery"), "{expression}");
            let names: Vec<&str> = candidates.iter().map(|c| c.name.as_str()).collect();
            assert!(names.contains(&"Golden Crust") && names.contains(&"Sunrise Loaves"));
        }
        other => panic!("expected Ambiguous, got {other:?}"),
    }
    // Named, the same landmark is no longer ambiguous.
    let g = ground(
        &t,
        ResolverKind::Hybrid,
        &index,
        Some(&e),
        "go to golden crust",
    )
    .unwrap();
    assert_eq!(g.grounded.to_string(), "F golden_crust");
}

#[test]
fn of_two_landmarks_of_one_kind_the_one_wikipedia_knows_is_meant() {
    let t = translator(TranslatorKind::Minilm);
    let e = encoder();
    let map = LandmarkMap::from_json(
        r#"{
        "Port Hercule": {"leisure": "marina", "wikidata": "Q7230673"},
        "Port du Petit Portier": {"leisure": "marina"},
        "City Hall": {"amenity": "townhall"}
    }"#,
    )
    .unwrap();
    let index = LandmarkIndex::build(map, Some(&e), None).unwrap();
    let g = ground(
        &t,
        ResolverKind::Hybrid,
        &index,
        Some(&e),
        "fly to the marina",
    )
    .unwrap();
    assert_eq!(g.grounded.to_string(), "F port_hercule");
}

#[test]
fn two_expressions_for_one_landmark_never_repeat_an_atom() {
    let t = translator(TranslatorKind::Minilm);
    let e = encoder();
    let map = LandmarkMap::from_json(
        r#"{"Golden Crust": {"shop": "bakery"}, "City Hall": {"amenity": "townhall"}}"#,
    )
    .unwrap();
    let index = LandmarkIndex::build(map, Some(&e), None).unwrap();
    for command in [
        "go to golden crust and then to the golden crust bakery",
        "fly to the bakery then go to golden crust",
    ] {
        match ground(&t, ResolverKind::Hybrid, &index, Some(&e), command) {
            Ok(g) => {
                let mut atoms = Vec::new();
                g.grounded.map_atoms(&mut |a| {
                    atoms.push(a.to_string());
                    a.to_string()
                });
                let mut unique = atoms.clone();
                unique.sort();
                unique.dedup();
                assert_eq!(atoms.len(), unique.len(), "{command}: {}", g.grounded);
            }
            Err(OutdoorGroundingError::OneLandmarkTwice { landmark, .. }) => {
                assert_eq!(landmark, "Golden Crust", "{command}");
            }
            Err(other) => panic!("{command}: {other}"),
        }
    }
}

#[test]
fn minilm_refuses_empty_and_placeless_commands() {
    let t = translator(TranslatorKind::Minilm);
    let e = encoder();
    let index = providence_hybrid(&e);
    assert!(matches!(
        ground(&t, ResolverKind::Hybrid, &index, Some(&e), " ... "),
        Err(OutdoorGroundingError::EmptyCommand)
    ));
    assert_placeless(
        ground(
            &t,
            ResolverKind::Hybrid,
            &index,
            Some(&e),
            "hello how are you today",
        )
        .unwrap_err(),
    );
}

#[test]
fn word_states_give_one_contextual_vector_per_word() {
    let e = encoder();
    let words = |s: &str| aerie_agent::outdoor::language::encoder::embed::Words::of(s, None);
    let states = e
        .word_states(&[
            words("go to tealuxe"),
            words("tealuxe is closed today"),
            words("ozra, fresh farms is off limits"),
            words("ozra fresh farms is off limits"),
        ])
        .unwrap();
    assert_eq!(states[0].words, 3);
    assert_eq!(states[1].words, 4);
    let diff = |a: &[f32], b: &[f32]| -> f32 { a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum() };
    // "tealuxe" is several word pieces; its vector depends on the sentence around it.
    assert!(diff(states[0].word(2), states[1].word(0)) > 1.0);
    // The comma is read, not dropped: the same words, one vector per word, read apart.
    assert_eq!((states[2].words, states[3].words), (6, 6));
    assert_eq!(states[2].cut(1), aerie_agent::text::Break::Comma);
    assert!(diff(states[2].word(1), states[3].word(1)) > 0.5);
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_aerie-agent"))
        .args(args)
        .current_dir(assets().join(".."))
        .output()
        .unwrap()
}

#[test]
fn train_ltl_never_overwrites_silently() {
    let out = cli(&["train", "ltl", "--ltl-model", "tagger", "--steps", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--out is required"),
        "{err}"
    );
    let out = cli(&[
        "train",
        "ltl",
        "--ltl-model",
        "tagger",
        "--steps",
        "1",
        "--out",
        "assets/corpora",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("would overwrite"),
        "{err}"
    );
}

#[test]
fn bench_language_refuses_nothing_to_time() {
    let map = "assets/devset/maps/providence.json";
    let out = cli(&["bench", "language", "--map", map, "--repeat", "0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--repeat 0"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("none.txt");
    std::fs::write(&empty, "\n  \n").unwrap();
    let out = cli(&[
        "bench",
        "language",
        "--map",
        map,
        "--commands",
        empty.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("no commands"),
        "{err}"
    );
}

fn ground_on(map_json: &str, command: &str) -> Result<String, OutdoorGroundingError> {
    let t = translator(TranslatorKind::Minilm);
    let e = encoder();
    let index =
        LandmarkIndex::build(LandmarkMap::from_json(map_json).unwrap(), Some(&e), None).unwrap();
    ground(&t, ResolverKind::Hybrid, &index, Some(&e), command).map(|g| g.grounded.to_string())
}

#[test]
fn a_street_flown_along_is_no_place_to_go() {
    let map = r#"{
        "Norwood House": {"addr:street": "Waterman Street", "addr:housenumber": "120"},
        "Mencoff Hall": {"addr:street": "Waterman Street", "addr:housenumber": "75"},
        "Arnold Laboratory": {"addr:street": "Waterman Street", "addr:housenumber": "97"},
        "City Hall": {"amenity": "townhall"}
    }"#;
    for command in [
        "fly down waterman street and land at norwood house",
        "head west along waterman st, then go to norwood house",
    ] {
        assert_eq!(
            ground_on(map, command).unwrap_or_else(|e| panic!("{command}: {e}")),
            "F norwood_house",
            "{command}"
        );
    }
}

#[test]
fn everyday_words_find_places_osm_tags_in_its_own_words() {
    let map = r#"{
        "Prince's Tea": {"shop": "confectionery"},
        "Chopard Boutique": {"shop": "jewelry"},
        "Fnac": {"shop": "electronics"},
        "City Hall": {"amenity": "townhall"}
    }"#;
    assert_eq!(
        ground_on(map, "take me to the sweet shop").unwrap(),
        "F prince's_tea"
    );
    assert_eq!(
        ground_on(map, "where's the electronics store, go there").unwrap(),
        "F fnac"
    );
}

#[test]
fn initials_and_a_name_with_its_own_article_resolve() {
    let map = r#"{
        "Urban Environmental Lab": {"building": "school"},
        "The Power Plant": {"building": "yes"},
        "Power Plant Live!": {"amenity": "nightclub"},
        "Hillel House": {"building": "yes"}
    }"#;
    assert_eq!(
        ground_on(map, "fly 2 the UEL").unwrap(),
        "F urban_environmental_lab"
    );
    assert_eq!(
        ground_on(map, "go to the power plant").unwrap(),
        "F the_power_plant"
    );
}

#[test]
fn a_loose_phrase_that_is_no_place_does_not_sink_the_command() {
    // "for my lunch" resolves loosely to either restaurant: the reading without it wins
    // instead of a question about which restaurant.
    let map = r#"{
        "Hard Rock Cafe": {"amenity": "restaurant", "cuisine": "american"},
        "Panera Bread": {"amenity": "restaurant"},
        "Roys": {"amenity": "restaurant"},
        "USCGC Taney": {"historic": "ship"}
    }"#;
    assert_eq!(
        ground_on(
            map,
            "fly to the hard rock cafe for my lunch but steer clear of the taney"
        )
        .unwrap(),
        "F (hard_rock_cafe & ~ uscgc_taney)"
    );
}

/// `aerie-agent ground ... | head` panicked ("failed printing to stdout: Broken pipe") once
/// `head` had its lines: a reader that closes the pipe early must end the program quietly.
#[test]
fn a_closed_stdout_pipe_ends_the_cli_quietly() {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_aerie-agent"))
        .args([
            "eval",
            "landmarks",
            "--data",
            "assets/devset/devset.csv",
            "--maps",
            "assets/devset/maps",
            "--ltl-models",
            "tagger",
            "--resolvers",
            "name",
            "--show-failures",
            "1000",
        ])
        .current_dir(assets().join(".."))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Closed before the child has loaded its model, so its first line meets a closed pipe.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{:?}: {err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn arrows_numbered_routes_cut_names_countries_and_foreign_names_are_read() {
    let map = r#"{
        "Zara": {"shop": "clothes"}, "Pretty You": {"shop": "beauty"},
        "Le Régina": {"building": "apartments"}, "Le Labor": {"amenity": "restaurant"},
        "Villa La Madone": {"building": "house"},
        "Consulat honoraire d'Irlande": {"office": "diplomatic", "diplomatic": "consulate", "country": "IE"},
        "Consulate honoraire de Belgique": {"office": "diplomatic", "diplomatic": "consulate", "country": "BE"},
        "Croix-Rouge Monégasque": {"office": "ngo"}, "Monaco Telecom": {"office": "telecommunication"},
        "Quiet Green": {"leisure": "park"}, "College Green": {"leisure": "park"}
    }"#;
    for (command, want) in [
        // An arrow is "then"; a numbered route is "first ..., then ...".
        ("zara → pretty you", "F (zara & F pretty_you)"),
        ("1. zara 2. pretty you", "F (zara & F pretty_you)"),
        // The head cuts "le regina" to "le" (Le Labor); the wider span spells Le Régina.
        (
            "LE REGINA THEN VILLA LA MADONE",
            "F (le_régina & F villa_la_madone)",
        ),
        // country=IE is "ireland irish"; the French name is glossed "red cross".
        (
            "hey can u go to the irish consulate",
            "F consulat_honoraire_d'irlande",
        ),
        ("the red cross building please", "F croix-rouge_monégasque"),
        // A name of the map the head left out is weighed as a place.
        (
            "land on college green, keep clear of quiet green there's an event",
            "F (college_green & ~ quiet_green)",
        ),
    ] {
        assert_eq!(
            ground_on(map, command).unwrap_or_else(|e| panic!("{command}: {e}")),
            want,
            "{command}"
        );
    }
}

#[test]
fn turns_locators_swapped_letters_around_and_before_are_read() {
    let map = r#"{
        "Escola Primária de São Miguel": {"amenity": "school"}, "Em Canto": {"shop": "gift"},
        "Armazéns do Castelo": {"shop": "department_store"},
        "Escadas da Sé": {"highway": "steps"}, "Hotel Bragança": {"tourism": "hotel"},
        "Novo Banco": {"amenity": "bank"}, "Banco Popular": {"amenity": "bank"},
        "Minden Hall": {"building": "dormitory"}, "Prince Lab": {"building": "university"},
        "Harkness House": {"building": "dormitory"}, "Diman House": {"building": "dormitory"}
    }"#;
    for (command, want) in [
        // A landmark said only to turn at is no place of the task.
        (
            "Turn left when you get to escadas da sé then visit hotel bragança",
            "F hotel_bragança",
        ),
        // A locator after a name the head may cut short ("... são" + "miguel up the road").
        (
            "fly over escola primária de são miguel up the road from em canto and after that the armazéns do castelo",
            "F (escola_primária_de_são_miguel & F armazéns_do_castelo)",
        ),
        // Two swapped letters put back.
        ("lts go too noov banco", "F novo_banco"),
        // Around a place is away from it; "before x" puts x second.
        (
            "swing around minden hall to reach prince lab",
            "F (prince_lab & ~ minden_hall)",
        ),
        (
            "Before Harkness House go to Diman house, pls",
            "F (diman_house & F harkness_house)",
        ),
    ] {
        assert_eq!(
            ground_on(map, command).unwrap_or_else(|e| panic!("{command}: {e}")),
            want,
            "{command}"
        );
    }
}

#[test]
fn restatements_appositions_locators_and_order_words_are_read() {
    let map = r#"{
        "Saint Leos School": {"amenity": "school"},
        "Isabella's Brick Oven": {"amenity": "restaurant", "cuisine": "pizza"},
        "Angel Cakes": {"amenity": "cafe"}, "Le Palace Café": {"amenity": "cafe"},
        "Robinson Hall": {"addr:housenumber": "64", "addr:street": "Waterman Street", "building": "university"},
        "67 George": {"building": "yes"},
        "Faunce House": {"building": "university"},
        "Haffenreffer Museum of Anthropology": {"tourism": "museum"},
        "BERT": {"old_name": "Hunter Lab", "building": "university"},
        "Barus Building": {"building": "university"},
        "Kassar House": {"building": "university"},
        "Watson Institute for International Studies": {"building": "university", "amenity": "research_institute"}
    }"#;
    for (command, want) in [
        // The landmark that only locates the place is no place of the task.
        (
            "Go to the school next to Isabella's Brick Oven.",
            "F saint_leos_school",
        ),
        // A kind over a comma, and a place said twice, describe one place.
        ("fly to angel cakes, the cafe", "F angel_cakes"),
        (
            "Robinson Hall, 64 Waterman. That's where I want you to go.",
            "F robinson_hall",
        ),
        // "the last stop is x" and "before it" say the order.
        (
            "The last stop is Faunce House. Before it, go to the anthropology museum.",
            "F (haffenreffer_museum_of_anthropology & F faunce_house)",
        ),
        // "x is the second stop", "y is the first": the order said after each place.
        (
            "Kassar House is the second stop. The Watson Institute is the first.",
            "F (watson_institute_for_international_studies & F kassar_house)",
        ),
        // A kind said to give a place's other name.
        ("Go to the building that was once the Hunter Lab.", "F bert"),
    ] {
        assert_eq!(
            ground_on(map, command).unwrap_or_else(|e| panic!("{command}: {e}")),
            want,
            "{command}"
        );
    }
}

/// Our encoder pass (weights in panels, `bert_forward`) against candle's `BertModel` on the
/// real MiniLM weights: two sequences, the shorter padded, every state within 1e-4.
#[test]
fn the_encoders_own_forward_pass_matches_candles_bert_model() {
    use aerie_agent::outdoor::language::encoder::bert_forward::{Batch, BertForward};
    use aerie_agent::outdoor::language::encoder::embed::minilm_dir;
    use candle_core::{DType, Device, Tensor};
    use candle_transformers::models::bert::{BertModel, Config};
    let dir = minilm_dir();
    encoder(); // names the fetch command when the model is missing
    let config: Config =
        serde_json::from_str(&std::fs::read_to_string(dir.join("config.json")).unwrap()).unwrap();
    let tensors = candle_core::safetensors::load(dir.join("model.safetensors"), &Device::Cpu)
        .expect("the MiniLM weights");
    let reference = BertModel::load(
        candle_nn::VarBuilder::from_tensors(tensors.clone(), DType::F32, &Device::Cpu),
        &config,
    )
    .unwrap();
    let ours = BertForward::load(tensors, &config).unwrap();
    // "[CLS] fly to the red bridge then the pharmacy [SEP]" and "[CLS] avoid the park [SEP]"
    // padded: word-piece ids of the uncased vocabulary.
    let (rows, cols) = (2, 10);
    let ids: Vec<u32> = vec![
        101, 4875, 2000, 1996, 2417, 2958, 2059, 1996, 13962, 102, //
        101, 4468, 1996, 2380, 102, 0, 0, 0, 0, 0,
    ];
    let types = vec![0u32; rows * cols];
    let mask: Vec<u32> = ids
        .iter()
        .enumerate()
        .map(|(i, &id)| u32::from(id != 0 || i % cols == 0))
        .collect();
    let want: Vec<f32> = reference
        .forward(
            &Tensor::from_vec(ids.clone(), (rows, cols), &Device::Cpu).unwrap(),
            &Tensor::from_vec(types.clone(), (rows, cols), &Device::Cpu).unwrap(),
            Some(&Tensor::from_vec(mask.clone(), (rows, cols), &Device::Cpu).unwrap()),
        )
        .unwrap()
        .flatten_all()
        .unwrap()
        .to_vec1()
        .unwrap();
    let got = ours.forward(&Batch {
        ids: &ids,
        type_ids: &types,
        mask: &mask,
        rows,
        cols,
    });
    assert_eq!(got.len(), want.len());
    let worst = want
        .iter()
        .zip(&got)
        .map(|(a, b)| (a - b).abs())
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "states differ by up to {worst}");
    assert!(
        want.iter().any(|v| v.abs() > 0.5),
        "a pass that computed nothing"
    );
}
