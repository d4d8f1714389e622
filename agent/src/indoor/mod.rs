//! The indoor domain: tasks grounded from commands, the drone MDP over a world, and the
//! planner that turns a task into a `Plan`.

pub mod drone_mdp;
pub mod planner;
pub mod task;

pub use planner::{plan_task, IndoorPlan, PlanningError};
pub use task::{Action, CallableUnit, IndoorTask, TaskError};
