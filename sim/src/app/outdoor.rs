//! The city's parts of the panels: a command read by the outdoor language side (the lifted
//! formula, each expression's top candidates with their scores, the grounded formula), two
//! landmarks that fit one expression as a choice between them, a refusal with the landmarks
//! nearest the drone to choose from instead; and the landmarks' names over the 3D view.

use super::scene::to_bevy;
use super::state::{say, Choice, Ui};
use super::view::ViewRect;
use super::{City, Twin};
use crate::live::city::{formula_mission, CityPlace};
use crate::live::{Live, Order};
use crate::verbs::grounding::{LandmarkIndex, OutdoorModels};
use aerie_agent::ltl::{self, Formula};
use aerie_agent::outdoor::language::ground::{OutdoorGrounding, OutdoorGroundingError};
use aerie_agent::outdoor::planner::{NameIndex, Scene};
use bevy::prelude::*;
use bevy_egui::egui::{self, Color32, LayerId};
use bevy_egui::EguiContexts;

/// Candidates shown per expression.
const TOP: usize = 3;
/// Landmarks tried for a label: the nearest to what the view looks at (those that would
/// overlap one already drawn are left out).
const LABELLED: usize = 40;
/// Landmarks offered when a command is refused: the nearest to the drone.
const OFFERED: usize = 4;

/// The outdoor language side over the region's landmarks (their index built once).
pub struct CityReader {
    models: OutdoorModels,
    index: LandmarkIndex,
}

impl CityReader {
    pub fn load(place: &CityPlace) -> Result<Self, String> {
        let models = OutdoorModels::load()?;
        let index = models.index(&place.city)?;
        Ok(Self { models, index })
    }

    pub fn read(&self, command: &str) -> Result<OutdoorGrounding, OutdoorGroundingError> {
        self.models.ground(&self.index, command)
    }
}

/// The region's landmarks for the panels, from one projection of the map: each name with
/// the point it is labelled and aimed at (`fly_city::aim_point`), and the index a formula
/// typed as it is resolves its atoms by.
pub fn landmarks(place: &CityPlace) -> (Vec<(String, [f64; 2])>, NameIndex) {
    let scene = Scene::from_city(&place.city);
    let names = NameIndex::new(&scene);
    let labels = scene
        .landmarks
        .into_iter()
        .map(|l| (l.name, crate::verbs::fly_city::aim_point(&l.shape)))
        .collect();
    (labels, names)
}

/// The reading in words: the lifted formula, each expression's candidates, the grounded one.
fn describe(g: &OutdoorGrounding) -> Vec<String> {
    let mut lines = vec![format!("lifted: {}", g.lifted_text())];
    for e in &g.expressions {
        lines.push(format!("\u{201c}{}\u{201d}", e.expression));
        for (i, c) in e.candidates.iter().take(TOP).enumerate() {
            let mark = if i == 0 { "\u{2192}" } else { " " };
            lines.push(format!("  {mark} {} ({:.3})", c.name, c.score));
        }
    }
    lines.push(format!("grounded: {}", g.grounded));
    lines
}

/// The command with `expression` replaced by a landmark's name (an answer to "which one?").
fn with_name(command: &str, expression: &str, name: &str) -> String {
    super::state::replace_phrase(command, expression, name)
        .unwrap_or_else(|| format!("go to {name}"))
}

/// The landmarks nearest the drone, as commands.
fn nearby(city: &City, live: Option<&Live>) -> Vec<String> {
    let here = live.map_or(city.place.start_en, |l| {
        [l.truth.position_m[0], l.truth.position_m[1]]
    });
    let mut by_distance: Vec<(f64, &String)> = city
        .labels
        .iter()
        .map(|(name, p)| (aerie_agent::geom::dist(here, *p), name))
        .collect();
    by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
    by_distance
        .into_iter()
        .take(OFFERED)
        .map(|(_, name)| format!("go to {name}"))
        .collect()
}

/// Grounds a command over the region; flies it, or opens a choice. Nothing moves unless the
/// whole command was grounded. Whether a mission was sent.
pub fn submit(command: &str, city: &City, live: Option<&Live>, twin: &Twin, ui: &mut Ui) -> bool {
    let command = command.trim();
    ui.choice = None;
    if let Some(formula) = given_formula(command, &city.names) {
        ui.reading = vec![format!("formula as given: {formula}")];
        say(&format!("grounded: {formula}"));
        fly(command, formula, city, twin, ui);
        return true;
    }
    let reading = city.reader.lock().expect("the reader").read(command);
    match reading {
        Ok(g) => {
            ui.reading = describe(&g);
            say(&format!("lifted: {}", g.lifted_text()));
            say(&format!("grounded: {}", g.grounded));
            fly(command, g.grounded, city, twin, ui);
            true
        }
        Err(OutdoorGroundingError::Ambiguous {
            expression,
            candidates,
        }) => {
            let names: Vec<&str> = candidates.iter().map(|c| c.name.as_str()).collect();
            let question = format!(
                "\u{201c}{expression}\u{201d} fits {}: which one?",
                names.join(" and ")
            );
            say(&format!("asked: {question}"));
            ui.reading = candidates
                .iter()
                .map(|c| format!("  {} ({:.3})", c.name, c.score))
                .collect();
            ui.choice = Some(Choice::Ask {
                question,
                answers: names
                    .iter()
                    .map(|n| (n.to_string(), with_name(command, &expression, n)))
                    .collect(),
            });
            false
        }
        Err(e) => {
            let reason = format!("cannot ground {command:?}: {e}");
            say(&format!("refused: {reason}"));
            ui.log(reason.clone());
            ui.reading.clear();
            ui.choice = Some(Choice::Refused {
                reason,
                suggestions: nearby(city, live),
            });
            false
        }
    }
}

