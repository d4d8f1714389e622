//! What a map's landmarks are called and how people describe them: map files (`landmark_map`),
//! trigrams (`lexical`), categories (`describe`, with `countries` and `gloss`), kind
//! words (`everyday`, over OSM's own vocabulary in `osm_kinds`), and which words of a command spell a name (`gazetteer`).

pub mod countries;
pub mod describe;
pub mod everyday;
pub mod gazetteer;
pub mod gloss;
pub mod landmark_map;
pub mod lexical;
pub mod osm_kinds;
