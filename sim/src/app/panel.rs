//! The egui panels: the command box and its reading (left), markers and the pilot's buttons
//! (left, below), the onboard camera and the log (right), the photos as they are taken
//! (bottom), a choice when a command asks or is refused, and labels over the 3D view (the
//! room's here; the city's parts are in `outdoor`).

use super::markers::Markers;
use super::pins::Pins;
use super::scene::{to_bevy, Handles};
use super::state::{replace_phrase, say, Choice, Ui};
use super::view::{Orbit, ViewRect};
use super::widgets::ordered_list;
use super::{City, Reader, Room, Twin};
use crate::live::input::PilotInput;
use crate::live::missions::command_mission;
use crate::live::{Live, Mode, Order};
use aerie_agent::indoor::command::{steps_text, Asked, Outcome, ReadStep, Source};
use aerie_agent::indoor::markers::MarkerKind;
use aerie_agent::indoor::sequence::goal_task;
use aerie_agent::indoor::world::World;
use bevy::prelude::*;
use bevy_egui::egui::{self, Color32, LayerId, RichText, UiBuilder};
use bevy_egui::input::EguiWantsInput;
use bevy_egui::{EguiContexts, EguiTextureHandle};
use std::time::Instant;

/// Keys type while a text box has them, and fly otherwise.
pub fn capture_keyboard(wants: Option<Res<EguiWantsInput>>, mut pilot: ResMut<PilotInput>) {
    pilot.keyboard_captured = wants.is_some_and(|w| w.wants_keyboard_input());
}

/// Commands the refusal offers instead: one per room and box of the world.
fn suggestions(world: &World) -> Vec<String> {
    let rooms = world
        .rooms
        .iter()
        .map(|r| format!("go to the {} room", r.colour));
    let boxes = world
        .boxes
        .iter()
        .map(|b| format!("take a photo of the {} box", b.colour));
    rooms.chain(boxes).collect()
}

/// The command with the clause that left it open said again with the choice in it.
fn answered(command: &str, clause: &str, about: Asked, choice: &str) -> String {
    let said = match about {
        Asked::Room => format!("go to the {choice} room"),
        Asked::Box => format!("take a photo of the {choice} box"),
    };
    replace_phrase(command, clause, &said).unwrap_or(said)
}

/// The reading in words: each clause, the model's unit and argument, the step, its reward.
fn describe(steps: &[ReadStep], notes: &[String], world: &World) -> Vec<String> {
    let mut lines = Vec::new();
    for s in steps {
        lines.push(format!("\u{201c}{}\u{201d} \u{2192} {}", s.clause, s.step));
        match &s.source {
            Source::Model {
                unit,
                argument,
                confidence,
            } => lines.push(format!(
                "   unit {}, argument {argument} (confidence {confidence:.2})",
                unit.name()
            )),
            Source::Rule => lines.push("   read by the flight-verb rules".into()),
        }
        if let Some(Ok(task)) = goal_task(&s.step, world) {
            lines.push(format!("   {}", task.describe(world)));
        }
    }
    lines.extend(notes.iter().map(|n| format!("note: {n}")));
    lines
}

/// Where the command is read: the room with its reader, or the city.
#[derive(Clone, Copy)]
pub enum PlaceRef<'a> {
    Room(&'a Room, &'a Reader),
    City(&'a City),
}

impl<'a> PlaceRef<'a> {
    /// The one the app holds (a room comes with its reader).
    pub fn of(
        room: &'a Option<Res<Room>>,
        reader: &'a Option<Res<Reader>>,
        city: &'a Option<Res<City>>,
    ) -> Self {
        match (room, reader, city) {
            (Some(room), Some(reader), _) => PlaceRef::Room(room, reader),
            (_, _, Some(city)) => PlaceRef::City(city),
            _ => unreachable!("the app holds a room and its reader, or a city"),
        }
    }
}

/// Reads a command; flies it, or opens a choice. Nothing moves unless it was read. The time
/// from here (Enter) to the drone moving, grounding included, is printed as `moving:`.
pub fn submit(command: &str, place: PlaceRef<'_>, twin: &Twin, ui: &mut Ui) {
    let entered = Instant::now();
    let sent = match place {
        PlaceRef::Room(room, reader) => submit_indoor(command, room, reader, twin, ui),
        PlaceRef::City(city) => {
            let live = ui.live.clone();
            super::outdoor::submit(command, city, live.as_ref(), twin, ui)
        }
    };
    if sent {
        ui.submitted_at = Some(entered);
    }
}

