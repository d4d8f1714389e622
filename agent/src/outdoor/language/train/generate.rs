//! A seeded generator of outdoor commands the way people type them, for training and for the
//! cross-city evaluation: many verbs, connectives and word orders for the three task shapes
//! (visit; visit then visit; visit while avoiding), filler ("please", "make sure to"),
//! manoeuvres that name no place ("turn left"), two sentences for one task, typos and odd
//! capitals, and expressions that are names, misspelt or partial names, descriptions
//! ("the chinese place", "the drug store") or addresses.
//!
//! Landmarks come from whatever maps the caller passes; training passes only the training
//! cities. Every phrase list is split: `Phrasing::Training` never draws the last fifth of any
//! list, `Phrasing::All` does, so a held-out evaluation meets wordings training never saw.

use crate::outdoor::language::names::describe::Categories;
use crate::outdoor::language::names::lexical::words;
use crate::outdoor::language::train::noise::{draw_casing, recase, slip, slip_words};
use crate::outdoor::language::translate::structure::{formula_of, Role};
use crate::ltl::Formula;
use crate::text::{atom_name, tokenize, tokenize_with_breaks, Break};
use rand::seq::IndexedRandom;
use rand::Rng;
use std::collections::BTreeMap;

/// Which share of the phrase lists a command may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phrasing {
    Training,
    All,
}

fn pick<'a>(rng: &mut impl Rng, list: &[&'a str], phrasing: Phrasing) -> &'a str {
    let usable = match phrasing {
        Phrasing::Training if list.len() >= 5 => &list[..list.len() - list.len() / 5],
        _ => list,
    };
    usable.choose(rng).expect("a non-empty phrase list")
}

