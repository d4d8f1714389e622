//! Amounts in a command: digits ("3", "2.5"), number words to ninety-nine ("twelve",
//! "twenty five"), "a couple of", "a few", "half a", "one and a half", "twice", and the unit
//! after them (cells, metres, feet, seconds, minutes, degrees). Metres become cells with the
//! world's cell size along the axis of the move, so the same words fit any world.

use crate::indoor::world::CellGeometry;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Cells of the grid (cell, space, square, step, level...).
    Cells,
    Metres,
    Seconds,
    Degrees,
    /// "twice", "3 times": repetitions of a one-cell move.
    Times,
}

/// An amount and the words it was read from (`start..end` in the clause).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    pub value: f64,
    pub unit: Option<Unit>,
    pub start: usize,
    pub end: usize,
}

impl Quantity {
    /// The number of cells a move of this amount covers, along a vertical axis or not. A
    /// length is rounded to the nearest whole cell, and a positive length is at least one.
    pub fn cells(&self, geometry: &CellGeometry, vertical: bool) -> f64 {
        match self.unit {
            Some(Unit::Metres) => {
                let side = if vertical {
                    geometry.layer_height_m
                } else {
                    geometry.cell_side_m
                };
                let cells = (self.value / side).round();
                if cells < 1.0 && self.value > 0.0 {
                    1.0
                } else {
                    cells
                }
            }
            _ if self.value > 0.0 && self.value < 1.0 => 1.0,
            _ => self.value.round(),
        }
    }
}

const SMALL: [&str; 20] = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
];
const TENS: [&str; 8] = [
    "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety",
];

/// Every word this module reads, for the spelling corrector's vocabulary.
pub fn number_words() -> impl Iterator<Item = &'static str> {
    SMALL
        .into_iter()
        .chain(TENS)
        .chain(UNIT_WORDS.iter().map(|(w, _, _)| *w))
        .chain([
            "half", "couple", "pair", "few", "several", "twice", "thrice", "hundred",
        ])
}

/// Unit words, the unit they name and the factor to that unit.
const UNIT_WORDS: [(&str, Unit, f64); 41] = [
    ("cell", Unit::Cells, 1.0),
    ("cells", Unit::Cells, 1.0),
    ("space", Unit::Cells, 1.0),
    ("spaces", Unit::Cells, 1.0),
    ("square", Unit::Cells, 1.0),
    ("squares", Unit::Cells, 1.0),
    ("step", Unit::Cells, 1.0),
    ("steps", Unit::Cells, 1.0),
    ("tile", Unit::Cells, 1.0),
    ("tiles", Unit::Cells, 1.0),
    ("block", Unit::Cells, 1.0),
    ("blocks", Unit::Cells, 1.0),
    ("unit", Unit::Cells, 1.0),
    ("units", Unit::Cells, 1.0),
    ("grid", Unit::Cells, 1.0),
    ("grids", Unit::Cells, 1.0),
    ("spot", Unit::Cells, 1.0),
    ("spots", Unit::Cells, 1.0),
    ("level", Unit::Cells, 1.0),
    ("levels", Unit::Cells, 1.0),
    ("layer", Unit::Cells, 1.0),
    ("layers", Unit::Cells, 1.0),
    ("m", Unit::Metres, 1.0),
    ("metre", Unit::Metres, 1.0),
    ("metres", Unit::Metres, 1.0),
    ("meter", Unit::Metres, 1.0),
    ("meters", Unit::Metres, 1.0),
    ("cm", Unit::Metres, 0.01),
    ("centimetres", Unit::Metres, 0.01),
    ("centimeters", Unit::Metres, 0.01),
    ("feet", Unit::Metres, 0.3048),
    ("foot", Unit::Metres, 0.3048),
    ("ft", Unit::Metres, 0.3048),
    ("s", Unit::Seconds, 1.0),
    ("sec", Unit::Seconds, 1.0),
    ("secs", Unit::Seconds, 1.0),
    ("seconds", Unit::Seconds, 1.0),
    ("second", Unit::Seconds, 1.0),
    ("minutes", Unit::Seconds, 60.0),
    ("degrees", Unit::Degrees, 1.0),
    ("times", Unit::Times, 1.0),
];

/// More unit spellings, looked up after [`UNIT_WORDS`].
const MORE_UNITS: [(&str, Unit, f64); 6] = [
    ("minute", Unit::Seconds, 60.0),
    ("min", Unit::Seconds, 60.0),
    ("mins", Unit::Seconds, 60.0),
    ("degree", Unit::Degrees, 1.0),
    ("deg", Unit::Degrees, 1.0),
    ("time", Unit::Times, 1.0),
];

fn unit_of(word: &str) -> Option<(Unit, f64)> {
    UNIT_WORDS
        .iter()
        .chain(&MORE_UNITS)
        .find(|(w, _, _)| *w == word)
        .map(|(_, u, f)| (*u, *f))
}

/// A number word or digits at `i`: its value and how many words it took.
fn number_at(words: &[String], i: usize) -> Option<(f64, usize)> {
    let w = words.get(i)?.as_str();
    if w.bytes().next().is_some_and(|b| b.is_ascii_digit()) {
        return w
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(|v| (v, 1));
    }
    if let Some(n) = SMALL.iter().position(|s| *s == w) {
        return Some((n as f64, 1));
    }
    let tens = TENS.iter().position(|t| *t == w)?;
    let tens = (tens as f64 + 2.0) * 10.0;
    match words
        .get(i + 1)
        .and_then(|u| SMALL[1..10].iter().position(|s| s == u))
    {
        Some(unit) => Some((tens + unit as f64 + 1.0, 2)),
        None => Some((tens, 1)),
    }
}