/// Whether a mission was sent.
fn submit_indoor(command: &str, room: &Room, reader: &Reader, twin: &Twin, ui: &mut Ui) -> bool {
    let command = command.trim();
    let world = &room.0;
    let reading = reader.0.lock().expect("the reader").read(command, world);
    ui.choice = None;
    match reading {
        Err(e) => {
            let reason = format!("cannot ground {command:?}: {e}");
            say(&format!("refused: {reason}"));
            ui.log(reason.clone());
            ui.reading.clear();
            ui.choice = Some(Choice::Refused {
                reason,
                suggestions: suggestions(world),
            });
            false
        }
        Ok(r) => match r.outcome {
            Outcome::Ask(q) => {
                say(&format!("asked: {q}"));
                ui.reading = vec![format!("{command:?} leaves it open: {q}")];
                ui.choice = Some(Choice::Ask {
                    question: q.to_string(),
                    answers: q
                        .choices
                        .iter()
                        .map(|o| (o.clone(), answered(command, &q.clause, q.about, o)))
                        .collect(),
                });
                false
            }
            Outcome::Steps(steps) => {
                ui.reading = describe(&steps, &r.notes, world);
                let plain: Vec<_> = steps.iter().map(|s| s.step.clone()).collect();
                say(&format!("grounded: {}", steps_text(&plain)));
                ui.log(format!("flying: {command}"));
                let mission = command_mission(world.clone(), command.to_string(), plain);
                twin.0.lock().expect("the twin").send(Order::Fly(mission));
                true
            }
        },
    }
}

/// The room's markers: what a click places, the list in its order, fly and clear.
fn markers_section(p: &mut egui::Ui, markers: &mut Markers, twin: &Twin, room: &Room) {
    p.heading("Markers");
    p.horizontal(|h| {
        h.label("a click places:");
        h.radio_value(&mut markers.kind, MarkerKind::Goal, "goal");
        h.radio_value(&mut markers.kind, MarkerKind::Photo, "photo here");
    });
    let rows: Vec<String> = markers
        .list
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let kind = match m.kind {
                MarkerKind::Goal => "goal",
                MarkerKind::Photo => "photo",
            };
            format!("{}. {kind} at {}", i + 1, m.cell)
        })
        .collect();
    let edit = ordered_list(p, &rows, markers.editing.selected);
    if let Some((a, b)) = edit.swap {
        markers.list.swap(a, b);
        markers.editing.selected = Some(b);
    }
    if let Some(i) = edit.select {
        markers.editing.selected = Some(i);
    }
    if let Some(i) = edit.delete {
        markers.remove(i);
    }
    if let Some(why) = &markers.editing.refusal {
        p.label(RichText::new(why).color(Color32::from_rgb(230, 90, 80)));
    }
    p.horizontal(|h| {
        if h.add_enabled(!markers.list.is_empty(), egui::Button::new("Fly markers"))
            .clicked()
        {
            super::markers::fly(markers, twin, room);
        }
        if h.button("Clear").clicked() {
            markers.list.clear();
            markers.editing = super::pointing::Editing::default();
        }
    });
}

fn mode_text(live: &Live) -> String {
    match live.mode {
        Mode::Idle if live.state.on_ground => "standing".into(),
        Mode::Idle => "holding".into(),
        Mode::Direct => "direct control".into(),
        Mode::Mission => format!("flying: {}", live.mission.as_deref().unwrap_or("")),
    }
}

