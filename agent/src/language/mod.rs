//! Natural language to tasks. `indoor` grounds drone commands to reward functions
//! (callable unit + argument); text handling shared by the models lives in `text`.

pub mod indoor;
pub mod outdoor;
pub mod seeded;
pub mod text;
