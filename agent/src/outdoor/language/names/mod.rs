//! What a map's landmarks are called and how people describe them: map files (`landmark_map`),
//! trigrams (`lexical`), categories (`describe`, with `countries` and `gloss`), everyday kind
//! words (`everyday`), and which words of a command spell a name (`gazetteer`).

pub mod countries;
pub mod describe;
pub mod everyday;
pub mod gazetteer;
pub mod gloss;
pub mod landmark_map;
pub mod lexical;
