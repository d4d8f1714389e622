//! `map.png` of an indoor flight, seen from above: the rooms in their colours, walls and
//! obstacles, the boxes, the planned path (dashed) and the path flown (from ground truth),
//! where photos were taken, start and end, a legend and a scale bar.

use crate::indoor::world::{colour_rgb, Cell, Column, World};
use crate::picture::canvas::{tint, Canvas, Rgb};

pub const FLOWN: Rgb = [230, 0, 230];
pub const PLANNED: Rgb = [40, 40, 40];
pub const PHOTO: Rgb = [255, 170, 0];
pub const ESTIMATED: Rgb = [0, 150, 255];
const WALL: Rgb = [20, 20, 20];
const GRID: Rgb = [200, 200, 200];
const INK: Rgb = [0, 0, 0];
const WHITE: Rgb = [255, 255, 255];

/// What one indoor flight shows.
#[derive(Debug, Clone, Copy)]
pub struct IndoorFlightView<'a> {
    pub world: &'a World,
    /// The planned cells, from the start cell.
    pub planned: &'a [Cell],
    /// Positions flown, room metres (the twin's ground truth).
    pub flown_m: &'a [[f64; 3]],
    /// Where the localiser believed the drone was, room metres (empty: not drawn).
    pub estimated_m: &'a [[f64; 3]],
    /// Where each photo was taken, room metres.
    pub photos_m: &'a [[f64; 3]],
    pub command: &'a str,
    /// The result line, printed under the command.
    pub result: &'a str,
}

/// Where the room's floor plan sits on the canvas.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    pub left: f64,
    pub top: f64,
    pub px_per_m: f64,
    /// Floor-plan height, metres (y grows upwards in the room, downwards on the canvas).
    pub height_m: f64,
}

impl Layout {
    pub fn new(world: &World) -> Self {
        let cells = world.size.x.max(world.size.y).max(1) as f64;
        let px_per_cell = (640.0 / cells).clamp(24.0, 96.0);
        Self {
            left: 30.0,
            top: 60.0,
            px_per_m: px_per_cell / world.geometry.cell_side_m,
            height_m: world.size.y as f64 * world.geometry.cell_side_m,
        }
    }

    /// Canvas pixel of a room position (x right, y forward).
    pub fn px(&self, p: [f64; 3]) -> [f64; 2] {
        [
            self.left + p[0] * self.px_per_m,
            self.top + (self.height_m - p[1]) * self.px_per_m,
        ]
    }
}

const LEGEND_W: f64 = 250.0;

