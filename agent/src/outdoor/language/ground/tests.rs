//! The grounder's rules, and `choose` on prepared readings.

use super::*;
use crate::outdoor::language::ground::locators::locates_by_another;
use crate::outdoor::language::ground::naming::renamed_by_another;
use crate::outdoor::language::ground::spelling::splits_a_name;
use crate::outdoor::language::ground::streets::StreetTest;
use crate::outdoor::language::ground::ties::{one_place_twice, ties};
use crate::outdoor::language::ground::turns::turns_at;
use crate::outdoor::language::ground::widen::{widen_cut_short, widen_tied};
use crate::outdoor::language::resolve::top_k;
use crate::text::tokenize;

/// A reading of `command` with these word spans (the formula does not matter here).
fn reading(command: &str, spans: &[(usize, usize)]) -> (Vec<String>, Reading) {
    let tokens = tokenize(command);
    let expressions = spans.iter().map(|&(s, e)| tokens[s..e].join(" ")).collect();
    let r = Reading {
        lifted: LiftedTranslation {
            expressions,
            formula: Formula::atom("a"),
        },
        spans: spans.to_vec(),
        log_prob: 0.0,
    };
    (tokens, r)
}

#[test]
fn a_landmark_said_after_a_locator_only_locates() {
    for (command, spans) in [
        (
            "navigate to os meninos next to david rosas",
            [(2, 4), (6, 8)],
        ),
        (
            "navigate to os meninos next to david rosas",
            [(2, 4), (7, 8)],
        ),
        (
            "go to miss pavlova across the street from dom gomes",
            [(2, 4), (8, 10)],
        ),
        (
            "go to the fashion clinic, the one on thayer street",
            [(3, 5), (8, 10)],
        ),
        (
            "littlefield, right by the john carter brown library",
            [(0, 1), (4, 8)],
        ),
        ("the marina at petit portier", [(1, 2), (3, 5)]),
        // A kind said after an article, and a place "up by" another.
        (
            "go to emery & wooley, the dorm next to alumnae hall",
            [(2, 4), (8, 10)],
        ),
        (
            "clark alumni house up by the wheeler school",
            [(0, 3), (6, 8)],
        ),
        (
            "fly to barclays, it's next to le saint-michel",
            [(2, 3), (5, 8)],
        ),
        // The locator's first word taken by the first span, its last by the second.
        (
            "navigate to os meninos next to david rosas",
            [(2, 5), (6, 8)],
        ),
        (
            "navigate to os meninos next to david rosas",
            [(2, 4), (5, 8)],
        ),
    ] {
        let (tokens, r) = reading(command, &spans);
        assert!(
            locates_by_another(&tokens, &r, |_| None),
            "{command} {spans:?}"
        );
    }
    for (command, spans) in [
        ("go to os meninos and then david rosas", [(2, 4), (6, 8)]),
        (
            "stop at the cafe but dont fly anywhere near the bank",
            [(3, 4), (10, 11)],
        ),
        // Regression: "on the way to" was read as the locator "on" and two words of a name.
        ("avoid starbucks on the way to andreas", [(1, 2), (6, 7)]),
        ("go to the cafe , not near the bank", [(3, 4), (7, 8)]),
        ("lunch at il calcio then dinner at marco", [(2, 4), (7, 8)]),
        // An article and nothing of a locator after it.
        (
            "stop at the cafe, the bank and then the museum",
            [(3, 4), (6, 7)],
        ),
    ] {
        let (tokens, r) = reading(command, &spans);
        assert!(
            !locates_by_another(&tokens, &r, |_| None),
            "{command} {spans:?}"
        );
    }
    // The first span cut its name short before the locator: the words left between are
    // the rest of the name it resolves to, not a negation.
    let command = "fly over escola primária de são miguel up the road from em canto";
    let (tokens, r) = reading(command, &[(2, 6), (11, 13)]);
    assert!(!locates_by_another(&tokens, &r, |_| None));
    let name = |k: usize| (k == 0).then_some("Escola Primária de São Miguel");
    assert!(locates_by_another(&tokens, &r, name));
    let (tokens, r) = reading("go to the cafe , not near the bank", &[(3, 4), (7, 8)]);
    assert!(!locates_by_another(&tokens, &r, |k| (k == 0).then_some("Cafe Luso")));
}

