//! A seeded generator of outdoor commands the way people type them, for training and for the
//! cross-city evaluation: many verbs, connectives and word orders for the three task shapes
//! (visit; visit then visit; visit while avoiding), filler ("please", "make sure to"),
//! manoeuvres that name no place ("turn left"), two sentences for one task, typos and odd
//! capitals, and expressions that are names, misspelt or partial names, descriptions
//! ("the chinese place", "the drug store") or addresses.
//!
//! Landmarks come from whatever maps the caller passes; training passes only the training
//! cities. Every phrase list is split: `Phrasing::Training` never draws the last fifth of any
//! list, `Phrasing::All` does, so a held-out evaluation meets wordings training never saw.
//!
//! The rooms: `phrases` (the phrase lists and their training share), `pool` (the landmarks a
//! command may name and the ways of saying each), `compose` (a command's pieces for each task
//! shape); this file draws the landmarks and writes the pieces out as text, tokens and spans.

mod compose;
mod phrases;
mod pool;

pub use phrases::Phrasing;
pub use pool::{ExpressionKind, Pool};

use crate::ltl::Formula;
use crate::outdoor::language::names::describe::Categories;
use crate::outdoor::language::names::lexical::words;
use crate::outdoor::language::train::noise::{draw_casing, recase, slip_words};
use crate::outdoor::language::translate::structure::{formula_of, Role};
use crate::text::{atom_name, tokenize, tokenize_with_breaks, Break};
use compose::compose;
use phrases::{pick, APPOSITIVES};
use pool::expression;
use rand::Rng;

/// A generated command: its text, tokens, the token span and role of each expression, and
/// the landmark each expression names.
#[derive(Debug, Clone)]
pub struct GeneratedCommand {
    pub text: String,
    pub tokens: Vec<String>,
    /// The punctuation cut before each token (`text::tokenize_with_breaks` of `text`).
    pub breaks: Vec<Break>,
    pub spans: Vec<(usize, usize, Role)>,
    pub landmarks: Vec<String>,
    pub kinds: Vec<ExpressionKind>,
}

impl GeneratedCommand {
    /// The grounded reference formula (atoms `atom_name` of the landmarks).
    pub fn reference(&self) -> Formula {
        let atoms: Vec<(String, Role)> = self
            .landmarks
            .iter()
            .zip(&self.spans)
            .map(|(l, s)| (atom_name(l), s.2))
            .collect();
        formula_of(&atoms).expect("a generated command visits a place")
    }
}

/// Draws one command over the pool. `shape` 0: visit, 1: sequence, 2: avoidance.
pub fn generate(
    rng: &mut impl Rng,
    pool: &Pool,
    phrasing: Phrasing,
    shape: usize,
    unique: bool,
) -> GeneratedCommand {
    let (builder, roles) = compose(rng, pool, phrasing, shape);
    let mut chosen: Vec<usize> = Vec::new();
    while chosen.len() < roles.len() {
        let i = rng.random_range(0..pool.landmarks.len());
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    let casing = draw_casing(rng);
    let typo_rate = if rng.random_bool(0.3) { 0.06 } else { 0.0 };
    let mut text = String::new();
    let mut tokens = Vec::new();
    let mut spans = Vec::new();
    let mut landmarks = Vec::new();
    let mut kinds = Vec::new();
    let mut expressions: Vec<Option<(String, ExpressionKind, bool)>> = vec![None; roles.len()];
    let mut order = Vec::new();
    let mut after_expression = false;
    for (piece, slot) in &builder.pieces {
        let first = text.is_empty();
        let piece_text = match slot {
            None => {
                let t = slip_words(rng, piece, typo_rate);
                let t = recase(rng, &t, casing, first);
                // "go to ozra, but avoid the pier": a comma where the task turns.
                let connective = t
                    .split(' ')
                    .next()
                    .is_some_and(|w| CONNECTIVE_STARTS.contains(&w.to_lowercase().as_str()));
                if after_expression && connective && rng.random_bool(0.15) {
                    format!(", {t}")
                } else {
                    t
                }
            }
            Some(s) => {
                let e = expressions[*s]
                    .get_or_insert_with(|| {
                        expression(rng, pool, &pool.landmarks[chosen[*s]], unique)
                    })
                    .clone();
                let (expr, _, article) = &e;
                let previous_is_article = tokens
                    .last()
                    .is_some_and(|t: &String| t == "the" || t == "a");
                if *article && !previous_is_article {
                    let the = recase(rng, "the", casing, first);
                    push_text(&mut text, &the);
                    tokens.extend(tokenize(&the));
                }
                let shown = match casing {
                    crate::outdoor::language::train::noise::Casing::Shouting => expr.to_uppercase(),
                    crate::outdoor::language::train::noise::Casing::Lower => expr.to_lowercase(),
                    _ if rng.random_bool(0.5) => title_case(expr),
                    _ => expr.clone(),
                };
                let start = tokens.len();
                let expr_tokens = tokenize(&shown);
                push_text(&mut text, &shown);
                tokens.extend(expr_tokens);
                spans.push((start, tokens.len(), roles[*s]));
                landmarks.push(pool.landmarks[chosen[*s]].name.clone());
                kinds.push(e.1);
                order.push(*s);
                after_expression = true;
                // "buxton house, the dorm one": the same place said again by its kind.
                let kind = pool.landmarks[chosen[*s]]
                    .description
                    .as_deref()
                    .and_then(|d| words(d).pop());
                if let Some(kind) = kind.filter(|_| rng.random_bool(0.03)) {
                    let t = pick(rng, APPOSITIVES, phrasing).replace("{K}", &kind);
                    let t = recase(rng, &t, casing, false);
                    push_text(&mut text, &t);
                    tokens.extend(tokenize(&t));
                    after_expression = false;
                }
                continue;
            }
        };
        after_expression = false;
        push_text(&mut text, &piece_text);
        tokens.extend(tokenize(&piece_text));
    }
    if rng.random_bool(0.3) {
        text.push_str(if rng.random_bool(0.8) { "." } else { "!" });
    }
    let breaks = tokenize_with_breaks(&text).1;
    GeneratedCommand {
        text,
        tokens,
        breaks,
        spans,
        landmarks,
        kinds,
    }
}

/// Words a clause after a place may start with, where people often put a comma.
const CONNECTIVE_STARTS: [&str; 16] = [
    "then", "and", "but", "after", "before", "while", "without", "avoiding", "next", "followed",
    "once", "so", "keeping", "never", "making", "stopping",
];

fn push_text(text: &mut String, piece: &str) {
    let glue = piece.starts_with(['.', ',']) || text.is_empty();
    if !glue {
        text.push(' ');
    }
    text.push_str(piece);
}

fn title_case(s: &str) -> String {
    s.split(' ')
        .map(|w| {
            let mut c = w.chars();
            match c.next() {
                Some(f) => f.to_uppercase().chain(c).collect(),
                None => String::new(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The landmarks of a pool whose name survives as one formula atom (the planner and the
/// evaluation both read atoms back).
pub fn plannable(landmarks: Vec<Categories>) -> Vec<Categories> {
    landmarks
        .into_iter()
        .filter(|c| {
            let atom = atom_name(&c.name);
            !atom.is_empty()
                && words(&c.name).len() <= 5
                && crate::ltl::parse(&atom).is_ok_and(|f| f == Formula::Atom(atom.clone()))
        })
        .collect()
}

#[cfg(test)]
mod tests;
