//! The generator's unit tests: spans and references agree with the text, and training
//! never draws the held-out fifth of a list.

use super::phrases::{
    pick, APPOSITIVES, ASIDES, AVOID, AVOID_SENTENCE, FORWARD, REASONS, REVERSED, TERSE_AVOID,
    TERSE_SEQUENCE, THEN, TURNS_AT, VISIT,
};
use super::*;
use rand::SeedableRng;

fn pool() -> Pool {
    let c = |name: &str, d: &str| Categories {
        name: name.into(),
        address: Some("12 Market Street".into()),
        description: Some(d.into()),
    };
    Pool::new(vec![
        c("Tai Pan Bakery", "bakery shop"),
        c("Golden Gate Pharmacy", "pharmacy"),
        c("Blue Bottle", "cafe"),
        c("City Hall", "townhall"),
    ])
}

#[test]
fn spans_cover_the_expressions_and_roles_give_the_reference() {
    let pool = pool();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for i in 0..300 {
        let g = generate(&mut rng, &pool, Phrasing::All, i % 3, true);
        assert_eq!(
            (g.tokens.clone(), g.breaks.clone()),
            tokenize_with_breaks(&g.text),
            "{}",
            g.text
        );
        assert_eq!(g.spans.len(), [1, 2, 2][i % 3], "{}", g.text);
        for &(s, e, _) in &g.spans {
            assert!(s < e && e <= g.tokens.len(), "{}", g.text);
        }
        let shape = crate::outdoor::language::eval::shape(&g.reference());
        let want = ["F a", "F (a & F b)", "F (a & ~ b)"][i % 3];
        assert!(
            shape == want || (i % 3 > 0 && shape.len() == want.len()),
            "{shape} {}",
            g.text
        );
    }
}

#[test]
fn training_phrasing_never_uses_the_held_out_fifth() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for list in [
        VISIT,
        THEN,
        REVERSED,
        FORWARD,
        AVOID,
        AVOID_SENTENCE,
        TERSE_SEQUENCE,
        TERSE_AVOID,
        ASIDES,
        REASONS,
        TURNS_AT,
        APPOSITIVES,
    ] {
        let held_out = &list[list.len() - list.len() / 5..];
        assert!(!held_out.is_empty());
        for _ in 0..500 {
            assert!(!held_out.contains(&pick(&mut rng, list, Phrasing::Training)));
        }
    }
}
