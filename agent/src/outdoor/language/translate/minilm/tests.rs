//! The MiniLM translator's unit tests: the frozen heads, span decoding and role choice.

use super::features::{ROLE_INPUT, TAG_INPUT};
use super::heads::Head;
use super::spans::uncut;
use super::*;
use crate::outdoor::language::names::gazetteer::NameMark;

#[test]
fn the_frozen_heads_give_what_the_trained_layers_give() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/models/ltl-minilm");
    let frozen = Heads::load(&dir).expect("the shipped heads");
    let mut layers = Heads::load(&dir).expect("the shipped heads");
    layers.frozen = None;
    for (head, width) in [(Head::Tag, TAG_INPUT), (Head::Role, ROLE_INPUT)] {
        for rows in [1usize, 5, 9] {
            // Features of the size and spread MiniLM gives (about ±0.3).
            let x: Vec<f32> = (0..rows * width)
                .map(|i| ((i * 7919 % 1000) as f32 / 1000.0 - 0.5) * 0.6)
                .collect();
            let a = frozen.log_probs(head, x.clone(), width).unwrap();
            let b = layers.log_probs(head, x, width).unwrap();
            assert_eq!((a.len(), a[0].len()), (b.len(), b[0].len()));
            let worst = a
                .iter()
                .flatten()
                .zip(b.iter().flatten())
                .map(|(p, q)| (p - q).abs())
                .fold(0f32, f32::max);
            assert!(
                worst < 1e-4,
                "{rows} rows: log-probabilities differ by {worst}"
            );
        }
    }
}

fn lp(rows: &[[f32; 3]]) -> Vec<Vec<f32>> {
    rows.iter()
        .map(|r| r.iter().map(|p| p.ln()).collect())
        .collect()
}

#[test]
fn viterbi_never_starts_a_span_with_i() {
    // "go tai pan bakery": the tagger likes I for "pan" after an O-ish "tai".
    let (spans, _) = viterbi(
        &lp(&[
            [0.9, 0.05, 0.05],
            [0.5, 0.1, 0.4],
            [0.2, 0.1, 0.7],
            [0.2, 0.1, 0.7],
        ]),
        &[],
    );
    assert_eq!(spans, vec![(1, 4)]);
}

#[test]
fn the_gazetteers_names_are_read_as_spans() {
    use NameMark::{Begin as B, Inside as I, Outside as O};
    assert_eq!(name_spans(&[O, O, B, I, I, O, B]), vec![(2, 5), (6, 7)]);
    assert!(name_spans(&[O, O]).is_empty());
}

#[test]
fn connectives_are_cut_from_the_edges_of_spans() {
    let tokens: Vec<String> = "180 george then 333 brook and then pls"
        .split(' ')
        .map(String::from)
        .collect();
    assert_eq!(
        without_connectives(&tokens, &[(0, 3), (3, 5), (5, 8)]),
        [(0, 2), (3, 5)]
    );
}

#[test]
fn no_span_reaches_over_punctuation() {
    // "ruth's chris -> aquarium": the head runs the names together.
    let (tokens, breaks) = crate::text::tokenize_with_breaks("ruth's chris -> aquarium");
    let probs = lp(&[[0.1, 0.8, 0.1], [0.1, 0.1, 0.8], [0.1, 0.2, 0.7]]);
    assert_eq!(viterbi(&probs, &[]).0, vec![(0, 3)]);
    let (best, _) = viterbi(&probs, &breaks);
    assert_eq!(best, vec![(0, 2), (2, 3)]);
    let variants = span_variants(&tokens, &breaks, &best);
    assert!(variants.iter().flatten().all(|&span| uncut(&breaks, span)));
    assert!(!variants.contains(&vec![(0, 3)]));
}

#[test]
fn a_span_cut_short_has_wider_variants_that_stop_short_of_other_spans() {
    let tokens = crate::text::tokenize("go to rua da bataria da vitória and avoid the arcos");
    assert_eq!(tokens[10], "arcos");
    let best = [(2, 3), (10, 11)];
    let variants = span_variants(&tokens, &[], &best);
    // The whole name, four words past the cut, and no further.
    assert!(variants.contains(&vec![(2, 7), (10, 11)]));
    assert!(variants.iter().all(|v| v[0] != (2, 8)));
    // Two words before a span, and its neighbour left as it was.
    assert!(variants.contains(&vec![(2, 3), (8, 11)]));
    for v in &variants {
        for w in v.windows(2) {
            assert!(w[0].1 <= w[1].0, "{v:?} overlaps");
        }
    }
}

#[test]
fn roles_are_one_order_with_a_visit() {
    let l = |p: [f32; 4]| p.iter().map(|x| x.ln()).collect::<Vec<f32>>();
    // Both look like first visits: one must become the second.
    let (roles, _) = assign_roles(&[l([0.6, 0.3, 0.05, 0.05]), l([0.5, 0.4, 0.05, 0.05])]).unwrap();
    assert_eq!(roles, vec![Role::First, Role::Second]);
    // Both look like avoidances: the likelier visit is visited.
    let (roles, _) = assign_roles(&[l([0.3, 0.05, 0.05, 0.6]), l([0.1, 0.05, 0.05, 0.8])]).unwrap();
    assert_eq!(roles, vec![Role::First, Role::Avoid]);
}

