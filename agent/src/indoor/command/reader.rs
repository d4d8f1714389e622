//! The front end around the I-DRAGGN grounder: a command as people say it -> the steps it
//! chains, each grounded, or a question when it leaves out which room or box, or one
//! refusal naming the step that cannot be done (nothing is flown halfway).
//!
//! Per clause: the flight verbs by rule (`verbs`); "the room" / "the box" with no colour
//! asked about (or, in a world with one, taken); everything else — rooms, boxes, photos and
//! moves — through the neural grounder, whose move count is then replaced by the amount the
//! clause says (digits, number words, metres), which the model could not read past six.

use super::clauses::split_clauses;
use super::lexicon::{
    self, direction_of, BOX_NOUNS, FILLERS, OPENERS, OTHER_COLOUR_WORDS, PHOTO_WORDS, ROOM_NOUNS,
};
use super::numbers::{find_quantities, number_words, Quantity, Unit};
use super::spelling::{Speller, Spelling};
use super::step::{goal_steps, Direction, Step};
use super::verbs::{read_flight_verb, VerbReading};
use super::words::{split_words, BREAK};
use crate::indoor::language::{Grounder, IndoorGroundingError};
use crate::indoor::world::{is_colour_word, World, PALETTE, UNPAINTABLE_COLOUR_WORDS};
use crate::indoor::{CallableUnit, IndoorTask};
use crate::vehicle::MAX_DURATION_S;
use std::fmt;

/// What the command is about when it must ask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Asked {
    Room,
    Box,
}

impl Asked {
    pub fn name(self) -> &'static str {
        match self {
            Self::Room => "room",
            Self::Box => "box",
        }
    }
}

/// A question back to the user instead of a guess: "which room: red, green or blue?".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Question {
    pub about: Asked,
    pub choices: Vec<String>,
    /// The clause that left it open.
    pub clause: String,
}

impl fmt::Display for Question {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let choices = match self.choices.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        write!(f, "which {}: {choices}?", self.about.name())
    }
}

/// Where a step came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The flight-verb rules, or an asked-for thing the world has only one of.
    Rule,
    /// The neural grounder's callable unit and argument, with its confidence.
    Model {
        unit: CallableUnit,
        argument: String,
        confidence: f32,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct ReadStep {
    pub step: Step,
    /// The clause the step was read from, as it was given to the reader.
    pub clause: String,
    pub source: Source,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Steps(Vec<ReadStep>),
    Ask(Question),
}

/// The reading and what the reader did to get there (spelling repaired, words ignored).
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    pub outcome: Outcome,
    pub notes: Vec<String>,
}

impl Reading {
    pub fn steps(&self) -> Option<Vec<Step>> {
        match &self.outcome {
            Outcome::Steps(s) => Some(s.iter().map(|r| r.step.clone()).collect()),
            Outcome::Ask(_) => None,
        }
    }
}

/// Why one step cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    #[error(transparent)]
    Grounding(#[from] IndoorGroundingError),
    #[error(
        "a move {direction} of {cells} cells ({metres:.2} m) would pass {wall}: the room is \
         {size} cells ({size_m:.2} m) {extent}"
    )]
    PastWall {
        direction: &'static str,
        cells: u32,
        metres: f64,
        wall: &'static str,
        size: i32,
        size_m: f64,
        extent: &'static str,
    },
    #[error("a hover of {seconds} s is longer than the drone may hold ({MAX_DURATION_S} s)")]
    TooLong { seconds: f64 },
    #[error("a move of no distance ({amount}) is not a move")]
    NoDistance { amount: String },
    #[error("this world has nothing {word} (rooms: {rooms}; boxes: {boxes})")]
    NoSuchColour {
        word: String,
        rooms: String,
        boxes: String,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    #[error("the command is empty")]
    Empty,
    #[error(
        "no word of {command:?} names a room, a box, a move or a flight verb this drone knows"
    )]
    NothingUnderstood { command: String },
    #[error("step {index} ({clause:?}) cannot be done, so nothing is flown: {reason}")]
    Step {
        /// 1-based, in the order the steps would be flown.
        index: usize,
        clause: String,
        reason: StepError,
    },
}

pub struct CommandReader {
    grounder: Grounder,
    speller: Speller,
}

/// The most cells one clause may move; past it the count is the model's own range anyway.
const MODEL_MAX_COUNT: f64 = 6.0;

impl CommandReader {
    pub fn new(grounder: Grounder) -> Self {
        let colours = PALETTE
            .iter()
            .map(|c| c.word)
            .chain(UNPAINTABLE_COLOUR_WORDS);
        let model_words: Vec<String> = grounder
            .predictor()
            .vocab()
            .tokens()
            .iter()
            .skip(2)
            .cloned()
            .collect();
        let preferred: Vec<&str> = colours
            .chain(lexicon::all_words())
            .chain(number_words())
            .collect();
        let speller = Speller::new(preferred, model_words.iter().map(String::as_str));
        Self { grounder, speller }
    }

