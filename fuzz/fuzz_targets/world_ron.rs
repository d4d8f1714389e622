//! World files from arbitrary RON; a world that validates must also be plannable without a
//! panic (a goal per room), as the `fly` verb would do with it.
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
    // Planning is linear in the cells per sweep; keep the fuzzer fast on big grids.
    if world.cells().count() > 1024 {
        return;
    }
    for room in 0..world.rooms.len() {
        let _ = plan_task(&world, &IndoorTask::AgentInRoom { room }, world.start);
    }
});
