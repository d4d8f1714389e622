//! Countries as people say them of a consulate or embassy: OSM tags a diplomatic office with
//! the ISO 3166-1 code of the country it represents (`country=IE`), while people say "the
//! irish consulate" or "the consulate of ireland".

/// ISO code, English name, adjective.
const COUNTRIES: [(&str, &str, &str); 64] = [
    ("AR", "argentina", "argentine argentinian"),
    ("AT", "austria", "austrian"),
    ("AU", "australia", "australian"),
    ("BE", "belgium", "belgian"),
    ("BG", "bulgaria", "bulgarian"),
    ("BR", "brazil", "brazilian"),
    ("CA", "canada", "canadian"),
    ("CH", "switzerland", "swiss"),
    ("CL", "chile", "chilean"),
    ("CN", "china", "chinese"),
    ("CO", "colombia", "colombian"),
    ("CY", "cyprus", "cypriot"),
    ("CZ", "czech republic czechia", "czech"),
    ("DE", "germany", "german"),
    ("DK", "denmark", "danish"),
    ("DO", "dominican republic", "dominican"),
    ("EE", "estonia", "estonian"),
    ("EG", "egypt", "egyptian"),
    ("ES", "spain", "spanish"),
    ("FI", "finland", "finnish"),
    ("FR", "france", "french"),
    ("GB", "united kingdom britain", "british english"),
    ("GR", "greece", "greek"),
    ("HR", "croatia", "croatian"),
    ("HU", "hungary", "hungarian"),
    ("ID", "indonesia", "indonesian"),
    ("IE", "ireland", "irish"),
    ("IL", "israel", "israeli"),
    ("IN", "india", "indian"),
    ("IS", "iceland", "icelandic"),
    ("IT", "italy", "italian"),
    ("JM", "jamaica", "jamaican"),
    ("JP", "japan", "japanese"),
    ("KR", "south korea korea", "korean"),
    ("LB", "lebanon", "lebanese"),
    ("LT", "lithuania", "lithuanian"),
    ("LU", "luxembourg", "luxembourgish"),
    ("LV", "latvia", "latvian"),
    ("MA", "morocco", "moroccan"),
    ("MC", "monaco", "monegasque"),
    ("MT", "malta", "maltese"),
    ("MU", "mauritius", "mauritian"),
    ("MX", "mexico", "mexican"),
    ("MY", "malaysia", "malaysian"),
    ("NG", "nigeria", "nigerian"),
    ("NL", "netherlands holland", "dutch"),
    ("NO", "norway", "norwegian"),
    ("NZ", "new zealand", "new zealander kiwi"),
    ("PE", "peru", "peruvian"),
    ("PH", "philippines", "filipino philippine"),
    ("PK", "pakistan", "pakistani"),
    ("PL", "poland", "polish"),
    ("PT", "portugal", "portuguese"),
    ("RO", "romania", "romanian"),
    ("RS", "serbia", "serbian"),
    ("RU", "russia", "russian"),
    ("SE", "sweden", "swedish"),
    ("SG", "singapore", "singaporean"),
    ("SK", "slovakia", "slovak"),
    ("TH", "thailand", "thai"),
    ("TR", "turkey turkiye", "turkish"),
    ("UA", "ukraine", "ukrainian"),
    ("US", "united states america usa", "american"),
    ("VN", "vietnam", "vietnamese"),
];

/// "ireland irish" for `IE`; `None` for a code the table does not hold.
pub fn spoken(code: &str) -> Option<String> {
    let code = code.trim().to_ascii_uppercase();
    COUNTRIES
        .iter()
        .find(|(c, _, _)| *c == code)
        .map(|(_, name, adjective)| format!("{name} {adjective}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_sorted_unique_and_spoken() {
        assert!(COUNTRIES.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(spoken("ie").as_deref(), Some("ireland irish"));
        assert_eq!(spoken("XX"), None);
    }
}
