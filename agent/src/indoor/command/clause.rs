//! One clause to its steps: a flight verb by rule, "the room" / "the box" with no colour as
//! a question (or the only one), "a photo of it" as the box named just before, anything else
//! through the grounder, with a move's direction and count taken from the clause's words.

use super::agreement::{agrees, AGREEMENT_FLOOR};
use super::errors::StepError;
use super::lexicon::{
    direction_of, named_directions, BOX_NOUNS, FILLERS, OPENERS, OTHER_COLOUR_WORDS, PHOTO_WORDS,
    ROOM_NOUNS,
};
use super::numbers::{find_quantities, Quantity, Unit};
use super::question::Asked;
use super::room_bounds::{check_within_room, checked_cells, model_text};
use super::step::{goal_steps, Direction, Source, Step};
use super::verbs::{read_flight_verb, VerbReading};
use crate::flying::vehicle::MAX_DURATION_S;
use crate::indoor::language::{Grounder, IndoorGroundingError};
use crate::indoor::world::{is_colour_word, World};
use crate::indoor::{CallableUnit, IndoorTask};

#[derive(Default)]
pub(super) struct Context {
    /// The colour of the last box a clause named, for "take a photo of it" / "the box".
    pub(super) last_box: Option<String>,
    /// Index of the step read from the clause just before, when that clause named one box.
    pub(super) box_clause: Option<usize>,
    pub(super) last_room: Option<String>,
    pub(super) steps_so_far: usize,
}

pub(super) enum ClauseReading {
    Steps(Vec<(Step, Source)>),
    /// A photo of the box the clause before named: one step with it (the index of the step
    /// that clause gave, when it gave one).
    PhotoOfLastBox(String, Option<usize>),
    Ask(Asked, Vec<String>),
    Nothing,
}

pub(super) fn read_clause(
    grounder: &Grounder,
    clause: &[String],
    world: &World,
    context: &mut Context,
) -> Result<ClauseReading, StepError> {
    let quantities = find_quantities(clause);
    let colours: Vec<&str> = clause
        .iter()
        .map(String::as_str)
        .filter(|w| is_colour_word(w))
        .collect();
    let box_noun = clause.iter().any(|w| BOX_NOUNS.contains(&w.as_str()));
    let room_noun = clause.iter().any(|w| ROOM_NOUNS.contains(&w.as_str()));
    let photo_word = clause.iter().any(|w| PHOTO_WORDS.contains(&w.as_str()));
    let step_index = context.steps_so_far;
    let result = read_clause_inner(
        grounder,
        clause,
        world,
        context,
        &quantities,
        &colours,
        box_noun,
        room_noun,
        photo_word,
    )?;
    // A box named with its colour is what a later "take a photo (of it)" is about.
    context.box_clause = None;
    if box_noun {
        if let [colour] = colours[..] {
            context.last_box = Some(colour.to_string());
            if matches!(&result, ClauseReading::Steps(s) if s.len() == 1) {
                context.box_clause = Some(step_index);
            }
        }
    }
    if room_noun {
        if let [colour] = colours[..] {
            context.last_room = Some(colour.to_string());
        }
    }
    Ok(result)
}

