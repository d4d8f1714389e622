//! Outdoor commands to grounded LTL. A command about landmarks the models never saw ("go to
//! the medicine store but avoid the red bridge") is translated to a *lifted* formula whose
//! atoms are referring expressions copied from the input
//! (`F ( lm( medicine store )lm & ~ lm( red bridge )lm )`); each expression is then resolved
//! to the landmark of the map (name -> OSM tags) it most resembles, giving the grounded
//! formula (`F ( cvs & ~ red_bridge )`).
//!
//! Rooms, bottom-up (each uses only those above it in this list, `scripts/check-module-cycles.py`
//! holds them to it):
//! - [`rules`]: the switches of the hand-written rule families (all on; the ablation turns
//!   them off one by one);
//! - [`lifted`]: a sentence with its referring-expression spans and its formula over slots;
//! - [`names`]: what a map's landmarks are called and how people describe them (map files and
//!   the evaluation contract's naming rules, trigrams, categories, glosses, everyday kind words,
//!   the gazetteer hint);
//! - [`encoder`]: all-MiniLM-L6-v2 (candle's weights, our own forward pass);
//! - [`resolve`]: referring expression -> landmark (the resolvers over a per-map index);
//! - [`translate`]: command -> lifted formula (the default MiniLM heads, the BiGRU tagger,
//!   CopyNet), their weights and metadata;
//! - [`ground`]: command -> grounded formula, or a question or a named refusal;
//! - [`eval`]: the `eval landmarks` contract; [`ablation`]: it again with each rule family off;
//! - [`train`]: training data (corpora, substitution, the generator, noise) and training.

pub mod ablation;
pub mod encoder;
pub mod eval;
pub mod ground;
pub mod lifted;
pub mod names;
pub mod resolve;
pub mod rules;
pub mod train;
pub mod translate;
