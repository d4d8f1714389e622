//! Outdoor commands to grounded LTL. A command about landmarks the models never saw ("go to
//! the medicine store but avoid the red bridge") is translated to a *lifted* formula whose
//! atoms are referring expressions copied from the input
//! (`F ( lm( medicine store )lm & ~ lm( red bridge )lm )`); each expression is then resolved
//! to the landmark of the map (name -> OSM tags) it most resembles, giving the grounded
//! formula (`F ( cvs & ~ red_bridge )`).
//!
//! - map side: `landmarks` (map files, the evaluation contract's naming rules), `describe`
//!   (name / address / description categories), `lexical` (trigrams, tf-idf), `embed`
//!   (all-MiniLM-L6-v2 in candle), `index` (per-map vectors, cached on disk; acronyms and
//!   streets), `everyday` (everyday words for OSM kinds: "sweet shop" = `shop=confectionery`),
//!   `resolve` (the resolvers), `tune` (choosing their constants on the augmentation maps),
//!   `gazetteer` (which words of a command spell a name of the map, a hint to the span head);
//! - language side: `corpus` (training corpora as lifted sentences), `augment` and `dataset`
//!   (landmark substitution, splits), `generate`, `noise` and `synthetic` (the training generator; invented landmarks),
//!   `minilm` and `structure` (the default translator: frozen MiniLM word vectors under a span
//!   head and a role head), `encoder` (BiGRU), `tagger` (expression tagger + lifted-formula
//!   classifier), `copynet` (the landmark-resolution study's copy-attention seq2seq),
//!   `translate` (any of them, selectable), `model_io` (weights, metadata, training plumbing);
//! - together: `ground` (command -> grounding) and `eval` (the `eval landmarks` contract).

pub mod augment;
pub mod bert_forward;
pub mod copynet;
pub mod countries;
pub mod dataset;
pub mod describe;
pub mod embed;
pub mod encoder;
pub mod eval;
pub mod everyday;
pub mod gazetteer;
pub mod generate;
pub mod gloss;
pub mod ground;
pub mod index;
pub mod landmark_map;
pub mod lexical;
pub mod ltl_corpus;
pub mod minilm;
pub mod minilm_train;
pub mod model_io;
pub mod noise;
pub mod panel_linear;
pub mod resolve;
pub mod structure;
pub mod synthetic;
pub mod tagger;
pub mod translate;
pub mod tune;
