//! Writing formulas back out: infix through `Display` (every binary operand that is itself
//! binary gets parentheses, so the text never depends on precedence rules) and prefix
//! through [`Formula::to_prefix`].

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
        let mut out = Vec::new();
        self.push_prefix(&mut out);
        out.join(" ")
    }

    fn push_prefix<'a>(&'a self, out: &mut Vec<&'a str>) {
        match self.shape() {
            Shape::Leaf(s) => out.push(s),
            Shape::Unary(_, p, a) => {
                out.push(p);
                a.push_prefix(out);
            }
            Shape::Binary(_, p, a, b) => {
                out.push(p);
                a.push_prefix(out);
                b.push_prefix(out);
            }
        }
    }

    fn fmt_operand(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.shape() {
            Shape::Binary(..) => write!(f, "({self})"),
            _ => write!(f, "{self}"),
        }
    }
}

impl fmt::Display for Formula {
    /// Infix, e.g. `F (a & F b)`; [`super::parse_infix`] reads it back to the same formula.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.shape() {
            Shape::Leaf(s) => f.write_str(s),
            Shape::Unary(op, _, a) => {
                write!(f, "{op} ")?;
                a.fmt_operand(f)
            }
            Shape::Binary(op, _, a, b) => {
                a.fmt_operand(f)?;
                write!(f, " {op} ")?;
                b.fmt_operand(f)
            }
        }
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