#[allow(clippy::too_many_arguments)]
fn read_clause_inner(
    grounder: &Grounder,
    clause: &[String],
    world: &World,
    context: &Context,
    quantities: &[Quantity],
    colours: &[&str],
    box_noun: bool,
    room_noun: bool,
    photo_word: bool,
) -> Result<ClauseReading, StepError> {
    let content = clause.iter().any(|w| {
        !FILLERS.contains(&w.as_str()) && !OPENERS.contains(&w.as_str())
            || direction_of(w).is_some()
    });
    if !content {
        return Ok(ClauseReading::Nothing);
    }
    if let Some(word) = clause
        .iter()
        .find(|w| OTHER_COLOUR_WORDS.contains(&w.as_str()))
    {
        let names = |v: Vec<&str>| v.join(", ");
        return Err(StepError::NoSuchColour {
            word: word.clone(),
            rooms: names(world.rooms.iter().map(|r| r.colour.as_str()).collect()),
            boxes: names(world.boxes.iter().map(|b| b.colour.as_str()).collect()),
        });
    }
    match read_flight_verb(clause, quantities) {
        Some(VerbReading::Step(Step::Hover { seconds })) if seconds > MAX_DURATION_S => {
            return Err(StepError::TooLong { seconds })
        }
        Some(VerbReading::Step(s)) => return Ok(ClauseReading::Steps(vec![(s, Source::Rule)])),
        Some(VerbReading::Qualifier) => return Ok(ClauseReading::Nothing),
        None => {}
    }
    let direction = clause.iter().any(|w| direction_of(w).is_some());
    let refers_back = clause
        .iter()
        .any(|w| matches!(w.as_str(), "it" | "that" | "this" | "them"));
    if colours.is_empty() && photo_word && refers_back && !room_noun {
        // "take a picture of it" after a clause about a coloured box.
        if let Some(c) = &context.last_box {
            return Ok(ClauseReading::PhotoOfLastBox(c.clone(), context.box_clause));
        }
    }
    if colours.is_empty() && quantities.is_empty() && !direction {
        if box_noun {
            if let Some(c) = &context.last_box {
                return Ok(if photo_word {
                    ClauseReading::PhotoOfLastBox(c.clone(), context.box_clause)
                } else {
                    ClauseReading::Steps(vec![(Step::Photo(c.clone()), Source::Rule)])
                });
            }
            return Ok(ask_or_take(Asked::Box, world));
        }
        if room_noun {
            if let Some(c) = &context.last_room {
                return Ok(ClauseReading::Steps(vec![(
                    Step::Room(c.clone()),
                    Source::Rule,
                )]));
            }
            return Ok(ask_or_take(Asked::Room, world));
        }
        if photo_word {
            // "capture an image right here": a photo of nothing named is taken where the
            // drone is, or of the box the clause just before named.
            if let (Some(c), Some(i)) = (&context.last_box, context.box_clause) {
                return Ok(ClauseReading::PhotoOfLastBox(c.clone(), Some(i)));
            }
            return Ok(ClauseReading::Steps(vec![(Step::TakePhoto, Source::Rule)]));
        }
    }
    let amount = quantities
        .iter()
        .find(|q| !matches!(q.unit, Some(Unit::Seconds | Unit::Degrees)))
        .copied();
    if !direction && !box_noun && !room_noun && !photo_word && colours.is_empty() {
        // "fly and take a picture...": a verb alone, with nowhere to go, adds nothing.
        if quantities.is_empty() && clause.len() <= 2 {
            return Ok(ClauseReading::Nothing);
        }
    }
    let text = model_text(clause, amount);
    let (unit, argument, confidence, task) = match grounder.ground(&text, world) {
        Ok(g) => match colour_named(g.unit, &g.argument, colours) {
            Some(c) => {
                let task = IndoorTask::from_grounding(g.unit, &c, world)
                    .map_err(IndoorGroundingError::from)?;
                (g.unit, c, g.confidence, task)
            }
            None => (g.unit, g.argument, g.confidence, g.task),
        },
        Err(IndoorGroundingError::LowConfidence {
            unit,
            argument,
            confidence,
            ..
        }) if confidence >= AGREEMENT_FLOOR
            && agrees(
                unit,
                &colour_named(unit, &argument, colours).unwrap_or_else(|| argument.clone()),
                clause,
                colours,
                photo_word,
                room_noun,
            ) =>
        {
            let argument = colour_named(unit, &argument, colours).unwrap_or(argument);
            let mut task = IndoorTask::from_grounding(unit, &argument, world)
                .map_err(IndoorGroundingError::from)?;
            // The model was unsure of its count, and the words give none: one cell.
            if let IndoorTask::Primitive { count, .. } = &mut task {
                *count = 1;
            }
            (unit, argument, confidence, task)
        }
        Err(e @ IndoorGroundingError::LowConfidence { .. })
            if room_noun && !photo_word && !box_noun && quantities.is_empty() =>
        {
            // "come back to the red room": the model is unsure, but the words name one room
            // and no photo, box or amount; the room is theirs (a direction said on the way,
            // "back" or "left into", is how to get there).
            match colours.split_first() {
                Some((&c, rest)) if rest.iter().all(|r| *r == c) => {
                    let task = IndoorTask::from_grounding(CallableUnit::AgentInRoom, c, world)
                        .map_err(IndoorGroundingError::from)?;
                    let steps = goal_steps(&task, world).expect("a room is a goal");
                    return Ok(ClauseReading::Steps(
                        steps.into_iter().map(|s| (s, Source::Rule)).collect(),
                    ));
                }
                _ => return Err(e.into()),
            }
        }
        Err(e @ IndoorGroundingError::LowConfidence { .. })
            if colours.is_empty() && !photo_word && !room_noun && !box_noun =>
        {
            // "go higher": the model is unsure, but the words name one direction and
            // nothing else; the move is theirs (one cell unless an amount is given).
            let dirs: Vec<Direction> = named_directions(clause);
            match dirs.split_first() {
                Some((&d, rest)) if rest.iter().all(|r| *r == d) => {
                    let cells = match amount {
                        Some(q) => checked_cells(&q, d, world)?,
                        None => 1,
                    };
                    check_within_room(d, cells, world)?;
                    let step = Step::Move {
                        direction: d,
                        cells,
                    };
                    return Ok(ClauseReading::Steps(vec![(step, Source::Rule)]));
                }
                _ => return Err(e.into()),
            }
        }
        Err(e) => return Err(e.into()),
    };
    let source = Source::Model {
        unit,
        argument: argument.clone(),
        confidence,
    };
    let steps = match (goal_steps(&task, world), task) {
        (Some(steps), _) => steps,
        (None, IndoorTask::Primitive { action, count }) => match Direction::of_action(action) {
            None => {
                // "take a photo of it" right after a clause about a coloured box.
                if let (Some(c), Some(i)) = (&context.last_box, context.box_clause) {
                    return Ok(ClauseReading::PhotoOfLastBox(c.clone(), Some(i)));
                }
                vec![Step::TakePhoto]
            }
            Some(guessed) => {
                // The words name one direction: that is the move's, whatever the model
                // made of a direction and a count it never saw together.
                let named: Vec<Direction> = named_directions(clause);
                let direction = match named.split_first() {
                    Some((&d, rest)) if rest.iter().all(|r| *r == d) => d,
                    _ => guessed,
                };
                let cells = match amount {
                    Some(q) => checked_cells(&q, direction, world)?,
                    None => count,
                };
                check_within_room(direction, cells, world)?;
                vec![Step::Move { direction, cells }]
            }
        },
        (None, _) => unreachable!("goal_steps reads every goal task"),
    };
    let mut steps: Vec<(Step, Source)> = steps.into_iter().map(|s| (s, source.clone())).collect();
    // "land in the green room": there, then down.
    if clause.iter().any(|w| w == "land") && steps.iter().all(|(s, _)| s.is_goal()) {
        steps.push((Step::Land, Source::Rule));
    }
    Ok(ClauseReading::Steps(steps))
}

