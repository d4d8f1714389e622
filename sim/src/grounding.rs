//! The grounder the twin flies with: the agent's neural indoor grounder, behind the plain
//! function type `fly` takes.

use crate::fly::Grounded;
use aerie_agent::world::World;

/// TEMPORARY until the neural grounder lands on main: refuses every command.
pub fn neural() -> Result<impl Fn(&str, &World) -> Result<Grounded, String>, String> {
    Ok(|_command: &str, _world: &World| Err("the neural grounder is not merged yet".to_string()))
}
