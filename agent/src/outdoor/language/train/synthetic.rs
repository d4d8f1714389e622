//! Landmarks of no city, for training: names made of invented words, put together the ways
//! place names are across languages ("Casa da Morvela", "Ristorante Tel Vasso", "Le Pradine",
//! "Brunhof Kitchen", "Chafariz do Luren 41"), each with a real landmark's description.
//!
//! Heads trained only on the training cities' names learn their vocabulary: in an unseen
//! city a name of invented-to-them words joined by "da", "do", "del" or "von" is cut into
//! pieces ("galilé da sé" + "porto"), or a word of it taken for a second place. Commands
//! about these landmarks make the span head find a name by its shape and its place in the
//! sentence, not by having seen it. The particles and kind words come from several
//! languages alike (English, Portuguese, Spanish, Italian, French, German, Dutch), none of
//! them a name of any map; the invented words are random syllables.

use crate::outdoor::language::names::describe::Categories;
use rand::seq::IndexedRandom;
use rand::Rng;

/// Words that join the parts of a name. Those that are also English words ("do", "a",
/// "no", "an") are the ones a head trained on English names cuts a name at, so they come as
/// often as the rest. English's own connectives and prepositions of place ("and", "at",
/// "on", "in") are left out: between two places they mostly join two expressions, and names
/// that hold them are the maps' own to teach.
const PARTICLES: [&str; 34] = [
    "de", "da", "do", "dos", "das", "del", "della", "di", "du", "des", "la", "le", "von", "van",
    "der", "den", "zum", "al", "el", "of", "the", "e", "y", "am", "an", "au", "en", "sur", "op",
    "aan", "no", "na", "a", "o",
];

/// Articles a name may begin with ("O Galo", "La Bohème", "The Mill").
const ARTICLES: [&str; 16] = [
    "o", "a", "os", "as", "la", "le", "les", "il", "lo", "el", "los", "las", "die", "het", "de",
    "the",
];

/// Kinds that open a name ("Casa ...", "Hotel ...", "Museo ...").
const KINDS_FIRST: [&str; 66] = [
    "casa",
    "café",
    "bar",
    "hotel",
    "villa",
    "palazzo",
    "maison",
    "haus",
    "torre",
    "tour",
    "porta",
    "fonte",
    "fuente",
    "jardim",
    "jardin",
    "giardino",
    "plaza",
    "praça",
    "piazza",
    "igreja",
    "iglesia",
    "église",
    "chiesa",
    "kirche",
    "museu",
    "museo",
    "musée",
    "mercado",
    "mercato",
    "marché",
    "livraria",
    "libreria",
    "librairie",
    "farmácia",
    "farmacia",
    "pharmacie",
    "apotheke",
    "restaurante",
    "ristorante",
    "restaurant",
    "taberna",
    "trattoria",
    "osteria",
    "pastelaria",
    "boulangerie",
    "loja",
    "tienda",
    "boutique",
    "banco",
    "banca",
    "banque",
    "escola",
    "escuela",
    "école",
    "instituto",
    "istituto",
    "institut",
    "teatro",
    "théâtre",
    "galeria",
    "galleria",
    "galerie",
    "palácio",
    "palacio",
    "palais",
    "capela",
];

/// Kinds that close a name ("... Kitchen", "... Bakery", "... Platz").
const KINDS_LAST: [&str; 24] = [
    "bakery",
    "cafe",
    "bar",
    "hotel",
    "kitchen",
    "house",
    "market",
    "store",
    "shop",
    "grill",
    "deli",
    "tavern",
    "hostel",
    "apartments",
    "gallery",
    "studio",
    "center",
    "hof",
    "platz",
    "garten",
    "huis",
    "bistro",
    "lounge",
    "club",
];

/// Street kinds of addresses, before or after the street's name.
const STREET_FIRST: [&str; 14] = [
    "rua",
    "avenida",
    "travessa",
    "largo",
    "calle",
    "paseo",
    "via",
    "viale",
    "corso",
    "rue",
    "boulevard",
    "avenue",
    "place",
    "quai",
];
const STREET_LAST: [&str; 8] = [
    "street", "avenue", "road", "lane", "straße", "weg", "gracht", "place",
];

/// Everyday English words that shops and bars take as names ("Blue", "Lucky Star", "The
/// Hive"). A real city has many ("Base", "Black", "Wine"), and a head that has met names only
/// as invented or foreign words reads an everyday word after "stay out of" as no place.
/// Kind words ("church", "kitchen") and directions ("north") are left out: they are the
/// descriptions and manoeuvres the generator says as such. Checked against the cross-city
/// test map (porto-centre): none of these is a word of its landmarks' names.
const EVERYDAY: &[&str] = &[
    "white", "blue", "green", "red", "silver", "golden", "royal", "urban", "fresh", "simple",
    "lucky", "happy", "sunny", "cozy", "wild", "metro", "prime", "core", "level", "union", "atlas",
    "echo", "pulse", "bloom", "spot", "vintage", "modern", "little", "grand", "harbor", "bridge",
    "river", "stone", "iron", "oak", "maple", "cedar", "pine", "rose", "lily", "olive", "honey",
    "sugar", "salt", "pepper", "ginger", "lemon", "cherry", "apple", "orange", "mint", "coco",
    "velvet", "copper", "amber", "pearl", "crystal", "diamond", "star", "moon", "sun", "sky",
    "cloud", "rain", "snow", "storm", "wave", "ocean", "island", "valley", "hill", "summit",
    "peak", "forest", "field", "meadow", "arc", "arcade", "edge", "frame", "space", "nest", "hive",
    "den", "yard", "dock", "pier", "gate", "door", "window", "lab", "table", "plate", "fork",
    "spoon", "cup", "jar", "bottle", "barrel", "basket",
];