#[test]
fn before_and_after_a_place_say_its_turn() {
    let l = |p: [f32; 4]| p.iter().map(|x| x.ln()).collect::<Vec<f32>>();
    let words = |t: &str| Words::of(t, None);
    // "before harkness house go to diman house": the head reads the words' order.
    let w = words("before harkness house go to diman house");
    assert_eq!(
        order_said(&w.tokens, &w.breaks, (1, 3), &[]),
        Order::NotFirst
    );
    let heads_order = [l([0.6, 0.3, 0.05, 0.05]), l([0.4, 0.5, 0.05, 0.05])];
    let orders = [Order::NotFirst, Order::Free];
    let (roles, _) = assign_roles_with(&heads_order, &orders).unwrap();
    assert_eq!(roles, vec![Role::Second, Role::First]);
    let w = words("go to the cafe after the museum");
    assert_eq!(
        order_said(&w.tokens, &w.breaks, (6, 7), &[]),
        Order::NotLast
    );
    let (roles, _) = assign_roles_with(&heads_order, &[Order::Free, Order::NotLast]).unwrap();
    assert_eq!(roles, vec![Role::Second, Role::First]);
    let w = words("stop at the 7-eleven on your way to subway");
    let subway = w.tokens.iter().position(|t| t == "subway").unwrap();
    assert_eq!(
        order_said(&w.tokens, &w.breaks, (subway, subway + 1), &[]),
        Order::NotFirst
    );
    let w = words("after you check out the urban environmental lab, go to the john hay");
    assert_eq!(
        order_said(&w.tokens, &w.breaks, (5, 8), &[]),
        Order::NotLast
    );
    for text in [
        "go to the castle and on the way stop at the bank",
        "fly towards the castle and on the way fly out to the bank",
        "go to the castle but before that check out the bank",
        "go to the castle , but first stop at the bank",
    ] {
        let w = words(text);
        let bank = w.tokens.iter().position(|t| t == "bank").unwrap();
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (bank, bank + 1), &[]),
            Order::NotLast,
            "{text}"
        );
    }
    // Words after a place, and the first or last stop named before it.
    for (text, place, want) in [
        (
            "take this bag to the nightclub and visit the marques beforehand",
            "marques",
            Order::NotLast,
        ),
        (
            "millennium is the first stop , then go visit viela",
            "millennium",
            Order::NotLast,
        ),
        (
            "quiet green first , ri hall second",
            "ri hall",
            Order::NotFirst,
        ),
        (
            "the last stop is faunce house . before it , go to the museum",
            "faunce house",
            Order::NotFirst,
        ),
        (
            "the last stop is faunce house . before it , go to the museum",
            "museum",
            Order::NotLast,
        ),
        (
            "go to the castle . before that , check out the bank",
            "bank",
            Order::NotLast,
        ),
        (
            "leave from the fernol and go to correio azul",
            "fernol",
            Order::NotLast,
        ),
        (
            "start at boucheron and end at tiffany",
            "tiffany",
            Order::NotFirst,
        ),
    ] {
        let w = words(text);
        let first = place.split(' ').next().unwrap();
        let at = w.tokens.iter().position(|t| t == first).unwrap();
        let span = (at, at + place.split(' ').count());
        assert_eq!(
            order_said(&w.tokens, &w.breaks, span, &[]),
            want,
            "{text}: {place}"
        );
    }
    // "after that" and "then" put the place after them after one said before them.
    let w = words("terrazino . after that , l'imperator on rue des iris");
    let at = w.tokens.iter().position(|t| t == "limperator").unwrap();
    assert_eq!(
        order_said(&w.tokens, &w.breaks, (at, at + 1), &[(0, 1)]),
        Order::NotFirst
    );
    let w = words("turn left then reach the subestacao");
    assert_eq!(order_said(&w.tokens, &w.breaks, (5, 6), &[]), Order::Free);
    // "on the way to" names the later place, not the earlier.
    let w = words("stop at the bank on the way to la costa");
    assert_eq!(
        order_said(&w.tokens, &w.breaks, (8, 10), &[]),
        Order::NotFirst
    );
    // Punctuation, "that" or other words between: no place's turn is said.
    for (text, start) in [
        ("go to park palace . after , la costa properties", 5),
        ("go to park palace after you get there go to la costa", 10),
        ("go to park palace and after that la costa", 7),
        ("go to park palace first and then la costa", 7),
        ("end up at the bar and after the gnr post", 8),
        ("park palace , and on the way back stop at la costa", 9),
    ] {
        let w = words(text);
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (start, w.tokens.len()), &[]),
            Order::Free,
            "{text}"
        );
    }
}

#[test]
fn a_place_said_after_around_is_gone_around() {
    let t = |s: &str| crate::text::tokenize(s);
    assert!(goes_around(&t("swing around")));
    assert!(goes_around(&t("go around the")));
    assert!(!goes_around(&t("turn around at")));
    assert!(!goes_around(&t("around the corner from")));
}