/// The colour the clause names, when the model read a room or a box of another colour: a
/// clause that names one colour means that one ("take a photo of cube b" read as `green`
/// when training never put "blue" with a lone box), as a move's direction is the words'.
fn colour_named(unit: CallableUnit, argument: &str, colours: &[&str]) -> Option<String> {
    if !matches!(unit, CallableUnit::PhotoInDrone | CallableUnit::AgentInRoom) {
        return None;
    }
    let (first, rest) = colours.split_first()?;
    (rest.iter().all(|c| c == first) && *first != argument).then(|| first.to_string())
}

/// The colour of the box a clause names when the next clause photographs nothing else
/// ("take a photo", "take a picture of it"), and the clause itself asks for no photo, room,
/// move or amount of its own.
pub(super) fn box_then_photo(clause: &[String], next: Option<&[String]>) -> Option<String> {
    let next = next?;
    let words = |c: &[String], list: &[&str]| c.iter().any(|w| list.contains(&w.as_str()));
    let colours: Vec<&String> = clause.iter().filter(|w| is_colour_word(w)).collect();
    let [colour] = colours[..] else {
        return None;
    };
    let plain = words(clause, BOX_NOUNS)
        && !words(clause, PHOTO_WORDS)
        && !words(clause, ROOM_NOUNS)
        && find_quantities(clause).is_empty();
    let bare_photo = words(next, PHOTO_WORDS)
        && !next.iter().any(|w| is_colour_word(w))
        && !words(next, ROOM_NOUNS)
        && !words(next, BOX_NOUNS)
        && next.iter().all(|w| direction_of(w).is_none());
    (plain && bare_photo).then(|| colour.clone())
}

pub(super) fn step_colour(step: &Step) -> Option<&str> {
    match step {
        Step::Photo(c) | Step::Room(c) => Some(c),
        _ => None,
    }
}

/// A box colour the world lacks refuses the step, as the grounder would.
pub(super) fn check_colour_in_world(colour: &str, world: &World) -> Result<(), StepError> {
    crate::indoor::task::box_named(world, colour)
        .map(drop)
        .map_err(|e| StepError::Grounding(IndoorGroundingError::Task(e)))
}

fn ask_or_take(about: Asked, world: &World) -> ClauseReading {
    let choices: Vec<String> = match about {
        Asked::Room => world.rooms.iter().map(|r| r.colour.clone()).collect(),
        Asked::Box => world.boxes.iter().map(|b| b.colour.clone()).collect(),
    };
    match (&choices[..], about) {
        ([only], Asked::Room) => {
            ClauseReading::Steps(vec![(Step::Room(only.clone()), Source::Rule)])
        }
        ([only], Asked::Box) => {
            ClauseReading::Steps(vec![(Step::Photo(only.clone()), Source::Rule)])
        }
        _ => ClauseReading::Ask(about, choices),
    }
}