const OPENERS: [&str; 18] = [
    "please",
    "hey drone",
    "ok",
    "alright",
    "i need you to",
    "can you",
    "could you please",
    "i want you to",
    "drone",
    "make sure to",
    "you should",
    "now",
    "go ahead and",
    "hi",
    "i'd like you to",
    "quick task",
    "would you",
    "so",
];
/// Clauses that say why, naming no place ("i want pizza, go to nice slice").
const ASIDES: &[&str] = &[
    "i want pizza",
    "im hungry",
    "i need coffee",
    "its urgent",
    "i am late",
    "the package is ready",
    "we need supplies",
    "it is raining",
    "i want to buy a book",
    "my friend is waiting",
    "i need groceries",
    "im starving",
    "the delivery is late",
    "lunch time",
    "i forgot my keys",
    "i need to buy bread",
    "the weather is nice",
    "we are out of milk",
    "i need medicine",
    "time to shop",
];
const CLOSERS: [&str; 14] = [
    "please",
    "thanks",
    "thank you",
    "now",
    "asap",
    "and land there",
    "and hover there",
    "and wait there",
    "quickly",
    "when you can",
    "and stay there",
    "if you can",
    "right away",
    "and take a picture",
];
const VISIT: &[&str] = &[
    "go to",
    "fly to",
    "head to",
    "head over to",
    "take me to",
    "navigate to",
    "get to",
    "travel to",
    "proceed to",
    "move to",
    "make your way to",
    "visit",
    "stop at",
    "stop by",
    "drop by",
    "swing by",
    "land at",
    "find",
    "reach",
    "bring me to",
    "fly over to",
    "go over to",
    "pay a visit to",
    "have dinner at",
    "grab lunch at",
    "get coffee at",
    "brunch at",
    "pick up the package at",
    "buy some bread at",
    "drop it off at",
    "deliver this to",
    "take this bag to",
    "go and see",
    "fly towards",
    "arrive at",
    "end up at",
    "go visit",
    "i want to go to",
    "i would like to go to",
    "lets go to",
    "get me to",
    "go find",
    "fly me to",
    "check out",
    "go",
    "drive to",
    "head on over to",
    "pop over to",
    "get yourself to",
    "set course for",
    "go check out",
    "fly on to",
    "take us to",
    "zip over to",
    "go on over to",
    "i need to get to",
    "fly out to",
    "hover at",
    "fly over",
    "go down to",
    "make a stop at",
    "run to",
    "go straight to",
    "find your way to",
    "take off for",
    "aim for",
];
/// "first A ... B": connectives that keep the order of the words.
const THEN: &[&str] = &[
    "then",
    "and then",
    "after that",
    "afterwards",
    "next",
    "and after that",
    "then after",
    "and next",
    "followed by",
    "and finally",
    "once there",
    "when you are done",
    "and later",
    "after which",
    "and once you are done",
    "subsequently",
    "after you get there",
    "and after",
    "and afterwards",
    "after this",
    "once finished there",
    "next up",
    "and lastly",
    "and straight after that",
    "and when that is done",
    "later",
    "then on to",
    "thereafter",
    "and when finished",
];
/// Words that open the second visit of a command in two sentences.
const SENTENCE_THEN: [&str; 8] = [
    "then",
    "after that",
    "next",
    "afterwards",
    "once done",
    "when done",
    "later",
    "and then",
];
/// Sequences written with the second place first: `{A}` is still visited first.
const REVERSED: &[&str] = &[
    "{B} is the last stop . before that {v} {A}",
    "end at {B} . {A} before that",
    "{B} last , {A} first",
    "{B} is the destination but hit {A} on the way",
    "{V} {B} . but first {v} {A}",
    "{V} {B} . before that stop at {A}",
    "on your way to {B} {v} {A}",
    "{B} is the last stop , before that {v} {A}",
    "{B} is the final destination but stop at {A} on the way",
    "end up at {B} but {v} {A} before that",
    "{V} {B} , but before that stop at {A}",
    "{B} is where you end but {v} {A} first",
    "on the way to {B} {v} {A}",
    "{V} {B} but on the way stop at {A}",
    "{V} {B} and on the way {v} {A}",
    "{V} {B} stopping at {A} on the way",
    "{V} {B} but {v} {A} first",
    "{V} {B} only after {A}",
    "before heading to {B} make a stop at {A}",
    "{V} {B} but stop at {A} first",
    "{V} {B} after visiting {A}",
    "before going to {B} stop at {A}",
    "before {B} , {v} {A}",
    "before {B} {v} {A}",
    "{V} {B} but first {v} {A}",
    "{V} {B} once you have been to {A}",
    "{V} {B} after you {v} {A}",
    "before you {v} {B} {v} {A}",
    "{V} {B} , but {v} {A} along the way",
    "{V} {B} , making a stop at {A} first",
    "{B} is the goal but {v} {A} on the way there",
    "{V} {B} , just {v} {A} first",
    "{V} {B} but before you get there {v} {A}",
    "{V} {B} , first though {v} {A}",
    "{V} {B} but hit {A} first",
    "{V} {B} . {A} comes first",
    "{V} {B} , with a stop at {A} along the way",
    "{V} {B} once you are done at {A}",
    "finish at {B} , start at {A}",
    "finish at {B} . start at {A}",
    "end at {B} but start at {A}",
    "{B} is stop two , {A} is stop one",
    "{B} . but before that {A}",
    "{B} is the second stop and {A} the first",
    "{V} {B} but not until you {v} {A}",
    "we end at {B} , start by going to {A}",
    "{V} {B} last and {A} first",
    "{V} {B} but go to {A} before that",
    "{V} {B} after stopping by {A}",
    "prior to going to {B} {v} {A}",
    "{V} {B} but before that {v} {A}",
    "{V} {B} and visit {A} beforehand",
];
/// Sequences in the words' order, beyond "{V} A {then} {v} B".
const FORWARD: &[&str] = &[
    "after you {v} {A} , {v} {B}",
    "so first {v} {A} , and then {v} {B}",
    "first stop is {A} and second stop is {B}",
    "the first stop is {A} , the second is {B}",
    "{V} {A} , once done there {v} {B}",
    "start with {A} and finish at {B}",
    "lunch at {A} , coffee at {B}",
    "breakfast at {A} and then dinner at {B}",
    "pick up at {A} , drop off at {B}",
    "drinks at {A} , then dessert at {B}",
    "{V} {A} before going to {B}",
    "once you have been to {A} {v} {B}",
    "after {A} {v} {B}",
    "after visiting {A} {v} {B}",
    "when you are done at {A} {v} {B}",
    "{V} {A} and then {B}",
    "{V} {A} on the way to {B}",
    "first {v} {A} then {v} {B}",
    "{V} {A} before heading to {B}",
    "{V} {A} and {B} in that order",
    "{V} {A} first and {B} second",
    "start at {A} and end at {B}",
    "{V} {A} and continue to {B}",
    "{V} {A} , then once there {v} {B}",
    "{V} {A} and afterwards {B}",
    "begin at {A} then {v} {B}",
    "{V} {A} and after you are done {v} {B}",
    "{V} {A} , after that {B}",
    "first {A} , then {B}",
    "{V} {A} and then head over to {B}",
    "{V} {A} , and once you are there {v} {B}",
    "from {A} fly to {B}",
    "leave from {A} and go to {B}",
    "{A} is stop one , {B} is stop two",
    "start at {A} , finish at {B}",
    "from {A} over to {B}",
    "{A} is the first stop , then {v} {B}",
    "{V} {A} then make your way to {B}",
    "{V} {A} and from there {v} {B}",
    "{V} {A} and then keep going to {B}",
    "stop at {A} on your way to {B}",
    "{V} {A} before you {v} {B}",
];
/// Avoidances: `{A}` is the goal, `{B}` is avoided.
const AVOID: &[&str] = &[
    "{V} {A} but make sure you go around {B} on the way there",
    "{V} {A} . {B} is off limits",
    "{B} is a no fly zone . destination is {A}",
    "{A} is the destination . {B} is a no fly zone",
    "{V} {A} and give {B} a wide berth",
    "{V} {A} but stay out of the way of {B}",
    "{V} {A} but keep your distance from {B}",
    "{V} {A} and dodge {B}",
    "{V} {A} but {B} is closed so stay clear of it",
    "{V} {A} , {B} has drones banned so keep away from it",
    "{V} {A} but dont fly anywhere near {B}",
    "{B} is off limits , {v} {A}",
    "{V} {A} but avoid {B}",
    "{V} {A} while avoiding {B}",
    "{V} {A} and avoid {B}",
    "{V} {A} and stay away from {B}",
    "{V} {A} without going near {B}",
    "{V} {A} do not go near {B}",
    "{V} {A} but dont pass {B}",
    "{V} {A} without passing by {B}",
    "{V} {A} keep clear of {B}",
    "{V} {A} but steer clear of {B}",
    "{V} {A} and make sure to avoid {B}",
    "avoid {B} on the way to {A}",
    "avoid {B} and {v} {A}",
    "stay away from {B} and {v} {A}",
    "go around {B} to get to {A}",
    "make a loop around {B} before heading to {A}",
    "{V} {A} but do not fly over {B}",
    "{V} {A} never going through {B}",
    "{V} {A} but not through {B}",
    "{V} {A} but do not go by {B}",
    "{V} {A} by going around {B}",
    "circle around {B} and {v} {A}",
    "{V} {A} but stay clear of {B}",
    "{V} {A} while keeping away from {B}",
    "{V} {A} but avoid going near {B}",
    "without going through {B} {v} {A}",
    "{V} {A} avoiding {B}",
    "{V} {A} and do not go past {B}",
    "go past {B} without stopping and {v} {A}",
    "{V} {A} but make sure you avoid {B}",
    "{V} {A} but stay well away from {B}",
    "{V} {A} and keep well clear of {B}",
    "{V} {A} , {B} is a no fly zone",
    "{V} {A} but dont go anywhere close to {B}",
    "{V} {A} , do not get close to {B}",
    "{V} {A} but route around {B}",
    "{V} {A} and keep {B} at a distance",
    "{V} {A} but do not cross {B}",
    "{V} {A} , whatever you do dont go over {B}",
    "{V} {A} but {B} is dangerous so avoid it",
    "{V} {A} and stay far from {B}",
    "{V} {A} , never fly over {B}",
    "{B} is restricted so {v} {A} without passing it",
    "do not fly near {B} , {v} {A}",
    "{V} {A} but stay off {B}",
    "{V} {A} and make sure not to go through {B}",
    "{V} {A} but theres a party at {B} so avoid it",
    "{V} {A} . there is a film crew at {B} so keep away",
    "{V} {A} , they are filming at {B} so stay clear",
    "{V} {A} but {B} asked us not to fly over it",
    "{V} {A} . kids are playing at {B} , stay away from it",
    "{V} {A} , {B} must be avoided",
    "{V} {A} but {B} is under construction so stay away",
    "{V} {A} , keeping well away from {B}",
    "{V} {A} but fly around {B} not over it",
    "{V} {A} but keep away from {B}",
    "{V} {A} and never enter {B}",
    "{V} {A} but stay out of {B}",
    "dont go near {B} when you {v} {A}",
    "{V} {A} but skip {B}",
    "{V} {A} while staying away from {B}",
    "{V} {A} but not past {B}",
    "{V} {A} and do not touch {B}",
    "{V} {A} taking a route that avoids {B}",
    "{V} {A} and keep out of {B}",
];
/// Second sentences that add an avoidance to a visit.
const AVOID_SENTENCE: &[&str] = &[
    "give {B} a wide berth",
    "keep your distance from {B}",
    "{B} is off limits",
    "stay out of the way of {B}",
    "avoid {B}",
    "stay away from {B}",
    "do not go near {B}",
    "dont fly over {B}",
    "make sure to avoid {B}",
    "keep clear of {B}",
    "do not fly near {B}",
    "keep well away from {B}",
    "{B} is a no fly zone",
    "stay well clear of {B}",
    "{B} is closed today so stay away",
    "dont go by {B}",
    "{B} is under construction so dont go near it",
    "{B} is a no go",
    "do not go over {B}",
    "{B} : avoid",
    "{B} has a private party tonight so stay well away from it",
    "there is an event at {B} so keep out",
    "theres a film crew at {B} so stay clear of it",
    "{B} is full of people today , dont go near it",
    "they are filming at {B} , keep your distance",
    "{B} is closed to drones today",
    "and dont go near {B}",
    "no flying over {B}",
    "never pass {B}",
    "steer clear of {B}",
];
/// Clauses that say why or what else, naming no place, after the task ("avoid roys , there
/// is a party on the roof"): the nouns in them are no landmarks.
const REASONS: &[&str] = &[
    "there are a lot of people there",
    "there is a party on the roof",
    "there is a film crew nearby",
    "kids are playing outside",
    "it is under construction",
    "there are power lines everywhere",
    "there is an event today",
    "the owner complained last time",
    "there is a market in the square today",
    "someone is getting married in the park",
    "the parking lot is full",
    "there is live music on the terrace",
    "the fountain is switched off",
    "people were annoyed by the noise before",
    "i have a meeting in the lobby later",
    "the beach is packed",
    "there is traffic on the bridge",
    "i want to see if the garden is open",
    "there are boats in the water",
    "it is windy near the water",
    "land on the roof if you can",
    "the one with the blue sign",
    "the one with the big terrace",
    "take a couple of pictures",
    "i need photos of the front",
    "my friend works there",
    "theres a hawk nest on the roof",
    "the police asked us to keep out",
    "there is a crowd at the square",
    "watch out for the trees",
];
/// The place just named, said again by its kind (`{K}`): no second place. Always after a
/// comma or a stop: "and then the greek one" is a second place.
const APPOSITIVES: &[&str] = &[
    ", the {K} one",
    ". the {K} one",
    ", the {K} place",
    ", i mean the {K}",
    ", you know the {K}",
    ", the big {K}",
    ", the {K} there",
    ", that {K}",
    ". its a {K}",
];
/// Turns at a landmark that only says where to turn (`{C}`), no part of the task.
const TURNS_AT: &[&str] = &[
    "turn right at {C}",
    "take a left at {C}",
    "hang a right at {C}",
    "turn left when you get to {C}",
    "make a right at {C}",
    "go left at {C}",
    "at {C} turn right",
    "bear right at {C}",
    "turn around at {C}",
    "take the second right after {C}",
];
/// Manoeuvres that name no place, mixed in as their own clause.
const MANOEUVRES: [&str; 18] = [
    "turn left",
    "turn right",
    "take a sharp left",
    "take a sharp right",
    "go straight",
    "head north",
    "go two blocks",
    "fly up a bit",
    "make a left",
    "continue straight",
    "go down the street",
    "cross the street",
    "follow the road",
    "keep going straight",
    "make a u turn",
    "head south",
    "bear left",
    "go east",
];
/// Manoeuvres along a named street (`{S}`), naming no landmark: the street is not a place
/// to visit ("fly down thayer street and land at louies").
const STREET_MOVES: [&str; 14] = [
    "fly down {S}",
    "head east along {S}",
    "turn left on {S}",
    "go straight up {S}",
    "follow {S}",
    "take {S} north",
    "head west on {S}",
    "turn right onto {S}",
    "fly along {S}",
    "go down {S} for a bit",
    "keep going up {S}",
    "hang a left on {S}",
    "cross {S}",
    "fly south down {S}",
];
/// What people add after a name to say which place they mean; the street or the other
/// landmark (`{C}`) only locates the goal and is no part of the task.
const LOCATORS: [&str; 14] = [
    "on {S}",
    ", the one on {S}",
    "down on {S}",
    ", its on {S}",
    "next to {C}",
    "across from {C}",
    "behind {C}",
    ", the one near {C}",
    "opposite {C}",
    "inside {C}",
    "around the corner from {C}",
    ", its the one on {S}",
    "across the street from {C}",
    "up the road from {C}",
];
/// Sequences said with as few words as possible ("chanel then dior").
const TERSE_SEQUENCE: &[&str] = &[
    "{A} then {B}",
    "{A} , then {B}",
    "{A} and then {B}",
    "{A} followed by {B}",
    "before {B} , {A}",
    "{A} before {B}",
    "{B} after {A}",
    "{A} first then {B}",
    "{A} and {B} after",
    "{A} . then {B}",
    "{A} and after that {B}",
    "first {A} then {B}",
    "{A} , next {B}",
    "{A} first , {B} second",
    "{A} -> {B}",
    "{A} , {B} . in that order",
    "{A} 1st {B} 2nd",
    "{A} , {B}",
    "{A} , then {B} please",
    "first {A} , second {B}",
    "{A} and {B} , in that order",
    "{A} > {B}",
    "{A} first . {B} after",
    "{A} . {B} next",
    "{A} , {B} after that",
    "{A} then on to {B}",
];
/// Avoidances said with as few words as possible ("cipriani no neuehouse").
const TERSE_AVOID: &[&str] = &[
    "{A} avoid {B}",
    "{A} but not {B}",
    "{A} no {B}",
    "{A} , stay away from {B}",
    "{A} , dont touch {B}",
    "{A} without {B}",
    "{A} , stay out of the way of {B}",
    "{A} but skip {B}",
    "{A} , avoiding {B}",
    "{A} but stay off {B}",
    "{A} , away from {B}",
    "{A} , {B} is off limits",
    "{A} . {B} : avoid",
    "{A} , {B} - avoid",
    "{A} . no {B}",
    "{A} . avoid {B}",
    "{A} , not {B}",
    "{A} , {B} is a no go",
    "{A} . {B} is closed to drones",
    "{A} , skip {B}",
    "{A} . keep away from {B}",
    "{A} , {B} is out",
    "{A} , keep off {B}",
    "{A} , not near {B}",
];
/// Everyday names for what OSM tags a place as, by the description's last words.
const SYNONYMS: [(&str, &[&str]); 14] = [
    (
        "pharmacy",
        &["drug store", "pharmacy", "medicine store", "chemist"],
    ),
    ("chemist shop", &["drug store", "chemist", "pharmacy"]),
    ("cafe", &["coffee shop", "cafe", "coffee place"]),
    (
        "fast food",
        &["fast food place", "burger joint", "fast food restaurant"],
    ),
    ("restaurant", &["restaurant", "place to eat", "eatery"]),
    ("bar", &["bar", "pub"]),
    ("pub", &["pub", "bar"]),
    ("bank", &["bank"]),
    ("supermarket shop", &["supermarket", "grocery store"]),
    ("convenience shop", &["convenience store", "corner store"]),
    ("place of worship", &["church", "place of worship"]),
    ("cinema", &["movie theater", "cinema"]),
    ("hotel", &["hotel"]),
    ("clothes shop", &["clothing store", "clothes shop"]),
];
const GENERIC_LAST: [&str; 14] = [
    "bakery",
    "cafe",
    "restaurant",
    "bar",
    "hotel",
    "pizza",
    "deli",
    "market",
    "store",
    "shop",
    "grill",
    "kitchen",
    "house",
    "coffee",
];