#[test]
fn the_town_beside_a_place_is_no_place_in_a_reading_with_or_without_spans() {
    let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(
        r#"{"Dot Club": {"addr:city": "Porto"}, "Base": {"addr:city": "Porto"},
            "Porto.": {"addr:city": "Porto", "tourism": "attraction"}}"#,
    )
    .unwrap();
    let index = LandmarkIndex::build(map, None, None).unwrap();
    let command = "dot club then porto";
    let (tokens, with_spans) = reading(command, &[(0, 2), (3, 4)]);
    let mut test = StreetTest::new(&index, &tokens);
    assert_eq!(test.streets_in(&with_spans), [1]);
    // The tagger's and CopyNet's readings hold no spans.
    let without_spans = Reading {
        spans: Vec::new(),
        ..with_spans.clone()
    };
    assert_eq!(test.streets_in(&without_spans), [1]);
    // Alone, the town's name is the place ("lets go to porto.").
    let (tokens, alone) = reading("lets go to porto", &[(3, 4)]);
    assert!(StreetTest::new(&index, &tokens)
        .streets_in(&alone)
        .is_empty());
}

#[test]
fn a_kind_said_to_give_a_places_other_name_is_no_place_of_the_task() {
    let scores = |k: usize| Some([0.6, 1.0][k]);
    for (command, spans) in [
        (
            "go to the building that used to be the hunter lab",
            [(3, 4), (9, 11)],
        ),
        (
            "the building that was once the hunter lab",
            [(1, 2), (6, 8)],
        ),
        ("a residential building called castellara", [(1, 3), (4, 5)]),
    ] {
        let (tokens, r) = reading(command, &spans);
        assert_eq!(
            renamed_by_another(&tokens, &r, scores),
            [spans[0]],
            "{command}"
        );
    }
    let (tokens, r) = reading(
        "go to the building and then the hunter lab",
        &[(3, 4), (7, 9)],
    );
    assert!(renamed_by_another(&tokens, &r, scores).is_empty());
}

#[test]
fn a_landmark_named_only_to_turn_at_or_fly_along_is_no_place_of_the_task() {
    for (command, spans) in [
        (
            "take a left at rua escura and the chafariz do anjo",
            [(4, 6)],
        ),
        (
            "turn left when you get to escadas da sé then visit hotel bragança",
            [(6, 9)],
        ),
        (
            "take the second right after flores village then hover at trinkas",
            [(5, 7)],
        ),
        ("make a u turn at the bank and land at louies", [(6, 7)]),
        ("at the bank turn right and land at louies", [(2, 3)]),
        ("keep going up rua das flores to the editora", [(3, 6)]),
        (
            "head west on praça da liberdade to as 7 maravilhas",
            [(3, 6)],
        ),
        ("go left at jll then land at carmo brewery", [(3, 4)]),
        (
            "go to versace, turn at the françois blanc plaque and end at vacheron",
            [(6, 9)],
        ),
    ] {
        let (tokens, r) = reading(command, &spans);
        assert!(turns_at(&tokens, &r), "{command}");
    }
    for (command, spans) in [
        ("stop right at the bank", [(4, 5)]),
        ("fly up to the rockefeller library", [(4, 6)]),
        ("go around the bank to get to louies", [(3, 4)]),
        ("turn left and land at louies", [(5, 6)]),
        ("at the bank take a picture", [(2, 3)]),
    ] {
        let (tokens, r) = reading(command, &spans);
        assert!(!turns_at(&tokens, &r), "{command}");
    }
}

#[test]
fn one_place_held_twice_is_one_candidate_and_two_places_stay_tied() {
    use crate::outdoor::language::names::describe::Categories;
    let restaurant = |name: &str| Categories {
        name: name.into(),
        address: None,
        description: Some("restaurant".into()),
    };
    let known = [
        restaurant("Miss Opo"),
        restaurant("Miss'Opo"),
        restaurant("Casa Guedes"),
        Categories {
            description: Some("hotel".into()),
            ..restaurant("Miss-Opo")
        },
    ];
    let categories = |name: &str| known.iter().find(|c| c.name == name);
    let candidate = |name: &str, score: f32| Candidate {
        name: name.into(),
        score,
    };
    let twice = [candidate("Miss Opo", 0.8), candidate("Miss'Opo", 0.8)];
    let one = one_place_twice("the miss opo", &twice, categories).expect("one place");
    assert_eq!(one.name, "Miss Opo");
    // Two restaurants, or one spelling over two kinds of place, are for the user to settle.
    let two = [candidate("Miss Opo", 0.8), candidate("Casa Guedes", 0.8)];
    assert_eq!(one_place_twice("the restaurant", &two, categories), None);
    let kinds = [candidate("Miss Opo", 0.8), candidate("Miss-Opo", 0.8)];
    assert_eq!(one_place_twice("miss opo", &kinds, categories), None);
}

