//! When a guess the grounder is unsure of is still taken: the clause's own words name the
//! same thing.

use super::lexicon::{named_directions, BOX_NOUNS};
use super::step::Direction;
use crate::indoor::CallableUnit;

/// A guess below the grounder's threshold is still taken, down to this probability, when
/// the clause's own words say the same: a clause is shorter than the commands the model was
/// trained on, and less sure for it, not more often wrong.
pub const AGREEMENT_FLOOR: f32 = 0.2;

/// Whether the clause's words name what the model guessed: its colours, a photo word for a
/// photo, a room word for a room, the direction of a move.
pub(super) fn agrees(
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
            let dirs: Vec<Direction> = named_directions(clause);
            colours.is_empty() && !dirs.is_empty() && dirs.iter().all(|d| d.name() == unit.name())
        }
    }
}