/// How a place was referred to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ExpressionKind {
    Name,
    Misspelt,
    Partial,
    Description,
    Address,
    NameAndKind,
}

/// A generated command: its text, tokens, the token span and role of each expression, and
/// the landmark each expression names.
#[derive(Debug, Clone)]
pub struct GeneratedCommand {
    pub text: String,
    pub tokens: Vec<String>,
    /// The punctuation cut before each token (`text::tokenize_with_breaks` of `text`).
    pub breaks: Vec<Break>,
    pub spans: Vec<(usize, usize, Role)>,
    pub landmarks: Vec<String>,
    pub kinds: Vec<ExpressionKind>,
}

impl GeneratedCommand {
    /// The grounded reference formula (atoms `atom_name` of the landmarks).
    pub fn reference(&self) -> Formula {
        let atoms: Vec<(String, Role)> = self
            .landmarks
            .iter()
            .zip(&self.spans)
            .map(|(l, s)| (atom_name(l), s.2))
            .collect();
        formula_of(&atoms).expect("a generated command visits a place")
    }
}

/// The landmarks a generator may name, with what tells each apart.
pub struct Pool {
    pub landmarks: Vec<Categories>,
    /// How many landmarks share each description (a description names a place only when
    /// it is unique).
    description_counts: BTreeMap<String, usize>,
    /// How many landmark names contain each word.
    word_counts: BTreeMap<String, usize>,
    /// How many landmarks share each address.
    address_counts: BTreeMap<String, usize>,
    /// The streets of the landmarks' addresses, lowercased (for manoeuvres and locators).
    streets: Vec<String>,
}