const ONSETS: [&str; 30] = [
    "b", "c", "d", "f", "g", "j", "l", "m", "n", "p", "r", "s", "t", "v", "z", "br", "ch", "cr",
    "dr", "fl", "gr", "lh", "nh", "pr", "qu", "sch", "st", "tr", "vl", "k",
];
const VOWELS: [&str; 22] = [
    "a", "e", "i", "o", "u", "a", "e", "i", "o", "a", "é", "á", "ó", "ã", "õ", "ê", "ô", "è", "ü",
    "ö", "í", "ú",
];
const CODAS: [&str; 10] = ["", "", "", "", "n", "r", "s", "l", "m", "x"];

/// An invented word of two or three syllables.
fn word(rng: &mut impl Rng) -> String {
    let syllables = rng.random_range(2..=3);
    let mut w = String::new();
    for i in 0..syllables {
        if i > 0 || rng.random_bool(0.85) {
            w.push_str(ONSETS.choose(rng).expect("onsets"));
        }
        w.push_str(VOWELS.choose(rng).expect("vowels"));
        if i + 1 == syllables || rng.random_bool(0.2) {
            w.push_str(CODAS.choose(rng).expect("codas"));
        }
    }
    capitalise(&w)
}

fn capitalise(w: &str) -> String {
    let mut c = w.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

fn one<'a>(rng: &mut impl Rng, list: &[&'a str]) -> &'a str {
    list.choose(rng).expect("a non-empty list")
}

/// A place name of one of the shapes names take.
fn name<R: Rng>(rng: &mut R) -> String {
    let everyday = |rng: &mut R| capitalise(one(rng, EVERYDAY));
    let mut parts: Vec<String> = match rng.random_range(0..12) {
        10 => vec![everyday(rng)],
        11 => match rng.random_range(0..3) {
            0 => vec![everyday(rng), everyday(rng)],
            1 => vec!["The".to_string(), everyday(rng)],
            _ => vec![everyday(rng), word(rng)],
        },
        0 => vec![word(rng)],
        1 => vec![word(rng), word(rng)],
        2 | 3 => vec![
            capitalise(one(rng, &KINDS_FIRST)),
            one(rng, &PARTICLES).to_string(),
            word(rng),
        ],
        4 => vec![
            capitalise(one(rng, &KINDS_FIRST)),
            one(rng, &PARTICLES).to_string(),
            word(rng),
            one(rng, &PARTICLES).to_string(),
            word(rng),
        ],
        5 => vec![word(rng), one(rng, &PARTICLES).to_string(), word(rng)],
        6 => vec![capitalise(one(rng, &ARTICLES)), word(rng)],
        7 => vec![word(rng), capitalise(one(rng, &KINDS_LAST))],
        8 => vec![capitalise(one(rng, &KINDS_FIRST)), word(rng), word(rng)],
        _ => vec![
            format!("{}'s", word(rng)),
            capitalise(one(rng, &KINDS_LAST)),
        ],
    };
    if rng.random_bool(0.06) {
        parts.push(rng.random_range(1..300).to_string());
    }
    parts.join(" ")
}

/// A street address: a house number and a street named the ways streets are.
fn address(rng: &mut impl Rng) -> String {
    let number = rng.random_range(1..400);
    let street = if rng.random_bool(0.6) {
        let particle = if rng.random_bool(0.6) {
            format!(" {}", one(rng, &PARTICLES[..17]))
        } else {
            String::new()
        };
        format!(
            "{}{particle} {}",
            capitalise(one(rng, &STREET_FIRST)),
            word(rng)
        )
    } else {
        format!("{} {}", word(rng), capitalise(one(rng, &STREET_LAST)))
    };
    format!("{number} {street}")
}

/// `n` invented landmarks, each described as one of `real` is (so descriptions still name
/// kinds people say), half of them with an address.
pub fn landmarks(rng: &mut impl Rng, real: &[Categories], n: usize) -> Vec<Categories> {
    let mut out: Vec<Categories> = Vec::with_capacity(n);
    while out.len() < n {
        let name = name(rng);
        if out.iter().any(|c| c.name == name) {
            continue;
        }
        let description = real.choose(rng).and_then(|c| c.description.clone());
        let address = rng.random_bool(0.5).then(|| address(rng));
        out.push(Categories {
            name,
            address,
            description,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn invented_landmarks_are_distinct_seeded_and_keep_real_descriptions() {
        let real = vec![Categories {
            name: "Tai Pan Bakery".into(),
            address: None,
            description: Some("bakery".into()),
        }];
        let draw = |seed| {
            landmarks(
                &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed),
                &real,
                200,
            )
        };
        let a = draw(3);
        assert_eq!(a.len(), 200);
        let mut names: Vec<&str> = a.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 200);
        assert!(a.iter().all(|c| c.description.as_deref() == Some("bakery")));
        assert_eq!(a, draw(3));
        // Several-word names joined by a particle are the shape this module exists for.
        assert!(a
            .iter()
            .any(|c| c.name.split(' ').any(|w| PARTICLES.contains(&w))));
        // So are everyday words taken as names ("Lucky", "The Hive").
        assert!(a
            .iter()
            .any(|c| EVERYDAY.contains(&c.name.to_lowercase().as_str())));
    }
}