pub fn draw(v: &IndoorFlightView<'_>) -> Canvas {
    let w = v.world;
    let layout = Layout::new(w);
    let side = w.geometry.cell_side_m;
    let map_w = w.size.x as f64 * side * layout.px_per_m;
    let map_h = w.size.y as f64 * side * layout.px_per_m;
    let width = (layout.left + map_w + 30.0 + LEGEND_W) as u32;
    let height = (layout.top + map_h + 60.0).max(layout.top + 300.0) as u32;
    let mut c = Canvas::new(width, height, WHITE);
    let corner = |col: Column| layout.px([col.x as f64 * side, (col.y + 1) as f64 * side, 0.0]);
    let centre = |col: Column| {
        layout.px([
            (col.x as f64 + 0.5) * side,
            (col.y as f64 + 0.5) * side,
            0.0,
        ])
    };
    let cell_px = side * layout.px_per_m;
    for x in 0..w.size.x {
        for y in 0..w.size.y {
            let col = Column { x, y };
            let fill = w
                .room_of(col)
                .map_or([235; 3], |r| tint(rgb(&w.rooms[r].colour), 0.6));
            let [px, py] = corner(col);
            c.fill_rect(px, py, px + cell_px, py + cell_px, fill);
        }
    }
    for x in 0..=w.size.x {
        let [px, _] = corner(Column { x, y: 0 });
        c.line([px, layout.top], [px, layout.top + map_h], 1.0, GRID);
    }
    for y in 0..=w.size.y {
        let [_, py] = corner(Column { x: 0, y });
        c.line(
            [layout.left, py + cell_px],
            [layout.left + map_w, py + cell_px],
            1.0,
            GRID,
        );
    }
    draw_walls(&mut c, w, &layout, map_w, map_h);
    for o in &w.obstacles {
        let [px, py] = corner(Column { x: o.x, y: o.y });
        let (a, b) = (
            [px + 4.0, py + 4.0],
            [px + cell_px - 4.0, py + cell_px - 4.0],
        );
        c.line(a, b, 2.0, [110; 3]);
        c.line([a[0], b[1]], [b[0], a[1]], 2.0, [110; 3]);
    }
    for b in &w.boxes {
        let [cx, cy] = centre(b.cell);
        let h = cell_px * 0.25;
        c.fill_rect(cx - h - 2.0, cy - h - 2.0, cx + h + 2.0, cy + h + 2.0, INK);
        c.fill_rect(cx - h, cy - h, cx + h, cy + h, rgb(&b.colour));
    }
    for room in &w.rooms {
        if let Some(r) = room.cells.first() {
            let [px, py] = corner(Column {
                x: r.min.x,
                y: r.max.y,
            });
            c.text(px + 4.0, py + 4.0, 2, &format!("{} room", room.colour), INK);
        }
    }
    let planned: Vec<[f64; 2]> = v
        .planned
        .iter()
        .map(|&cell| layout.px(w.cell_centre_m(cell)))
        .collect();
    for seg in planned.windows(2) {
        c.dashed_line(seg[0], seg[1], 3.0, 8.0, PLANNED);
    }
    let flown: Vec<[f64; 2]> = v.flown_m.iter().map(|&p| layout.px(p)).collect();
    c.polyline(&flown, 3.0, FLOWN);
    let estimated: Vec<[f64; 2]> = v.estimated_m.iter().map(|&p| layout.px(p)).collect();
    c.polyline(&estimated, 1.5, ESTIMATED);
    for &p in v.photos_m {
        photo_mark(&mut c, layout.px(p));
    }
    if let Some(&start) = planned.first() {
        c.start_mark(start);
    }
    if let Some(&end) = flown.last() {
        c.end_mark(end);
    }
    c.text(
        layout.left,
        12.0,
        2,
        &clip(v.command, width as f64 - 40.0, 2),
        INK,
    );
    c.text(
        layout.left,
        36.0,
        2,
        &clip(v.result, width as f64 - 40.0, 2),
        INK,
    );
    legend(
        &mut c,
        layout.left + map_w + 30.0,
        layout.top,
        w,
        !v.estimated_m.is_empty(),
    );
    c.scale_bar(
        layout.left,
        layout.top + map_h + 25.0,
        layout.px_per_m,
        "1 m",
    );
    c
}

fn draw_walls(c: &mut Canvas, w: &World, layout: &Layout, map_w: f64, map_h: f64) {
    let side = w.geometry.cell_side_m;
    for x in 0..w.size.x {
        for y in 0..w.size.y {
            let a = Column { x, y };
            // The edge to the right of `a`, then the edge above it.
            if x + 1 < w.size.x && w.wall_between(a, Column { x: x + 1, y }) {
                let ex = (x + 1) as f64 * side;
                let p = layout.px([ex, y as f64 * side, 0.0]);
                let q = layout.px([ex, (y + 1) as f64 * side, 0.0]);
                c.line(p, q, 4.0, WALL);
            }
            if y + 1 < w.size.y && w.wall_between(a, Column { x, y: y + 1 }) {
                let ey = (y + 1) as f64 * side;
                let p = layout.px([x as f64 * side, ey, 0.0]);
                let q = layout.px([(x + 1) as f64 * side, ey, 0.0]);
                c.line(p, q, 4.0, WALL);
            }
        }
    }
    let (l, t) = (layout.left, layout.top);
    for (a, b) in [
        ([l, t], [l + map_w, t]),
        ([l + map_w, t], [l + map_w, t + map_h]),
        ([l + map_w, t + map_h], [l, t + map_h]),
        ([l, t + map_h], [l, t]),
    ] {
        c.line(a, b, 4.0, WALL);
    }
}

