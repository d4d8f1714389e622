//! A cell written as text, `x,y,z` (the `--start` flag of both binaries).

use super::world::Cell;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cell {text:?} must be three integers `x,y,z`")]
pub struct CellParseError {
    pub text: String,
}

impl std::str::FromStr for Cell {
    type Err = CellParseError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || CellParseError {
            text: text.to_string(),
        };
        let parts: Vec<i32> = text
            .split(',')
            .map(|p| p.trim().parse::<i32>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        match parts[..] {
            [x, y, z] => Ok(Cell::new(x, y, z)),
            _ => Err(bad()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_parse_with_spaces_and_refuse_other_shapes() {
        assert_eq!("1, 2,0".parse::<Cell>(), Ok(Cell::new(1, 2, 0)));
        assert_eq!("-1,0,3".parse::<Cell>(), Ok(Cell::new(-1, 0, 3)));
        for bad in ["1,2", "1,2,3,4", "a,b,c", "", "1,,2"] {
            let err = bad.parse::<Cell>().unwrap_err();
            assert_eq!(
                err.to_string(),
                format!("cell {bad:?} must be three integers `x,y,z`")
            );
        }
    }
}
