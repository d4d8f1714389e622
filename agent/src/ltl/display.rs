//! Writing formulas back out: infix through `Display` (every binary operand that is itself
//! binary gets parentheses, so the text never depends on precedence rules) and prefix
//! through [`Formula::to_prefix`]. Both walk the tree with a heap stack, so a formula of any
//! depth prints.

use super::Formula;
use std::fmt;

enum Shape<'a> {
    Leaf(&'a str),
    Unary(&'static str, &'static str, &'a Formula),
    Binary(&'static str, &'static str, &'a Formula, &'a Formula),
}

impl Formula {
    /// (infix symbol, prefix symbol) and operands.
    fn shape(&self) -> Shape<'_> {
        use Formula::*;
        match self {
            True => Shape::Leaf("true"),
            False => Shape::Leaf("false"),
            Atom(a) => Shape::Leaf(a),
            Not(a) => Shape::Unary("~", "!", a),
            Next(a) => Shape::Unary("X", "X", a),
            Finally(a) => Shape::Unary("F", "F", a),
            Globally(a) => Shape::Unary("G", "G", a),
            And(a, b) => Shape::Binary("&", "&", a, b),
            Or(a, b) => Shape::Binary("|", "|", a, b),
            Implies(a, b) => Shape::Binary("->", "i", a, b),
            Iff(a, b) => Shape::Binary("<->", "e", a, b),
            Until(a, b) => Shape::Binary("U", "U", a, b),
            WeakUntil(a, b) => Shape::Binary("W", "W", a, b),
            Release(a, b) => Shape::Binary("R", "R", a, b),
            StrongRelease(a, b) => Shape::Binary("M", "M", a, b),
        }
    }

    /// Prefix (Polish) notation as in the lifted corpus: `F & a F b`.
    pub fn to_prefix(&self) -> String {
        let mut out: Vec<&str> = Vec::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f.shape() {
                Shape::Leaf(s) => out.push(s),
                Shape::Unary(_, p, a) => {
                    out.push(p);
                    stack.push(a);
                }
                Shape::Binary(_, p, a, b) => {
                    out.push(p);
                    stack.push(b);
                    stack.push(a);
                }
            }
        }
        out.join(" ")
    }
}

/// One piece of infix output still to write.
enum Piece<'a> {
    Text(&'static str),
    /// A formula; `operand` when it is a binary operator's operand (parenthesised if binary).
    Node(&'a Formula, bool),
}

impl fmt::Display for Formula {
    /// Infix, e.g. `F (a & F b)`; [`super::parse_infix`] reads it back to the same formula.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut stack = vec![Piece::Node(self, false)];
        while let Some(piece) = stack.pop() {
            let (node, operand) = match piece {
                Piece::Text(t) => {
                    f.write_str(t)?;
                    continue;
                }
                Piece::Node(node, operand) => (node, operand),
            };
            match node.shape() {
                Shape::Leaf(s) => f.write_str(s)?,
                Shape::Unary(op, _, a) => {
                    f.write_str(op)?;
                    f.write_str(" ")?;
                    stack.push(Piece::Node(a, true));
                }
                Shape::Binary(op, _, a, b) => {
                    if operand {
                        f.write_str("(")?;
                        stack.push(Piece::Text(")"));
                    }
                    stack.push(Piece::Node(b, true));
                    stack.push(Piece::Text(" "));
                    stack.push(Piece::Text(op));
                    stack.push(Piece::Text(" "));
                    stack.push(Piece::Node(a, true));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::ltl::{parse_infix, parse_prefix};

    #[test]
    fn infix_and_prefix_text() {
        let f = parse_prefix("F & a F b").unwrap();
        assert_eq!(f.to_string(), "F (a & F b)");
        assert_eq!(f.to_prefix(), "F & a F b");
        let g = parse_infix("(a -> b) U ~c").unwrap();
        assert_eq!(g.to_string(), "(a -> b) U ~ c");
        assert_eq!(g.to_prefix(), "U i a b ! c");
    }
}