#[test]
fn a_tied_expression_takes_the_wider_span_another_reading_resolved() {
    let command = "go to the sindicato and do not go past the banco de portugal";
    let (_, chosen) = reading(command, &[(3, 4), (10, 11)]);
    // The whole name is held only by a reading that differs elsewhere too.
    let (_, other) = reading(command, &[(2, 4), (10, 13)]);
    let (_, overlapping) = reading(command, &[(3, 4), (4, 11)]);
    let best_of = |e: &String| match e.as_str() {
        "sindicato" | "the sindicato" => Some(("Sindicato".to_string(), 0.9)),
        "banco" => Some(("Banco Popular".to_string(), 0.82)),
        "banco de portugal" => Some(("Banco de Portugal".to_string(), 1.0)),
        _ => Some(("Sindicato".to_string(), 0.95)),
    };
    let is_tied = |e: &String| e == "banco";
    let readings = [chosen.clone(), other, overlapping];
    let widened = widen_tied(&chosen, &readings, is_tied, best_of, 0.35).expect("widened");
    assert_eq!(
        widened.lifted.expressions,
        ["sindicato", "banco de portugal"]
    );
    assert_eq!(widened.spans, [(3, 4), (10, 13)]);
    // Nothing tied, nothing to widen; and a wider span over another expression is no help.
    assert_eq!(
        widen_tied(&chosen, &readings, |_: &String| false, best_of, 0.35),
        None
    );
    let readings = [chosen.clone(), reading(command, &[(3, 11)]).1];
    assert_eq!(widen_tied(&chosen, &readings, is_tied, best_of, 0.35), None);
    // A reading without spans (the tagger's, CopyNet's) is left as it is.
    let spanless = Reading {
        spans: Vec::new(),
        ..chosen.clone()
    };
    assert_eq!(
        widen_tied(&spanless, &readings, is_tied, best_of, 0.35),
        None
    );
}

#[test]
fn a_name_cut_short_takes_the_wider_span_that_spells_it() {
    let command = "le regina then villa la madone";
    let (_, chosen) = reading(command, &[(0, 1), (3, 6)]);
    let (_, wider) = reading(command, &[(0, 2), (3, 6)]);
    let readings = [chosen.clone(), wider];
    let best_of = |gain: f32| {
        move |e: &String| match e.as_str() {
            "le" => Some(("Le Labor".to_string(), 0.55)),
            "le regina" => Some(("Le Régina".to_string(), 0.55 + gain)),
            _ => Some(("Villa La Madone".to_string(), 1.0)),
        }
    };
    let spells = |e: &String| e != "le";
    let untied = |_: &String| false;
    let widened =
        widen_cut_short(&chosen, &readings, untied, best_of(0.45), spells).expect("widened");
    assert_eq!(widened.lifted.expressions, ["le regina", "villa la madone"]);
    // Too little better, or not the name's spelling, or tied: the head's span stays.
    assert_eq!(
        widen_cut_short(&chosen, &readings, untied, best_of(0.1), spells),
        None
    );
    assert_eq!(
        widen_cut_short(&chosen, &readings, untied, best_of(0.45), |_: &String| {
            false
        }),
        None
    );
    assert_eq!(
        widen_cut_short(&chosen, &readings, |_: &String| true, best_of(0.45), spells),
        None
    );
}

