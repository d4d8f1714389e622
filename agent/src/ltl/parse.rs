//! Parsers for the two notations in our corpora: infix (Lang2LTL's and PiDrone's, with
//! Spot-style precedence) and prefix (the lifted corpus). Both yield the same [`Formula`].
//!
//! Both refuse, with an error that says so, a formula nested deeper than [`MAX_DEPTH`] or
//! longer than [`MAX_TOKENS`] tokens, so no text can make them (or anything that walks a
//! parsed formula recursively) run out of stack.

use super::lex::{lex, LexError, Token};
use super::Formula;

/// Greatest height (operators along any root-to-atom path, plus one) of a formula the parsers
/// build; infix parentheses may nest up to four times as deep. The corpora nest below 20;
/// 256 leaves room while keeping every recursive walk of a parsed formula far from the
/// stack's end.
pub const MAX_DEPTH: usize = 256;

/// Most tokens, parentheses aside, the parsers accept. It bounds the formula's size, and so the longest chain
/// that flattening `&`/`|` operands (as the evaluation does) can build.
pub const MAX_TOKENS: usize = 1024;

/// Why a formula could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    #[error("empty formula")]
    Empty,
    #[error("unexpected character {ch:?} at offset {offset}")]
    BadCharacter { offset: usize, ch: char },
    #[error("formula ends early: `{after}` needs {missing}")]
    UnexpectedEnd {
        after: String,
        missing: &'static str,
    },
    #[error("unexpected `{token}` at offset {offset}: expected {expected}")]
    Unexpected {
        token: String,
        offset: usize,
        expected: &'static str,
    },
    #[error("formula is complete before `{token}` at offset {offset}; the rest is left over")]
    Trailing { token: String, offset: usize },
    #[error(
        "atom {atom:?} at offset {offset} has an unbalanced parenthesis; the formula's own \
         parentheses must stand as separate tokens"
    )]
    UnbalancedAtom { offset: usize, atom: String },
    #[error("formula nests deeper than {limit} levels (at offset {offset})")]
    TooDeep { offset: usize, limit: usize },
    #[error("formula has {tokens} tokens besides parentheses; at most {limit} are accepted")]
    TooLong { tokens: usize, limit: usize },
    #[error("neither notation fits: as prefix, {prefix}; as infix, {infix}")]
    Neither {
        prefix: Box<ParseError>,
        infix: Box<ParseError>,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Unary {
    Not,
    Next,
    Finally,
    Globally,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Binary {
    And,
    Or,
    Implies,
    Iff,
    Until,
    WeakUntil,
    Release,
    StrongRelease,
}

impl Unary {
    fn of(word: &str) -> Option<Unary> {
        Some(match word {
            "!" | "~" => Unary::Not,
            "X" => Unary::Next,
            "F" => Unary::Finally,
            "G" => Unary::Globally,
            _ => return None,
        })
    }

    fn apply(self, a: Formula) -> Formula {
        let a = Box::new(a);
        match self {
            Unary::Not => Formula::Not(a),
            Unary::Next => Formula::Next(a),
            Unary::Finally => Formula::Finally(a),
            Unary::Globally => Formula::Globally(a),
        }
    }
}

impl Binary {
    /// Infix operators; `prefix` adds the corpus's letters `i` (implies) and `e` (iff).
    fn of(word: &str, prefix: bool) -> Option<Binary> {
        Some(match word {
            "&" | "&&" => Binary::And,
            "|" | "||" => Binary::Or,
            "->" | "=>" => Binary::Implies,
            "<->" | "<=>" => Binary::Iff,
            "U" => Binary::Until,
            "W" => Binary::WeakUntil,
            "R" => Binary::Release,
            "M" => Binary::StrongRelease,
            "i" if prefix => Binary::Implies,
            "e" if prefix => Binary::Iff,
            _ => return None,
        })
    }

    /// Binding strength in infix (Spot's order): temporal binaries bind tightest.
    fn precedence(self) -> u8 {
        match self {
            Binary::Iff => 1,
            Binary::Implies => 2,
            Binary::Or => 3,
            Binary::And => 4,
            Binary::Until | Binary::WeakUntil | Binary::Release | Binary::StrongRelease => 5,
        }
    }

    fn right_assoc(self) -> bool {
        !matches!(self, Binary::And | Binary::Or)
    }

    pub(super) fn apply(self, a: Formula, b: Formula) -> Formula {
        let (a, b) = (Box::new(a), Box::new(b));
        match self {
            Binary::And => Formula::And(a, b),
            Binary::Or => Formula::Or(a, b),
            Binary::Implies => Formula::Implies(a, b),
            Binary::Iff => Formula::Iff(a, b),
            Binary::Until => Formula::Until(a, b),
            Binary::WeakUntil => Formula::WeakUntil(a, b),
            Binary::Release => Formula::Release(a, b),
            Binary::StrongRelease => Formula::StrongRelease(a, b),
        }
    }
}

fn constant(word: &str) -> Option<Formula> {
    match word {
        "true" => Some(Formula::True),
        "false" => Some(Formula::False),
        _ => None,
    }
}

fn tokens(input: &str) -> Result<Vec<Token>, ParseError> {
    let toks = lex(input).map_err(|e| match e {
        LexError::BadCharacter { offset, ch } => ParseError::BadCharacter { offset, ch },
        LexError::Unbalanced { offset, atom } => ParseError::UnbalancedAtom { offset, atom },
    })?;
    if toks.is_empty() {
        return Err(ParseError::Empty);
    }
    // Parentheses are not counted: they add no node, and `Display` adds its own.
    let counted = toks
        .iter()
        .filter(|t| t.text != "(" && t.text != ")")
        .count();
    if counted > MAX_TOKENS {
        return Err(ParseError::TooLong {
            tokens: counted,
            limit: MAX_TOKENS,
        });
    }
    Ok(toks)
}

/// Infix recursion allowed per level of height: a binary operand in parentheses costs three
/// calls, so every formula of height [`MAX_DEPTH`] that `Display` prints reads back.
const INFIX_CALLS_PER_LEVEL: usize = 4;

/// Refuses to go deeper than `limit`; `depth` counts from 1 at the root.
fn check(depth: usize, limit: usize, toks: &[Token], pos: usize) -> Result<(), ParseError> {
    if depth > limit {
        return Err(ParseError::TooDeep {
            offset: toks.get(pos).or(toks.last()).map_or(0, |t| t.offset),
            limit: MAX_DEPTH,
        });
    }
    Ok(())
}

fn is_operator(word: &str, prefix: bool) -> bool {
    Unary::of(word).is_some() || Binary::of(word, prefix).is_some() || word == "(" || word == ")"
}

/// Reads prefix (Polish) notation: `F & a F b`, `& G ! a F b`, `G i a X b`.
pub fn parse_prefix(input: &str) -> Result<Formula, ParseError> {
    let toks = tokens(input)?;
    let mut pos = 0;
    let f = prefix_expr(&toks, &mut pos, None, 1)?;
    match toks.get(pos) {
        None => Ok(f),
        Some(t) => Err(ParseError::Trailing {
            token: t.text.clone(),
            offset: t.offset,
        }),
    }
}

/// One operand; in prefix notation the formula's height is the recursion depth, so the depth
/// check bounds both.
fn prefix_expr(
    toks: &[Token],
    pos: &mut usize,
    parent: Option<&str>,
    depth: usize,
) -> Result<Formula, ParseError> {
    check(depth, MAX_DEPTH, toks, *pos)?;
    let Some(tok) = toks.get(*pos) else {
        return Err(ParseError::UnexpectedEnd {
            after: parent.unwrap_or("").to_string(),
            missing: "an operand",
        });
    };
    *pos += 1;
    let word = tok.text.as_str();
    if let Some(op) = Unary::of(word) {
        return Ok(op.apply(prefix_expr(toks, pos, Some(word), depth + 1)?));
    }
    if let Some(op) = Binary::of(word, true) {
        let a = prefix_expr(toks, pos, Some(word), depth + 1)?;
        let b = prefix_expr(toks, pos, Some(word), depth + 1)?;
        return Ok(op.apply(a, b));
    }
    if word == "(" || word == ")" {
        return Err(ParseError::Unexpected {
            token: word.to_string(),
            offset: tok.offset,
            expected: "an operator or atom (prefix notation has no parentheses)",
        });
    }
    Ok(constant(word).unwrap_or_else(|| Formula::Atom(word.to_string())))
}

/// Reads infix notation with Spot's precedence: unary > `U W R M` > `&` > `|` > `->` > `<->`.
pub fn parse_infix(input: &str) -> Result<Formula, ParseError> {
    let toks = tokens(input)?;
    let mut pos = 0;
    let (f, _) = infix_expr(&toks, &mut pos, 0, 1)?;
    match toks.get(pos) {
        None => Ok(f),
        Some(t) => Err(ParseError::Trailing {
            token: t.text.clone(),
            offset: t.offset,
        }),
    }
}

/// A parsed operand and its height (1 for an atom).
type Sized = (Formula, usize);

/// Precedence climbing: parses operators binding at least as tightly as `min_prec`. `depth`
/// bounds the recursion; the height check bounds left-nested chains (`a & b & c ...`),
/// which the loop builds without recursing.
fn infix_expr(
    toks: &[Token],
    pos: &mut usize,
    min_prec: u8,
    depth: usize,
) -> Result<Sized, ParseError> {
    check(depth, MAX_DEPTH * INFIX_CALLS_PER_LEVEL, toks, *pos)?;
    let (mut lhs, mut height) = infix_unary(toks, pos, depth + 1)?;
    while let Some(tok) = toks.get(*pos) {
        let Some(op) = Binary::of(&tok.text, false) else {
            if tok.text == ")" {
                break;
            }
            return Err(ParseError::Unexpected {
                token: tok.text.clone(),
                offset: tok.offset,
                expected: "a binary operator or `)`",
            });
        };
        let prec = op.precedence();
        if prec < min_prec {
            break;
        }
        *pos += 1;
        let next_min = if op.right_assoc() { prec } else { prec + 1 };
        let (rhs, rhs_height) = infix_expr(toks, pos, next_min, depth + 1)?;
        height = height.max(rhs_height) + 1;
        check(height, MAX_DEPTH, toks, *pos)?;
        lhs = op.apply(lhs, rhs);
    }
    Ok((lhs, height))
}

fn infix_unary(toks: &[Token], pos: &mut usize, depth: usize) -> Result<Sized, ParseError> {
    check(depth, MAX_DEPTH * INFIX_CALLS_PER_LEVEL, toks, *pos)?;
    let Some(tok) = toks.get(*pos) else {
        let after = pos
            .checked_sub(1)
            .and_then(|p| toks.get(p))
            .map_or(String::new(), |t| t.text.clone());
        return Err(ParseError::UnexpectedEnd {
            after,
            missing: "an operand",
        });
    };
    *pos += 1;
    let word = tok.text.as_str();
    if let Some(op) = Unary::of(word) {
        let (a, height) = infix_unary(toks, pos, depth + 1)?;
        check(height + 1, MAX_DEPTH, toks, *pos)?;
        return Ok((op.apply(a), height + 1));
    }
    if word == "(" {
        let inner = infix_expr(toks, pos, 0, depth + 1)?;
        return match toks.get(*pos) {
            Some(t) if t.text == ")" => {
                *pos += 1;
                Ok(inner)
            }
            Some(t) => Err(ParseError::Unexpected {
                token: t.text.clone(),
                offset: t.offset,
                expected: "`)`",
            }),
            None => Err(ParseError::UnexpectedEnd {
                after: "(".to_string(),
                missing: "a closing `)`",
            }),
        };
    }
    if is_operator(word, false) {
        return Err(ParseError::Unexpected {
            token: word.to_string(),
            offset: tok.offset,
            expected: "an atom, `(` or a unary operator",
        });
    }
    Ok((
        constant(word).unwrap_or_else(|| Formula::Atom(word.to_string())),
        1,
    ))
}

/// Reads either notation: prefix first (the corpus's), then infix. Formulas valid in both
/// (`F a`, `G ! a`) mean the same in both.
pub fn parse(input: &str) -> Result<Formula, ParseError> {
    match parse_prefix(input) {
        Ok(f) => Ok(f),
        Err(prefix) => parse_infix(input).map_err(|infix| match (&prefix, &infix) {
            // Errors of the text itself, the same whichever notation reads it.
            (
                ParseError::Empty
                | ParseError::BadCharacter { .. }
                | ParseError::UnbalancedAtom { .. }
                | ParseError::TooLong { .. },
                _,
            )
            | (ParseError::TooDeep { .. }, ParseError::TooDeep { .. }) => prefix,
            _ => ParseError::Neither {
                prefix: Box::new(prefix),
                infix: Box::new(infix),
            },
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Formula::*;

    fn a(s: &str) -> Box<Formula> {
        Box::new(Formula::atom(s))
    }

    #[test]
    fn infix_task_shapes() {
        assert_eq!(
            parse_infix("F ( a & F ( b ) )").unwrap(),
            Finally(Box::new(And(a("a"), Box::new(Finally(a("b"))))))
        );
        assert_eq!(
            parse_infix("F ( a & ~ b )").unwrap(),
            Finally(Box::new(And(a("a"), Box::new(Not(a("b"))))))
        );
    }

    #[test]
    fn prefix_corpus_shapes() {
        assert_eq!(
            parse_prefix("F & a F b").unwrap(),
            parse_infix("F (a & F b)").unwrap()
        );
        assert_eq!(
            parse_prefix("& G F a G F b").unwrap(),
            parse_infix("G F a & G F b").unwrap()
        );
        assert_eq!(
            parse_prefix("G i a X G ! b").unwrap(),
            parse_infix("G (a -> X G !b)").unwrap()
        );
        assert_eq!(
            parse_prefix("U ! a b").unwrap(),
            parse_infix("!a U b").unwrap()
        );
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(
            parse_infix("a | b & c U d").unwrap(),
            Or(
                a("a"),
                Box::new(And(a("b"), Box::new(Until(a("c"), a("d")))))
            )
        );
        assert_eq!(
            parse_infix("a -> b -> c").unwrap(),
            Implies(a("a"), Box::new(Implies(a("b"), a("c"))))
        );
        assert_eq!(
            parse_infix("a & b & c").unwrap(),
            And(Box::new(And(a("a"), a("b"))), a("c"))
        );
    }

    #[test]
    fn every_corpus_pattern_parses() {
        // A sample of each pattern family in the lifted corpus (prefix notation).
        for s in [
            "& F a & F b F c",
            "F & a F & b F c",
            "& U ! b a & U ! c b F c",
            "& & U ! b a F b U ! a U a U ! a b",
            "& G ! a G ! b",
            "! F & a U a & ! a U ! a F a",
            "M & a F & ! a F a | ! a G | a G ! a",
            "G e a X b",
            "G i a F b",
            "U a b",
        ] {
            let f = parse_prefix(s).unwrap_or_else(|e| panic!("{s}: {e}"));
            assert_eq!(parse_prefix(&f.to_prefix()).unwrap(), f, "{s}");
            assert_eq!(parse_infix(&f.to_string()).unwrap(), f, "{s} -> {f}");
        }
    }

    #[test]
    fn errors_name_the_problem() {
        assert!(matches!(
            parse_prefix("F & a"),
            Err(ParseError::UnexpectedEnd { .. })
        ));
        assert!(
            matches!(parse_prefix("F a b"), Err(ParseError::Trailing { ref token, .. }) if token == "b")
        );
        assert!(matches!(
            parse_infix("F ( a & b"),
            Err(ParseError::UnexpectedEnd { .. })
        ));
        assert!(
            matches!(parse_infix("a b"), Err(ParseError::Unexpected { ref token, .. }) if token == "b")
        );
        assert!(matches!(parse(""), Err(ParseError::Empty)));
        assert!(matches!(parse("F ( a &"), Err(ParseError::Neither { .. })));
    }

    #[test]
    fn parse_picks_the_notation() {
        assert_eq!(
            parse("F & a F b").unwrap(),
            parse("F ( a & F ( b ) )").unwrap()
        );
        assert_eq!(
            parse("Empire_State_Building").unwrap(),
            Formula::atom("Empire_State_Building")
        );
    }
}