    pub fn grounder(&self) -> &Grounder {
        &self.grounder
    }

    pub fn read(&self, command: &str, world: &World) -> Result<Reading, CommandError> {
        let raw = split_words(command);
        if raw.iter().all(|w| w == BREAK) {
            return Err(CommandError::Empty);
        }
        let mut notes = Vec::new();
        let mut words = Vec::with_capacity(raw.len());
        for w in raw {
            if w == BREAK {
                words.push(w);
                continue;
            }
            match self.speller.read(&w) {
                Spelling::Known => words.push(w),
                Spelling::Corrected(c) => {
                    notes.push(format!("read {w:?} as {c:?}"));
                    words.push(c);
                }
                Spelling::Unknown => notes.push(format!("ignored {w:?} (like no word I know)")),
            }
        }
        expand_colour_letters(&mut words);
        let words = strip_politeness(words);
        let clauses = split_clauses(&words);
        let mut steps: Vec<ReadStep> = Vec::new();
        let mut context = Context::default();
        let mut question = None;
        let mut clauses = clauses.into_iter().peekable();
        while let Some(clause) = clauses.next() {
            context.steps_so_far = steps.len();
            // "fly to the green cube, take a photo": a box named by its colour and then a
            // photo of nothing else is one step, a photo of that box.
            if let Some(colour) = box_then_photo(&clause, clauses.peek().map(Vec::as_slice)) {
                let next = clauses.next().expect("peeked");
                let text = format!("{} + {}", clause.join(" "), next.join(" "));
                context.last_box = Some(colour.clone());
                let step = Step::Photo(colour);
                if steps.last().is_none_or(|l| l.step != step) {
                    if let Some(c) = step_colour(&step) {
                        check_colour_in_world(c, world).map_err(|reason| CommandError::Step {
                            index: steps.len() + 1,
                            clause: text.clone(),
                            reason,
                        })?;
                    }
                    steps.push(ReadStep {
                        step,
                        clause: text,
                        source: Source::Rule,
                    });
                }
                continue;
            }
            let text = clause.join(" ");
            let read = self
                .read_clause(&clause, world, &mut context)
                .map_err(|reason| CommandError::Step {
                    index: steps.len() + 1,
                    clause: text.clone(),
                    reason,
                })?;
            match read {
                ClauseReading::Steps(new) => {
                    for (step, source) in new {
                        // "hover over the blue box and take a picture of the blue box": one
                        // goal said twice in a row is one step.
                        if step.is_goal() && steps.last().is_some_and(|l| l.step == step) {
                            continue;
                        }
                        steps.push(ReadStep {
                            step,
                            clause: text.clone(),
                            source,
                        });
                    }
                }
                ClauseReading::PhotoOfLastBox(colour, box_step) => match steps.len().checked_sub(1)
                {
                    Some(i) if steps[i].step == Step::Photo(colour.clone()) => {}
                    Some(i) if box_step == Some(i) => {
                        let last = &mut steps[i];
                        last.step = Step::Photo(colour);
                        last.clause = format!("{} + {text}", last.clause);
                    }
                    _ => steps.push(ReadStep {
                        step: Step::Photo(colour),
                        clause: text.clone(),
                        source: Source::Rule,
                    }),
                },
                ClauseReading::Ask(about, choices) => {
                    question.get_or_insert(Question {
                        about,
                        choices,
                        clause: text.clone(),
                    });
                }
                ClauseReading::Nothing => notes.push(format!("nothing to do in {text:?}")),
            }
        }
        // "come down and land": the descent is the landing's, not a move of its own.
        let mut i = 0;
        while i + 1 < steps.len() {
            let bare_descent = steps[i].step
                == Step::Move {
                    direction: Direction::Down,
                    cells: 1,
                }
                && find_quantities(&split_words(&steps[i].clause)).is_empty();
            if bare_descent && steps[i + 1].step == Step::Land {
                steps.remove(i);
            } else {
                i += 1;
            }
        }
        if let Some(q) = question {
            return Ok(Reading {
                outcome: Outcome::Ask(q),
                notes,
            });
        }
        if steps.is_empty() {
            return Err(CommandError::NothingUnderstood {
                command: command.to_string(),
            });
        }
        Ok(Reading {
            outcome: Outcome::Steps(steps),
            notes,
        })
    }