#[test]
fn a_tied_restatement_of_another_place_is_dropped() {
    let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(
        r#"{"Valentino": {"shop": "clothes"},
            "La vita e stracciatella": {"amenity": "ice_cream"},
            "Pattaya": {"amenity": "ice_cream"}}"#,
    )
    .unwrap();
    let index = LandmarkIndex::build(map, None, None).unwrap();
    let command = "valentino avoid the ice cream place la vita e stracciatella";
    let (_, mut three) = reading(command, &[(0, 1), (3, 5), (6, 10)]);
    three.log_prob = -2.0;
    let (_, mut two) = reading(command, &[(0, 1), (6, 10)]);
    two.log_prob = -8.0;
    let candidate = |name: &str, score: f32| Candidate {
        name: name.into(),
        score,
    };
    let prepared = Prepared {
        resolver: ResolverKind::Hybrid,
        readings: vec![three, two],
        streets: vec![false; 2],
        splits: vec![false; 2],
        locators: vec![false; 2],
        turns: vec![false; 2],
        idle: vec![Vec::new(); 2],
        texts: vec![
            "valentino".into(),
            "ice cream".into(),
            "la vita e stracciatella".into(),
        ],
        tops: vec![
            vec![candidate("Valentino", 1.0)],
            vec![
                candidate("Pattaya", 0.795),
                candidate("La vita e stracciatella", 0.793),
            ],
            vec![candidate("La vita e stracciatella", 1.0)],
        ],
        scores: Vec::new(),
        tokens: tokenize(command),
        breaks: Vec::new(),
    };
    let grounding = prepared.choose(&index, &JOINT).expect("grounded");
    let said: Vec<&str> = grounding
        .expressions
        .iter()
        .map(|e| e.expression.as_str())
        .collect();
    assert_eq!(said, ["valentino", "la vita e stracciatella"]);
}

/// A `Prepared` over `map` with these readings (spans and log-probabilities) and, per
/// expression text, every landmark's score in the map's order (best first as the tops).
fn prepared_with(
    map: &str,
    command: &str,
    readings: &[(&[(usize, usize)], f32)],
    scores: &[(&str, &[f32])],
) -> (LandmarkIndex, Prepared) {
    let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(map).unwrap();
    let index = LandmarkIndex::build(map, None, None).unwrap();
    let (tokens, breaks) = crate::text::tokenize_with_breaks(command);
    let readings: Vec<Reading> = readings
        .iter()
        .map(|&(spans, log_prob)| Reading {
            log_prob,
            ..reading(command, spans).1
        })
        .collect();
    let n = readings.len();
    let tops = scores.iter().map(|(_, s)| top_k(&index, s, 3)).collect();
    let prepared = Prepared {
        resolver: ResolverKind::Hybrid,
        readings,
        streets: vec![false; n],
        splits: vec![false; n],
        locators: vec![false; n],
        turns: vec![false; n],
        idle: vec![Vec::new(); n],
        texts: scores.iter().map(|(t, _)| t.to_string()).collect(),
        tops,
        scores: scores.iter().map(|(_, s)| s.to_vec()).collect(),
        tokens,
        breaks,
    };
    (index, prepared)
}

fn said(grounding: &OutdoorGrounding) -> Vec<&str> {
    grounding
        .expressions
        .iter()
        .map(|e| e.expression.as_str())
        .collect()
}

#[test]
fn a_place_said_twice_is_one_place_of_the_task() {
    // "64 waterman" is Robinson Hall's address: the reading that reads it as a second
    // place names one landmark twice, and beats the one that drops it.
    let map = r#"{"Robinson Hall": {"building": "university"},
                  "67 George": {"building": "yes"}}"#;
    let (index, prepared) = prepared_with(
        map,
        "robinson hall , 64 waterman",
        &[
            (&[(0, 2), (2, 4)], -1.0),
            (&[(0, 2), (2, 3)], -9.0),
            (&[(0, 2)], -12.0),
        ],
        &[
            ("robinson hall", &[0.3, 1.0]),
            ("64 waterman", &[0.2, 0.876]),
            ("64", &[0.377, 0.2]),
        ],
    );
    let grounding = prepared.choose(&index, &JOINT).expect("grounded");
    assert_eq!(said(&grounding), ["robinson hall"]);
}

#[test]
fn a_reading_whose_landmark_only_locates_another_means_the_reading_without_it() {
    // "go to the school next to isabella's brick oven": the likeliest reading reads both,
    // the second only locating the first; without it, the school, though reading only
    // the pizzeria is likelier than reading only the school.
    let map = r#"{"Isabella's Brick Oven": {"amenity": "restaurant"},
                  "Saint Leos School": {"amenity": "school"}}"#;
    let (index, mut prepared) = prepared_with(
        map,
        "go to the school next to isabellas brick oven",
        &[
            (&[(3, 4), (6, 9)], -0.04),
            (&[(6, 9)], -7.5),
            (&[(3, 4)], -14.0),
        ],
        &[
            ("school", &[0.1, 0.89]),
            ("isabellas brick oven", &[1.0, 0.1]),
        ],
    );
    prepared.locators[0] = true;
    prepared.idle[0] = vec![(6, 9)];
    let grounding = prepared.choose(&index, &JOINT).expect("grounded");
    assert_eq!(said(&grounding), ["school"]);
}