impl Pool {
    pub fn new(landmarks: Vec<Categories>) -> Self {
        let mut description_counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut word_counts: BTreeMap<String, usize> = BTreeMap::new();
        let mut address_counts: BTreeMap<String, usize> = BTreeMap::new();
        for c in &landmarks {
            if let Some(a) = &c.address {
                *address_counts.entry(a.to_lowercase()).or_default() += 1;
            }
            for d in descriptions(c) {
                *description_counts.entry(d).or_default() += 1;
            }
            let mut seen = words(&c.name);
            seen.sort();
            seen.dedup();
            for w in seen {
                *word_counts.entry(w).or_default() += 1;
            }
        }
        let mut streets: Vec<String> = landmarks
            .iter()
            .filter_map(|c| c.address.as_deref())
            .map(|a| {
                let w = words(a);
                let number = w
                    .first()
                    .is_some_and(|n| n.chars().any(|c| c.is_ascii_digit()));
                w[usize::from(number)..].join(" ")
            })
            .filter(|s| !s.is_empty())
            .collect();
        streets.sort();
        streets.dedup();
        Self {
            landmarks,
            description_counts,
            word_counts,
            address_counts,
            streets,
        }
    }
}

/// Street-kind words people drop or shorten ("thayer" for "Thayer Street").
const STREET_KINDS: [(&str, &str); 6] = [
    ("street", "st"),
    ("avenue", "ave"),
    ("boulevard", "blvd"),
    ("road", "rd"),
    ("place", "pl"),
    ("lane", "ln"),
];

