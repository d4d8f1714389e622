//! Splits a formula into tokens shared by both notations.
//!
//! The contract is whitespace-separated tokens, as in the evaluation corpus: every token that
//! is not an operator or a lone parenthesis is an atom, and an atom may hold `( ) & ' .`
//! (`central_library_(main)`, `sushi&ramen`, `b.b._king's`). So that compact input still
//! reads, each whitespace-separated word is split further by these rules, in order:
//!
//! 1. leading `(`, `!` and `~` are tokens of their own, and so is an operator letter
//!    (`F G X U W R M`) directly followed by `(`: `F(a)` is `F ( a )`, `~(a` is `~ ( a`;
//! 2. trailing `)` that the rest of the word does not open are tokens of their own:
//!    `(central_library_(main))` is `( central_library_(main) )`;
//! 3. what is left, if it holds `| < = >` or `->`, is split at those operators and at every
//!    parenthesis (`a->b`, `G(a->X(b))`);
//! 4. otherwise it is one atom, and its parentheses must balance (`a_(b` is an error that
//!    says so, rather than a silent guess).
//!
//! Operators are whole words, so `&` inside a word is part of an atom (`Barnes_&_Noble`);
//! the operator `&` stands alone. An atom whose own name begins `F(` cannot be written
//! compactly; atoms in the corpus are lowercase, operators uppercase.

use std::fmt;

/// One lexical token, with its byte offset for error messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Token {
    pub text: String,
    pub offset: usize,
}

/// Why a formula could not be split into tokens.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum LexError {
    /// A character that belongs to no token.
    BadCharacter { offset: usize, ch: char },
    /// An atom whose parentheses do not balance.
    Unbalanced { offset: usize, atom: String },
}

impl fmt::Display for LexError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LexError::BadCharacter { offset, ch } => {
                write!(f, "unexpected character {ch:?} at offset {offset}")
            }
            LexError::Unbalanced { offset, atom } => write!(f, "{atom:?} at offset {offset}"),
        }
    }
}

/// Letters, digits and the punctuation place names hold: apostrophes typewriter and
/// typographic ("Pierce’s Park"), `& . - @ / + # , :` and balanced parentheses.
fn is_atom_char(c: char) -> bool {
    c.is_alphanumeric()
        || matches!(
            c,
            '_' | '\''
                | '\u{2019}'
                | '\u{2018}'
                | '-'
                | '.'
                | '&'
                | '@'
                | '('
                | ')'
                | '/'
                | '+'
                | '#'
                | ','
                | ':'
        )
}

/// Characters that always start an operator of their own (rule 3).
fn is_symbol_start(c: char) -> bool {
    matches!(c, '(' | ')' | '!' | '~' | '|' | '<' | '=' | '>')
}

/// Words that are operators in either notation (the prefix-only `i` and `e` are left to the
/// parser, which knows the notation).
fn is_operator_word(w: &str) -> bool {
    matches!(
        w,
        "F" | "G"
            | "X"
            | "U"
            | "W"
            | "R"
            | "M"
            | "!"
            | "~"
            | "&"
            | "&&"
            | "|"
            | "||"
            | "->"
            | "=>"
            | "<->"
            | "<=>"
            | "("
            | ")"
    )
}

/// Tokenise by the rules in the module documentation.
pub(crate) fn lex(input: &str) -> Result<Vec<Token>, LexError> {
    let mut tokens = Vec::new();
    let mut rest = input;
    let mut base = 0;
    while let Some(start) = rest.find(|c: char| !c.is_whitespace()) {
        let after = &rest[start..];
        let len = after.find(char::is_whitespace).unwrap_or(after.len());
        lex_word(&after[..len], base + start, &mut tokens)?;
        base += start + len;
        rest = &after[len..];
    }
    Ok(tokens)
}

fn push(tokens: &mut Vec<Token>, text: &str, offset: usize) {
    tokens.push(Token {
        text: text.to_string(),
        offset,
    });
}

/// One whitespace-separated word, starting at byte `offset` of the input.
fn lex_word(word: &str, offset: usize, tokens: &mut Vec<Token>) -> Result<(), LexError> {
    if is_operator_word(word) {
        push(tokens, word, offset);
        return Ok(());
    }
    // Rule 1: leading parentheses, negations and operator letters before `(`.
    let mut start = 0;
    loop {
        let rest = &word[start..];
        let mut chars = rest.chars();
        match (chars.next(), chars.next()) {
            (Some(c @ ('(' | '!' | '~')), _) => {
                push(tokens, &rest[..1], offset + start);
                start += c.len_utf8();
            }
            (Some(c @ ('F' | 'G' | 'X' | 'U' | 'W' | 'R' | 'M')), Some('(')) => {
                push(tokens, &rest[..1], offset + start);
                push(tokens, "(", offset + start + 1);
                start += c.len_utf8() + 1;
            }
            _ => break,
        }
    }
    // Rule 2: trailing `)` that the word does not open.
    let mut end = word.len();
    let mut closers = 0;
    // Opened minus closed in `word[start..end]`, kept as `end` moves (linear, not quadratic).
    let rest = &word[start..];
    let mut opens = rest.matches('(').count() as isize - rest.matches(')').count() as isize;
    while end > start && word[..end].ends_with(')') && opens < 0 {
        end -= 1;
        closers += 1;
        opens += 1;
    }
    let core = &word[start..end];
    if !core.is_empty() {
        if is_operator_word(core) {
            push(tokens, core, offset + start);
        } else if core.contains(['|', '<', '=', '>']) {
            // Rule 3: a compact form with binary operators.
            lex_compact(core, offset + start, tokens)?;
        } else {
            lex_atom(core, offset + start, tokens)?;
        }
    }
    for k in 0..closers {
        push(tokens, ")", offset + end + k);
    }
    Ok(())
}

