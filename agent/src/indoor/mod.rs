//! The indoor domain: the room (`world`: grid, rooms, boxes, floor; `floor`: its pattern), commands grounded to
//! tasks (`language`), the drone MDP over the room (`mdp`), and the planner that turns a task
//! into a `Plan` (`planner`), with a breadth-first baseline (`bfs`) and `x,y,z` cells as text
//! (`cell_text`); `landing` says where in a room the drone may set down on the floor. `eval`
//! is the `eval drone` protocol: the model alone on a corpus, and a reader end to end on
//! labelled commands.

pub mod bfs;
pub mod cell_text;
pub mod command;
pub mod eval;
pub mod floor;
pub mod landing;
pub mod language;
pub mod localise;
pub mod markers;
pub mod mdp;
pub mod picture;
pub mod planner;
pub mod sequence;
pub mod task;
pub mod world;

pub use planner::{plan_task, plan_task_to_land, IndoorPlan, PlanningError};
pub use task::{Action, CallableUnit, IndoorTask, TaskError};