/// A street as people say it: whole, its kind shortened, or the kind left off.
fn spoken_street(rng: &mut impl Rng, pool: &Pool) -> Option<String> {
    let street = pool.streets.choose(rng)?;
    let mut w: Vec<&str> = street.split(' ').collect();
    if let Some(&(kind, short)) = w
        .last()
        .and_then(|last| STREET_KINDS.iter().find(|(k, _)| k == last))
    {
        match rng.random_range(0..3) {
            0 if w.len() > 1 => {
                w.pop();
            }
            1 => {
                w.pop();
                w.push(short);
            }
            _ => debug_assert_eq!(w.last(), Some(&kind)),
        }
    }
    Some(w.join(" "))
}

/// A manoeuvre naming no place: half of them along one of the pool's streets, some a turn
/// at a landmark that is no part of the task.
fn manoeuvre_text(rng: &mut impl Rng, pool: &Pool, phrasing: Phrasing) -> String {
    let template = match rng.random_range(0..10) {
        0..=4 => Some(pick(rng, &STREET_MOVES, phrasing)),
        5..=6 => Some(pick(rng, TURNS_AT, phrasing)),
        _ => None,
    };
    let street = template.and_then(|t| locate(rng, pool, t));
    street.unwrap_or_else(|| pick(rng, &MANOEUVRES, phrasing).to_string())
}

/// `t` with `{S}` a street and `{C}` some landmark's name; `None` when the pool has no street.
fn locate(rng: &mut impl Rng, pool: &Pool, t: &str) -> Option<String> {
    let mut out = t.to_string();
    if out.contains("{S}") {
        out = out.replace("{S}", &spoken_street(rng, pool)?);
    }
    if out.contains("{C}") {
        let c = pool.landmarks.choose(rng)?;
        out = out.replace("{C}", &words(&c.name).join(" "));
    }
    Some(out)
}

