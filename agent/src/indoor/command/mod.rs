//! Indoor commands the way people give them: chains of clauses ("take a photo of the red
//! box, then go to the blue room"), the basic flight verbs, amounts in digits, words and
//! metres, misspellings, and a question back when a command leaves out which room or box.
//! The I-DRAGGN grounder (`indoor::language`) still grounds every clause about a room, a
//! box or a move; this front end splits, repairs and checks around it.
//!
//! `words` splits, `spelling` repairs, `tidy` drops politeness, `clauses` cuts and orders,
//! `numbers` reads amounts, `verbs` reads the flight verbs, `clause` grounds one clause (with
//! `agreement` for unsure guesses, `room_bounds` for amounts against the room and `question`
//! for what is left open), `reader` puts the clauses together into one reading, `errors`
//! says why a command cannot be done, `step` is the grounded step, `single` reads a whole
//! command with the grounder alone (the baseline), and `blind_eval` scores either on a
//! labelled set of commands.

mod agreement;
pub mod blind_eval;
mod clause;
pub mod clauses;
pub mod errors;
pub mod lexicon;
pub mod numbers;
pub mod question;
pub mod reader;
mod room_bounds;
pub mod single;
pub mod spelling;
pub mod step;
mod tidy;
pub mod verbs;
pub mod words;

pub use errors::{CommandError, StepError};
pub use question::{Asked, Question};
pub use reader::{CommandReader, Outcome, ReadStep, Reading};
pub use step::{steps_text, Direction, Source, Step, Turn};