fn legend(c: &mut Canvas, x: f64, y: f64, w: &World, estimated: bool) {
    c.text(x, y, 2, "Legend", INK);
    let row = |i: usize| y + 28.0 * i as f64;
    c.legend_row(x, row(1), "Planned", |c, [cx, cy]| {
        c.dashed_line([cx - 20.0, cy], [cx + 20.0, cy], 3.0, 8.0, PLANNED)
    });
    c.legend_row(x, row(2), "Flown", |c, [cx, cy]| {
        c.line([cx - 20.0, cy], [cx + 20.0, cy], 3.0, FLOWN)
    });
    c.legend_row(x, row(3), "Photo", photo_mark);
    c.legend_row(x, row(4), "Start", Canvas::start_mark);
    c.legend_row(x, row(5), "End", Canvas::end_mark);
    c.legend_row(x, row(6), "Wall", |c, [cx, cy]| {
        c.line([cx - 20.0, cy], [cx + 20.0, cy], 4.0, WALL)
    });
    let boxes = format!("Box ({})", w.boxes.len());
    c.legend_row(x, row(7), &boxes, |c, [cx, cy]| {
        c.fill_rect(cx - 8.0, cy - 8.0, cx + 8.0, cy + 8.0, INK);
        c.fill_rect(cx - 6.0, cy - 6.0, cx + 6.0, cy + 6.0, tint(INK, 0.5));
    });
    let mut next = 8;
    if estimated {
        c.legend_row(x, row(next), "Estimated", |c, [cx, cy]| {
            c.line([cx - 20.0, cy], [cx + 20.0, cy], 1.5, ESTIMATED)
        });
        next += 1;
    }
    c.text(x, row(next), 1, "x right, y up the page (forward)", INK);
    let cell = format!("Cell {:.2} m; layers not shown", w.geometry.cell_side_m);
    c.text(x, row(next) + 14.0, 1, &cell, INK);
}

fn photo_mark(c: &mut Canvas, [x, y]: [f64; 2]) {
    c.ring(x, y, 10.0, 4.0, PHOTO);
    c.ring(x, y, 13.0, 1.5, INK);
}

fn rgb(colour: &str) -> Rgb {
    colour_rgb(colour).map_or([150; 3], |c| c.map(|v| (v * 255.0).round() as u8))
}

/// `text` cut to fit `max_px` drawn at `scale`, ending in "..." where it was cut.
fn clip(text: &str, max_px: f64, scale: u32) -> String {
    if Canvas::text_width(text, scale) <= max_px {
        return text.to_string();
    }
    let mut kept: String = text.to_string();
    while !kept.is_empty() && Canvas::text_width(&format!("{kept}..."), scale) > max_px {
        kept.pop();
    }
    kept + "..."
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flown_path_is_drawn_where_the_drone_flew() {
        let w = World::demo_room();
        let planned = [Cell::new(0, 0, 0), Cell::new(1, 0, 0), Cell::new(1, 1, 0)];
        let flown: Vec<[f64; 3]> = planned.iter().map(|&c| w.cell_centre_m(c)).collect();
        let photo = [w.cell_centre_m(planned[2])];
        let view = IndoorFlightView {
            world: &w,
            planned: &planned,
            flown_m: &flown,
            estimated_m: &[],
            photos_m: &photo,
            command: "go",
            result: "result: success",
        };
        let c = draw(&view);
        let layout = Layout::new(&w);
        // Midway along the first leg: on the flown path.
        let mid = [(flown[0][0] + flown[1][0]) / 2.0, flown[0][1], 0.0];
        let [x, y] = layout.px(mid);
        assert_eq!(c.get(x as u32, y as u32), Some(FLOWN));
        // The blue room's far corner holds no path.
        let [x, y] = layout.px([1.9, 1.9, 0.0]);
        assert_ne!(c.get(x as u32, y as u32), Some(FLOWN));
    }

    #[test]
    fn long_lines_are_cut_to_the_width_they_may_take() {
        let long = "fly to the red box, then to the blue box ".repeat(10);
        let cut = clip(&long, 300.0, 2);
        assert!(cut.ends_with("..."), "{cut}");
        assert!(Canvas::text_width(&cut, 2) <= 300.0);
        assert!(Canvas::text_width(&cut, 2) > 250.0);
        assert_eq!(clip("go", 300.0, 2), "go");
    }
}