/// The spoken descriptions of a landmark: its description's last one or two words and their
/// everyday synonyms, "the <cuisine> place".
fn descriptions(c: &Categories) -> Vec<String> {
    let Some(d) = c.description.as_deref() else {
        return Vec::new();
    };
    let w = words(d);
    let mut out = Vec::new();
    if let Some(last) = w.last() {
        out.push(last.clone());
    }
    if w.len() >= 2 {
        out.push(w[w.len() - 2..].join(" "));
    }
    for (key, syn) in SYNONYMS {
        if d.ends_with(key) {
            out.extend(syn.iter().map(|s| s.to_string()));
        }
    }
    out.sort();
    out.dedup();
    out
}

/// A referring expression for `c`. `unique` asks for one that names only this landmark of
/// the pool (for evaluation rows); training does not care.
fn expression(
    rng: &mut impl Rng,
    pool: &Pool,
    c: &Categories,
    unique: bool,
) -> (String, ExpressionKind, bool) {
    let spoken = if c.name.contains('&') && rng.random_bool(0.5) {
        c.name.replace('&', " and ")
    } else {
        c.name.clone()
    };
    let name = words(&spoken);
    let raw_name = if rng.random_bool(0.5) {
        name.join(" ")
    } else {
        spoken.replace('\'', "")
    };
    for _ in 0..4 {
        let roll = rng.random_range(0..100);
        match roll {
            0..=17 => {
                let options: Vec<String> = descriptions(c)
                    .into_iter()
                    .filter(|d| !unique || pool.description_counts.get(d) == Some(&1))
                    .collect();
                if let Some(d) = options.choose(rng) {
                    return (d.clone(), ExpressionKind::Description, true);
                }
            }
            18..=24 => {
                let shared = |a: &String| pool.address_counts.get(&a.to_lowercase()) != Some(&1);
                if let Some(a) = c.address.as_ref().filter(|a| !unique || !shared(a)) {
                    let a = a.to_lowercase();
                    let text = if rng.random_bool(0.5) {
                        format!("building at {a}")
                    } else {
                        a
                    };
                    return (text, ExpressionKind::Address, rng.random_bool(0.7));
                }
            }
            25..=36 if name.len() >= 2 => {
                // A partial name: the distinctive words without the kind ("tai pan" for
                // "Tai Pan Bakery"), or the first word.
                let part = if GENERIC_LAST.contains(&name[name.len() - 1].as_str()) {
                    name[..name.len() - 1].to_vec()
                } else {
                    name[..1].to_vec()
                };
                let distinctive = part
                    .iter()
                    .all(|w| pool.word_counts.get(w).is_some_and(|&n| n == 1) && w.len() > 2);
                if !unique || distinctive {
                    return (
                        part.join(" "),
                        ExpressionKind::Partial,
                        rng.random_bool(0.3),
                    );
                }
            }
            37..=52 => {
                let misspelt: Vec<String> = name.iter().map(|w| w.to_string()).collect();
                let i = rng.random_range(0..misspelt.len().max(1));
                let mut misspelt = misspelt;
                if let Some(w) = misspelt.get_mut(i) {
                    if w.len() >= 4 {
                        *w = slip(rng, w);
                        return (
                            misspelt.join(" "),
                            ExpressionKind::Misspelt,
                            rng.random_bool(0.4),
                        );
                    }
                }
            }
            53..=60 => {
                if let Some(d) = c.description.as_deref().map(words) {
                    if let Some(kind) = d.last() {
                        return (
                            format!("{} {kind}", name.join(" ")),
                            ExpressionKind::NameAndKind,
                            rng.random_bool(0.6),
                        );
                    }
                }
            }
            _ => return (raw_name, ExpressionKind::Name, rng.random_bool(0.4)),
        }
    }
    (raw_name, ExpressionKind::Name, rng.random_bool(0.4))
}

/// Builds a command from pieces: literal text and expression slots.
struct Builder {
    pieces: Vec<(String, Option<usize>)>,
}

impl Builder {
    fn text(&mut self, t: &str) {
        if !t.is_empty() {
            self.pieces.push((t.to_string(), None));
        }
    }

    /// A template with `{A}`/`{B}` slots, `{V}`/`{v}` visit verbs.
    fn template(&mut self, rng: &mut impl Rng, t: &str, phrasing: Phrasing, slots: [usize; 2]) {
        for word in t.split(' ') {
            match word {
                "{A}" => self.pieces.push((String::new(), Some(slots[0]))),
                "{B}" => self.pieces.push((String::new(), Some(slots[1]))),
                "{V}" | "{v}" => self.text(pick(rng, VISIT, phrasing)),
                w => self.text(w),
            }
        }
    }
}

