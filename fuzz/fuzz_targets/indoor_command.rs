//! The indoor command path on arbitrary text: ground in the demonstration room (the
//! grounder alone, and the front end around it), then plan whatever was grounded. Refusals
//! and questions are fine; panics are not.
#![no_main]
use aerie_agent::indoor::planner::plan_task;
use aerie_agent::indoor::sequence::plan_sequence;
use aerie_agent::indoor::world::World;
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fuzz_target!(|data: &[u8]| {
    static WORLD: OnceLock<World> = OnceLock::new();
    let world = WORLD.get_or_init(World::demo_room);
    let command = String::from_utf8_lossy(data);
    if let Ok(g) = aerie_fuzz::grounder().ground(&command, world) {
        let _ = plan_task(world, &g.task, world.start);
    }
    if let Ok(reading) = aerie_fuzz::command_reader().read(&command, world) {
        if let Some(steps) = reading.steps() {
            let _ = plan_sequence(world, &steps, world.start);
        }
    }
});
