//! Training: corpora as lifted sentences (`ltl_corpus`), landmark substitution (`augment`),
//! the generator (`generate`, `noise`, `synthetic`), splits (`dataset`), the MiniLM heads' training
//! (`minilm_train`, with the joint grounder's constants on its validation commands), the
//! resolvers' constants (`tune`), and the cross-city protocol (`cross_city`: heads trained
//! on some cities, scored on another).

pub mod augment;
pub mod cross_city;
pub mod dataset;
pub mod generate;
pub mod ltl_corpus;
pub mod minilm_train;
pub mod noise;
pub mod synthetic;
pub mod tune;
