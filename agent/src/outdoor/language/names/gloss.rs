//! English glosses of place names written in the Romance languages of the maps ("Jardins de
//! la Petite Afrique" -> "gardens of the little africa"): people who do not speak the
//! language say the English words ("the gardens of la petite afrique", "the little marina",
//! "the red cross building"), and neither trigrams nor the English encoder join "jardins" to
//! "gardens". Word by word, so the gloss keeps the name's word order; it is one more name
//! form of the landmark, never its name.

use crate::outdoor::language::names::lexical::words;
use crate::text::fold_accents;

/// Two-word kinds glossed together, before single words.
const PAIRS: [(&str, &str, &str); 3] = [
    ("croix", "rouge", "red cross"),
    ("cruz", "vermelha", "red cross"),
    ("hotel", "de ville", "town hall"),
];

/// Words of French, Portuguese, Spanish and Italian place names and their English, accents
/// dropped. Kinds of place first, then the words that join them.
const WORDS: [(&str, &str); 78] = [
    ("jardin", "garden"),
    ("jardins", "gardens"),
    ("jardim", "garden"),
    ("jardines", "gardens"),
    ("giardino", "garden"),
    ("parc", "park"),
    ("parque", "park"),
    ("place", "square"),
    ("praca", "square"),
    ("plaza", "square"),
    ("piazza", "square"),
    ("rue", "street"),
    ("rua", "street"),
    ("calle", "street"),
    ("eglise", "church"),
    ("igreja", "church"),
    ("iglesia", "church"),
    ("chiesa", "church"),
    ("chapelle", "chapel"),
    ("capela", "chapel"),
    ("cathedrale", "cathedral"),
    ("catedral", "cathedral"),
    ("musee", "museum"),
    ("museu", "museum"),
    ("museo", "museum"),
    ("palais", "palace"),
    ("palacio", "palace"),
    ("palazzo", "palace"),
    ("theatre", "theatre"),
    ("teatro", "theatre"),
    ("bibliotheque", "library"),
    ("biblioteca", "library"),
    ("marche", "market"),
    ("mercado", "market"),
    ("tour", "tower"),
    ("torre", "tower"),
    ("fontaine", "fountain"),
    ("fonte", "fountain"),
    ("fuente", "fountain"),
    ("pont", "bridge"),
    ("ponte", "bridge"),
    ("puente", "bridge"),
    ("gare", "station"),
    ("estacao", "station"),
    ("estacion", "station"),
    ("plage", "beach"),
    ("praia", "beach"),
    ("playa", "beach"),
    ("ecole", "school"),
    ("escola", "school"),
    ("escuela", "school"),
    ("hopital", "hospital"),
    ("consulat", "consulate"),
    ("consulado", "consulate"),
    ("ambassade", "embassy"),
    ("embaixada", "embassy"),
    ("poste", "post"),
    ("boulangerie", "bakery"),
    ("padaria", "bakery"),
    ("pharmacie", "pharmacy"),
    ("farmacia", "pharmacy"),
    ("librairie", "bookshop"),
    ("livraria", "bookshop"),
    ("escadas", "stairs"),
    ("escaliers", "stairs"),
    ("miradouro", "viewpoint"),
    ("mosteiro", "monastery"),
    ("estatua", "statue"),
    ("casa", "house"),
    ("maison", "house"),
    ("petit", "little"),
    ("petite", "little"),
    ("grand", "big"),
    ("grande", "big"),
    ("nord", "north"),
    ("sud", "south"),
    ("vieux", "old"),
    ("velho", "old"),
];

/// Articles and prepositions, glossed only when a kind beside them was.
const JOINERS: [(&str, &str); 14] = [
    ("de", "of"),
    ("du", "of the"),
    ("des", "of the"),
    ("da", "of the"),
    ("do", "of the"),
    ("dos", "of the"),
    ("das", "of the"),
    ("del", "of the"),
    ("di", "of"),
    ("la", "the"),
    ("le", "the"),
    ("les", "the"),
    ("il", "the"),
    ("l", "the"),
];

/// The name glossed word by word, `None` when no word of it is in `WORDS` or `PAIRS`.
pub fn english_gloss(name: &str) -> Option<String> {
    let said = words(&fold_accents(name));
    let mut out: Vec<&str> = Vec::with_capacity(said.len());
    let mut glossed = false;
    let mut i = 0;
    while i < said.len() {
        let pair = PAIRS.iter().find(|(a, b, _)| {
            let n = b.split(' ').count();
            said[i] == *a
                && said
                    .get(i + 1..i + 1 + n)
                    .is_some_and(|w| w.join(" ") == *b)
        });
        if let Some((_, b, english)) = pair {
            out.push(english);
            glossed = true;
            i += 1 + b.split(' ').count();
            continue;
        }
        match WORDS.iter().find(|(w, _)| *w == said[i]) {
            Some((_, english)) => {
                out.push(english);
                glossed = true;
            }
            None => match JOINERS.iter().find(|(w, _)| *w == said[i]) {
                Some((_, english)) => out.push(english),
                None => out.push(&said[i]),
            },
        }
        i += 1;
    }
    glossed.then(|| out.join(" "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn romance_names_gloss_word_by_word() {
        assert_eq!(
            english_gloss("Jardins de la Petite Afrique").as_deref(),
            Some("gardens of the little afrique")
        );
        assert_eq!(
            english_gloss("Croix-Rouge Monégasque").as_deref(),
            Some("red cross monegasque")
        );
        assert_eq!(
            english_gloss("Port du Petit Portier").as_deref(),
            Some("port of the little portier")
        );
        assert_eq!(english_gloss("Le Labor"), None);
        assert_eq!(english_gloss("Starbucks Coffee"), None);
    }
}
