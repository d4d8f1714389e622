//! Indoor commands the way people give them: chains of clauses ("take a photo of the red
//! box, then go to the blue room"), the basic flight verbs, amounts in digits, words and
//! metres, misspellings, and a question back when a command leaves out which room or box.
//! The I-DRAGGN grounder (`indoor::language`) still grounds every clause about a room, a
//! box or a move; this front end splits, repairs and checks around it.
//!
//! `words` splits, `spelling` repairs, `clauses` cuts and orders, `numbers` reads amounts,
//! `verbs` reads the flight verbs, `reader` puts them together with the grounder, `step` is
//! the grounded step, `single` reads a whole command with the grounder alone (the baseline),
//! and `blind_eval` scores either on a labelled set of commands.

pub mod blind_eval;
pub mod clauses;
pub mod lexicon;
pub mod numbers;
pub mod reader;
pub mod single;
pub mod spelling;
pub mod step;
pub mod verbs;
pub mod words;

pub use reader::{
    Asked, CommandError, CommandReader, Outcome, Question, ReadStep, Reading, Source,
};
pub use step::{steps_text, Direction, Step, Turn};