/// A formula typed as it is (a scenario's `ltl`, or a user who writes LTL): one with a
/// temporal operator whose every atom names a landmark of the region. Anything else is read
/// as language.
fn given_formula(text: &str, names: &NameIndex) -> Option<Formula> {
    let temporal = text
        .split_whitespace()
        .any(|t| matches!(t, "F" | "G" | "U"));
    let formula = ltl::parse(text).ok().filter(|_| temporal)?;
    formula
        .atoms()
        .iter()
        .all(|a| names.resolve(a).is_ok())
        .then_some(formula)
}

fn fly(command: &str, formula: Formula, city: &City, twin: &Twin, ui: &mut Ui) {
    ui.log(format!("flying: {command}"));
    // Both vehicles photograph: the twin with its forward camera, a MAVLink one with the
    // camera protocol (as `aerie fly --osm --vehicle mavlink:` does).
    let mission = formula_mission(city.place.clone(), command.to_string(), formula, true);
    twin.0.lock().expect("the twin").send(Order::Fly(mission));
}

/// Names over the view: the drone, the pins' order, and the landmarks nearest what the view
/// looks at, as many as fit without overlapping; with the map's attribution.
#[allow(clippy::too_many_arguments)]
pub fn labels(
    mut contexts: EguiContexts,
    city: Res<City>,
    handles: Res<super::scene::Handles>,
    rect: Res<ViewRect>,
    orbit: Res<super::view::Orbit>,
    pins: Res<super::pins::Pins>,
    ui: Res<Ui>,
    cameras: Query<(&Camera, &GlobalTransform)>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let Some(clip) = rect.0 else { return Ok(()) };
    let Ok((camera, at)) = cameras.get(handles.entities.chase_camera) else {
        return Ok(());
    };
    let painter = ctx
        .layer_painter(LayerId::new(egui::Order::Middle, egui::Id::new("labels")))
        .with_clip_rect(clip);
    // Drawn in order of importance, each only where it overlaps none drawn before: a city
    // centre has more names than the view has room for.
    let mut taken: Vec<egui::Rect> = Vec::new();
    let mut label = |p: [f64; 3], text: &str, colour: Color32| {
        let Ok(v) = camera.world_to_viewport(at, to_bevy(p)) else {
            return;
        };
        let galley =
            painter.layout_no_wrap(text.to_string(), egui::FontId::proportional(13.0), colour);
        let rect = egui::Rect::from_center_size(egui::pos2(v.x, v.y), galley.size());
        if !clip.intersects(rect) || taken.iter().any(|t| t.intersects(rect)) {
            return;
        }
        taken.push(rect);
        painter.galley(rect.min, galley, colour);
    };
    if let Some(live) = &ui.live {
        let mut p = live.truth.position_m;
        p[2] += 4.0;
        label(p, "drone", Color32::from_rgb(255, 200, 120));
    }
    for (i, p) in pins.list.iter().enumerate() {
        label(
            [p.0[0], p.0[1], 12.0],
            &format!("{}", i + 1),
            Color32::from_rgb(120, 240, 255),
        );
    }
    let looked_at = [orbit.target.x as f64, orbit.target.y as f64];
    let mut near: Vec<(f64, &(String, [f64; 2]))> = city
        .labels
        .iter()
        .map(|l| (aerie_agent::geom::dist(looked_at, l.1), l))
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, (name, [e, n])) in near.into_iter().take(LABELLED) {
        label([*e, *n, 8.0], name, Color32::WHITE);
    }
    painter.text(
        clip.right_bottom() - egui::vec2(6.0, 4.0),
        egui::Align2::RIGHT_BOTTOM,
        aerie_agent::outdoor::picture::ATTRIBUTION,
        egui::FontId::proportional(11.0),
        Color32::from_rgb(30, 30, 30),
    );
    Ok(())
}

/// `--trace` over a city: a grid of points on the ground in view, each with where it is on
/// screen and whether a pin may go there (for tests that click the view).
pub fn trace_ground(place: &CityPlace, camera: &Camera, at: &GlobalTransform, view: &ViewRect) {
    let [e0, n0] = place.start_en;
    for dn in (-120..=120).step_by(20) {
        for de in (-120..=120).step_by(20) {
            let p = [e0 + de as f64, n0 + dn as f64];
            let Ok(v) = camera.world_to_viewport(at, to_bevy([p[0], p[1], 0.0])) else {
                continue;
            };
            if !view.contains(v) {
                continue;
            }
            let open = match place.check_open(p) {
                Ok(()) => "open".to_string(),
                Err(why) => format!("refused: {why}"),
            };
            say(&format!(
                "ground ({:.0}, {:.0}) at pixel ({:.0}, {:.0}): {open}",
                p[0], p[1], v.x, v.y
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::with_name;

    #[test]
    fn an_answer_puts_the_landmark_in_place_of_the_expression() {
        assert_eq!(
            with_name(
                "fly to The Bakery and then home",
                "the bakery",
                "Bakery Two"
            ),
            "fly to Bakery Two and then home"
        );
        // Not found (or not ASCII, where case-folding moves byte offsets): the landmark alone.
        assert_eq!(
            with_name("go to the bakery", "cafe", "Café Un"),
            "go to Café Un"
        );
        assert_eq!(
            with_name("vá à padaria", "padaria", "Padaria Ribeiro"),
            "go to Padaria Ribeiro"
        );
    }
}
