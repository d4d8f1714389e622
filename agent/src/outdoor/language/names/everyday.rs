//! Everyday words for the kinds of place OSM tags name in its own vocabulary: people ask for
//! "the sweet shop", "the sub place" or "the gas station", and the map says
//! `shop=confectionery`, `cuisine=sandwich`, `amenity=fuel`. MiniLM puts some of these pairs
//! far apart ("sweet shop" is nearer "jewelry shop" than "confectionery shop"), so an
//! expression that contains one of these words lifts every landmark of that kind by
//! `KIND_LIFT` (to at least `KIND_FLOOR`). The lift keeps the order among landmarks of the
//! kind, so an address or a cuisine said beside the word still tells them apart, and two that
//! stay close tie and are asked about, never chosen between silently (`ground::ties`).

use crate::outdoor::language::names::landmark_map::TaggedLandmark;

/// What a landmark of the kind an expression asks for gains under `hybrid`, and the least it
/// then scores: above the refusal threshold and what loosely related descriptions reach.
/// Set on the hand-written tuning set (`assets/devset-crowd`), never on a blind set.
pub const KIND_LIFT: f32 = 0.2;
pub const KIND_FLOOR: f32 = 0.55;

/// A landmark's score once lifted for being of the kind asked for.
pub fn lifted(score: f32) -> f32 {
    (score + KIND_LIFT).clamp(KIND_FLOOR, 1.0)
}

/// An OSM tag, key and value.
type Tag = (&'static str, &'static str);

