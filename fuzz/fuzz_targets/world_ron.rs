//! World files from arbitrary RON; a small world that validates must also be plannable
//! without a panic (a goal in its first room), as the `fly` verb would do with it.
#![no_main]
use aerie_agent::indoor::planner::plan_task;
use aerie_agent::indoor::world::World;
use aerie_agent::indoor::IndoorTask;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(world) = World::from_ron_str(text, "<fuzz>") else {
        return;
    };
    // Instrumented value iteration takes about 0.3 s on the 196-cell seed world; small
    // worlds keep the fuzzer at hundreds of inputs a second.
    if world.cells().count() > 64 || world.rooms.is_empty() {
        return;
    }
    let _ = plan_task(&world, &IndoorTask::AgentInRoom { room: 0 }, world.start);
});