/// Rule 4: one atom, whose parentheses must balance.
fn lex_atom(core: &str, offset: usize, tokens: &mut Vec<Token>) -> Result<(), LexError> {
    if let Some((i, ch)) = core.char_indices().find(|&(_, c)| !is_atom_char(c)) {
        return Err(LexError::BadCharacter {
            offset: offset + i,
            ch,
        });
    }
    let mut depth = 0i32;
    for c in core.chars() {
        depth += match c {
            '(' => 1,
            ')' => -1,
            _ => 0,
        };
        if depth < 0 {
            break;
        }
    }
    if depth != 0 {
        return Err(LexError::Unbalanced {
            offset,
            atom: core.to_string(),
        });
    }
    push(tokens, core, offset);
    Ok(())
}

/// Rule 3: splits at every symbol and arrow, as the character lexer always did.
fn lex_compact(word: &str, offset: usize, tokens: &mut Vec<Token>) -> Result<(), LexError> {
    let chars: Vec<(usize, char)> = word.char_indices().collect();
    let mut i = 0;
    while i < chars.len() {
        let (at, c) = chars[i];
        let peek = |k: usize| chars.get(i + k).map(|&(_, c)| c);
        if is_symbol_start(c) || (c == '-' && peek(1) == Some('>')) {
            let text: &str = match (c, peek(1), peek(2)) {
                ('<', Some('-'), Some('>')) => "<->",
                ('<', Some('='), Some('>')) => "<=>",
                ('-', Some('>'), _) => "->",
                ('=', Some('>'), _) => "=>",
                ('|', Some('|'), _) => "||",
                ('(' | ')' | '!' | '~' | '|', _, _) => &word[at..at + c.len_utf8()],
                _ => {
                    return Err(LexError::BadCharacter {
                        offset: offset + at,
                        ch: c,
                    })
                }
            };
            push(tokens, text, offset + at);
            i += text.chars().count();
            continue;
        }
        if !is_atom_char(c) {
            return Err(LexError::BadCharacter {
                offset: offset + at,
                ch: c,
            });
        }
        let first = i;
        // A word stops before `->` and before any parenthesis here.
        while i < chars.len()
            && is_atom_char(chars[i].1)
            && !matches!(chars[i].1, '(' | ')')
            && !(chars[i].1 == '-' && chars.get(i + 1).map(|p| p.1) == Some('>'))
        {
            i += 1;
        }
        let stop = chars.get(i).map_or(word.len(), |&(o, _)| o);
        push(tokens, &word[chars[first].0..stop], offset + chars[first].0);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(s: &str) -> Vec<String> {
        lex(s).unwrap().into_iter().map(|t| t.text).collect()
    }

    #[test]
    fn names_with_ampersands_and_dashes_stay_whole() {
        assert_eq!(
            texts("F ( Barnes_&_Noble & ~ St._Mary's-Hall )"),
            ["F", "(", "Barnes_&_Noble", "&", "~", "St._Mary's-Hall", ")"]
        );
    }

    #[test]
    fn corpus_atoms_hold_parentheses_ampersands_and_dots() {
        assert_eq!(
            texts("F ( central_library_(main) & ~ sushi&ramen ) & F b.b._king's"),
            [
                "F",
                "(",
                "central_library_(main)",
                "&",
                "~",
                "sushi&ramen",
                ")",
                "&",
                "F",
                "b.b._king's"
            ]
        );
    }

    #[test]
    fn compact_forms_still_split() {
        assert_eq!(texts("F(a)"), ["F", "(", "a", ")"]);
        assert_eq!(
            texts("F(central_library_(main))"),
            ["F", "(", "central_library_(main)", ")"]
        );
        assert_eq!(texts("(~a)"), ["(", "~", "a", ")"]);
        assert_eq!(
            texts("G(a->X(b))"),
            ["G", "(", "a", "->", "X", "(", "b", ")", ")"]
        );
    }

    #[test]
    fn arrows_split_words() {
        assert_eq!(texts("a->b<->!c"), ["a", "->", "b", "<->", "!", "c"]);
    }

    #[test]
    fn place_name_punctuation_stays_in_its_atom() {
        assert_eq!(
            texts("F ( pierce’s_park & ~ 7/11 )"),
            ["F", "(", "pierce’s_park", "&", "~", "7/11", ")"]
        );
    }

    #[test]
    fn stray_character_is_reported_with_offset() {
        assert_eq!(
            lex("F a $ b"),
            Err(LexError::BadCharacter { offset: 4, ch: '$' })
        );
    }

    #[test]
    fn an_atom_with_an_unclosed_parenthesis_is_an_error() {
        assert_eq!(
            lex("F ( central_library_(main & b )"),
            Err(LexError::Unbalanced {
                offset: 4,
                atom: "central_library_(main".into()
            })
        );
        assert!(matches!(lex("a)_b"), Err(LexError::Unbalanced { .. })));
    }
}
