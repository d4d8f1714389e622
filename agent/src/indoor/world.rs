//! The indoor world: a grid of cells grouped into coloured rooms joined by doors, with coloured
//! boxes on the floor and blocked cells. One world file feeds the planner, the twin's scene
//! builder and the scenario checks, so it is described once, here.

use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;

/// Integer coordinates of a cell: `x` to the right, `y` forward, `z` up (layers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Cell {
    pub x: i32,
    pub y: i32,
    pub z: i32,
}

impl Cell {
    pub const fn new(x: i32, y: i32, z: i32) -> Self {
        Self { x, y, z }
    }
    pub fn offset(self, d: (i32, i32, i32)) -> Self {
        Self::new(self.x + d.0, self.y + d.1, self.z + d.2)
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {}, {})", self.x, self.y, self.z)
    }
}

/// A floor-plan cell (column of cells through every layer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Column {
    pub x: i32,
    pub y: i32,
}

/// An inclusive rectangle of floor-plan cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    pub min: Column,
    pub max: Column,
}

impl Rect {
    pub fn contains(&self, c: Column) -> bool {
        (self.min.x..=self.max.x).contains(&c.x) && (self.min.y..=self.max.y).contains(&c.y)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSize {
    pub x: i32,
    pub y: i32,
    pub z: i32,
}

/// Metric dimensions of the grid. Defaults are the thesis's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellGeometry {
    /// Width (x) and depth (y) of a cell.
    #[serde(default = "default_cell_side")]
    pub cell_side_m: f64,
    /// Height of one flight layer.
    #[serde(default = "default_layer_height")]
    pub layer_height_m: f64,
    /// Altitude of the centre of layer 0: above the boxes, so the downward camera sees them.
    #[serde(default = "default_first_layer_altitude")]
    pub first_layer_altitude_m: f64,
    /// Height of a box standing on the floor.
    #[serde(default = "default_box_height")]
    pub box_height_m: f64,
}

fn default_cell_side() -> f64 {
    0.5
}
fn default_layer_height() -> f64 {
    0.3
}
fn default_first_layer_altitude() -> f64 {
    0.5
}
fn default_box_height() -> f64 {
    0.2
}

impl Default for CellGeometry {
    fn default() -> Self {
        Self {
            cell_side_m: default_cell_side(),
            layer_height_m: default_layer_height(),
            first_layer_altitude_m: default_first_layer_altitude(),
            box_height_m: default_box_height(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Room {
    /// The colour people call the room by ("red"): lowercase ASCII letters.
    pub colour: String,
    /// Floor-plan rectangles; a room spans every layer.
    pub cells: Vec<Rect>,
}

/// An opening between two horizontally adjacent columns of different rooms, full height.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Door {
    pub a: Column,
    pub b: Column,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub colour: String,
    /// The box stands on the floor of this column, below layer 0.
    pub cell: Column,
}

/// The world file. Walls stand between every two neighbouring columns of different rooms that
/// no door joins, and around the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    pub name: String,
    pub size: GridSize,
    #[serde(default)]
    pub geometry: CellGeometry,
    pub rooms: Vec<Room>,
    #[serde(default)]
    pub doors: Vec<Door>,
    #[serde(default)]
    pub boxes: Vec<BoxSpec>,
    /// Cells the drone may not enter (furniture, pillars).
    #[serde(default)]
    pub obstacles: Vec<Cell>,
    pub start: Cell,
    /// Seed of the procedural high-texture floor pattern the localiser tracks.
    #[serde(default)]
    pub floor_texture_seed: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    // The reason is part of the message and not a `source`, so chained printing (`{:#}`)
    // does not say it twice.
    #[error("cannot read world file {path}: {reason}")]
    Io {
        path: String,
        reason: std::io::Error,
    },
    #[error("world file {path} is malformed: {message}")]
    Parse { path: String, message: String },
    #[error("world file {path} is invalid: {problem}")]
    Invalid { path: String, problem: String },
    #[error("unknown built-in world {name:?}; built-ins are: {known}")]
    UnknownBuiltin { name: String, known: String },
}

/// Worlds shipped inside the binary, loadable by name.
pub const BUILTIN_WORLDS: [&str; 2] = ["indoor", "indoor-7x7x4"];

const DEMO_ROOM_RON: &str = include_str!("../../../scenarios/worlds/indoor.ron");
const LARGE_ROOM_RON: &str = include_str!("../../../scenarios/worlds/indoor-7x7x4.ron");

impl World {
    /// The thesis's demonstration room (4 x 4 x 2), built in so it needs no file.
    pub fn demo_room() -> Self {
        Self::from_ron_str(DEMO_ROOM_RON, "<built-in indoor>").expect("built-in world is valid")
    }

    /// A 7 x 7 x 4 room like the one the drone corpus was collected in.
    pub fn large_room() -> Self {
        Self::from_ron_str(LARGE_ROOM_RON, "<built-in indoor-7x7x4>")
            .expect("built-in world is valid")
    }

    pub fn builtin(name: &str) -> Result<Self, WorldError> {
        match name {
            "indoor" => Ok(Self::demo_room()),
            "indoor-7x7x4" => Ok(Self::large_room()),
            _ => Err(WorldError::UnknownBuiltin {
                name: name.to_string(),
                known: BUILTIN_WORLDS.join(", "),
            }),
        }
    }

    /// A built-in name or a path to a `.ron` world file.
    pub fn load(name_or_path: &str) -> Result<Self, WorldError> {
        let path = Path::new(name_or_path);
        // A bare word that is no file was meant as a built-in name: list those.
        let bare_word = path.extension().is_none() && path.components().count() == 1;
        if BUILTIN_WORLDS.contains(&name_or_path) || (bare_word && !path.exists()) {
            return Self::builtin(name_or_path);
        }
        Self::from_file(path)
    }

    pub fn from_file(path: &Path) -> Result<Self, WorldError> {
        let text = std::fs::read_to_string(path).map_err(|reason| WorldError::Io {
            path: path.display().to_string(),
            reason,
        })?;
        Self::from_ron_str(&text, &path.display().to_string())
    }

    pub fn from_ron_str(text: &str, origin: &str) -> Result<Self, WorldError> {
        let world: World = ron::from_str(text).map_err(|e| WorldError::Parse {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        world.validate().map_err(|problem| WorldError::Invalid {
            path: origin.to_string(),
            problem,
        })?;
        Ok(world)
    }

    fn validate(&self) -> Result<(), String> {
        let s = self.size;
        if s.x <= 0 || s.y <= 0 || s.z <= 0 || s.x * s.y * s.z > 1_000_000 {
            return Err(format!(
                "size {}x{}x{} must be positive and at most a million cells",
                s.x, s.y, s.z
            ));
        }
        let g = self.geometry;
        for (name, v) in [
            ("cell_side_m", g.cell_side_m),
            ("layer_height_m", g.layer_height_m),
            ("first_layer_altitude_m", g.first_layer_altitude_m),
            ("box_height_m", g.box_height_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("geometry.{name} = {v} must be a positive number"));
            }
        }
        let in_plan = |c: Column| c.x >= 0 && c.y >= 0 && c.x < s.x && c.y < s.y;
        let mut colours = BTreeSet::new();
        for room in &self.rooms {
            check_colour_word(&room.colour)?;
            if !colours.insert(room.colour.as_str()) {
                return Err(format!("two rooms are both called {:?}", room.colour));
            }
            if room.cells.is_empty() {
                return Err(format!("room {:?} has no cells", room.colour));
            }
            for r in &room.cells {
                if !in_plan(r.min) || !in_plan(r.max) || r.min.x > r.max.x || r.min.y > r.max.y {
                    return Err(format!(
                        "room {:?} rectangle ({},{})..({},{}) is empty or outside the {}x{} grid",
                        room.colour, r.min.x, r.min.y, r.max.x, r.max.y, s.x, s.y
                    ));
                }
            }
        }
        for x in 0..s.x {
            for y in 0..s.y {
                let c = Column { x, y };
                let n = self
                    .rooms
                    .iter()
                    .filter(|r| r.cells.iter().any(|q| q.contains(c)))
                    .count();
                if n > 1 {
                    return Err(format!("cell ({x},{y}) belongs to {n} rooms"));
                }
            }
        }
        for d in &self.doors {
            if !in_plan(d.a) || !in_plan(d.b) || (d.a.x - d.b.x).abs() + (d.a.y - d.b.y).abs() != 1
            {
                return Err(format!(
                    "door ({},{})-({},{}) must join two neighbouring cells inside the grid",
                    d.a.x, d.a.y, d.b.x, d.b.y
                ));
            }
        }
        let mut box_colours = BTreeSet::new();
        for b in &self.boxes {
            check_colour_word(&b.colour)?;
            if !box_colours.insert(b.colour.as_str()) {
                return Err(format!("two boxes are both {:?}", b.colour));
            }
            if !in_plan(b.cell) {
                return Err(format!(
                    "box {:?} at ({},{}) is outside the grid",
                    b.colour, b.cell.x, b.cell.y
                ));
            }
        }
        for o in &self.obstacles {
            if !self.in_bounds(*o) {
                return Err(format!("obstacle {o} is outside the grid"));
            }
        }
        if !self.in_bounds(self.start) || self.obstacles.contains(&self.start) {
            return Err(format!(
                "start {} is outside the grid or blocked",
                self.start
            ));
        }
        Ok(())
    }

    pub fn in_bounds(&self, c: Cell) -> bool {
        c.x >= 0
            && c.y >= 0
            && c.z >= 0
            && c.x < self.size.x
            && c.y < self.size.y
            && c.z < self.size.z
    }

    pub fn is_free(&self, c: Cell) -> bool {
        self.in_bounds(c) && !self.obstacles.contains(&c)
    }

    /// Index of the room a floor-plan column belongs to.
    pub fn room_of(&self, c: Column) -> Option<usize> {
        self.rooms
            .iter()
            .position(|r| r.cells.iter().any(|q| q.contains(c)))
    }

    pub fn room_index(&self, colour: &str) -> Option<usize> {
        self.rooms.iter().position(|r| r.colour == colour)
    }

    pub fn box_index(&self, colour: &str) -> Option<usize> {
        self.boxes.iter().position(|b| b.colour == colour)
    }

    pub fn box_below(&self, c: Cell) -> Option<usize> {
        self.boxes
            .iter()
            .position(|b| b.cell.x == c.x && b.cell.y == c.y)
    }

    fn door_between(&self, a: Column, b: Column) -> bool {
        self.doors
            .iter()
            .any(|d| (d.a == a && d.b == b) || (d.a == b && d.b == a))
    }

    /// Whether a wall stands between two horizontally neighbouring columns.
    pub fn wall_between(&self, a: Column, b: Column) -> bool {
        self.room_of(a) != self.room_of(b) && !self.door_between(a, b)
    }

    /// The cell reached by one move, or why it is blocked.
    pub fn step(&self, from: Cell, d: (i32, i32, i32)) -> Result<Cell, Blocked> {
        let to = from.offset(d);
        if !self.in_bounds(to) {
            return Err(Blocked::OutsideGrid(to));
        }
        if self.obstacles.contains(&to) {
            return Err(Blocked::Obstacle(to));
        }
        if d.2 == 0
            && self.wall_between(
                Column {
                    x: from.x,
                    y: from.y,
                },
                Column { x: to.x, y: to.y },
            )
        {
            return Err(Blocked::Wall { from, to });
        }
        Ok(to)
    }

    /// Centre of a cell in the room frame (metres; origin at the grid's floor corner).
    pub fn cell_centre_m(&self, c: Cell) -> [f64; 3] {
        let g = self.geometry;
        [
            (c.x as f64 + 0.5) * g.cell_side_m,
            (c.y as f64 + 0.5) * g.cell_side_m,
            g.first_layer_altitude_m + c.z as f64 * g.layer_height_m,
        ]
    }

    /// The cell whose volume holds a point, if any.
    pub fn cell_at_m(&self, p: [f64; 3]) -> Option<Cell> {
        let g = self.geometry;
        let c = Cell::new(
            (p[0] / g.cell_side_m).floor() as i32,
            (p[1] / g.cell_side_m).floor() as i32,
            ((p[2] - g.first_layer_altitude_m) / g.layer_height_m + 0.5).floor() as i32,
        );
        self.in_bounds(c).then_some(c)
    }

    /// Every cell in a fixed order (x fastest, then y, then z).
    pub fn cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.size.z).flat_map(move |z| {
            (0..self.size.y).flat_map(move |y| (0..self.size.x).map(move |x| Cell::new(x, y, z)))
        })
    }

    /// Colour words the world knows, for spotting commands about things it lacks.
    pub fn colour_words(&self) -> BTreeSet<&str> {
        self.rooms
            .iter()
            .map(|r| r.colour.as_str())
            .chain(self.boxes.iter().map(|b| b.colour.as_str()))
            .collect()
    }
}

fn check_colour_word(word: &str) -> Result<(), String> {
    if word.is_empty() || !word.bytes().all(|b| b.is_ascii_lowercase()) {
        return Err(format!("colour {word:?} must be a lowercase word"));
    }
    Ok(())
}

/// Why a single move did not happen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Blocked {
    #[error("cell {0} is outside the grid")]
    OutsideGrid(Cell),
    #[error("cell {0} is blocked by an obstacle")]
    Obstacle(Cell),
    #[error("a wall stands between {from} and {to}")]
    Wall { from: Cell, to: Cell },
}

/// Named RGB for colour words, used by the renderer and photo checks (linear 0..1).
pub fn colour_rgb(word: &str) -> Option<[f32; 3]> {
    Some(match word {
        "red" => [0.85, 0.08, 0.08],
        "green" => [0.08, 0.7, 0.12],
        "blue" => [0.08, 0.2, 0.9],
        "yellow" => [0.9, 0.85, 0.1],
        "purple" => [0.55, 0.1, 0.75],
        "orange" => [0.95, 0.5, 0.05],
        "white" => [0.95, 0.95, 0.95],
        "black" => [0.05, 0.05, 0.05],
        "pink" => [0.95, 0.5, 0.7],
        _ => return None,
    })
}

/// Colour words people may use for rooms and boxes; a command naming one the world lacks is
/// refused rather than guessed.
pub const KNOWN_COLOUR_WORDS: [&str; 14] = [
    "red", "green", "blue", "yellow", "purple", "orange", "white", "black", "pink", "brown",
    "grey", "gray", "violet", "cyan",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_room_matches_the_thesis_layout() {
        let w = World::demo_room();
        assert_eq!((w.size.x, w.size.y, w.size.z), (4, 4, 2));
        let red = w.room_index("red").unwrap();
        assert_eq!(w.room_of(Column { x: 0, y: 0 }), Some(red));
        // Red joins green and blue through doors; green and blue do not touch through a door.
        assert!(!w.wall_between(Column { x: 1, y: 1 }, Column { x: 1, y: 2 }));
        assert!(!w.wall_between(Column { x: 3, y: 1 }, Column { x: 3, y: 2 }));
        assert!(w.wall_between(Column { x: 0, y: 1 }, Column { x: 0, y: 2 }));
        assert!(w.wall_between(Column { x: 1, y: 2 }, Column { x: 2, y: 2 }));
    }

    #[test]
    fn cell_centres_round_trip() {
        let w = World::large_room();
        for c in w.cells() {
            assert_eq!(w.cell_at_m(w.cell_centre_m(c)), Some(c));
        }
    }

    #[test]
    fn moves_into_walls_are_blocked_with_a_reason() {
        let w = World::demo_room();
        let from = Cell::new(0, 1, 0);
        assert!(matches!(w.step(from, (0, 1, 0)), Err(Blocked::Wall { .. })));
        assert!(matches!(
            w.step(Cell::new(0, 0, 0), (-1, 0, 0)),
            Err(Blocked::OutsideGrid(_))
        ));
        assert_eq!(
            w.step(Cell::new(1, 1, 0), (0, 1, 0)),
            Ok(Cell::new(1, 2, 0))
        );
    }

    #[test]
    fn unknown_field_is_rejected_by_name() {
        let text = DEMO_ROOM_RON.replacen("name:", "colour_scheme: 1, name:", 1);
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("colour_scheme"), "{err}");
    }

    #[test]
    fn overlapping_rooms_are_invalid() {
        let text = DEMO_ROOM_RON.replacen("max: (x: 3, y: 1)", "max: (x: 3, y: 2)", 1);
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("belongs to 2 rooms"), "{err}");
    }
}