    fn read_clause(
        &self,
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
        let result = self.read_clause_inner(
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
        &self,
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
        let (unit, argument, confidence, task) = match self.grounder.ground(&text, world) {
            Ok(g) => (g.unit, g.argument, g.confidence, g.task),
            Err(IndoorGroundingError::LowConfidence {
                unit,
                argument,
                confidence,
                ..
            }) if confidence >= AGREEMENT_FLOOR
                && agrees(unit, &argument, clause, colours, photo_word, room_noun) =>
            {
                let mut task = IndoorTask::from_grounding(unit, &argument, world)
                    .map_err(IndoorGroundingError::from)?;
                // The model was unsure of its count, and the words give none: one cell.
                if let IndoorTask::Primitive { count, .. } = &mut task {
                    *count = 1;
                }
                (unit, argument, confidence, task)
            }
            Err(e @ IndoorGroundingError::LowConfidence { .. })
                if colours.is_empty() && !photo_word && !room_noun && !box_noun =>
            {
                // "go higher": the model is unsure, but the words name one direction and
                // nothing else; the move is theirs (one cell unless an amount is given).
                let dirs: Vec<Direction> = clause.iter().filter_map(|w| direction_of(w)).collect();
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
                    let named: Vec<Direction> =
                        clause.iter().filter_map(|w| direction_of(w)).collect();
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
        let mut steps: Vec<(Step, Source)> =
            steps.into_iter().map(|s| (s, source.clone())).collect();
        // "land in the green room": there, then down.
        if clause.iter().any(|w| w == "land") && steps.iter().all(|(s, _)| s.is_goal()) {
            steps.push((Step::Land, Source::Rule));
        }
        Ok(ClauseReading::Steps(steps))
    }
}

/// A guess below the grounder's threshold is still taken, down to this probability, when
/// the clause's own words say the same: a clause is shorter than the commands the model was
/// trained on, and less sure for it, not more often wrong.
pub const AGREEMENT_FLOOR: f32 = 0.2;

/// Whether the clause's words name what the model guessed: its colours, a photo word for a
/// photo, a room word for a room, the direction of a move.
fn agrees(
    unit: CallableUnit,
    argument: &str,
    clause: &[String],
    colours: &[&str],
    photo_word: bool,
    room_noun: bool,
) -> bool {
    let named = |c: &str| colours.contains(&c);
    let only = |c: &[&str]| colours.iter().all(|x| c.contains(x));
    match unit {
        CallableUnit::AgentInRoom => {
            named(argument) && only(&[argument]) && room_noun && !photo_word
        }
        CallableUnit::PhotoInDrone => {
            let box_noun = clause.iter().any(|w| BOX_NOUNS.contains(&w.as_str()));
            named(argument) && only(&[argument]) && (photo_word || box_noun) && !room_noun
        }
        CallableUnit::PhotoInDroneAgentInRoom => argument
            .split_once('_')
            .is_some_and(|(b, r)| named(b) && named(r) && only(&[b, r]) && photo_word && room_noun),
        CallableUnit::TakePhoto => photo_word && colours.is_empty(),
        _ => {
            let dirs: Vec<Direction> = clause.iter().filter_map(|w| direction_of(w)).collect();
            colours.is_empty() && !dirs.is_empty() && dirs.iter().all(|d| d.name() == unit.name())
        }
    }
}

/// The colour of the box a clause names when the next clause photographs nothing else
/// ("take a photo", "take a picture of it"), and the clause itself asks for no photo, room,
/// move or amount of its own.
fn box_then_photo(clause: &[String], next: Option<&[String]>) -> Option<String> {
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

fn step_colour(step: &Step) -> Option<&str> {
    match step {
        Step::Photo(c) | Step::Room(c) => Some(c),
        _ => None,
    }
}

/// A box colour the world lacks refuses the step, as the grounder would.
fn check_colour_in_world(colour: &str, world: &World) -> Result<(), StepError> {
    crate::indoor::task::box_named(world, colour)
        .map(drop)
        .map_err(|e| StepError::Grounding(IndoorGroundingError::Task(e)))
}

/// "could you ...", "i want you to ...", "... for me": said to be polite, and no part of
/// the task; the model never saw them.
fn strip_politeness(words: Vec<String>) -> Vec<String> {
    const OPENINGS: [&[&str]; 8] = [
        &["could", "you"],
        &["can", "you"],
        &["would", "you"],
        &["will", "you"],
        &["i", "want", "you", "to"],
        &["i", "would", "like", "you", "to"],
        &["id", "like", "you", "to"],
        &["i", "need", "you", "to"],
    ];
    const ENDINGS: [&[&str]; 3] = [&["for", "me"], &["thanks"], &["thank", "you"]];
    let mut out: Vec<String> = Vec::with_capacity(words.len());
    let mut i = 0;
    'outer: while i < words.len() {
        let clause_start = out
            .last()
            .is_none_or(|w| w == BREAK || w == "then" || w == "and");
        if clause_start {
            for o in OPENINGS {
                if words[i..].starts_with_words(o) {
                    i += o.len();
                    continue 'outer;
                }
            }
        }
        for e in ENDINGS {
            let ends_clause = words
                .get(i + e.len())
                .is_none_or(|w| w == BREAK || w == "and" || w == "then");
            if words[i..].starts_with_words(e) && ends_clause {
                i += e.len();
                continue 'outer;
            }
        }
        out.push(words[i].clone());
        i += 1;
    }
    out
}

trait StartsWithWords {
    fn starts_with_words(&self, prefix: &[&str]) -> bool;
}

impl StartsWithWords for [String] {
    fn starts_with_words(&self, prefix: &[&str]) -> bool {
        self.len() >= prefix.len() && self.iter().zip(prefix).all(|(a, b)| a == b)
    }
}

/// "cube g", "the r box": a colour's first letter next to a box or room word is the colour.
fn expand_colour_letters(words: &mut [String]) {
    let noun = |w: Option<&String>| {
        w.is_some_and(|w| BOX_NOUNS.contains(&w.as_str()) || ROOM_NOUNS.contains(&w.as_str()))
    };
    for i in 0..words.len() {
        let colour = match words[i].as_str() {
            "r" => "red",
            "g" => "green",
            "b" => "blue",
            _ => continue,
        };
        let next_to_noun =
            noun(i.checked_sub(1).and_then(|j| words.get(j))) || noun(words.get(i + 1));
        if next_to_noun {
            words[i] = colour.to_string();
        }
    }
}

#[derive(Default)]
struct Context {
    /// The colour of the last box a clause named, for "take a photo of it" / "the box".
    last_box: Option<String>,
    /// Index of the step read from the clause just before, when that clause named one box.
    box_clause: Option<usize>,
    last_room: Option<String>,
    steps_so_far: usize,
}

enum ClauseReading {
    Steps(Vec<(Step, Source)>),
    /// A photo of the box the clause before named: one step with it (the index of the step
    /// that clause gave, when it gave one).
    PhotoOfLastBox(String, Option<usize>),
    Ask(Asked, Vec<String>),
    Nothing,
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

/// The clause as the model is given it: an amount it could not read (past six, a length, a
/// number word it never saw) becomes a small count in cells, as in its corpus; the count the
/// step takes comes from the amount itself.
fn model_text(clause: &[String], amount: Option<Quantity>) -> String {
    let Some(q) = amount else {
        return clause.join(" ");
    };
    let in_range = q.value.fract() == 0.0 && (1.0..=MODEL_MAX_COUNT).contains(&q.value);
    let replacement: Vec<String> = match q.unit {
        Some(Unit::Times) => clause[q.start..q.end].to_vec(),
        Some(Unit::Cells) if in_range => {
            vec![format!("{}", q.value as u32), clause[q.end - 1].clone()]
        }
        None if in_range => vec![format!("{}", q.value as u32)],
        _ => vec!["2".into(), "cells".into()],
    };
    clause[..q.start]
        .iter()
        .cloned()
        .chain(replacement)
        .chain(clause[q.end..].iter().cloned())
        .collect::<Vec<_>>()
        .join(" ")
}

fn checked_cells(q: &Quantity, direction: Direction, world: &World) -> Result<u32, StepError> {
    let cells = q.cells(&world.geometry, direction.is_vertical());
    if cells < 1.0 {
        return Err(StepError::NoDistance {
            amount: format!("{}", q.value),
        });
    }
    Ok(cells.min(u32::MAX as f64) as u32)
}

/// A move longer than the whole room along its axis cannot be what was meant: an error that
/// names the wall it would hit. A shorter one that meets a wall stops there (the planner says
/// so).
fn check_within_room(direction: Direction, cells: u32, world: &World) -> Result<(), StepError> {
    let g = &world.geometry;
    let (size, side, wall, extent) = match direction {
        Direction::Forward => (world.size.y, g.cell_side_m, "the front wall", "deep"),
        Direction::Back => (world.size.y, g.cell_side_m, "the back wall", "deep"),
        Direction::Left => (world.size.x, g.cell_side_m, "the left wall", "wide"),
        Direction::Right => (world.size.x, g.cell_side_m, "the right wall", "wide"),
        Direction::Up => (world.size.z, g.layer_height_m, "the ceiling", "high"),
        Direction::Down => (world.size.z, g.layer_height_m, "the floor", "high"),
    };
    if cells as i64 > size as i64 {
        return Err(StepError::PastWall {
            direction: direction.name(),
            cells,
            metres: cells as f64 * side,
            wall,
            size,
            size_m: size as f64 * side,
            extent,
        });
    }
    Ok(())
}
