//! Outdoor commands to grounded LTL. A command about landmarks the models never saw ("go to
//! the medicine store but avoid the red bridge") is translated to a *lifted* formula whose
//! atoms are referring expressions copied from the input
//! (`F ( lm( medicine store )lm & ~ lm( red bridge )lm )`); each expression is then resolved
//! to the landmark of the map (name -> OSM tags) it most resembles, giving the grounded
//! formula (`F ( cvs & ~ red_bridge )`).
//!
//! - `landmarks`: map files and the naming rules of the evaluation contract;
//! - `describe`, `lexical`, `embed`, `index`, `resolve`: landmark resolution;

pub mod describe;
pub mod embed;
pub mod index;
pub mod landmarks;
pub mod lexical;
pub mod resolve;

pub mod augment;
pub mod copynet;
pub mod corpus;
pub mod dataset;
pub mod encoder;
pub mod eval;
pub mod ground;
pub mod model_io;
pub mod tagger;
pub mod translate;
pub mod tune;