/// Phrases (whole words, in order) and the tags, any of which marks the kind they mean.
const KINDS: &[(&[&str], &[Tag])] = &[
    (
        &[
            "sweet shop",
            "candy store",
            "candy shop",
            "sweets",
            "chocolate shop",
            "chocolatier",
        ],
        &[("shop", "confectionery"), ("shop", "chocolate")],
    ),
    (
        &["electronics store", "electronics shop", "electronics"],
        &[("shop", "electronics")],
    ),
    (
        &[
            "sub shop",
            "sub place",
            "sandwich place",
            "sandwich shop",
            "sandwiches",
            "sub",
        ],
        &[("cuisine", "sandwich")],
    ),
    (&["diner"], &[("cuisine", "american"), ("cuisine", "diner")]),
    (
        &[
            "drug store",
            "drugstore",
            "pharmacy",
            "chemist",
            "medicine store",
        ],
        &[("amenity", "pharmacy"), ("shop", "chemist")],
    ),
    (
        &["gas station", "petrol station", "fuel station", "gas"],
        &[("amenity", "fuel")],
    ),
    (&["atm", "cash machine", "cashpoint"], &[("amenity", "atm")]),
    (&["post office"], &[("amenity", "post_office")]),
    (
        &[
            "liquor store",
            "liquor shop",
            "wine shop",
            "off licence",
            "bottle shop",
        ],
        &[("shop", "alcohol"), ("shop", "wine")],
    ),
    (
        &["ice cream", "gelato", "frozen yogurt"],
        &[
            ("amenity", "ice_cream"),
            ("cuisine", "ice_cream"),
            ("shop", "ice_cream"),
        ],
    ),
    (
        &["grocery store", "grocery", "groceries", "supermarket"],
        &[
            ("shop", "supermarket"),
            ("shop", "convenience"),
            ("shop", "greengrocer"),
        ],
    ),
    (
        &["corner store", "convenience store", "bodega"],
        &[("shop", "convenience")],
    ),
    (
        &["gym", "fitness center", "fitness centre", "health club"],
        &[("leisure", "fitness_centre"), ("leisure", "sports_centre")],
    ),
    (
        &["movie theater", "movie theatre", "movies", "cinema"],
        &[("amenity", "cinema")],
    ),
    (
        &["parking garage", "car park", "parking lot", "parking"],
        &[("amenity", "parking")],
    ),
    (
        &["hotel", "motel"],
        &[("tourism", "hotel"), ("tourism", "motel")],
    ),
    (&["museum"], &[("tourism", "museum")]),
    (&["library"], &[("amenity", "library")]),
    (
        &["church", "chapel", "cathedral"],
        &[
            ("religion", "christian"),
            ("building", "church"),
            ("building", "chapel"),
        ],
    ),
    (&["synagogue", "temple"], &[("religion", "jewish")]),
    (&["mosque"], &[("religion", "muslim")]),
    (&["bank"], &[("amenity", "bank")]),
    (
        &["pub", "bar", "tavern"],
        &[("amenity", "pub"), ("amenity", "bar")],
    ),
    (
        &["coffee shop", "coffee place", "cafe", "coffee"],
        &[("amenity", "cafe"), ("cuisine", "coffee_shop")],
    ),
    (
        &["bookstore", "book store", "bookshop", "book shop"],
        &[("shop", "books")],
    ),
    (
        &["hardware store"],
        &[("shop", "hardware"), ("shop", "doityourself")],
    ),
    (
        &["barber", "barbershop", "hair salon", "hairdresser"],
        &[("shop", "hairdresser")],
    ),
    (
        &["jeweler", "jeweller", "jewelry store", "jewellery store"],
        &[("shop", "jewelry")],
    ),
    (&["shoe store", "shoe shop"], &[("shop", "shoes")]),
    (&["bakery"], &[("shop", "bakery"), ("cuisine", "bakery")]),
    (
        &["pizza place", "pizzeria", "pizza"],
        &[("cuisine", "pizza")],
    ),
    (
        &["burger place", "burger joint", "burgers"],
        &[("cuisine", "burger")],
    ),
    (&["sushi place", "sushi"], &[("cuisine", "sushi")]),
    (
        &["consulate", "embassy"],
        &[
            ("office", "diplomatic"),
            ("diplomatic", "consulate"),
            ("diplomatic", "embassy"),
        ],
    ),
    (
        &["school"],
        &[("amenity", "school"), ("building", "school")],
    ),
    (
        &["hospital"],
        &[("amenity", "hospital"), ("building", "hospital")],
    ),
    (&["playground"], &[("leisure", "playground")]),
    (&["park"], &[("leisure", "park")]),
    (&["police station", "police"], &[("amenity", "police")]),
    (&["fire station"], &[("amenity", "fire_station")]),
    (
        &["dentist"],
        &[("amenity", "dentist"), ("healthcare", "dentist")],
    ),
    (
        &["doctor", "clinic"],
        &[("amenity", "doctors"), ("amenity", "clinic")],
    ),
    (&["theater", "theatre"], &[("amenity", "theatre")]),
    (&["laundromat", "laundry"], &[("shop", "laundry")]),
    (&["car wash"], &[("amenity", "car_wash")]),
    (&["florist", "flower shop"], &[("shop", "florist")]),
    (
        &["vape shop", "vape store", "vape", "e cigarette shop"],
        &[("shop", "e-cigarette")],
    ),
    (
        &[
            "beauty salon",
            "beauty shop",
            "skincare",
            "skin care",
            "cosmetics",
            "nail salon",
            "makeup store",
        ],
        &[("shop", "beauty"), ("shop", "cosmetics")],
    ),
    (&["pet shop", "pet store"], &[("shop", "pet")]),
    (&["toy store", "toy shop"], &[("shop", "toys")]),
    (
        &["optician", "eyeglasses", "glasses shop", "eyewear"],
        &[("shop", "optician")],
    ),
    (
        &["tobacco shop", "tobacconist", "cigar shop", "smoke shop"],
        &[("shop", "tobacco")],
    ),
    (
        &[
            "phone store",
            "phone shop",
            "cell phone store",
            "mobile shop",
        ],
        &[("shop", "mobile_phone")],
    ),
    (
        &["bike shop", "bicycle shop", "bike store"],
        &[("shop", "bicycle")],
    ),
    (
        &["travel agency", "travel agent"],
        &[("shop", "travel_agency")],
    ),
    (
        &["real estate", "estate agent", "realtor"],
        &[("office", "estate_agent")],
    ),
    (
        &["insurance office", "insurance agency", "insurance"],
        &[("office", "insurance")],
    ),
    (
        &["law office", "law firm", "lawyer", "attorney"],
        &[("office", "lawyer")],
    ),
    (
        &["dry cleaner", "dry cleaners"],
        &[("shop", "dry_cleaning")],
    ),
    (&["bus stop"], &[("highway", "bus_stop")]),
    (&["marina"], &[("leisure", "marina")]),
    (&["fountain"], &[("amenity", "fountain")]),
    (
        &["memorial", "monument", "statue"],
        &[
            ("historic", "memorial"),
            ("historic", "monument"),
            ("memorial", "statue"),
        ],
    ),
    (&["art gallery", "gallery"], &[("tourism", "gallery")]),
    (&["lighthouse"], &[("man_made", "lighthouse")]),
    (&["stadium", "arena"], &[("leisure", "stadium")]),
    (&["nightclub", "night club"], &[("amenity", "nightclub")]),
    (
        &["fast food", "fast food place"],
        &[("amenity", "fast_food")],
    ),
    (
        &["tourist office", "tourist information"],
        &[("tourism", "information")],
    ),
];

