//! A command's pieces for each task shape: literal text and expression slots, in one of
//! many word orders, with asides, manoeuvres, locators and reasons around them.

use super::phrases::{
    pick, Phrasing, ASIDES, AVOID, AVOID_SENTENCE, CLOSERS, FORWARD, LOCATORS, MANOEUVRES, OPENERS,
    REASONS, REVERSED, SENTENCE_THEN, STREET_MOVES, TERSE_AVOID, TERSE_SEQUENCE, THEN, TURNS_AT,
    VISIT,
};
use super::pool::{locate, Pool};
use crate::outdoor::language::translate::structure::Role;
use rand::Rng;

/// A manoeuvre naming no place: half of them along one of the pool's streets, some a turn
/// at a landmark that is no part of the task.
fn manoeuvre_text(rng: &mut impl Rng, pool: &Pool, phrasing: Phrasing) -> String {
    let template = match rng.random_range(0..10) {
        0..=4 => Some(pick(rng, &STREET_MOVES, phrasing)),
        5..=6 => Some(pick(rng, TURNS_AT, phrasing)),
        _ => None,
    };
    let street = template.and_then(|t| locate(rng, pool, t));
    street.unwrap_or_else(|| pick(rng, &MANOEUVRES, phrasing).to_string())
}

/// Builds a command from pieces: literal text and expression slots.
pub(super) struct Builder {
    pub(super) pieces: Vec<(String, Option<usize>)>,
}

impl Builder {
    fn text(&mut self, t: &str) {
        if !t.is_empty() {
            self.pieces.push((t.to_string(), None));
        }
    }

    /// A template with `{A}`/`{B}` slots, `{V}`/`{v}` visit verbs.
    fn template(&mut self, rng: &mut impl Rng, t: &str, phrasing: Phrasing, slots: [usize; 2]) {
        for word in t.split(' ') {
            match word {
                "{A}" => self.pieces.push((String::new(), Some(slots[0]))),
                "{B}" => self.pieces.push((String::new(), Some(slots[1]))),
                "{V}" | "{v}" => self.text(pick(rng, VISIT, phrasing)),
                w => self.text(w),
            }
        }
    }
}

/// One command about `targets` (landmark indices into the pool) with `roles`.
pub(super) fn compose(
    rng: &mut impl Rng,
    pool: &Pool,
    phrasing: Phrasing,
    shape: usize,
) -> (Builder, Vec<Role>) {
    let mut b = Builder { pieces: Vec::new() };
    if rng.random_bool(0.08) {
        b.text(pick(rng, ASIDES, phrasing));
        b.text(if rng.random_bool(0.5) { "," } else { "so" });
    }
    if rng.random_bool(0.25) {
        b.text(pick(rng, &OPENERS, phrasing));
    }
    let manoeuvre = rng.random_bool(0.15);
    if manoeuvre && rng.random_bool(0.5) {
        b.text(&manoeuvre_text(rng, pool, phrasing));
        b.text(if rng.random_bool(0.5) { "and" } else { "then" });
    }
    let roles = match shape {
        0 => {
            // "nice slice pls": a name alone is a command too.
            if !rng.random_bool(0.08) {
                b.text(pick(rng, VISIT, phrasing));
            }
            b.pieces.push((String::new(), Some(0)));
            vec![Role::First]
        }
        1 => {
            // slot 0 is visited first whatever the wording's order.
            match rng.random_range(0..100) {
                0..=9 => {
                    let t = pick(rng, TERSE_SEQUENCE, phrasing);
                    b.template(rng, t, phrasing, [0, 1]);
                }
                10..=44 => {
                    b.text(pick(rng, VISIT, phrasing));
                    b.pieces.push((String::new(), Some(0)));
                    if rng.random_bool(0.2) {
                        b.text(".");
                        b.text(pick(rng, &SENTENCE_THEN, phrasing));
                    } else {
                        b.text(pick(rng, THEN, phrasing));
                    }
                    if rng.random_bool(0.6) {
                        b.text(pick(rng, VISIT, phrasing));
                    }
                    b.pieces.push((String::new(), Some(1)));
                }
                45..=69 => {
                    let t = pick(rng, FORWARD, phrasing);
                    b.template(rng, t, phrasing, [0, 1]);
                }
                _ => {
                    let t = pick(rng, REVERSED, phrasing);
                    b.template(rng, t, phrasing, [0, 1]);
                }
            }
            vec![Role::First, Role::Second]
        }
        _ => {
            if rng.random_bool(0.15) {
                // Two sentences: the visit, then the avoidance (or the reverse).
                let avoid = pick(rng, AVOID_SENTENCE, phrasing);
                let first_avoid = rng.random_bool(0.3);
                if first_avoid {
                    b.template(rng, avoid, phrasing, [0, 1]);
                    b.text(".");
                }
                b.text(pick(rng, VISIT, phrasing));
                b.pieces.push((String::new(), Some(0)));
                if !first_avoid {
                    b.text(".");
                    b.template(rng, avoid, phrasing, [0, 1]);
                }
            } else if rng.random_bool(0.12) {
                let t = pick(rng, TERSE_AVOID, phrasing);
                b.template(rng, t, phrasing, [0, 1]);
            } else {
                let t = pick(rng, AVOID, phrasing);
                b.template(rng, t, phrasing, [0, 1]);
            }
            vec![Role::First, Role::Avoid]
        }
    };
    if manoeuvre && b.pieces.len() > 2 && rng.random_bool(0.5) {
        let at = rng.random_range(1..b.pieces.len());
        if b.pieces[at - 1].1.is_some() {
            let m = manoeuvre_text(rng, pool, phrasing);
            b.pieces.insert(at, (format!(", {m},"), None));
        }
    }
    // Which place is meant, said by where it is: the first place visited gets a street or a
    // neighbour after it, which the task does not name.
    if rng.random_bool(0.12) {
        if let Some(at) = b.pieces.iter().position(|p| p.1 == Some(0)) {
            let t = pick(rng, &LOCATORS, phrasing);
            if let Some(l) = locate(rng, pool, t) {
                b.pieces.insert(at + 1, (l, None));
            }
        }
    }
    if rng.random_bool(0.12) {
        b.text(if rng.random_bool(0.5) { "," } else { "." });
        b.text(pick(rng, REASONS, phrasing));
    } else if rng.random_bool(0.2) {
        b.text(pick(rng, &CLOSERS, phrasing));
    }
    (b, roles)
}