#[test]
fn a_kind_said_beside_a_name_over_a_comma_describes_it() {
    let map = r#"{"Angel Cakes": {"amenity": "cafe"},
                  "Café de Paris": {"amenity": "cafe"},
                  "Zara": {"shop": "clothes"},
                  "Pretty You": {"shop": "clothes"}}"#;
    // Landmarks in name order: Angel Cakes, Café de Paris, Pretty You, Zara.
    let (index, prepared) = prepared_with(
        map,
        "fly to angel cakes, the cafe",
        &[(&[(2, 4), (5, 6)], -1.0), (&[(2, 4)], -3.0)],
        &[
            ("angel cakes", &[1.0, 0.4, 0.1, 0.1]),
            ("cafe", &[0.66, 0.72, 0.1, 0.1]),
        ],
    );
    let grounding = prepared.choose(&index, &JOINT).expect("grounded");
    assert_eq!(said(&grounding), ["angel cakes"]);
    // Two names over a comma are two places.
    let (index, prepared) = prepared_with(
        map,
        "zara, pretty you",
        &[(&[(0, 1), (1, 3)], -1.0), (&[(0, 1)], -3.0)],
        &[
            ("zara", &[0.1, 0.1, 0.2, 1.0]),
            ("pretty you", &[0.1, 0.1, 1.0, 0.2]),
        ],
    );
    let grounding = prepared.choose(&index, &JOINT).expect("grounded");
    assert_eq!(said(&grounding), ["zara", "pretty you"]);
    // The kind said first, then the name: the park is Le Parc Spélugues, though "park"
    // resolves best to another park.
    let map = r#"{"La Pinède": {"leisure": "garden"},
                  "Le Parc Spélugues": {"leisure": "park"}}"#;
    let (index, prepared) = prepared_with(
        map,
        "stay away from the park, le parc spelugues",
        &[(&[(4, 5), (5, 8)], -1.0), (&[(5, 8)], -3.0)],
        &[("park", &[0.8, 0.5]), ("le parc spelugues", &[0.3, 1.0])],
    );
    let grounding = prepared.choose(&index, &JOINT).expect("grounded");
    assert_eq!(said(&grounding), ["le parc spelugues"]);
}

#[test]
fn two_pieces_that_spell_one_resolved_name_split_it() {
    let candidate = |name: &str| Candidate {
        name: name.into(),
        score: 0.7,
    };
    let (tokens, r) = reading("swing by galilé da sé do porto please", &[(2, 5), (6, 7)]);
    let tops = [
        vec![candidate("Galilé da Sé do Porto")],
        vec![candidate("Porto.")],
    ];
    let top_of = |e: &String| &tops[r.lifted.expressions.iter().position(|x| x == e).unwrap()];
    assert!(splits_a_name(&tokens, &r, top_of));
    // Two places said one after the other spell no one name together.
    let (tokens, r) = reading("go to porto then the sé", &[(2, 3), (5, 6)]);
    let tops = [vec![candidate("Porto.")], vec![candidate("Sé")]];
    let top_of = |e: &String| &tops[r.lifted.expressions.iter().position(|x| x == e).unwrap()];
    assert!(!splits_a_name(&tokens, &r, top_of));
}

#[test]
fn a_name_said_with_its_kind_after_it_ties_with_no_other_place_of_that_kind() {
    let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(
        r#"{"The Coffee Room": {"amenity": "cafe"}, "Costa Coffee": {"amenity": "cafe"}}"#,
    )
    .unwrap();
    let index = LandmarkIndex::build(map, None, None).unwrap();
    let candidates = [
        Candidate {
            name: "The Coffee Room".into(),
            score: 1.0,
        },
        Candidate {
            name: "Costa Coffee".into(),
            score: 0.95,
        },
    ];
    assert_eq!(
        ties(&index, "coffee room cafe", &candidates, 0.005).len(),
        1
    );
    // Said only by its kind, the two cafes tie.
    let kind_only = [
        Candidate {
            name: "The Coffee Room".into(),
            score: 0.6,
        },
        Candidate {
            name: "Costa Coffee".into(),
            score: 0.59,
        },
    ];
    assert_eq!(ties(&index, "the cafe", &kind_only, 0.005).len(), 2);
}
