//! The front end around the I-DRAGGN grounder: a command as people say it -> the steps it
//! chains, each grounded, or a question when it leaves out which room or box, or one
//! refusal naming the step that cannot be done (nothing is flown halfway).
//!
//! Per clause: the flight verbs by rule (`verbs`); "the room" / "the box" with no colour
//! asked about (or, in a world with one, taken); everything else — rooms, boxes, photos and
//! moves — through the neural grounder, whose move count is then replaced by the amount the
//! clause says (digits, number words, metres), which the model could not read past six.

use super::clause::{
    box_then_photo, check_colour_in_world, read_clause, step_colour, ClauseReading, Context,
};
use super::clauses::split_clauses;
use super::errors::CommandError;
use super::lexicon;
use super::numbers::{find_quantities, number_words};
use super::question::Question;
use super::spelling::{Speller, Spelling};
use super::step::{Direction, Source, Step};
use super::tidy::{
    coloured_block_is_a_box, drop_emphatic_right, expand_colour_letters, strip_politeness,
};
use super::words::{split_words, BREAK};
use crate::indoor::language::Grounder;
use crate::indoor::world::{World, PALETTE, UNPAINTABLE_COLOUR_WORDS};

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

pub struct CommandReader {
    grounder: Grounder,
    speller: Speller,
}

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
        let speller = Speller::new(preferred, model_words.iter().map(String::as_str))
            .with_rule_words(lexicon::DIRECTION_WORDS.iter().map(|(w, _)| *w));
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
        coloured_block_is_a_box(&mut words);
        let words = drop_emphatic_right(strip_politeness(words));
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
            let read =
                read_clause(&self.grounder, &clause, world, &mut context).map_err(|reason| {
                    CommandError::Step {
                        index: steps.len() + 1,
                        clause: text.clone(),
                        reason,
                    }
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
}