/// Whether `phrase`'s words occur in `words`, together and in order.
fn contains_phrase(words: &[String], phrase: &str) -> bool {
    let phrase: Vec<&str> = phrase.split(' ').collect();
    words
        .windows(phrase.len())
        .any(|w| w.iter().zip(&phrase).all(|(a, b)| a == b))
}

/// The kinds an expression asks for by everyday words: the words said, and the tags that
/// mark a place of the kind.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KindsAsked {
    pub phrases: Vec<&'static str>,
    pub tags: Vec<Tag>,
}

impl KindsAsked {
    pub fn is_empty(&self) -> bool {
        self.phrases.is_empty()
    }
}

/// Words that may follow the kind word of an expression, opening what qualifies it ("the
/// church on george street", "the diner, the american one").
const QUALIFIERS: [&str; 16] = [
    "on", "at", "in", "near", "by", "across", "next", "off", "along", "inside", "behind",
    "opposite", "with", "of", "from", "the",
];

/// Whether `phrase` is the head of the expression `words`: it ends it, or only a qualifier
/// follows. "school groups all" does not ask for a school; "the school on hope street" does.
fn heads(words: &[String], phrase: &str) -> bool {
    let phrase: Vec<&str> = phrase.split(' ').collect();
    (0..=words.len().saturating_sub(phrase.len())).any(|at| {
        let end = at + phrase.len();
        end <= words.len()
            && words[at..end].iter().zip(&phrase).all(|(a, b)| a == b)
            && words
                .get(end)
                .is_none_or(|next| QUALIFIERS.contains(&next.as_str()))
    })
}

/// The kinds an expression asks for (none for a name alone).
pub fn kinds_asked(expression: &str) -> KindsAsked {
    let words = crate::outdoor::language::names::lexical::words(expression);
    let mut asked = KindsAsked::default();
    for (phrases, tags) in KINDS {
        let said: Vec<&'static str> = phrases
            .iter()
            .copied()
            .filter(|p| heads(&words, p))
            .collect();
        if !said.is_empty() {
            asked.phrases.extend(said);
            asked.tags.extend(tags.iter().copied());
        }
    }
    asked
}

/// Whether a landmark is of a kind asked for: a tag says so (`a;b` lists read apart), or its
/// name does ("Baltimore Civil War Museum" is a museum whatever its tags).
pub fn is_of_kind(landmark: &TaggedLandmark, kinds: &KindsAsked) -> bool {
    let tagged = kinds.tags.iter().any(|(key, value)| {
        landmark
            .tags
            .get(*key)
            .is_some_and(|v| v.split(';').any(|part| part.trim() == *value))
    });
    tagged || {
        let name = crate::outdoor::language::names::lexical::words(&landmark.name);
        kinds.phrases.iter().any(|p| contains_phrase(&name, p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn landmark(tags: &[(&str, &str)]) -> TaggedLandmark {
        TaggedLandmark {
            name: "x".into(),
            tags: tags
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        }
    }

    #[test]
    fn everyday_words_name_osm_kinds() {
        let sweets = kinds_asked("the sweet shop");
        assert!(is_of_kind(&landmark(&[("shop", "confectionery")]), &sweets));
        assert!(!is_of_kind(&landmark(&[("shop", "jewelry")]), &sweets));
        let subs = kinds_asked("go to the sub place");
        assert!(is_of_kind(
            &landmark(&[("amenity", "fast_food"), ("cuisine", "burger;sandwich")]),
            &subs
        ));
    }

    #[test]
    fn a_name_that_says_the_kind_is_of_it() {
        let museums = kinds_asked("the civil war museum");
        let named = TaggedLandmark {
            name: "Baltimore Civil War Museum".into(),
            tags: [("historic".to_string(), "building".to_string())].into(),
        };
        assert!(is_of_kind(&named, &museums));
    }

    #[test]
    fn a_name_asks_for_no_kind_and_words_match_whole() {
        assert!(kinds_asked("tealuxe").is_empty());
        // "subway" is a name, not "sub"; "gasoline" is not "gas".
        assert!(kinds_asked("subway").is_empty());
        assert!(kinds_asked("gasoline alley").is_empty());
        // The kind word must head the expression.
        assert!(kinds_asked("school groups all").is_empty());
        assert!(!kinds_asked("the school on hope street").is_empty());
    }
}