#[allow(clippy::too_many_arguments)]
pub fn panels(
    mut contexts: EguiContexts,
    mut ui: ResMut<Ui>,
    mut markers: ResMut<Markers>,
    mut orbit: ResMut<Orbit>,
    mut rect: ResMut<ViewRect>,
    mut pins: ResMut<Pins>,
    pilot: Res<PilotInput>,
    twin: Res<Twin>,
    room: Option<Res<Room>>,
    reader: Option<Res<Reader>>,
    city: Option<Res<City>>,
    handles: Res<Handles>,
    time: Res<Time>,
) -> Result {
    let place = PlaceRef::of(&room, &reader, &city);
    let onboard = contexts.add_image(EguiTextureHandle::Strong(handles.onboard.clone()));
    let photos: Vec<_> = ui
        .photos
        .iter()
        .map(|(h, at)| {
            (
                contexts.add_image(EguiTextureHandle::Strong(h.clone())),
                *at,
            )
        })
        .collect();
    let ctx = contexts.ctx_mut()?.clone();
    if ui.frame_s.len() == 60 {
        ui.frame_s.pop_front();
    }
    ui.frame_s.push_back(time.delta_secs());
    let fps = ui.frame_s.len() as f32 / ui.frame_s.iter().sum::<f32>().max(1e-6);
    let mut root = egui::Ui::new(
        ctx.clone(),
        "aerie".into(),
        UiBuilder::new()
            .layer_id(LayerId::background())
            .max_rect(ctx.viewport_rect()),
    );
    let send = |o: Order| twin.0.lock().expect("the twin").send(o);
    let mut to_submit: Option<String> = None;

    egui::Panel::left("command")
        .resizable(false)
        .exact_size(340.0)
        .show(&mut root, |p| {
            p.heading("Say what to do");
            let hint = match place {
                PlaceRef::Room(..) => {
                    "e.g. take a photo of the blue box, then go to the green room"
                }
                PlaceRef::City(_) => "e.g. go to the casino but avoid the cafe de paris",
            };
            let edit = egui::TextEdit::singleline(&mut ui.command)
                .hint_text(hint)
                .desired_width(f32::INFINITY)
                .id(egui::Id::new("command box"));
            let response = p.add(edit);
            // Asked for until it holds: a request in the window's first frames, before the
            // window itself has the focus, can be dropped.
            if !ui.focused_once || ui.refocus {
                response.request_focus();
                if response.has_focus() {
                    ui.focused_once = true;
                    ui.refocus = false;
                }
            }
            if response.lost_focus() && p.input(|i| i.key_pressed(egui::Key::Enter)) {
                to_submit = Some(ui.command.clone());
            }
            p.label(
                RichText::new("Enter flies it; Escape gives the keys back to the drone.")
                    .small()
                    .weak(),
            );
            for line in &ui.reading {
                p.label(RichText::new(line).monospace().size(11.0));
            }
            if let Some(r) = &ui.last_result {
                let colour = if r.ends_with("success") {
                    Color32::from_rgb(80, 200, 120)
                } else {
                    Color32::from_rgb(230, 90, 80)
                };
                p.label(RichText::new(r).color(colour));
            }
            p.separator();
            match place {
                PlaceRef::Room(room, _) => markers_section(p, &mut markers, &twin, room),
                PlaceRef::City(city) => super::pins::section(p, &mut pins, &twin, city),
            }
            p.separator();
            p.heading("Pilot");
            p.horizontal_wrapped(|h| {
                for (label, order) in [
                    ("Arm", Order::Arm),
                    ("Disarm", Order::Disarm),
                    ("Take off", Order::TakeOff),
                    ("Land", Order::Land),
                    ("Hold", Order::Hold),
                ] {
                    if h.button(label).clicked() {
                        send(order);
                    }
                }
            });
            let stop = egui::Button::new(
                RichText::new("EMERGENCY STOP")
                    .strong()
                    .color(Color32::WHITE),
            )
            .fill(Color32::from_rgb(190, 30, 30));
            if p.add(stop).clicked() {
                send(Order::EmergencyStop);
            }
            if let Some(live) = &ui.live {
                let s = &live.truth;
                p.label(format!("mode: {}", mode_text(live)));
                p.label(format!(
                    "at {:.2?} m, {:.2} m/s, heading {:.0}\u{b0}, {}",
                    s.position_m,
                    s.speed_m_s(),
                    s.attitude_rad[2].to_degrees(),
                    if s.armed { "armed" } else { "disarmed" }
                ));
                p.label(format!(
                    "twin {:.3}x real time, {} slips; {fps:.0} frames/s",
                    live.real_time_factor.unwrap_or(1.0),
                    live.slips
                ));
            }
            p.label(format!("gamepads: {}", pilot.gamepads));
            p.label(
                RichText::new(
                    "keys: arrows/WASD move, R/F up/down, Q/E turn, T take off, L land, C view, \
                     M flies the markers; mouse: left places or drags a marker, Delete removes \
                     it, right-drag turns the view, middle-drag pans, wheel zooms",
                )
                .small()
                .weak(),
            );
            p.checkbox(&mut orbit.chase, "chase view");
        });

    egui::Panel::right("onboard")
        .resizable(false)
        .exact_size(336.0)
        .show(&mut root, |p| {
            p.heading("Onboard camera");
            let [w, h] = super::scene::ONBOARD_SIZE;
            p.image(egui::load::SizedTexture::new(onboard, [w as f32, h as f32]));
            p.separator();
            p.heading("Log");
            egui::ScrollArea::vertical()
                .stick_to_bottom(true)
                .show(p, |s| {
                    for line in &ui.log {
                        s.label(RichText::new(line).size(11.0));
                    }
                });
        });

    egui::Panel::bottom("photos")
        .resizable(false)
        .exact_size(150.0)
        .show(&mut root, |p| {
            p.label(format!("Photos ({})", photos.len()));
            egui::ScrollArea::horizontal().show(p, |s| {
                s.horizontal(|h| {
                    for (tex, at) in photos.iter().rev() {
                        h.vertical(|v| {
                            v.image(egui::load::SizedTexture::new(*tex, [144.0, 108.0]));
                            v.label(RichText::new(format!("{at:.1?}")).size(10.0));
                        });
                    }
                });
            });
        });

    rect.0 = Some(root.available_rect_before_wrap());

    if let Some(choice) = ui.choice.clone() {
        let mut close = false;
        egui::Window::new("aerie asks")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(&ctx, |w| match &choice {
                Choice::Ask { question, answers } => {
                    w.label(question);
                    w.horizontal_wrapped(|h| {
                        for (label, command) in answers {
                            if h.button(label).clicked() {
                                to_submit = Some(command.clone());
                            }
                        }
                    });
                    if w.button("Cancel").clicked() {
                        close = true;
                    }
                }
                Choice::Refused {
                    reason,
                    suggestions,
                } => {
                    w.label(RichText::new(reason).color(Color32::from_rgb(230, 90, 80)));
                    w.label("Nothing moved. Did you mean one of these?");
                    for s in suggestions {
                        if w.button(s).clicked() {
                            to_submit = Some(s.clone());
                        }
                    }
                    if w.button("Edit the command").clicked() {
                        close = true;
                    }
                }
            });
        if close {
            ui.choice = None;
            ui.refocus = true;
        }
    }
    if let Some(command) = to_submit {
        if !command.trim().is_empty() {
            ui.command = command.clone();
            submit(&command, place, &twin, &mut ui);
        }
    }
    Ok(())
}