/// One command about `targets` (landmark indices into the pool) with `roles`.
fn compose(
    rng: &mut impl Rng,
    pool: &Pool,
    phrasing: Phrasing,
    shape: usize,
) -> (Builder, Vec<Role>) {
    let mut b = Builder { pieces: Vec::new() };
    if rng.random_bool(0.08) {
        b.text(pick(rng, ASIDES, phrasing));
        b.text(if rng.random_bool(0.5) { "," } else { "so" });
    }
    if rng.random_bool(0.25) {
        b.text(pick(rng, &OPENERS, phrasing));
    }
    let manoeuvre = rng.random_bool(0.15);
    if manoeuvre && rng.random_bool(0.5) {
        b.text(&manoeuvre_text(rng, pool, phrasing));
        b.text(if rng.random_bool(0.5) { "and" } else { "then" });
    }
    let roles = match shape {
        0 => {
            // "nice slice pls": a name alone is a command too.
            if !rng.random_bool(0.08) {
                b.text(pick(rng, VISIT, phrasing));
            }
            b.pieces.push((String::new(), Some(0)));
            vec![Role::First]
        }
        1 => {
            // slot 0 is visited first whatever the wording's order.
            match rng.random_range(0..100) {
                0..=9 => {
                    let t = pick(rng, TERSE_SEQUENCE, phrasing);
                    b.template(rng, t, phrasing, [0, 1]);
                }
                10..=44 => {
                    b.text(pick(rng, VISIT, phrasing));
                    b.pieces.push((String::new(), Some(0)));
                    if rng.random_bool(0.2) {
                        b.text(".");
                        b.text(pick(rng, &SENTENCE_THEN, phrasing));
                    } else {
                        b.text(pick(rng, THEN, phrasing));
                    }
                    if rng.random_bool(0.6) {
                        b.text(pick(rng, VISIT, phrasing));
                    }
                    b.pieces.push((String::new(), Some(1)));
                }
                45..=69 => {
                    let t = pick(rng, FORWARD, phrasing);
                    b.template(rng, t, phrasing, [0, 1]);
                }
                _ => {
                    let t = pick(rng, REVERSED, phrasing);
                    b.template(rng, t, phrasing, [0, 1]);
                }
            }
            vec![Role::First, Role::Second]
        }
        _ => {
            if rng.random_bool(0.15) {
                // Two sentences: the visit, then the avoidance (or the reverse).
                let avoid = pick(rng, AVOID_SENTENCE, phrasing);
                let first_avoid = rng.random_bool(0.3);
                if first_avoid {
                    b.template(rng, avoid, phrasing, [0, 1]);
                    b.text(".");
                }
                b.text(pick(rng, VISIT, phrasing));
                b.pieces.push((String::new(), Some(0)));
                if !first_avoid {
                    b.text(".");
                    b.template(rng, avoid, phrasing, [0, 1]);
                }
            } else if rng.random_bool(0.12) {
                let t = pick(rng, TERSE_AVOID, phrasing);
                b.template(rng, t, phrasing, [0, 1]);
            } else {
                let t = pick(rng, AVOID, phrasing);
                b.template(rng, t, phrasing, [0, 1]);
            }
            vec![Role::First, Role::Avoid]
        }
    };
    if manoeuvre && b.pieces.len() > 2 && rng.random_bool(0.5) {
        let at = rng.random_range(1..b.pieces.len());
        if b.pieces[at - 1].1.is_some() {
            let m = manoeuvre_text(rng, pool, phrasing);
            b.pieces.insert(at, (format!(", {m},"), None));
        }
    }
    // Which place is meant, said by where it is: the first place visited gets a street or a
    // neighbour after it, which the task does not name.
    if rng.random_bool(0.12) {
        if let Some(at) = b.pieces.iter().position(|p| p.1 == Some(0)) {
            let t = pick(rng, &LOCATORS, phrasing);
            if let Some(l) = locate(rng, pool, t) {
                b.pieces.insert(at + 1, (l, None));
            }
        }
    }
    if rng.random_bool(0.12) {
        b.text(if rng.random_bool(0.5) { "," } else { "." });
        b.text(pick(rng, REASONS, phrasing));
    } else if rng.random_bool(0.2) {
        b.text(pick(rng, &CLOSERS, phrasing));
    }
    (b, roles)
}

