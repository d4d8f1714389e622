//! Training: corpora as lifted sentences (`ltl_corpus`), landmark substitution (`augment`),
//! the generator (`generate`, `noise`, `synthetic`), splits (`dataset`), the MiniLM heads' training
//! (`minilm_train`) and the resolvers' constants (`tune`).

pub mod augment;
pub mod dataset;
pub mod generate;
pub mod ltl_corpus;
pub mod minilm_train;
pub mod noise;
pub mod synthetic;
pub mod tune;
