//! The grounders the twin flies with: the agent's neural indoor grounder (shipped weights)
//! alone, and the agent's front end around it (chains, verbs, amounts, spelling), behind the
//! plain function types `fly` and `fly_steps` take, so tests can pass their own.

use aerie_agent::indoor::command::{CommandReader, Outcome, Step};
use aerie_agent::indoor::language::{Grounder, IndoorGrounding};
use aerie_agent::indoor::world::World;

/// Loads the shipped grounder; its errors become the failure text `fly` reports.
pub fn neural() -> Result<impl Fn(&str, &World) -> Result<IndoorGrounding, String>, String> {
    let grounder = Grounder::builtin().map_err(|e| format!("cannot load the grounder: {e}"))?;
    Ok(move |command: &str, world: &World| {
        grounder
            .ground(command, world)
            .map_err(|e| format!("cannot ground {command:?}: {e}"))
    })
}

/// The agent's front end around the same grounder: a command -> the steps it chains. A
/// question back ("which room: red, green or blue?") is reported as why it cannot fly.
pub fn front_end() -> Result<impl Fn(&str, &World) -> Result<Vec<Step>, String>, String> {
    let grounder = Grounder::builtin().map_err(|e| format!("cannot load the grounder: {e}"))?;
    let reader = CommandReader::new(grounder);
    Ok(move |command: &str, world: &World| {
        let reading = reader
            .read(command, world)
            .map_err(|e| format!("cannot ground {command:?}: {e}"))?;
        match reading.outcome {
            Outcome::Steps(steps) => Ok(steps.into_iter().map(|r| r.step).collect()),
            Outcome::Ask(q) => Err(format!("{command:?} leaves it open: {q}")),
        }
    })
}
