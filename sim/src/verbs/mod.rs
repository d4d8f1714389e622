//! The library side of the `aerie` binary's verbs, so tests call what the CLI calls: `fly`
//! (ground, plan and fly one command, judged from ground truth), `fly_mavlink` (the same chain
//! flown over MAVLink, judged from telemetry) and `bench`. `grounding`
//! loads the shipped grounder `fly` uses; `output` writes a flight's files.

pub mod bench;
pub mod fly;
pub mod fly_city;
pub mod fly_mavlink;
pub mod grounding;
pub mod localisation;
pub mod output;
pub mod record;