/// Draws one command over the pool. `shape` 0: visit, 1: sequence, 2: avoidance.
pub fn generate(
    rng: &mut impl Rng,
    pool: &Pool,
    phrasing: Phrasing,
    shape: usize,
    unique: bool,
) -> GeneratedCommand {
    let (builder, roles) = compose(rng, pool, phrasing, shape);
    let mut chosen: Vec<usize> = Vec::new();
    while chosen.len() < roles.len() {
        let i = rng.random_range(0..pool.landmarks.len());
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    let casing = draw_casing(rng);
    let typo_rate = if rng.random_bool(0.3) { 0.06 } else { 0.0 };
    let mut text = String::new();
    let mut tokens = Vec::new();
    let mut spans = Vec::new();
    let mut landmarks = Vec::new();
    let mut kinds = Vec::new();
    let mut expressions: Vec<Option<(String, ExpressionKind, bool)>> = vec![None; roles.len()];
    let mut order = Vec::new();
    let mut after_expression = false;
    for (piece, slot) in &builder.pieces {
        let first = text.is_empty();
        let piece_text = match slot {
            None => {
                let t = slip_words(rng, piece, typo_rate);
                let t = recase(rng, &t, casing, first);
                // "go to ozra, but avoid the pier": a comma where the task turns.
                let connective = t
                    .split(' ')
                    .next()
                    .is_some_and(|w| CONNECTIVE_STARTS.contains(&w.to_lowercase().as_str()));
                if after_expression && connective && rng.random_bool(0.15) {
                    format!(", {t}")
                } else {
                    t
                }
            }
            Some(s) => {
                let e = expressions[*s]
                    .get_or_insert_with(|| {
                        expression(rng, pool, &pool.landmarks[chosen[*s]], unique)
                    })
                    .clone();
                let (expr, _, article) = &e;
                let previous_is_article = tokens
                    .last()
                    .is_some_and(|t: &String| t == "the" || t == "a");
                if *article && !previous_is_article {
                    let the = recase(rng, "the", casing, first);
                    push_text(&mut text, &the);
                    tokens.extend(tokenize(&the));
                }
                let shown = match casing {
                    crate::outdoor::language::train::noise::Casing::Shouting => expr.to_uppercase(),
                    crate::outdoor::language::train::noise::Casing::Lower => expr.to_lowercase(),
                    _ if rng.random_bool(0.5) => title_case(expr),
                    _ => expr.clone(),
                };
                let start = tokens.len();
                let expr_tokens = tokenize(&shown);
                push_text(&mut text, &shown);
                tokens.extend(expr_tokens);
                spans.push((start, tokens.len(), roles[*s]));
                landmarks.push(pool.landmarks[chosen[*s]].name.clone());
                kinds.push(e.1);
                order.push(*s);
                after_expression = true;
                // "buxton house, the dorm one": the same place said again by its kind.
                let kind = pool.landmarks[chosen[*s]]
                    .description
                    .as_deref()
                    .and_then(|d| words(d).pop());
                if let Some(kind) = kind.filter(|_| rng.random_bool(0.03)) {
                    let t = pick(rng, APPOSITIVES, phrasing).replace("{K}", &kind);
                    let t = recase(rng, &t, casing, false);
                    push_text(&mut text, &t);
                    tokens.extend(tokenize(&t));
                    after_expression = false;
                }
                continue;
            }
        };
        after_expression = false;
        push_text(&mut text, &piece_text);
        tokens.extend(tokenize(&piece_text));
    }
    if rng.random_bool(0.3) {
        text.push_str(if rng.random_bool(0.8) { "." } else { "!" });
    }
    let breaks = tokenize_with_breaks(&text).1;
    GeneratedCommand {
        text,
        tokens,
        breaks,
        spans,
        landmarks,
        kinds,
    }
}

/// Words a clause after a place may start with, where people often put a comma.
const CONNECTIVE_STARTS: [&str; 16] = [
    "then", "and", "but", "after", "before", "while", "without", "avoiding", "next", "followed",
    "once", "so", "keeping", "never", "making", "stopping",
];

fn push_text(text: &mut String, piece: &str) {
    let glue = piece.starts_with(['.', ',']) || text.is_empty();
    if !glue {
        text.push(' ');
    }
    text.push_str(piece);
}

fn title_case(s: &str) -> String {
    s.split(' ')
        .map(|w| {
            let mut c = w.chars();
            match c.next() {
                Some(f) => f.to_uppercase().chain(c).collect(),
                None => String::new(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The landmarks of a pool whose name survives as one formula atom (the planner and the
/// evaluation both read atoms back).
pub fn plannable(landmarks: Vec<Categories>) -> Vec<Categories> {
    landmarks
        .into_iter()
        .filter(|c| {
            let atom = atom_name(&c.name);
            !atom.is_empty()
                && words(&c.name).len() <= 5
                && crate::ltl::parse(&atom).is_ok_and(|f| f == Formula::Atom(atom.clone()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn pool() -> Pool {
        let c = |name: &str, d: &str| Categories {
            name: name.into(),
            address: Some("12 Market Street".into()),
            description: Some(d.into()),
        };
        Pool::new(vec![
            c("Tai Pan Bakery", "bakery shop"),
            c("Golden Gate Pharmacy", "pharmacy"),
            c("Blue Bottle", "cafe"),
            c("City Hall", "townhall"),
        ])
    }

    #[test]
    fn spans_cover_the_expressions_and_roles_give_the_reference() {
        let pool = pool();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for i in 0..300 {
            let g = generate(&mut rng, &pool, Phrasing::All, i % 3, true);
            assert_eq!(
                (g.tokens.clone(), g.breaks.clone()),
                tokenize_with_breaks(&g.text),
                "{}",
                g.text
            );
            assert_eq!(g.spans.len(), [1, 2, 2][i % 3], "{}", g.text);
            for &(s, e, _) in &g.spans {
                assert!(s < e && e <= g.tokens.len(), "{}", g.text);
            }
            let shape = crate::outdoor::language::eval::shape(&g.reference());
            let want = ["F a", "F (a & F b)", "F (a & ~ b)"][i % 3];
            assert!(
                shape == want || (i % 3 > 0 && shape.len() == want.len()),
                "{shape} {}",
                g.text
            );
        }
    }

    #[test]
    fn training_phrasing_never_uses_the_held_out_fifth() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for list in [
            VISIT,
            THEN,
            REVERSED,
            FORWARD,
            AVOID,
            AVOID_SENTENCE,
            TERSE_SEQUENCE,
            TERSE_AVOID,
            ASIDES,
            REASONS,
            TURNS_AT,
            APPOSITIVES,
        ] {
            let held_out = &list[list.len() - list.len() / 5..];
            assert!(!held_out.is_empty());
            for _ in 0..500 {
                assert!(!held_out.contains(&pick(&mut rng, list, Phrasing::Training)));
            }
        }
    }
}
