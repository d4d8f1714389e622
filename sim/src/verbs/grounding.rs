//! The grounder the twin flies with: the agent's neural indoor grounder (shipped weights),
//! behind the plain function type `fly` takes so tests can pass their own.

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
