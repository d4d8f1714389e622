//! How tall a building (or a `building:part`) stands, after the OSM wiki's Simple 3D
//! Buildings: the top is `height`, else `building:levels` x [`LEVEL_HEIGHT_M`] plus the roof
//! (`roof:height`, else `roof:levels` x [`LEVEL_HEIGHT_M`]); the base is `min_height`, else
//! `building:min_level` x [`LEVEL_HEIGHT_M`], else the ground. Pure data: the twin extrudes
//! footprints between the two.

use super::osm::{tag, Tags};

/// One storey. The wiki leaves it to renderers: OSM Buildings and blosm use 3 m, OSM2World
/// 2.5 m. Offices (most of a city centre's levels) run 3-4 m, so 3 m errs low, not high.
pub const LEVEL_HEIGHT_M: f64 = 3.0;

/// Storeys of a building tagged with no height and no levels: most untagged buildings are
/// houses, sheds and garages, and two storeys is the usual house.
pub const DEFAULT_LEVELS: f64 = 2.0;

/// [`DEFAULT_LEVELS`] in metres.
pub const DEFAULT_HEIGHT_M: f64 = DEFAULT_LEVELS * LEVEL_HEIGHT_M;

/// Where a building's solid starts and ends above the ground, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heights {
    /// The base: 0 unless lifted (a skybridge, an overhang, a tower's upper part).
    pub min_height_m: f64,
    /// The top of the roof.
    pub height_m: f64,
}

/// A length tag in metres: `12`, `12.5 m`, `12m`, `40'`, `40 ft`, `40 feet`, `12'6"`; `None`
/// unless it reads as a positive finite number.
pub fn parse_height_m(raw: &str) -> Option<f64> {
    let s = raw.trim().to_ascii_lowercase();
    let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
    // Feet and inches, as `12'6"`.
    if let Some((feet, inches)) = s.split_once('\'') {
        let feet: f64 = feet.trim().parse().ok()?;
        let inches = inches.trim().trim_end_matches('"').trim();
        let inches: f64 = if inches.is_empty() {
            0.0
        } else {
            inches.parse().ok()?
        };
        return positive((feet * 12.0 + inches) * 0.0254);
    }
    let (number, scale) = if let Some(n) = s.strip_suffix("feet").or_else(|| s.strip_suffix("ft")) {
        (n, 0.3048)
    } else {
        (s.strip_suffix('m').unwrap_or(&s), 1.0)
    };
    positive(number.trim().parse::<f64>().ok()? * scale)
}

/// A level count (`building:levels`, `roof:levels`, `building:min_level`): a finite number,
/// zero allowed (a roof with no levels, a part that starts at the ground).
fn parse_levels(raw: &str) -> Option<f64> {
    raw.trim()
        .parse::<f64>()
        .ok()
        .filter(|l| l.is_finite() && *l >= 0.0)
}

fn levels_tag(tags: &Tags, key: &str) -> Option<f64> {
    tag(tags, key).and_then(parse_levels)
}

/// The roof's own height, for a top counted in levels: `roof:height`, else `roof:levels`.
fn roof_height_m(tags: &Tags) -> f64 {
    tag(tags, "roof:height")
        .and_then(parse_height_m)
        .or_else(|| levels_tag(tags, "roof:levels").map(|l| l * LEVEL_HEIGHT_M))
        .unwrap_or(0.0)
}

/// The top of the roof: `height` (which includes the roof), else levels plus the roof, else
/// `default_m`.
pub fn top_height_m(tags: &Tags, default_m: f64) -> f64 {
    if let Some(h) = tag(tags, "height").and_then(parse_height_m) {
        return h;
    }
    match levels_tag(tags, "building:levels").filter(|l| *l > 0.0) {
        Some(levels) => levels * LEVEL_HEIGHT_M + roof_height_m(tags),
        None => default_m,
    }
}

