//! The front end's own word splitting. Unlike the model's tokenizer it keeps what reading a
//! spoken command needs: decimal numbers ("2.5"), the degree sign, and clause boundaries
//! (commas, full stops, semicolons), which become the token [`BREAK`].

/// A clause boundary the writer marked with punctuation.
pub const BREAK: &str = ",";

pub fn split_words(text: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut current = String::new();
    let chars: Vec<char> = text.chars().flat_map(char::to_lowercase).collect();
    for (i, &ch) in chars.iter().enumerate() {
        let digit_before = current.chars().last().is_some_and(|c| c.is_ascii_digit());
        let digit_after = chars.get(i + 1).is_some_and(|c| c.is_ascii_digit());
        if ch.is_alphanumeric() {
            // "3cells", "1m": a number and its unit are two words.
            let is_digit = ch.is_ascii_digit();
            if let Some(last) = current.chars().last() {
                if last.is_ascii_digit() != is_digit && last != '.' {
                    flush(&mut current, &mut words);
                }
            }
            current.push(ch);
        } else if ch == '.' && digit_before && digit_after {
            current.push(ch);
        } else if ch == '\'' || ch == '\u{2019}' {
            // "don't" -> "dont", as the model's tokenizer reads it.
        } else {
            flush(&mut current, &mut words);
            match ch {
                ',' | ';' | '.' | '!' | '?' | ':' if words.last().is_some_and(|w| w != BREAK) => {
                    words.push(BREAK.to_string());
                }
                '\u{b0}' => words.push("degrees".to_string()),
                _ => {}
            }
        }
    }
    flush(&mut current, &mut words);
    while words.last().is_some_and(|w| w == BREAK) {
        words.pop();
    }
    words
}

fn flush(current: &mut String, words: &mut Vec<String>) {
    if !current.is_empty() {
        words.push(std::mem::take(current));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_decimals_degrees_and_boundaries() {
        assert_eq!(
            split_words("Fly UP 1.5m, then turn 90\u{b0}; don't stop."),
            ["fly", "up", "1.5", "m", ",", "then", "turn", "90", "degrees", ",", "dont", "stop"]
        );
        assert_eq!(
            split_words("twenty-five 3cells"),
            ["twenty", "five", "3", "cells"]
        );
        assert!(split_words(" ,,. ").is_empty());
    }
}