/// Names over the 3D view: rooms, boxes, the markers' order, the drone.
pub fn labels(
    mut contexts: EguiContexts,
    room: Res<Room>,
    handles: Res<Handles>,
    rect: Res<ViewRect>,
    markers: Res<Markers>,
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
    let world = &room.0;
    let label = |p: [f64; 3], text: &str, colour: Color32| {
        if let Ok(v) = camera.world_to_viewport(at, to_bevy(p)) {
            painter.text(
                egui::pos2(v.x, v.y),
                egui::Align2::CENTER_CENTER,
                text,
                egui::FontId::proportional(13.0),
                colour,
            );
        }
    };
    let s = world.geometry.cell_side_m;
    for (i, r) in world.rooms.iter().enumerate() {
        let columns: Vec<_> = (0..world.size.y)
            .flat_map(|y| (0..world.size.x).map(move |x| (x, y)))
            .filter(|&(x, y)| world.room_of(aerie_agent::indoor::world::Column { x, y }) == Some(i))
            .collect();
        if columns.is_empty() {
            continue;
        }
        let n = columns.len() as f64;
        let cx = columns.iter().map(|c| (c.0 as f64 + 0.5) * s).sum::<f64>() / n;
        let cy = columns.iter().map(|c| (c.1 as f64 + 0.5) * s).sum::<f64>() / n;
        label(
            [cx, cy, 0.02],
            &format!("{} room", r.colour),
            Color32::WHITE,
        );
    }
    for b in &world.boxes {
        let [x0, y0, x1, y1] = world.box_top_m(b);
        let top = world.geometry.first_layer_altitude_m * 0.5;
        label(
            [(x0 + x1) / 2.0, (y0 + y1) / 2.0, top],
            &format!("{} box", b.colour),
            Color32::from_rgb(255, 240, 160),
        );
    }
    for (i, m) in markers.list.iter().enumerate() {
        let mut p = world.cell_centre_m(m.cell);
        p[2] += 0.18;
        label(p, &format!("{}", i + 1), Color32::from_rgb(120, 240, 255));
    }
    if let Some(live) = &ui.live {
        let mut p = live.truth.position_m;
        p[2] += 0.15;
        label(p, "drone", Color32::from_rgb(255, 200, 120));
    }
    Ok(())
}