/// The base: `min_height`, else `building:min_level` levels up, else the ground.
pub fn base_height_m(tags: &Tags) -> f64 {
    tag(tags, "min_height")
        .and_then(parse_height_m)
        .or_else(|| levels_tag(tags, "building:min_level").map(|l| l * LEVEL_HEIGHT_M))
        .unwrap_or(0.0)
}

/// Base and top together. A base at or above the top (contradictory tags) is dropped to the
/// ground, so every building is a solid with some height rather than nothing at all.
pub fn heights(tags: &Tags, default_m: f64) -> Heights {
    let height_m = top_height_m(tags, default_m);
    let base = base_height_m(tags);
    Heights {
        min_height_m: if base < height_m { base } else { 0.0 },
        height_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::outdoor::map::osm::tags_of as tags;

    fn near(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn height_reads_metres_with_or_without_a_unit_and_feet() {
        assert_eq!(parse_height_m("12"), Some(12.0));
        assert_eq!(parse_height_m("12 m"), Some(12.0));
        assert_eq!(parse_height_m("12m"), Some(12.0));
        assert_eq!(parse_height_m(" 12.5 M "), Some(12.5));
        assert!(near(parse_height_m("40'").unwrap(), 12.192));
        assert!(near(parse_height_m("40 ft").unwrap(), 12.192));
        assert!(near(parse_height_m("40 feet").unwrap(), 12.192));
        assert!(near(parse_height_m("12'6\"").unwrap(), 3.81));
        for bad in ["tall", "", "-3", "0", "NaN", "inf m", "12 storeys"] {
            assert_eq!(parse_height_m(bad), None, "{bad}");
        }
    }

    #[test]
    fn height_wins_over_levels_and_includes_the_roof() {
        let t = tags(&[
            ("height", "30"),
            ("building:levels", "4"),
            ("roof:height", "5"),
        ]);
        assert_eq!(top_height_m(&t, 6.0), 30.0);
    }

    #[test]
    fn levels_count_level_height_each_plus_the_roof() {
        assert_eq!(top_height_m(&tags(&[("building:levels", "4")]), 6.0), 12.0);
        let with_roof = tags(&[("building:levels", "4"), ("roof:height", "2.5 m")]);
        assert_eq!(top_height_m(&with_roof, 6.0), 14.5);
        let roof_levels = tags(&[("building:levels", "4"), ("roof:levels", "1")]);
        assert_eq!(top_height_m(&roof_levels, 6.0), 15.0);
    }

    #[test]
    fn no_height_and_no_levels_is_the_default_two_storeys() {
        assert_eq!(DEFAULT_HEIGHT_M, 6.0);
        let h = heights(&tags(&[("building", "yes")]), DEFAULT_HEIGHT_M);
        assert_eq!(
            h,
            Heights {
                min_height_m: 0.0,
                height_m: 6.0
            }
        );
        // Unreadable values fall through to the next rule, not to zero.
        let junk = tags(&[("height", "tall"), ("building:levels", "many")]);
        assert_eq!(top_height_m(&junk, DEFAULT_HEIGHT_M), 6.0);
    }

    #[test]
    fn min_height_then_min_level_lift_the_base() {
        let lifted = tags(&[("height", "40"), ("min_height", "25 m")]);
        assert_eq!(heights(&lifted, 6.0).min_height_m, 25.0);
        let by_level = tags(&[("building:levels", "10"), ("building:min_level", "3")]);
        assert_eq!(
            heights(&by_level, 6.0),
            Heights {
                min_height_m: 9.0,
                height_m: 30.0
            }
        );
        let both = tags(&[
            ("height", "40"),
            ("min_height", "20"),
            ("building:min_level", "3"),
        ]);
        assert_eq!(heights(&both, 6.0).min_height_m, 20.0);
    }

    #[test]
    fn a_base_above_the_top_is_dropped_to_the_ground() {
        let t = tags(&[("height", "10"), ("min_height", "12")]);
        assert_eq!(
            heights(&t, 6.0),
            Heights {
                min_height_m: 0.0,
                height_m: 10.0
            }
        );
    }
}
