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

/// Metric dimensions of the grid. Defaults are PiDrone's figures.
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
    /// Floor-plan rectangles painted flat mid-grey, with no texture (a patch of floor the
    /// localiser cannot see features on). Empty in every shipped world.
    #[serde(default)]
    pub plain_floor: Vec<Rect>,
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

/// A box covers this share of its cell's side (centred), so a drone above it sees floor
/// around it. The twin's solids, the localiser's map of box tops and the synthetic views all
/// read it here.
pub const BOX_FOOTPRINT: f64 = 0.6;

impl World {
    /// The top of a box as a floor-plan rectangle `[x0, y0, x1, y1]` in metres (see
    /// [`BOX_FOOTPRINT`]).
    pub fn box_top_m(&self, b: &BoxSpec) -> [f64; 4] {
        let s = self.geometry.cell_side_m;
        let half = s * BOX_FOOTPRINT / 2.0;
        let (cx, cy) = ((b.cell.x as f64 + 0.5) * s, (b.cell.y as f64 + 0.5) * s);
        [cx - half, cy - half, cx + half, cy + half]
    }

    /// PiDrone's demonstration room (4 x 4 x 2), built in so it needs no file.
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
        let cells = [s.x, s.y, s.z]
            .iter()
            .try_fold(1i64, |n, &d| (d > 0).then(|| n * i64::from(d)))
            .filter(|&n| n <= MAX_CELLS);
        if cells.is_none() {
            return Err(format!(
                "size {}x{}x{} must be positive and at most {MAX_CELLS} cells",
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
            if !(v.is_finite() && v > 0.0 && v <= MAX_LENGTH_M) {
                return Err(format!(
                    "geometry.{name} = {v} must be a positive number of at most {MAX_LENGTH_M} m"
                ));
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
        self.check_rooms_are_disjoint()?;
        for r in &self.plain_floor {
            if !in_plan(r.min) || !in_plan(r.max) || r.min.x > r.max.x || r.min.y > r.max.y {
                return Err(format!(
                    "plain_floor rectangle ({},{})..({},{}) is empty or outside the {}x{} grid",
                    r.min.x, r.min.y, r.max.x, r.max.y, s.x, s.y
                ));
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

    /// Paints each column with its rectangle's room; the first column painted twice is the
    /// error. Stopping there bounds the work by the grid's columns, however many rectangles a
    /// file lists.
    fn check_rooms_are_disjoint(&self) -> Result<(), String> {
        let (sx, sy) = (self.size.x as usize, self.size.y as usize);
        let mut owner: Vec<Option<usize>> = vec![None; sx * sy];
        for (i, room) in self.rooms.iter().enumerate() {
            for r in &room.cells {
                for y in r.min.y..=r.max.y {
                    for x in r.min.x..=r.max.x {
                        let slot = &mut owner[y as usize * sx + x as usize];
                        match *slot {
                            None => *slot = Some(i),
                            Some(j) if j == i => {
                                return Err(format!(
                                    "cell ({x},{y}) is in two rectangles of room {:?}",
                                    room.colour
                                ))
                            }
                            Some(_) => return Err(format!("cell ({x},{y}) belongs to 2 rooms")),
                        }
                    }
                }
            }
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

    /// Whether a floor-plan column is painted plain (no texture).
    pub fn is_plain_floor(&self, c: Column) -> bool {
        self.plain_floor.iter().any(|r| r.contains(c))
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
    if colour_rgb(word).is_none() {
        let known: Vec<&str> = PALETTE.iter().map(|c| c.word).collect();
        return Err(format!(
            "colour {word:?} is not in the palette ({}): the twin could not paint it or tell it \
             apart in a photo",
            known.join(", ")
        ));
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

/// The most cells a world may have: value iteration sweeps every (cell, photo) state.
pub const MAX_CELLS: i64 = 1_000_000;
/// The longest length a world's geometry may give (a cell side, a layer height...).
pub const MAX_LENGTH_M: f64 = 100.0;

/// A colour a room or box may have: the word people call it by and its paint (linear RGB,
/// 0..1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaletteColour {
    pub word: &'static str,
    pub rgb: [f32; 3],
}

/// The one list of colours a world may use. The twin paints with these, the photo judge
/// tells boxes apart by their hues (so each is saturated, and its hue further from every
/// other's than the judge's tolerance), and the grounder knows each word.
pub const PALETTE: [PaletteColour; 7] = [
    PaletteColour {
        word: "red",
        rgb: [0.85, 0.08, 0.08],
    },
    PaletteColour {
        word: "green",
        rgb: [0.08, 0.7, 0.12],
    },
    PaletteColour {
        word: "blue",
        rgb: [0.08, 0.2, 0.9],
    },
    PaletteColour {
        word: "yellow",
        rgb: [0.9, 0.9, 0.05],
    },
    PaletteColour {
        word: "purple",
        rgb: [0.55, 0.1, 0.75],
    },
    PaletteColour {
        word: "orange",
        rgb: [0.95, 0.3, 0.02],
    },
    PaletteColour {
        word: "cyan",
        rgb: [0.05, 0.6, 0.75],
    },
];

/// Colour words people use that no world may paint: a photo cannot tell white, black or grey
/// boxes from the grey floor, nor brown from orange, nor pink from red. A command naming one
/// is refused as being about something the world lacks, not mapped to a colour it has.
pub const UNPAINTABLE_COLOUR_WORDS: [&str; 7] =
    ["white", "black", "grey", "gray", "brown", "pink", "violet"];

/// The paint of a palette colour (linear 0..1), `None` for any other word.
pub fn colour_rgb(word: &str) -> Option<[f32; 3]> {
    PALETTE.iter().find(|c| c.word == word).map(|c| c.rgb)
}

/// Whether a word names a colour, paintable or not: the language side refuses a command
/// naming one the world lacks rather than guessing.
pub fn is_colour_word(word: &str) -> bool {
    colour_rgb(word).is_some() || UNPAINTABLE_COLOUR_WORDS.contains(&word)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_room_matches_the_pidrone_layout() {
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
    fn a_size_whose_cell_count_overflows_i32_is_invalid_not_a_panic() {
        // 2000^3 overflows i32; the check must say so rather than wrap or panic.
        let text = DEMO_ROOM_RON.replacen(
            "size: (x: 4, y: 4, z: 2)",
            "size: (x: 2000, y: 2000, z: 2000)",
            1,
        );
        assert_ne!(text, DEMO_ROOM_RON);
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("at most 1000000 cells"), "{err}");
        let text = DEMO_ROOM_RON.replacen(
            "size: (x: 4, y: 4, z: 2)",
            "size: (x: -65536, y: 65536, z: -1)",
            1,
        );
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("must be positive"), "{err}");
    }

    #[test]
    fn absurd_geometry_is_invalid() {
        let text = DEMO_ROOM_RON.replacen("name:", "geometry: (cell_side_m: 1e300), name:", 1);
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("geometry.cell_side_m"), "{err}");
    }

    #[test]
    fn a_colour_outside_the_palette_is_invalid_by_name() {
        let text = DEMO_ROOM_RON.replacen("colour: \"blue\"", "colour: \"white\"", 1);
        assert_ne!(text, DEMO_ROOM_RON);
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("\"white\" is not in the palette"), "{err}");
    }

    #[test]
    fn every_palette_colour_is_a_colour_word_and_distinct() {
        for (i, c) in PALETTE.iter().enumerate() {
            assert!(is_colour_word(c.word));
            assert!(!UNPAINTABLE_COLOUR_WORDS.contains(&c.word), "{}", c.word);
            assert!(PALETTE[..i].iter().all(|d| d.word != c.word), "{}", c.word);
        }
    }

    #[test]
    fn overlapping_rooms_are_invalid() {
        let text = DEMO_ROOM_RON.replacen("max: (x: 3, y: 1)", "max: (x: 3, y: 2)", 1);
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("belongs to 2 rooms"), "{err}");
    }

    #[test]
    fn a_plain_floor_rectangle_outside_the_grid_is_invalid_by_name() {
        let text = DEMO_ROOM_RON.replacen(
            "floor_texture_seed: 7,",
            "floor_texture_seed: 7, plain_floor: [(min: (x: 1, y: 1), max: (x: 4, y: 1))],",
            1,
        );
        let err = World::from_ron_str(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("plain_floor rectangle (1,1)..(4,1)"), "{err}");
        let fine = DEMO_ROOM_RON.replacen(
            "floor_texture_seed: 7,",
            "floor_texture_seed: 7, plain_floor: [(min: (x: 1, y: 1), max: (x: 2, y: 1))],",
            1,
        );
        let world = World::from_ron_str(&fine, "x.ron").unwrap();
        assert!(world.is_plain_floor(Column { x: 2, y: 1 }));
        assert!(!world.is_plain_floor(Column { x: 3, y: 1 }));
    }
}
