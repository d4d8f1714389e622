//! Splits a formula into tokens shared by both notations. Operators are whole words (`F`,
//! `U`, `&`, `->`, ...) so that landmark names, which may contain `&`, `-` and `.`, stay
//! single atoms.

/// One lexical token, with its character offset for error messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Token {
    pub text: String,
    pub offset: usize,
}

fn is_atom_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | '\'' | '-' | '.' | '&' | '@')
}

/// Characters that are always a token of their own (or start a multi-character operator).
fn is_symbol_start(c: char) -> bool {
    matches!(c, '(' | ')' | '!' | '~' | '|' | '<' | '=' | '>')
}

/// Tokenise; the only failure is a character that belongs to no token.
pub(crate) fn lex(input: &str) -> Result<Vec<Token>, (usize, char)> {
    let chars: Vec<(usize, char)> = input.char_indices().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let (offset, c) = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let peek = |k: usize| chars.get(i + k).map(|&(_, c)| c);
        if is_symbol_start(c) || (c == '-' && peek(1) == Some('>')) {
            let text: &str = match (c, peek(1), peek(2)) {
                ('<', Some('-'), Some('>')) => "<->",
                ('<', Some('='), Some('>')) => "<=>",
                ('-', Some('>'), _) => "->",
                ('=', Some('>'), _) => "=>",
                ('|', Some('|'), _) => "||",
                ('(' | ')' | '!' | '~' | '|', _, _) => &input[offset..offset + c.len_utf8()],
                _ => return Err((offset, c)),
            };
            tokens.push(Token {
                text: text.to_string(),
                offset,
            });
            i += text.chars().count();
            continue;
        }
        if !is_atom_char(c) {
            return Err((offset, c));
        }
        let start = i;
        // A word stops before `->`, so `a->b` reads as `a -> b`.
        while i < chars.len()
            && is_atom_char(chars[i].1)
            && !(chars[i].1 == '-' && chars.get(i + 1).map(|p| p.1) == Some('>'))
        {
            i += 1;
        }
        let end = chars.get(i).map_or(input.len(), |&(o, _)| o);
        tokens.push(Token {
            text: input[chars[start].0..end].to_string(),
            offset,
        });
    }
    Ok(tokens)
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
    fn arrows_split_words() {
        assert_eq!(texts("a->b<->!c"), ["a", "->", "b", "<->", "!", "c"]);
    }

    #[test]
    fn stray_character_is_reported_with_offset() {
        assert_eq!(lex("F a $ b"), Err((4, '$')));
    }
}
