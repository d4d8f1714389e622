//! A plot of a few quantities over time on one axis (the localiser's error and spread in
//! centimetres over a flight): lines, a labelled y axis from zero, time ticks.

use crate::picture::canvas::{Canvas, Rgb};

const INK: Rgb = [0, 0, 0];
const GRID: Rgb = [215, 215, 215];
const WHITE: Rgb = [255, 255, 255];

/// One line of the plot.
pub struct Series<'a> {
    pub label: &'a str,
    pub colour: Rgb,
    /// (time, value) points in time order.
    pub points: &'a [(f64, f64)],
}

/// Draws `series` against time, the y axis from 0 to just above the largest value (at most
/// `y_cap`, so one outlier does not flatten the rest; a value past it is drawn at the top).
pub fn draw(title: &str, y_unit: &str, series: &[Series<'_>], y_cap: f64) -> Canvas {
    let (width, height) = (900u32, 420u32);
    let (left, top, right, bottom) = (70.0, 50.0, 880.0, 370.0);
    let mut c = Canvas::new(width, height, WHITE);
    c.text(left, 14.0, 2, title, INK);
    let all = series.iter().flat_map(|s| s.points.iter());
    let t_end = all.clone().map(|p| p.0).fold(0.0, f64::max).max(1e-3);
    let y_top = nice_ceiling(all.map(|p| p.1).fold(0.0, f64::max).min(y_cap));
    let px = |t: f64, v: f64| {
        [
            left + (right - left) * t / t_end,
            bottom - (bottom - top) * (v.min(y_top) / y_top),
        ]
    };
    for i in 0..=4 {
        let v = y_top * i as f64 / 4.0;
        let [_, y] = px(0.0, v);
        c.line([left, y], [right, y], 1.0, GRID);
        c.text(8.0, y - 4.0, 1, &format!("{v:.1} {y_unit}"), INK);
    }
    let step = nice_ceiling(t_end / 6.0);
    let mut t = 0.0;
    while t <= t_end + 1e-9 {
        let [x, _] = px(t, 0.0);
        c.line([x, bottom], [x, bottom + 5.0], 1.0, INK);
        c.text(x - 8.0, bottom + 10.0, 1, &format!("{t:.0} s"), INK);
        t += step;
    }
    c.line([left, top], [left, bottom], 2.0, INK);
    c.line([left, bottom], [right, bottom], 2.0, INK);
    for (i, s) in series.iter().enumerate() {
        let points: Vec<[f64; 2]> = s.points.iter().map(|&(t, v)| px(t, v)).collect();
        c.polyline(&points, 2.0, s.colour);
        let lx = left + 10.0 + 220.0 * i as f64;
        c.line([lx, 406.0], [lx + 30.0, 406.0], 3.0, s.colour);
        c.text(lx + 36.0, 402.0, 1, s.label, INK);
    }
    c
}

/// The smallest of 1, 2, 2.5 or 5 times a power of ten at or above `v` (1 for nothing).
fn nice_ceiling(v: f64) -> f64 {
    if v.is_nan() || v <= 0.0 || v.is_infinite() {
        return 1.0;
    }
    let magnitude = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|&c| c >= v)
        .unwrap_or(10.0 * magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_round_up_to_nice_numbers() {
        assert_eq!(nice_ceiling(3.2), 5.0);
        assert_eq!(nice_ceiling(0.018), 0.02);
        assert_eq!(nice_ceiling(0.0), 1.0);
        assert_eq!(nice_ceiling(f64::NAN), 1.0);
    }

    #[test]
    fn a_series_is_drawn_in_its_colour_inside_the_plot() {
        let points = [(0.0, 1.0), (5.0, 2.0), (10.0, 1.5)];
        let c = draw(
            "Error",
            "cm",
            &[Series {
                label: "Error",
                colour: [255, 0, 0],
                points: &points,
            }],
            100.0,
        );
        let red = (70..880)
            .flat_map(|x| (50..370).map(move |y| (x, y)))
            .filter(|&(x, y)| c.get(x, y) == Some([255, 0, 0]))
            .count();
        assert!(red > 500, "{red} red pixels");
    }
}