fn is(words: &[String], i: usize, w: &str) -> bool {
    words.get(i).is_some_and(|x| x == w)
}

/// The amount starting at `i`, without its unit: value and words taken.
fn amount_at(words: &[String], i: usize) -> Option<(f64, usize)> {
    let article = is(words, i, "a") || is(words, i, "an");
    if article && (is(words, i + 1, "couple") || is(words, i + 1, "pair")) {
        let of = usize::from(is(words, i + 2, "of"));
        return Some((2.0, 2 + of));
    }
    if (is(words, i, "couple") || is(words, i, "pair")) && is(words, i + 1, "of") {
        return Some((2.0, 2));
    }
    if article && is(words, i + 1, "few") {
        return Some((3.0, 2));
    }
    if is(words, i, "several") {
        return Some((3.0, 1));
    }
    if is(words, i, "half") {
        let a = usize::from(is(words, i + 1, "a") || is(words, i + 1, "an"));
        return Some((0.5, 1 + a));
    }
    if article && is(words, i + 1, "half") {
        return Some((0.5, 2));
    }
    if article && words.get(i + 1).is_some_and(|u| unit_of(u).is_some()) {
        return Some((1.0, 1));
    }
    let (mut value, mut taken) = number_at(words, i)?;
    // "one and a half metres"
    if is(words, i + taken, "and")
        && is(words, i + taken + 1, "a")
        && is(words, i + taken + 2, "half")
    {
        value += 0.5;
        taken += 3;
    } else if is(words, i + taken, "hundred") {
        value *= 100.0;
        taken += 1;
    }
    Some((value, taken))
}

/// Every amount in a clause, left to right.
pub fn find_quantities(words: &[String]) -> Vec<Quantity> {
    let mut found = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let w = words[i].as_str();
        let times = match w {
            "twice" => Some(2.0),
            "thrice" => Some(3.0),
            _ => None,
        };
        if let Some(value) = times {
            found.push(Quantity {
                value,
                unit: Some(Unit::Times),
                start: i,
                end: i + 1,
            });
            i += 1;
            continue;
        }
        let Some((value, taken)) = amount_at(words, i) else {
            i += 1;
            continue;
        };
        let mut end = i + taken;
        // "one of the boxes", "two of the rooms": a choice among things, not an amount.
        if is(words, end, "of") && number_at(words, i).is_some() {
            i = end + 1;
            continue;
        }
        // "3 more cells", "two extra squares"
        if is(words, end, "more") || is(words, end, "extra") {
            end += 1;
        }
        let (unit, value) = match words.get(end).and_then(|u| unit_of(u)) {
            Some((unit, factor)) => {
                end += 1;
                (Some(unit), value * factor)
            }
            None => (None, value),
        };
        found.push(Quantity {
            value,
            unit,
            start: i,
            end,
        });
        i = end;
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::tokenize;

    fn read(text: &str) -> Vec<(f64, Option<Unit>)> {
        find_quantities(&tokenize(text))
            .into_iter()
            .map(|q| (q.value, q.unit))
            .collect()
    }

    #[test]
    fn digits_words_and_phrases() {
        assert_eq!(read("fly forward 9"), [(9.0, None)]);
        assert_eq!(read("twelve cells"), [(12.0, Some(Unit::Cells))]);
        assert_eq!(read("twenty five squares"), [(25.0, Some(Unit::Cells))]);
        assert_eq!(read("a couple of cells"), [(2.0, Some(Unit::Cells))]);
        assert_eq!(read("a cell"), [(1.0, Some(Unit::Cells))]);
        assert_eq!(read("half a metre"), [(0.5, Some(Unit::Metres))]);
        assert_eq!(read("one and a half meters"), [(1.5, Some(Unit::Metres))]);
        assert_eq!(read("fly back twice"), [(2.0, Some(Unit::Times))]);
        assert_eq!(read("wait 3 s"), [(3.0, Some(Unit::Seconds))]);
        assert_eq!(read("two minutes"), [(120.0, Some(Unit::Seconds))]);
        assert_eq!(read("turn 45 degrees"), [(45.0, Some(Unit::Degrees))]);
        assert_eq!(read("go to the red room"), []);
        assert_eq!(read("photograph one of the boxes"), []);
        assert_eq!(read("go to either of the two rooms"), [(2.0, None)]);
        assert_eq!(read("a couple of cells"), [(2.0, Some(Unit::Cells))]);
    }

    #[test]
    fn metres_become_cells_with_the_world_geometry() {
        let g = CellGeometry::default();
        let q = |value| Quantity {
            value,
            unit: Some(Unit::Metres),
            start: 0,
            end: 1,
        };
        assert_eq!(q(0.5).cells(&g, false), 1.0);
        assert_eq!(q(1.0).cells(&g, false), 2.0);
        assert_eq!(q(0.9).cells(&g, true), 3.0);
        assert_eq!(q(0.1).cells(&g, false), 1.0);
        let wide = CellGeometry {
            cell_side_m: 1.0,
            ..g
        };
        assert_eq!(q(1.0).cells(&wide, false), 1.0);
    }
}
