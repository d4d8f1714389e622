//! The whole outdoor pipeline: command -> lifted formula (a translation model) -> each
//! referring expression resolved on the map -> grounded formula over landmark atoms.
//!
//! Grounding is joint: the translator proposes several readings (spans and formula), every
//! expression of every reading is resolved, and the reading whose expressions all resolve
//! well wins by its translation log-probability plus `JOINT_WEIGHT` times its resolution
//! scores. One badly cut span ("tai" + "bakery" for "Tai Pan Bakery", a stray "left") then
//! costs that reading, not the command. Only when no reading resolves fully is the command
//! refused, naming the expression of the likeliest reading that failed and its closest
//! landmarks. Two landmarks that fit one expression equally well are never chosen between
//! silently: the grounding is refused as ambiguous, listing both, unless a wider span over
//! the same words tells them apart or they are one place that OSM holds twice.

use crate::outdoor::language::encoder::embed::SentenceEncoder;
use crate::outdoor::language::encoder::embed::Words;
use crate::outdoor::language::resolve::index::LandmarkIndex;
use crate::outdoor::language::names::lexical::{trim_expression, Trigrams};
use crate::outdoor::language::translate::minilm::Reading;
use crate::outdoor::language::translate::model_io::LtlModelError;
use crate::outdoor::language::resolve::{
    no_good_match, score_many, top_k, Candidate, ResolveError, ResolverKind,
    NEAR_EXACT,
};
use crate::outdoor::language::translate::tagger::LiftedTranslation;
use crate::outdoor::language::translate::Translator;
use crate::ltl::Formula;
use crate::text::{atom_name, Break};

#[derive(Debug, thiserror::Error)]
pub enum OutdoorGroundingError {
    #[error("the command is empty")]
    EmptyCommand,
    #[error(transparent)]
    Translation(#[from] LtlModelError),
    #[error(transparent)]
    Resolution(#[from] ResolveError),
    #[error(
        "{expression:?} fits more than one landmark about equally well: {}; say which",
        .candidates.iter().map(|c| format!("{} ({:.3})", c.name, c.score)).collect::<Vec<_>>().join(", ")
    )]
    Ambiguous {
        expression: String,
        candidates: Vec<Candidate>,
    },
    #[error(
        "{first:?} and {second:?} both name {landmark}, and no other reading of the command \
         tells them apart; name each place once"
    )]
    OneLandmarkTwice {
        first: String,
        second: String,
        landmark: String,
    },
}

impl OutdoorGroundingError {
    /// The refusal's kind, for counting refusals (`eval landmarks`, `bench language`).
    pub fn refusal_kind(&self) -> &'static str {
        match self {
            Self::EmptyCommand => "empty",
            Self::Translation(_) => "translation",
            Self::Resolution(_) => "no good match",
            Self::Ambiguous { .. } => "ambiguous",
            Self::OneLandmarkTwice { .. } => "one landmark twice",
        }
    }
}

/// The joint grounder's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSettings {
    /// Nats of translation log-probability one unit of resolution score is worth when
    /// readings compete.
    pub joint_weight: f32,
    /// What an expression must score to add to its reading: each expression adds
    /// `joint_weight * (score - span_baseline)`, so a stray span that resolves only loosely
    /// ("for my lunch" -> Panera Bread, 0.38) costs its reading instead of paying for it.
    pub span_baseline: f32,
    /// Two candidates closer than this in score are a tie the user must settle.
    pub tie_margin: f32,
    /// An expression whose best candidate scores below this resolves to nothing; `None`
    /// takes the resolver's own (`ResolverKind::threshold`).
    pub threshold: Option<f32>,
}

/// The weight and threshold were chosen on generated validation commands over the training
/// maps (`train ltl --ltl-model minilm` prints that grid); the span baseline on the
/// hand-written tuning set (`eval landmarks --calibrate` on `assets/devset-crowd`). Never on
/// a blind set.
pub const JOINT: JointSettings = JointSettings {
    joint_weight: 4.0,
    span_baseline: 0.5,
    tie_margin: 0.005,
    threshold: None,
};

/// One referring expression and the landmarks it may mean, best first.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedExpression {
    pub expression: String,
    pub candidates: Vec<Candidate>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutdoorGrounding {
    pub lifted: LiftedTranslation,
    pub expressions: Vec<ResolvedExpression>,
    /// The formula over landmark atoms (`atom_name` of each chosen landmark).
    pub grounded: Formula,
}

impl OutdoorGrounding {
    /// The lifted formula with each slot written `lm( expression )lm`.
    pub fn lifted_text(&self) -> String {
        lifted_text(&self.lifted)
    }
}

pub fn lifted_text(lifted: &LiftedTranslation) -> String {
    lifted
        .formula
        .map_atoms(&mut |slot| match slot_index(slot) {
            Some(i) if i < lifted.expressions.len() => {
                format!("lm( {} )lm", lifted.expressions[i])
            }
            _ => slot.to_string(),
        })
        .to_string()
}

fn slot_index(slot: &str) -> Option<usize> {
    crate::outdoor::language::lifted::SLOTS.iter().position(|s| *s == slot)
}

/// Translates, resolves the expressions of every candidate reading, and keeps the best
/// reading whose every expression resolves (see the module's notes).
pub fn ground(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
) -> Result<OutdoorGrounding, OutdoorGroundingError> {
    ground_with(translator, resolver, index, encoder, command, &JOINT)
}

/// `ground` with the joint weight and tie margin given (for calibrating them).
pub fn ground_with(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
    settings: &JointSettings,
) -> Result<OutdoorGrounding, OutdoorGroundingError> {
    prepare(
        translator,
        resolver,
        index,
        encoder,
        command,
        std::slice::from_ref(settings),
    )?
    .choose(index, settings)
}

/// A command's readings with their expressions resolved: the part of grounding that does
/// not depend on the joint settings, so calibration computes it once per command.
pub struct Prepared {
    resolver: ResolverKind,
    readings: Vec<Reading>,
    /// Per reading, whether one of its expressions names a street or the map's town
    /// (`names_a_street`, `names_the_city`).
    streets: Vec<bool>,
    /// Per reading, whether two of its expressions are pieces of one name (`splits_a_name`).
    splits: Vec<bool>,
    /// Per reading, whether an expression only says where the one before it is
    /// (`locates_by_another`), or what kind of place the one beside it is, under its other
    /// name (`renamed_by_another`).
    locators: Vec<bool>,
    /// Per reading, whether an expression only says where to turn or which way to fly along
    /// (`turns_at`).
    turns: Vec<bool>,
    /// Per reading, the spans of its expressions that are no place of the task: the landmark
    /// that locates another, the kind that gives another's other name, the one turned at or
    /// flown along.
    idle: Vec<Vec<(usize, usize)>>,
    texts: Vec<String>,
    tops: Vec<Vec<Candidate>>,
    /// Every landmark's score for each of `texts`, in the index's order.
    scores: Vec<Vec<f32>>,
    /// The command's words and the punctuation before each (`text::tokenize_with_breaks`).
    tokens: Vec<String>,
    breaks: Vec<Break>,
}

/// Resolves the readings `choose` may pick under any of `settings`. The most likely reading
/// is resolved first; when it is acceptable (and none of its expressions ties, so no wider
/// reading may stand in for it), a reading that could not beat it even if every one of its
/// expressions scored 1 (no score is higher) is dropped unresolved. It saves the MiniLM work
/// of embedding span variants that cannot win; the result is the same as resolving every
/// reading unless a less likely reading wins with a tie that a dropped wider one resolves.
pub fn prepare(
    translator: &Translator,
    resolver: ResolverKind,
    index: &LandmarkIndex,
    encoder: Option<&SentenceEncoder>,
    command: &str,
    settings: &[JointSettings],
) -> Result<Prepared, OutdoorGroundingError> {
    let words = Words::of(command, Some(&index.gazetteer));
    let tokens = &words.tokens;
    if tokens.is_empty() {
        return Err(OutdoorGroundingError::EmptyCommand);
    }
    let mut readings = translator.readings(&words)?;
    let mut street_test = StreetTest::new(index, tokens);
    // Stable: readings of equal probability keep the translator's order.
    readings.sort_by(|a, b| b.log_prob.total_cmp(&a.log_prob));
    let mut texts: Vec<String> = Vec::new();
    let mut tops: Vec<Vec<Candidate>> = Vec::new();
    let mut all_scores: Vec<Vec<f32>> = Vec::new();
    let resolve = |readings: &[Reading],
                   texts: &mut Vec<String>,
                   tops: &mut Vec<Vec<Candidate>>,
                   all_scores: &mut Vec<Vec<f32>>|
     -> Result<(), OutdoorGroundingError> {
        let mut new: Vec<String> = Vec::new();
        for r in readings {
            for e in &r.lifted.expressions {
                if !texts.contains(e) && !new.contains(e) {
                    new.push(e.clone());
                }
            }
        }
        let scores = score_many(resolver, index, encoder, &new)?;
        tops.extend(scores.iter().map(|s| top_k(index, s, 3)));
        all_scores.extend(scores);
        texts.extend(new);
        Ok(())
    };
    if let Some((first, rest)) = readings.split_first() {
        resolve(
            std::slice::from_ref(first),
            &mut texts,
            &mut tops,
            &mut all_scores,
        )?;
        let best: Vec<Option<&Candidate>> = first
            .lifted
            .expressions
            .iter()
            .map(|e| tops[texts.iter().position(|t| t == e).expect("resolved")].first())
            .collect();
        let strictest = settings
            .iter()
            .map(|s| s.threshold.unwrap_or(resolver.threshold()))
            .fold(f32::MIN, f32::max);
        let widest_tie = settings
            .iter()
            .map(|s| s.tie_margin)
            .fold(f32::MIN, f32::max);
        let mut names: Vec<&str> = best.iter().flatten().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        let acceptable = !best.is_empty()
            && !street_test.reading(first)
            && !locates_by_another(tokens, first, |k| best[k].map(|c| c.name.as_str()))
            && !turns_at(tokens, first)
            && renamed_by_another(tokens, first, |k| best[k].map(|c| c.score)).is_empty()
            && !splits_a_name(tokens, first, |e| {
                &tops[texts.iter().position(|t| t == e).expect("resolved")]
            })
            && names.windows(2).all(|w| w[0] != w[1])
            && appositions(
                tokens,
                &words.breaks,
                first,
                |e| tops[texts.iter().position(|t| t == e).expect("resolved")].first(),
                |e, landmark| score_in(&texts, &all_scores, index, e, landmark),
                |e, landmark| says_the_kind_of(index, e, landmark),
            )
            .is_empty()
            && best.iter().all(|c| c.is_some_and(|c| c.score >= strictest))
            && !first.lifted.expressions.iter().any(|e| {
                let top = &tops[texts.iter().position(|t| t == e).expect("resolved")];
                ties(index, e, top, widest_tie).len() > 1
            });
        let mut keep: Vec<bool> = vec![true; rest.len()];
        if acceptable {
            let first_sum: f32 = best.iter().flatten().map(|c| c.score).sum();
            let first_n = best.len() as f32;
            // A little slack, so rounding never drops a reading that could tie.
            const SLACK: f32 = 1e-3;
            // A span that widens one of the first reading's expressions that is no
            // near-exact name may be the name the head cut short (`widen_cut_short`): it is
            // resolved whatever its reading's chances, when it spells some name (only such a
            // span can pass `widen_cut_short`, and the trigram test is cheap beside the
            // embedding each new span's text costs).
            let cut_short = |(s, e): (usize, usize)| {
                first.spans.iter().zip(&best).any(|(&(fs, fe), b)| {
                    s <= fs
                        && e >= fe
                        && (s, e) != (fs, fe)
                        && b.is_some_and(|b| b.score < NEAR_NAME)
                }) && spells_some_name(index, &tokens[s..e].join(" "))
            };
            for (k, r) in keep.iter_mut().zip(rest) {
                let n = r.lifted.expressions.len() as f32;
                *k = r.spans.iter().any(|&span| cut_short(span))
                    || settings.iter().any(|s| {
                        r.log_prob + s.joint_weight * n * (1.0 - s.span_baseline) + SLACK
                            >= first.log_prob
                                + s.joint_weight * (first_sum - first_n * s.span_baseline)
                    });
            }
        }
        let mut flags = std::iter::once(true).chain(keep);
        readings.retain(|_| flags.next().unwrap_or(true));
        if readings.len() > 1 {
            resolve(&readings[1..], &mut texts, &mut tops, &mut all_scores)?;
        }
    }
    let streets: Vec<bool> = readings
        .iter()
        .map(|r| !street_test.streets_in(r).is_empty())
        .collect();
    let splits = readings
        .iter()
        .map(|r| {
            splits_a_name(tokens, r, |e| {
                &tops[texts.iter().position(|t| t == e).expect("resolved")]
            })
        })
        .collect();
    // A landmark said only to locate another and a kind said only to name another are one
    // flag: each says which place another is.
    let located: Vec<Vec<(usize, usize)>> = readings
        .iter()
        .map(|r| {
            let best = |k: usize| {
                let e = &r.lifted.expressions[k];
                tops[texts.iter().position(|t| t == e).expect("resolved")].first()
            };
            let mut spans = located_by_another(tokens, r, |k| best(k).map(|c| c.name.as_str()));
            spans.extend(renamed_by_another(tokens, r, |k| best(k).map(|c| c.score)));
            spans
        })
        .collect();
    let turned: Vec<Vec<(usize, usize)>> = readings.iter().map(|r| turned_at(tokens, r)).collect();
    let idle = (0..readings.len())
        .map(|i| {
            // Not the streets: a street said with its number is an address, a place ("go to
            // 67 george street"), and the street test only breaks ties.
            let mut spans: Vec<(usize, usize)> = [&located[i], &turned[i]]
                .into_iter()
                .flatten()
                .copied()
                .collect();
            spans.sort_unstable();
            spans.dedup();
            spans
        })
        .collect();
    Ok(Prepared {
        resolver,
        readings,
        streets,
        splits,
        locators: located.iter().map(|s| !s.is_empty()).collect(),
        turns: turned.iter().map(|s| !s.is_empty()).collect(),
        idle,
        texts,
        tops,
        scores: all_scores,
        tokens: words.tokens.clone(),
        breaks: words.breaks.clone(),
    })
}

/// Words of a kind that say nothing of which kind ("the watch shop", "the sushi place").
const KIND_HEADS: [&str; 6] = ["shop", "store", "place", "spot", "joint", "one"];

/// Whether `expression` says only what kind of place `landmark` (by name) is: the everyday
/// words for its kind (`everyday::kinds_asked`), or words of its description tags
/// ("cafe" for `amenity=cafe`, "watch shop" for `shop=watches`), an article and
/// `KIND_HEADS` aside.
fn says_the_kind_of(index: &LandmarkIndex, expression: &str, landmark: &str) -> bool {
    let Some(at) = index.map.landmarks.iter().position(|l| l.name == landmark) else {
        return false;
    };
    let asked = crate::outdoor::language::names::everyday::kinds_asked(expression);
    if !asked.is_empty() && crate::outdoor::language::names::everyday::is_of_kind(&index.map.landmarks[at], &asked) {
        return true;
    }
    // "watches" and "watch", "cafes" and "cafe".
    let stem = |w: &str| {
        let w = w.strip_suffix('s').unwrap_or(w);
        match w.strip_suffix('e') {
            Some(base)
                if ["ch", "sh", "x", "ss", "z"]
                    .iter()
                    .any(|e| base.ends_with(e)) =>
            {
                base.to_string()
            }
            _ => w.to_string(),
        }
    };
    let described: Vec<String> = index.categories[at]
        .description
        .as_deref()
        .map(|d| crate::outdoor::language::names::lexical::words(&crate::text::fold_accents(d)))
        .unwrap_or_default()
        .iter()
        .map(|w| stem(w))
        .collect();
    let said: Vec<String> = crate::outdoor::language::names::lexical::words(&crate::text::fold_accents(expression))
        .into_iter()
        .filter(|w| !["the", "a", "an"].contains(&w.as_str()))
        .collect();
    let telling: Vec<&String> = said
        .iter()
        .filter(|w| !KIND_HEADS.contains(&w.as_str()))
        .collect();
    !telling.is_empty() && telling.iter().all(|w| described.contains(&stem(w)))
}

/// The score of `landmark` (by name) for `text` among resolved `texts` and their `scores`.
fn score_in(
    texts: &[String],
    scores: &[Vec<f32>],
    index: &LandmarkIndex,
    text: &str,
    landmark: &str,
) -> Option<f32> {
    let t = texts.iter().position(|x| x == text)?;
    let l = index
        .map
        .landmarks
        .iter()
        .position(|l| l.name == landmark)?;
    scores.get(t)?.get(l).copied()
}

/// A resolution score at or above which an expression is taken to say its landmark's name
/// in full, so no wider span is sought for it.
const NEAR_NAME: f32 = 0.9;

/// English phrases that place one landmark by another ("x next to y", "x, the one near y",
/// "x down on 27 rua y"): said right after an expression, the expression they lead to only
/// says which place the first one is, and is no part of the task.
const LOCATORS: [&[&str]; 23] = [
    &["next", "to"],
    &["by"],
    &["at"],
    &["in"],
    &["across", "from"],
    &["across", "the", "street", "from"],
    &["opposite"],
    &["behind"],
    &["beside"],
    &["inside"],
    &["near"],
    &["close", "to"],
    &["in", "front", "of"],
    &["around", "the", "corner", "from"],
    &["round", "the", "corner", "from"],
    &["up", "the", "road", "from"],
    &["down", "the", "road", "from"],
    &["down", "the", "street", "from"],
    &["on"],
    &["down", "on"],
    &["up", "on"],
    &["over", "on"],
    &["just", "off"],
];

/// Words that may stand between an expression and a locator after it ("its the one on",
/// "which is next to", "the one located near", "up by", "it's right beside").
const LOCATOR_FILLERS: [&str; 15] = [
    "the", "one", "its", "itts", "it", "is", "that", "thats", "which", "located", "right", "just",
    "up", "down", "over",
];

/// Words of a kind that may follow an article among the fillers ("emery & wooley, the dorm
/// next to alumnae hall", "barclays, the bank next to le saint-michel"), at most.
const LOCATOR_KIND_WORDS: usize = 2;

/// Words that are never a kind said before a locator: a negation keeps its place ("the
/// cafe, not the one near the bank").
const NOT_KIND_WORDS: [&str; 4] = ["not", "no", "never", "dont"];

/// Words after a locator that may still be the landmark it names, cut off by the span head
/// ("next to david rosas" read as "rosas"): at most this many, none of `CLAUSE_WORDS`, and
/// only after a locator that says nothing else (not the bare "on" or "near" of "on the way
/// to", "near the end").
const LOCATED_REST: usize = 2;

/// Words that begin a clause of the task or a route: after them an expression is a place
/// again.
const CLAUSE_WORDS: [&str; 8] = ["and", "then", "but", "or", "so", "while", "to", "way"];

/// Whether one of the reading's expressions follows the one before it over nothing but a
/// locator (`LOCATORS`, with `LOCATOR_FILLERS` before it, an article and at most
/// `LOCATED_REST` words of the located landmark's name after it). `best_name` gives the
/// name of the landmark an expression (by its index in the reading) resolves to: words the
/// first span left out before the locator may be the rest of that name ("escola primária de
/// são" + "miguel up the road from em canto").
fn locates_by_another<'a>(
    tokens: &[String],
    reading: &Reading,
    best_name: impl Fn(usize) -> Option<&'a str>,
) -> bool {
    !located_by_another(tokens, reading, best_name).is_empty()
}

/// The spans of the expressions that only say where the one before them is
/// (`locates_by_another`).
fn located_by_another<'a>(
    tokens: &[String],
    reading: &Reading,
    best_name: impl Fn(usize) -> Option<&'a str>,
) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k]);
    let located = order.windows(2).filter(|w| {
        let ((start, end), (next, next_end)) = (reading.spans[w[0]], reading.spans[w[1]]);
        if next <= end {
            return false;
        }
        // The locator may straddle the spans' edges: the first span may have taken its first
        // words ("os meninos next" + "david rosas"), the second its last ("to david rosas").
        // Such a reading still only places one landmark by another. (A word left between a
        // name and its locator is not skipped unless it is more of the first place's name: it
        // may be a negation, "the cafe, not near the bank".)
        let swallowed = (end - start - 1).min(SWALLOWED);
        let rest = name_rest(tokens, (start, end), next, best_name(w[0]));
        let taken = usize::from(next_end - next > 1);
        (end - swallowed..=end + rest)
            .any(|from| (next..=next + taken).any(|to| locator_between(&tokens[from..to])))
    });
    located.map(|w| reading.spans[w[1]]).collect()
}

/// Phrases that give a landmark's other name ("the building that used to be the hunter
/// lab", "a residential building called castellara"), after words of `NAMING_FILLERS`, with
/// an article after them.
const NAMINGS: [&[&str]; 11] = [
    &["used", "to", "be"],
    &["once"],
    &["formerly"],
    &["once", "called"],
    &["formerly", "called"],
    &["formerly", "known", "as"],
    &["also", "known", "as"],
    &["known", "as"],
    &["aka"],
    &["called"],
    &["named"],
];

const NAMING_FILLERS: [&str; 7] = ["that", "which", "it", "its", "is", "was", "thats"];

/// The spans of the expressions that only say what kind of place the expression beside them
/// is, under another name (`NAMINGS` between the two): of such a pair, the one that resolves
/// worse (`best_score`), "building" of "the building that used to be the hunter lab".
fn renamed_by_another(
    tokens: &[String],
    reading: &Reading,
    best_score: impl Fn(usize) -> Option<f32>,
) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k]);
    order
        .windows(2)
        .filter(|w| {
            let ((_, end), (next, _)) = (reading.spans[w[0]], reading.spans[w[1]]);
            if next <= end {
                return false;
            }
            let gap: Vec<&str> = tokens[end..next].iter().map(String::as_str).collect();
            let fillers = gap
                .iter()
                .take_while(|t| NAMING_FILLERS.contains(t))
                .count();
            let rest = &gap[fillers..];
            NAMINGS.iter().any(|n| {
                rest.strip_prefix(*n)
                    .is_some_and(|after| after.is_empty() || matches!(after, ["the" | "a" | "an"]))
            })
        })
        .map(|w| {
            let (a, b) = (best_score(w[0]), best_score(w[1]));
            if a.unwrap_or(f32::MIN) < b.unwrap_or(f32::MIN) {
                reading.spans[w[0]]
            } else {
                reading.spans[w[1]]
            }
        })
        .collect()
}

/// How many of the words after `span` (at most `LOCATED_REST`, none at or past `limit`)
/// continue the name `name` that the span resolves to: with them the span spells it closer
/// (trigram cosine). 0 when no name is known.
fn name_rest(
    tokens: &[String],
    (start, end): (usize, usize),
    limit: usize,
    name: Option<&str>,
) -> usize {
    let Some(name) = name else {
        return 0;
    };
    let name = Trigrams::of(&trim_expression(name));
    let closeness =
        |to: usize| Trigrams::of(&trim_expression(&tokens[start..to].join(" "))).cosine(&name);
    let mut best = (0, closeness(end));
    for extra in 1..=LOCATED_REST.min(limit.saturating_sub(end)) {
        let c = closeness(end + extra);
        if c > best.1 {
            best = (extra, c);
        }
    }
    best.0
}

/// Verbs of a turn ("take a left at", "bear right at", "go left at").
const TURN_VERBS: [&str; 11] = [
    "turn", "take", "make", "hang", "bear", "go", "veer", "swing", "hook", "keep", "head",
];
/// Words between a turn's verb and its direction ("take the second right", "make a sharp
/// left", "make a u turn").
const TURN_MODIFIERS: [&str; 11] = [
    "a", "the", "sharp", "hard", "slight", "quick", "first", "second", "third", "next", "u",
];
const TURN_DIRECTIONS: [&str; 4] = ["left", "right", "around", "turn"];
/// What joins a turn to the landmark it is made at ("turn right at", "take the second
/// right after", "turn left when you get to").
const TURN_PLACES: [&[&str]; 12] = [
    &["at"],
    &["on"],
    &["onto"],
    &["after"],
    &["by"],
    &["when", "you", "get", "to"],
    &["when", "you", "reach"],
    &["when", "you", "see"],
    &["once", "you", "reach"],
    &["once", "you", "get", "to"],
    &["once", "you", "see"],
    &["as", "you", "reach"],
];
/// Moves along a way ("fly down", "keep going up", "head west on"): the landmark after
/// them is the way flown, not a place to visit.
const ALONG_MOVES: [&[&str]; 16] = [
    &["fly", "down"],
    &["fly", "up"],
    &["fly", "along"],
    &["go", "down"],
    &["go", "up"],
    &["go", "along"],
    &["go", "straight", "up"],
    &["go", "straight", "down"],
    &["head", "down"],
    &["head", "up"],
    &["head", "along"],
    &["keep", "going", "up"],
    &["keep", "going", "down"],
    &["keep", "going", "along"],
    &["continue", "along"],
    &["follow"],
];
const COMPASS: [&str; 4] = ["north", "south", "east", "west"];

/// Whether one of the reading's expressions names a landmark only to say where to turn or
/// which way to fly along ("take a left at rua escura", "turn left when you get to escadas
/// da sé", "at the bank turn right", "keep going up rua das flores", "head west on
/// praça da liberdade"): such a landmark is no place of the task.
fn turns_at(tokens: &[String], reading: &Reading) -> bool {
    !turned_at(tokens, reading).is_empty()
}

/// The spans of the expressions named only to turn at or fly along (`turns_at`).
fn turned_at(tokens: &[String], reading: &Reading) -> Vec<(usize, usize)> {
    let t: Vec<&str> = tokens.iter().map(String::as_str).collect();
    reading
        .spans
        .iter()
        .copied()
        .filter(|&(start, end)| turn_before(&t[..start]) || turn_after(&t[..start], &t[end..]))
        .collect()
}

/// Whether `before` ends in a turn made at the words after it, or a move along them (an
/// article may stand last).
fn turn_before(before: &[&str]) -> bool {
    let before = match before.split_last() {
        Some((last, rest)) if ["the", "a"].contains(last) => rest,
        _ => before,
    };
    // "turn at the françois blanc plaque", "make a turn at x": a turn without its way.
    let turn = TURN_PLACES.iter().any(|place| {
        before
            .strip_suffix(*place)
            .is_some_and(|b| ends_in_turn(b) || b.last() == Some(&"turn"))
    });
    let along = ALONG_MOVES.iter().any(|m| before.ends_with(m))
        || COMPASS.iter().any(|c| {
            before.ends_with(&[c, "on"])
                || before.ends_with(&[c, "along"])
                || before.ends_with(&[c, "down"])
        });
    turn || along
}

/// "at the bank turn right": the landmark after "at", and a turn right after it.
fn turn_after(before: &[&str], after: &[&str]) -> bool {
    let at = match before.split_last() {
        Some((last, rest)) if ["the", "a"].contains(last) => rest.last(),
        other => other.map(|(last, _)| last),
    };
    at == Some(&"at")
        && after.first().is_some_and(|verb| TURN_VERBS.contains(verb))
        && (1..=after.len().min(4)).any(|n| ends_in_turn(&after[..n]))
}

/// Whether `words` end in a turn: a direction with a turn's verb before it, over at most
/// three modifiers ("take the second right", "turn left", "make a u turn").
fn ends_in_turn(words: &[&str]) -> bool {
    let Some((direction, rest)) = words.split_last() else {
        return false;
    };
    if !TURN_DIRECTIONS.contains(direction) || (*direction == "turn" && rest.last() != Some(&"u")) {
        return false;
    }
    let modifiers = rest
        .iter()
        .rev()
        .take_while(|w| TURN_MODIFIERS.contains(w))
        .take(3)
        .count();
    rest.len() > modifiers && TURN_VERBS.contains(&rest[rest.len() - 1 - modifiers])
}

/// Words of a locator that the span before it may have taken, at most.
const SWALLOWED: usize = 2;

/// Whether `gap` is a locator (`LOCATORS`, with `LOCATOR_FILLERS` before it, an article and at
/// most `LOCATED_REST` words of the located landmark's name after it).
fn locator_between(gap: &[String]) -> bool {
    let gap: Vec<&str> = gap.iter().map(String::as_str).collect();
    let fillers = gap
        .iter()
        .take_while(|t| LOCATOR_FILLERS.contains(t))
        .count();
    // "the one on" keeps its "the" among the fillers, so every split is tried; after an
    // article, a kind's words may stand before the locator ("the dorm next to").
    let mut starts = (0..=fillers).flat_map(|f| {
        let after_article = f > 0 && ["the", "a", "an"].contains(&gap[f - 1]);
        let kind = gap[f..]
            .iter()
            .take(LOCATOR_KIND_WORDS)
            .take_while(|w| !CLAUSE_WORDS.contains(w) && !NOT_KIND_WORDS.contains(w))
            .count();
        (0..=if after_article { kind } else { 0 }).map(move |k| f + k)
    });
    starts.any(|f| {
        LOCATORS.iter().any(|l| {
            let Some(rest) = gap[f..].strip_prefix(*l) else {
                return false;
            };
            let rest = match rest.split_first() {
                Some((first, more)) if ["the", "a", "an"].contains(first) => more,
                _ => rest,
            };
            let specific = l.len() > 1 || !["on", "near", "by", "at", "in"].contains(&l[0]);
            rest.is_empty()
                || (specific
                    && rest.len() <= LOCATED_REST
                    && !rest.iter().any(|t| CLAUSE_WORDS.contains(t)))
        })
    })
}

/// How closely two neighbouring expressions joined over the words between them must spell a
/// landmark's name (trigram cosine) to be taken for that one name cut in two.
const JOINED_SPELLING: f32 = 0.8;

/// Whether two neighbouring expressions of the reading, at most one word apart, are pieces of
/// one name: joined with the word between them they spell a landmark that one of them
/// resolves to, closer than either spells it alone ("galilé da sé" + "porto" in "galilé da
/// sé do porto", where a landmark is called "Porto."; "all in" + "porto"). A head that has
/// not met a city's names cuts them at words it knows ("do", "in"), and the piece that is
/// another place's whole name then pays for its reading; the joined variant says it better.
fn splits_a_name<'a>(
    tokens: &[String],
    reading: &Reading,
    top_of: impl Fn(&String) -> &'a Vec<Candidate>,
) -> bool {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k].0);
    order.windows(2).any(|w| {
        let ((s, e), (s2, e2)) = (reading.spans[w[0]], reading.spans[w[1]]);
        if s2 < e || s2 - e > 1 {
            return false;
        }
        let [first, second] = [w[0], w[1]].map(|k| &reading.lifted.expressions[k]);
        let joined = Trigrams::of(&trim_expression(&tokens[s..e2].join(" ")));
        let parts = [first, second].map(|x| Trigrams::of(&trim_expression(x)));
        top_of(first).iter().chain(top_of(second)).any(|c| {
            let name = Trigrams::of(&c.name);
            let together = joined.cosine(&name);
            together >= JOINED_SPELLING && parts.iter().all(|p| p.cosine(&name) < together)
        })
    })
}

/// Whether a reading's expressions name streets rather than places, each (expression, word
/// before it) tested once: the readings of one command share most of their spans, and the
/// test compares trigrams with every street and landmark name of the map.
struct StreetTest<'a> {
    index: &'a LandmarkIndex,
    tokens: &'a [String],
    known: std::collections::BTreeMap<(String, Option<&'a str>), bool>,
}

impl<'a> StreetTest<'a> {
    fn new(index: &'a LandmarkIndex, tokens: &'a [String]) -> Self {
        Self {
            index,
            tokens,
            known: Default::default(),
        }
    }

    /// Whether one of the reading's expressions names a street, or the map's town, rather
    /// than a place.
    fn reading(&mut self, reading: &Reading) -> bool {
        !self.streets_in(reading).is_empty()
    }

    /// The reading's expressions that name a street or the map's town.
    /// (By the expressions' indices: the tagger's and CopyNet's readings hold no spans.)
    fn streets_in(&mut self, reading: &Reading) -> Vec<usize> {
        let tokens = self.tokens;
        // A town's name alone is the one place of "lets go to porto." (a landmark called
        // "Porto."); beside another place it says where that one is.
        let several = reading.lifted.expressions.len() > 1;
        let mut out = Vec::new();
        for (k, e) in reading.lifted.expressions.iter().enumerate() {
            if several && self.index.names_the_city(e) {
                out.push(k);
                continue;
            }
            let before = reading
                .spans
                .get(k)
                .and_then(|&(start, _)| start.checked_sub(1))
                .and_then(|i| tokens.get(i))
                .map(String::as_str);
            let index = self.index;
            let street = *self.known.entry((e.clone(), before)).or_insert_with(|| {
                // A span run on over a connective ("rua das flores and i") names the
                // street its words before the connective name.
                let before_connective: Vec<&str> = e
                    .split(' ')
                    .take_while(|w| !STREET_RUN_ON.contains(w))
                    .collect();
                index.names_a_street(e, before)
                    || (!before_connective.is_empty()
                        && before_connective.len() < e.split(' ').count()
                        && index.names_a_street(&before_connective.join(" "), before))
            });
            if street {
                out.push(k);
            }
        }
        out
    }
}

/// Connectives that end a street's name when a span runs on over them.
const STREET_RUN_ON: [&str; 3] = ["and", "then", "but"];

impl Prepared {
    /// Every reading considered, likeliest first, with each expression's best landmark: what
    /// `ground --explain` prints.
    pub fn explain(&self) -> Vec<String> {
        self.readings
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let places: Vec<String> = r
                    .lifted
                    .expressions
                    .iter()
                    .map(|e| {
                        let top = self
                            .texts
                            .iter()
                            .position(|t| t == e)
                            .and_then(|i| self.tops[i].first());
                        match top {
                            Some(c) => format!("{e:?} -> {} ({:.3})", c.name, c.score),
                            None => format!("{e:?} -> nothing"),
                        }
                    })
                    .collect();
                let flags = [
                    (self.streets[i], "names a street or the town"),
                    (self.splits[i], "splits a name"),
                    (self.locators[i], "locates by another"),
                    (self.turns[i], "turns at a landmark"),
                ];
                let street: String = flags
                    .iter()
                    .filter(|(on, _)| *on)
                    .map(|(_, what)| format!("  [{what}]"))
                    .collect();
                format!(
                    "{:8.3}  {}  {}{street}",
                    r.log_prob,
                    lifted_text(&r.lifted),
                    places.join(", ")
                )
            })
            .collect()
    }

    /// The score of `landmark` (by name) for the expression `text`, when both are known.
    fn score_for(&self, index: &LandmarkIndex, text: &str, landmark: &str) -> Option<f32> {
        score_in(&self.texts, &self.scores, index, text, landmark)
    }

    /// The best reading whose every expression resolves under `settings`, grounded.
    pub fn choose(
        &self,
        index: &LandmarkIndex,
        settings: &JointSettings,
    ) -> Result<OutdoorGrounding, OutdoorGroundingError> {
        let JointSettings {
            joint_weight,
            span_baseline,
            tie_margin,
            ..
        } = *settings;
        let (readings, texts, tops, resolver) =
            (&self.readings, &self.texts, &self.tops, self.resolver);
        let top_of = |e: &String| &tops[texts.iter().position(|t| t == e).expect("resolved")];
        let threshold = settings.threshold.unwrap_or(resolver.threshold());
        let mut best: Option<(f32, &Reading)> = None;
        // Every reading good in the pass that found one, with its total.
        let mut goods: Vec<(f32, &Reading)> = Vec::new();
        // Readings of that pass that would be good but name one landmark twice.
        let mut restating: Vec<(f32, &Reading)> = Vec::new();
        // Readings that would be good but for expressions that are no place of the task (a
        // landmark that locates another, one turned at), with their index.
        let mut idling: Vec<(f32, &Reading, usize)> = Vec::new();
        // A reading that makes a street a place ("fly down waterman street to norwood
        // house"), cuts one name in two, or makes a place of a landmark named only to say
        // where another is ("x next to y") or where to turn ("take a left at y") loses to
        // one that does not; only when every reading does is it taken.
        for allow_streets in [false, true] {
            restating.clear();
            for (i, r) in readings.iter().enumerate() {
                let mut total = r.log_prob;
                let suspect =
                    self.streets[i] || self.splits[i] || self.locators[i] || self.turns[i];
                let mut good = allow_streets || !suspect;
                let mut repeats = false;
                let mut places: Vec<&str> = Vec::new();
                for e in &r.lifted.expressions {
                    let best = top_of(e).first();
                    let score = best.map_or(f32::MIN, |c| c.score);
                    good &= score >= threshold;
                    total += joint_weight * (score - span_baseline);
                    // Two expressions on one landmark would repeat an atom ("i want pizza, go
                    // to nice slice"): some other reading says it better.
                    if let Some(c) = best {
                        repeats |= places.contains(&c.name.as_str());
                        places.push(&c.name);
                    }
                }
                if good && repeats {
                    restating.push((total, r));
                }
                if !allow_streets
                    && suspect
                    && !self.splits[i]
                    && !repeats
                    && !self.idle[i].is_empty()
                {
                    let fits = r
                        .lifted
                        .expressions
                        .iter()
                        .all(|e| top_of(e).first().is_some_and(|c| c.score >= threshold));
                    if fits {
                        idling.push((total, r, i));
                    }
                }
                let good = good && !repeats;
                if good {
                    goods.push((total, r));
                }
                if good && best.as_ref().is_none_or(|b| total > b.0) {
                    best = Some((total, r));
                }
            }
            if best.is_some() {
                break;
            }
        }
        // A reading that names one landmark twice, and is likelier than any good one, names
        // it once more to say which it is ("robinson hall, 64 waterman", "i want pizza, go to
        // nice slice"): the reading without the restatements (each landmark kept at its
        // best-resolving expression) says the task, when it is good, and when the restating
        // reading reads every word the good one reads as a place (a reading that left a
        // place out, "metcalf then bert, the old hunter lab" read as "bert" and "old hunter
        // lab", is not the task restated).
        restating.sort_by(|a, b| b.0.total_cmp(&a.0));
        let beaten = best;
        for &(total, restated) in &restating {
            if beaten.is_some_and(|b| total <= b.0) {
                break;
            }
            // The tagger's and CopyNet's readings hold no spans to keep.
            if restated.spans.len() != restated.lifted.expressions.len() {
                continue;
            }
            let covers = beaten.is_none_or(|(_, b)| reads_all_of(&self.tokens, restated, b));
            let kept = restated_once(restated, |e| top_of(e).first());
            if let (true, Some(once)) = (covers, best_holding(&goods, &kept)) {
                best = Some(once);
                break;
            }
        }
        // A reading whose only fault is an expression that is no place of the task ("the
        // school next to isabella's brick oven", "fly to the whitaker building at hamilton
        // school") means the reading without it, which wins as likely as it is, when it is
        // good and the faulty reading reads every place the best good one reads: the place a
        // locator names must not win for having been named.
        if best.is_some() {
            idling.sort_by(|a, b| b.0.total_cmp(&a.0));
            let beaten = best;
            for &(total, r, i) in &idling {
                if beaten.is_some_and(|b| total <= b.0) {
                    break;
                }
                if !beaten.is_none_or(|(_, b)| reads_all_of(&self.tokens, r, b)) {
                    continue;
                }
                let kept: Vec<(usize, usize)> = r
                    .spans
                    .iter()
                    .copied()
                    .filter(|span| !self.idle[i].contains(span))
                    .collect();
                if let Some(without) = best_holding(&goods, &kept) {
                    best = Some(without);
                    break;
                }
            }
        }
        // An expression said right after another over a comma that the other's landmark
        // fits about as well as its own best ("angel cakes, the cafe", "the park, le parc
        // spélugues") describes that landmark again: the reading without it says the task,
        // when it is good.
        if let Some((_, chosen)) = best {
            let again = appositions(
                &self.tokens,
                &self.breaks,
                chosen,
                |e| top_of(e).first(),
                |e, landmark| self.score_for(index, e, landmark),
                |e, landmark| says_the_kind_of(index, e, landmark),
            );
            if !again.is_empty() {
                let rest: Vec<(usize, usize)> = chosen
                    .spans
                    .iter()
                    .copied()
                    .filter(|span| !again.contains(span))
                    .collect();
                if let Some(fewer) = best_holding(&goods, &rest) {
                    best = Some(fewer);
                }
            }
        }
        // An expression that ties ("escola" with two schools on the map) may be a name the
        // span head cut short ("escola primária de são miguel"): a reading that only widens
        // such spans, and whose expressions then tie no more, says what the user said.
        let is_tied = |e: &String| ties(index, e, top_of(e), tie_margin).len() > 1;
        if let Some((_, chosen)) = best {
            if chosen.lifted.expressions.iter().any(is_tied) {
                let widens = |r: &Reading| {
                    r.spans.len() == chosen.spans.len()
                        && r.spans != chosen.spans
                        && r.spans
                            .iter()
                            .zip(&chosen.spans)
                            .zip(&chosen.lifted.expressions)
                            .all(|((&(s, e), &(cs, ce)), expression)| {
                                (s, e) == (cs, ce) || (s <= cs && e >= ce && is_tied(expression))
                            })
                };
                if let Some(wider) = goods
                    .iter()
                    .filter(|(_, r)| widens(r) && !r.lifted.expressions.iter().any(is_tied))
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                {
                    best = Some(*wider);
                }
            }
        }
        // A tied expression that only restates a place another expression names ("the ice
        // cream place la vita e stracciatella", "my hotel is the fairfield inn": the tie holds
        // that place), or that fits nothing well ("to compare watch prices" -> Chopard 0.37,
        // tied), is no place of the task: the reading without it says the task, when it is
        // good and ties nowhere.
        if let Some((_, chosen)) = best {
            let idle = idle_tied_spans(
                chosen,
                |e| top_of(e).first().map(|c| c.name.as_str()),
                |e| ties(index, e, top_of(e), tie_margin),
                span_baseline,
            );
            if !idle.is_empty() {
                let rest: Vec<(usize, usize)> = chosen
                    .spans
                    .iter()
                    .copied()
                    .filter(|span| !idle.contains(span))
                    .collect();
                let without = |r: &Reading| same_spans(&r.spans, &rest);
                if let Some(fewer) = goods
                    .iter()
                    .filter(|(_, r)| without(r) && !r.lifted.expressions.iter().any(is_tied))
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                {
                    best = Some(*fewer);
                }
            }
        }
        let Some((_, reading)) = best else {
            // Say why the most likely reading failed: an expression that matches nothing
            // well, else two expressions on one landmark.
            let Some(first) = readings.first() else {
                return Err(LtlModelError::NoExpression.into());
            };
            let expressions = &first.lifted.expressions;
            if let Some(failed) = expressions
                .iter()
                .find(|e| top_of(e).first().is_none_or(|c| c.score < threshold))
            {
                return Err(no_good_match(failed, threshold, top_of(failed)).into());
            }
            let best_name = |e: &String| top_of(e).first().map(|c| c.name.clone());
            for (i, a) in expressions.iter().enumerate() {
                if let Some(b) = expressions[i + 1..]
                    .iter()
                    .find(|b| best_name(b) == best_name(a))
                {
                    return Err(OutdoorGroundingError::OneLandmarkTwice {
                        first: a.clone(),
                        second: b.clone(),
                        landmark: best_name(a).unwrap_or_default(),
                    });
                }
            }
            // Scores that compare with nothing (NaN) are the one way left to get here.
            let e = expressions.first().ok_or(LtlModelError::NoExpression)?;
            return Err(no_good_match(e, threshold, top_of(e)).into());
        };
        let best_of = |e: &String| top_of(e).first().map(|c| (c.name.clone(), c.score));
        let widened = widen_tied(reading, readings, is_tied, best_of, threshold);
        let reading = widened.as_ref().unwrap_or(reading);
        let spells_best = |e: &String| top_of(e).first().is_some_and(|c| spells(index, e, &c.name));
        let lengthened = widen_cut_short(reading, readings, is_tied, best_of, spells_best);
        let reading = lengthened.as_ref().unwrap_or(reading);
        let mut expressions = Vec::new();
        for e in &reading.lifted.expressions {
            let mut candidates = top_of(e).clone();
            let tied = ties(index, e, &candidates, tie_margin);
            if let [chosen] = &tied[..] {
                // A notable place may have won a tie from behind: it is the one meant.
                if let Some(at) = candidates.iter().position(|c| c.name == chosen.name) {
                    let c = candidates.remove(at);
                    candidates.insert(0, c);
                }
            }
            if tied.len() > 1 {
                return Err(OutdoorGroundingError::Ambiguous {
                    expression: e.clone(),
                    candidates: tied,
                });
            }
            expressions.push(ResolvedExpression {
                expression: e.clone(),
                candidates,
            });
        }
        let lifted = reading.lifted.clone();
        let grounded = lifted.formula.map_atoms(&mut |slot| {
            slot_index(slot)
                .and_then(|i| expressions.get(i))
                .map_or(slot.to_string(), |e| atom_name(&e.candidates[0].name))
        });
        Ok(OutdoorGrounding {
            lifted,
            expressions,
            grounded,
        })
    }
}

/// How close to an expression's own best score another expression's landmark must come for
/// the expression to be taken for that landmark described again (`appositions`).
const APPOSITION_MARGIN: f32 = 0.1;

/// The spans of `reading`'s expressions that only describe again the landmark of the
/// expression right before or after them: the two stand over a comma with at most an article
/// between ("angel cakes, the cafe", "the park, le parc spélugues"), and the other's landmark
/// (`best`) scores for this one (`score_of`) within `APPOSITION_MARGIN` of this one's own
/// best, or this one only says the kind the other landmark is (`kind_of`: "the cafe" of a
/// cafe whose name says no "café"). When both fit, the later is the description; the
/// earlier is ("the park, le parc spélugues", "the main green, the college green i mean")
/// unless it runs over a connective ("metcalf then bert, the old hunter lab": the span that
/// holds two places fits any of them loosely).
fn appositions<'a>(
    tokens: &[String],
    breaks: &[Break],
    reading: &Reading,
    best: impl Fn(&String) -> Option<&'a Candidate>,
    score_of: impl Fn(&String, &str) -> Option<f32>,
    kind_of: impl Fn(&String, &str) -> bool,
) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..reading.spans.len()).collect();
    order.sort_by_key(|&k| reading.spans[k]);
    let mut out = Vec::new();
    for w in order.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ((_, a_end), (b_start, _)) = (reading.spans[a], reading.spans[b]);
        if b_start < a_end {
            continue;
        }
        let gap = &tokens[a_end..b_start];
        let article_only =
            gap.len() <= 1 && gap.iter().all(|t| ["the", "a", "an"].contains(&t.as_str()));
        let over_comma = breaks.get(a_end) == Some(&Break::Comma)
            && (a_end + 1..=b_start).all(|i| breaks.get(i).is_none_or(|b| *b == Break::None));
        if !article_only || !over_comma {
            continue;
        }
        let (ea, eb) = (
            &reading.lifted.expressions[a],
            &reading.lifted.expressions[b],
        );
        let (Some(la), Some(lb)) = (best(ea), best(eb)) else {
            continue;
        };
        if la.name == lb.name {
            continue;
        }
        let describes = |e: &String, own: &Candidate, other: &Candidate| {
            kind_of(e, &other.name)
                || score_of(e, &other.name).is_some_and(|s| s >= own.score - APPOSITION_MARGIN)
        };
        if describes(eb, lb, la) {
            out.push(reading.spans[b]);
        } else if describes(ea, la, lb) && !ea.split(' ').any(|w| CLAUSE_WORDS.contains(&w)) {
            out.push(reading.spans[a]);
        }
    }
    out
}

/// The spans of `reading` with each landmark kept once: at the expression that resolves to it
/// best (the first of equals), the others dropped.
fn restated_once<'a>(
    reading: &Reading,
    best: impl Fn(&String) -> Option<&'a Candidate>,
) -> Vec<(usize, usize)> {
    let tops: Vec<Option<&Candidate>> = reading.lifted.expressions.iter().map(best).collect();
    reading
        .spans
        .iter()
        .enumerate()
        .filter(|&(i, _)| {
            let Some(mine) = tops[i] else {
                return true;
            };
            !tops.iter().enumerate().any(|(k, other)| {
                other.is_some_and(|o| {
                    k != i
                        && o.name == mine.name
                        && (o.score > mine.score || (o.score == mine.score && k < i))
                })
            })
        })
        .map(|(_, &span)| span)
        .collect()
}

/// Whether `reading` reads every place `other` reads: each of `other`'s spans overlaps one
/// of its own, and the words of `other`'s spans it leaves out hold no connective ("metcalf
/// then bert" read as "bert" alone leaves a place out).
fn reads_all_of(tokens: &[String], reading: &Reading, other: &Reading) -> bool {
    let inside = |w: usize| reading.spans.iter().any(|&(s, e)| (s..e).contains(&w));
    other.spans.iter().all(|&(s, e)| {
        (s..e).any(inside)
            && (s..e)
                .filter(|&w| !inside(w))
                .all(|w| !CLAUSE_WORDS.contains(&tokens[w].as_str()))
    })
}

/// The best of `goods` (readings with their totals) that holds just `spans`, in any order.
fn best_holding<'a>(
    goods: &[(f32, &'a Reading)],
    spans: &[(usize, usize)],
) -> Option<(f32, &'a Reading)> {
    goods
        .iter()
        .filter(|(_, r)| same_spans(&r.spans, spans))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .copied()
}

/// Whether two readings hold the same spans, in any order.
fn same_spans(a: &[(usize, usize)], b: &[(usize, usize)]) -> bool {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    a.sort_unstable();
    b.sort_unstable();
    a == b
}

/// The spans of `chosen`'s tied expressions (`tied_of` gives more than one candidate) that
/// are no place of the task: the tie holds a landmark another of its expressions resolves to
/// (`best_name`), or its best candidate scores below `loose`.
fn idle_tied_spans<'a>(
    chosen: &Reading,
    best_name: impl Fn(&String) -> Option<&'a str>,
    tied_of: impl Fn(&String) -> Vec<Candidate>,
    loose: f32,
) -> Vec<(usize, usize)> {
    let names: Vec<Option<&str>> = chosen.lifted.expressions.iter().map(&best_name).collect();
    chosen
        .lifted
        .expressions
        .iter()
        .zip(&chosen.spans)
        .enumerate()
        .filter_map(|(i, (e, &span))| {
            let tied = tied_of(e);
            if tied.len() < 2 {
                return None;
            }
            let restates = tied.iter().any(|c| {
                names
                    .iter()
                    .enumerate()
                    .any(|(k, n)| k != i && *n == Some(c.name.as_str()))
            });
            (restates || tied[0].score < loose).then_some(span)
        })
        .collect()
}

/// `chosen` with each tied expression replaced by the wider span over the same words, held by
/// any reading weighed, that resolves best, better than the tied one and to one landmark
/// alone ("banco" of "the banco de portugal" when the reading that holds the whole name
/// also cut another name in two). A tie is often a name the head cut short, and the
/// readings' single variants widen only the likeliest spans; the wider span keeps the
/// expression's role. `None` when no tied expression has such a span, or when the result
/// would name one landmark twice.
fn widen_tied(
    chosen: &Reading,
    readings: &[Reading],
    is_tied: impl Fn(&String) -> bool,
    best_of: impl Fn(&String) -> Option<(String, f32)>,
    threshold: f32,
) -> Option<Reading> {
    widen(
        chosen,
        readings,
        &is_tied,
        |narrow, wider, score| score >= threshold && score > narrow && !is_tied(wider),
        best_of,
    )
}

/// How much better a wider span over a name the head cut short must resolve than the cut
/// one ("le" -> Le Labor 0.55, "le regina" -> Le Régina 1.0; "college" -> College Green
/// 0.66, "hope college" -> Hope College 1.0).
const CUT_SHORT_GAIN: f32 = 0.15;

/// `chosen` with each untied expression replaced by a wider span over the same words that
/// spells the name of the landmark it resolves to (`spells`) and resolves at least
/// `CUT_SHORT_GAIN` better: the head cut the name short at a word it did not know, and the
/// piece it kept ("le", "college") is a worse fit for another place. Keeps each role; `None`
/// when nothing widens.
fn widen_cut_short(
    chosen: &Reading,
    readings: &[Reading],
    is_tied: impl Fn(&String) -> bool,
    best_of: impl Fn(&String) -> Option<(String, f32)>,
    spells_best: impl Fn(&String) -> bool,
) -> Option<Reading> {
    widen(
        chosen,
        readings,
        |e| !is_tied(e),
        |narrow, wider, score| {
            score >= narrow + CUT_SHORT_GAIN && !is_tied(wider) && spells_best(wider)
        },
        best_of,
    )
}

/// `chosen` with each expression that `needs` widening replaced by the best-resolving wider
/// span over the same words, from any reading weighed, that `accepts` (the narrow score, the
/// wider text, its score). `None` when none changes, or when the result would name one
/// landmark twice.
fn widen(
    chosen: &Reading,
    readings: &[Reading],
    needs: impl Fn(&String) -> bool,
    accepts: impl Fn(f32, &String, f32) -> bool,
    best_of: impl Fn(&String) -> Option<(String, f32)>,
) -> Option<Reading> {
    let mut out = chosen.clone();
    let mut changed = false;
    for (i, expression) in chosen.lifted.expressions.iter().enumerate() {
        if !needs(expression) {
            continue;
        }
        // Readings of the tagger and CopyNet carry no spans: nothing to widen.
        let Some(&(cs, ce)) = chosen.spans.get(i) else {
            continue;
        };
        let narrow = best_of(expression).map_or(f32::MIN, |b| b.1);
        let overlaps_another = |(s, e): (usize, usize)| {
            chosen
                .spans
                .iter()
                .enumerate()
                .any(|(k, &(os, oe))| k != i && os < e && s < oe)
        };
        let mut wider: Option<((usize, usize), &String, f32)> = None;
        for r in readings {
            for (&span, text) in r.spans.iter().zip(&r.lifted.expressions) {
                let covers = span.0 <= cs && span.1 >= ce && span != (cs, ce);
                if !covers || overlaps_another(span) {
                    continue;
                }
                let Some((_, score)) = best_of(text) else {
                    continue;
                };
                let better = wider.is_none_or(|(w, _, ws)| {
                    score > ws || (score == ws && span.1 - span.0 < w.1 - w.0)
                });
                if better && accepts(narrow, text, score) {
                    wider = Some((span, text, score));
                }
            }
        }
        if let Some((span, text, _)) = wider {
            out.spans[i] = span;
            out.lifted.expressions[i] = text.clone();
            changed = true;
        }
    }
    let mut names: Vec<String> = out
        .lifted
        .expressions
        .iter()
        .filter_map(|e| best_of(e).map(|b| b.0))
        .collect();
    names.sort_unstable();
    let distinct = names.windows(2).all(|w| w[0] != w[1]);
    let mut texts = out.lifted.expressions.clone();
    texts.sort_unstable();
    (changed && distinct && texts.windows(2).all(|w| w[0] != w[1])).then_some(out)
}

/// A description shared by landmarks ("bakery") ties them within this margin when the
/// expression does not spell the best one's name.
pub const DESCRIPTION_TIE: f32 = 0.05;

/// Whether OSM links a landmark to Wikipedia or Wikidata: the casino of Monte Carlo, not the
/// hotel's gaming room. Geocoders rank by the same signal (Nominatim's importance).
fn notable(index: &LandmarkIndex, name: &str) -> bool {
    index
        .map
        .landmarks
        .iter()
        .find(|l| l.name == name)
        .is_some_and(|l| l.tags.contains_key("wikidata") || l.tags.contains_key("wikipedia"))
}

/// The candidates the best one cannot be told from: any within `tie_margin`, and, when the
/// expression does not spell the best one's name, those within `DESCRIPTION_TIE` that share
/// its description (two bakeries for "the bakery"). When a description ties several and just
/// one of them is notable, that one is meant ("the marina" of Monaco is Port Hercule).
/// Kind words people say after a name ("the coffee room cafe", "dot club nightclub").
const KIND_AFTER_NAME: [&str; 10] = [
    "cafe",
    "café",
    "shop",
    "store",
    "restaurant",
    "bar",
    "hotel",
    "place",
    "pub",
    "nightclub",
];

/// Whether `expression` spells one of the landmark's names (any name OSM gives it, with or
/// without its article) as written, a kind word said after it aside.
fn spells(index: &LandmarkIndex, expression: &str, name: &str) -> bool {
    let Some(at) = index.map.landmarks.iter().position(|l| l.name == name) else {
        return false;
    };
    Spelling::of(expression).spells(index, at)
}

/// Whether `expression` spells any landmark's name as `spells` reads it.
fn spells_some_name(index: &LandmarkIndex, expression: &str) -> bool {
    let spelling = Spelling::of(expression);
    (0..index.map.landmarks.len()).any(|at| spelling.spells(index, at))
}

/// An expression's trigrams as `spells` compares them with names.
struct Spelling {
    /// As said, and without a kind word said after the name.
    forms: Vec<Trigrams>,
    unaccented: Trigrams,
}

impl Spelling {
    fn of(expression: &str) -> Self {
        let said = trim_expression(expression);
        let mut forms = vec![Trigrams::of(&said)];
        if let Some((head, last)) = said.rsplit_once(' ') {
            if KIND_AFTER_NAME.contains(&last) {
                forms.push(Trigrams::of(head));
            }
        }
        let unaccented = Trigrams::of(&crate::text::fold_accents(&said));
        Self { forms, unaccented }
    }

    /// Whether it spells a name of the landmark at `at`.
    fn spells(&self, index: &LandmarkIndex, at: usize) -> bool {
        index.name_trigrams[at].iter().any(|(_, g, plain)| {
            self.forms.iter().any(|f| f.cosine(g) >= NEAR_EXACT)
                || self.unaccented.cosine(plain) >= NEAR_EXACT
        })
    }
}

fn ties(
    index: &LandmarkIndex,
    expression: &str,
    candidates: &[Candidate],
    tie_margin: f32,
) -> Vec<Candidate> {
    let Some(best) = candidates.first() else {
        return Vec::new();
    };
    let categories = |name: &str| {
        index
            .map
            .landmarks
            .iter()
            .position(|l| l.name == name)
            .map(|i| &index.categories[i])
    };
    let best_categories = categories(&best.name);
    let spelt = spells(index, expression, &best.name);
    let tied = candidates
        .iter()
        .filter(|c| {
            let gap = best.score - c.score;
            let same_kind = !spelt
                && gap <= DESCRIPTION_TIE
                && best_categories.is_some_and(|b| {
                    b.description.is_some()
                        && categories(&c.name).is_some_and(|o| o.description == b.description)
                });
            gap <= tie_margin || same_kind
        })
        .cloned()
        .collect::<Vec<_>>();
    if tied.len() > 1 && !spelt {
        let mut notables = tied.iter().filter(|c| notable(index, &c.name));
        if let (Some(one), None) = (notables.next(), notables.next()) {
            return vec![one.clone()];
        }
    }
    if let Some(one) = one_place_twice(expression, &tied, categories) {
        return vec![one];
    }
    tied
}

/// A name's letters and digits alone, lowercased: "Miss'Opo" and "Miss Opo" are one spelling.
fn letters(name: &str) -> String {
    name.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// When every tied candidate is one spelling of one name (letters and digits equal, the same
/// description or none), they are one place that OSM holds twice (a node and its building,
/// "Miss Opo" and "Miss'Opo"); no word of the user's can tell them apart, and either is the
/// place meant. The one whose name the expression spells closest is taken (the better score
/// when that ties too).
fn one_place_twice<'a>(
    expression: &str,
    tied: &[Candidate],
    categories: impl Fn(&str) -> Option<&'a crate::outdoor::language::names::describe::Categories>,
) -> Option<Candidate> {
    let (first, rest) = tied.split_first()?;
    if rest.is_empty() {
        return None;
    }
    let spelling = letters(&first.name);
    let description = categories(&first.name).map(|c| &c.description);
    let same = |c: &Candidate| {
        letters(&c.name) == spelling && categories(&c.name).map(|o| &o.description) == description
    };
    if spelling.is_empty() || !rest.iter().all(same) {
        return None;
    }
    let said = Trigrams::of(&trim_expression(expression));
    let closeness = |c: &Candidate| said.cosine(&Trigrams::of(&c.name));
    tied.iter()
        .enumerate()
        .max_by(|(i, a), (j, b)| {
            closeness(a)
                .total_cmp(&closeness(b))
                .then(a.score.total_cmp(&b.score))
                .then(j.cmp(i))
        })
        .map(|(_, c)| c.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::tokenize;

    /// A reading of `command` with these word spans (the formula does not matter here).
    fn reading(command: &str, spans: &[(usize, usize)]) -> (Vec<String>, Reading) {
        let tokens = tokenize(command);
        let expressions = spans.iter().map(|&(s, e)| tokens[s..e].join(" ")).collect();
        let r = Reading {
            lifted: LiftedTranslation {
                expressions,
                formula: Formula::atom("a"),
            },
            spans: spans.to_vec(),
            log_prob: 0.0,
        };
        (tokens, r)
    }

    #[test]
    fn a_landmark_said_after_a_locator_only_locates() {
        for (command, spans) in [
            (
                "navigate to os meninos next to david rosas",
                [(2, 4), (6, 8)],
            ),
            (
                "navigate to os meninos next to david rosas",
                [(2, 4), (7, 8)],
            ),
            (
                "go to miss pavlova across the street from dom gomes",
                [(2, 4), (8, 10)],
            ),
            (
                "go to the fashion clinic, the one on thayer street",
                [(3, 5), (8, 10)],
            ),
            (
                "littlefield, right by the john carter brown library",
                [(0, 1), (4, 8)],
            ),
            ("the marina at petit portier", [(1, 2), (3, 5)]),
            // A kind said after an article, and a place "up by" another.
            (
                "go to emery & wooley, the dorm next to alumnae hall",
                [(2, 4), (8, 10)],
            ),
            (
                "clark alumni house up by the wheeler school",
                [(0, 3), (6, 8)],
            ),
            (
                "fly to barclays, it's next to le saint-michel",
                [(2, 3), (5, 8)],
            ),
            // The locator's first word taken by the first span, its last by the second.
            (
                "navigate to os meninos next to david rosas",
                [(2, 5), (6, 8)],
            ),
            (
                "navigate to os meninos next to david rosas",
                [(2, 4), (5, 8)],
            ),
        ] {
            let (tokens, r) = reading(command, &spans);
            assert!(
                locates_by_another(&tokens, &r, |_| None),
                "{command} {spans:?}"
            );
        }
        for (command, spans) in [
            ("go to os meninos and then david rosas", [(2, 4), (6, 8)]),
            (
                "stop at the cafe but dont fly anywhere near the bank",
                [(3, 4), (10, 11)],
            ),
            // Regression: "on the way to" was read as the locator "on" and two words of a name.
            ("avoid starbucks on the way to andreas", [(1, 2), (6, 7)]),
            ("go to the cafe , not near the bank", [(3, 4), (7, 8)]),
            ("lunch at il calcio then dinner at marco", [(2, 4), (7, 8)]),
            // An article and nothing of a locator after it.
            (
                "stop at the cafe, the bank and then the museum",
                [(3, 4), (6, 7)],
            ),
        ] {
            let (tokens, r) = reading(command, &spans);
            assert!(
                !locates_by_another(&tokens, &r, |_| None),
                "{command} {spans:?}"
            );
        }
        // The first span cut its name short before the locator: the words left between are
        // the rest of the name it resolves to, not a negation.
        let command = "fly over escola primária de são miguel up the road from em canto";
        let (tokens, r) = reading(command, &[(2, 6), (11, 13)]);
        assert!(!locates_by_another(&tokens, &r, |_| None));
        let name = |k: usize| (k == 0).then_some("Escola Primária de São Miguel");
        assert!(locates_by_another(&tokens, &r, name));
        let (tokens, r) = reading("go to the cafe , not near the bank", &[(3, 4), (7, 8)]);
        assert!(!locates_by_another(&tokens, &r, |k| (k == 0).then_some("Cafe Luso")));
    }

    #[test]
    fn the_town_beside_a_place_is_no_place_in_a_reading_with_or_without_spans() {
        let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(
            r#"{"Dot Club": {"addr:city": "Porto"}, "Base": {"addr:city": "Porto"},
                "Porto.": {"addr:city": "Porto", "tourism": "attraction"}}"#,
        )
        .unwrap();
        let index = LandmarkIndex::build(map, None, None).unwrap();
        let command = "dot club then porto";
        let (tokens, with_spans) = reading(command, &[(0, 2), (3, 4)]);
        let mut test = StreetTest::new(&index, &tokens);
        assert_eq!(test.streets_in(&with_spans), [1]);
        // The tagger's and CopyNet's readings hold no spans.
        let without_spans = Reading {
            spans: Vec::new(),
            ..with_spans.clone()
        };
        assert_eq!(test.streets_in(&without_spans), [1]);
        // Alone, the town's name is the place ("lets go to porto.").
        let (tokens, alone) = reading("lets go to porto", &[(3, 4)]);
        assert!(StreetTest::new(&index, &tokens)
            .streets_in(&alone)
            .is_empty());
    }

    #[test]
    fn a_kind_said_to_give_a_places_other_name_is_no_place_of_the_task() {
        let scores = |k: usize| Some([0.6, 1.0][k]);
        for (command, spans) in [
            (
                "go to the building that used to be the hunter lab",
                [(3, 4), (9, 11)],
            ),
            (
                "the building that was once the hunter lab",
                [(1, 2), (6, 8)],
            ),
            ("a residential building called castellara", [(1, 3), (4, 5)]),
        ] {
            let (tokens, r) = reading(command, &spans);
            assert_eq!(
                renamed_by_another(&tokens, &r, scores),
                [spans[0]],
                "{command}"
            );
        }
        let (tokens, r) = reading(
            "go to the building and then the hunter lab",
            &[(3, 4), (7, 9)],
        );
        assert!(renamed_by_another(&tokens, &r, scores).is_empty());
    }

    #[test]
    fn a_landmark_named_only_to_turn_at_or_fly_along_is_no_place_of_the_task() {
        for (command, spans) in [
            (
                "take a left at rua escura and the chafariz do anjo",
                [(4, 6)],
            ),
            (
                "turn left when you get to escadas da sé then visit hotel bragança",
                [(6, 9)],
            ),
            (
                "take the second right after flores village then hover at trinkas",
                [(5, 7)],
            ),
            ("make a u turn at the bank and land at louies", [(6, 7)]),
            ("at the bank turn right and land at louies", [(2, 3)]),
            ("keep going up rua das flores to the editora", [(3, 6)]),
            (
                "head west on praça da liberdade to as 7 maravilhas",
                [(3, 6)],
            ),
            ("go left at jll then land at carmo brewery", [(3, 4)]),
            (
                "go to versace, turn at the françois blanc plaque and end at vacheron",
                [(6, 9)],
            ),
        ] {
            let (tokens, r) = reading(command, &spans);
            assert!(turns_at(&tokens, &r), "{command}");
        }
        for (command, spans) in [
            ("stop right at the bank", [(4, 5)]),
            ("fly up to the rockefeller library", [(4, 6)]),
            ("go around the bank to get to louies", [(3, 4)]),
            ("turn left and land at louies", [(5, 6)]),
            ("at the bank take a picture", [(2, 3)]),
        ] {
            let (tokens, r) = reading(command, &spans);
            assert!(!turns_at(&tokens, &r), "{command}");
        }
    }

    #[test]
    fn one_place_held_twice_is_one_candidate_and_two_places_stay_tied() {
        use crate::outdoor::language::names::describe::Categories;
        let restaurant = |name: &str| Categories {
            name: name.into(),
            address: None,
            description: Some("restaurant".into()),
        };
        let known = [
            restaurant("Miss Opo"),
            restaurant("Miss'Opo"),
            restaurant("Casa Guedes"),
            Categories {
                description: Some("hotel".into()),
                ..restaurant("Miss-Opo")
            },
        ];
        let categories = |name: &str| known.iter().find(|c| c.name == name);
        let candidate = |name: &str, score: f32| Candidate {
            name: name.into(),
            score,
        };
        let twice = [candidate("Miss Opo", 0.8), candidate("Miss'Opo", 0.8)];
        let one = one_place_twice("the miss opo", &twice, categories).expect("one place");
        assert_eq!(one.name, "Miss Opo");
        // Two restaurants, or one spelling over two kinds of place, are for the user to settle.
        let two = [candidate("Miss Opo", 0.8), candidate("Casa Guedes", 0.8)];
        assert_eq!(one_place_twice("the restaurant", &two, categories), None);
        let kinds = [candidate("Miss Opo", 0.8), candidate("Miss-Opo", 0.8)];
        assert_eq!(one_place_twice("miss opo", &kinds, categories), None);
    }

    #[test]
    fn a_tied_expression_takes_the_wider_span_another_reading_resolved() {
        let command = "go to the sindicato and do not go past the banco de portugal";
        let (_, chosen) = reading(command, &[(3, 4), (10, 11)]);
        // The whole name is held only by a reading that differs elsewhere too.
        let (_, other) = reading(command, &[(2, 4), (10, 13)]);
        let (_, overlapping) = reading(command, &[(3, 4), (4, 11)]);
        let best_of = |e: &String| match e.as_str() {
            "sindicato" | "the sindicato" => Some(("Sindicato".to_string(), 0.9)),
            "banco" => Some(("Banco Popular".to_string(), 0.82)),
            "banco de portugal" => Some(("Banco de Portugal".to_string(), 1.0)),
            _ => Some(("Sindicato".to_string(), 0.95)),
        };
        let is_tied = |e: &String| e == "banco";
        let readings = [chosen.clone(), other, overlapping];
        let widened = widen_tied(&chosen, &readings, is_tied, best_of, 0.35).expect("widened");
        assert_eq!(
            widened.lifted.expressions,
            ["sindicato", "banco de portugal"]
        );
        assert_eq!(widened.spans, [(3, 4), (10, 13)]);
        // Nothing tied, nothing to widen; and a wider span over another expression is no help.
        assert_eq!(
            widen_tied(&chosen, &readings, |_: &String| false, best_of, 0.35),
            None
        );
        let readings = [chosen.clone(), reading(command, &[(3, 11)]).1];
        assert_eq!(widen_tied(&chosen, &readings, is_tied, best_of, 0.35), None);
        // A reading without spans (the tagger's, CopyNet's) is left as it is.
        let spanless = Reading {
            spans: Vec::new(),
            ..chosen.clone()
        };
        assert_eq!(
            widen_tied(&spanless, &readings, is_tied, best_of, 0.35),
            None
        );
    }

    #[test]
    fn a_name_cut_short_takes_the_wider_span_that_spells_it() {
        let command = "le regina then villa la madone";
        let (_, chosen) = reading(command, &[(0, 1), (3, 6)]);
        let (_, wider) = reading(command, &[(0, 2), (3, 6)]);
        let readings = [chosen.clone(), wider];
        let best_of = |gain: f32| {
            move |e: &String| match e.as_str() {
                "le" => Some(("Le Labor".to_string(), 0.55)),
                "le regina" => Some(("Le Régina".to_string(), 0.55 + gain)),
                _ => Some(("Villa La Madone".to_string(), 1.0)),
            }
        };
        let spells = |e: &String| e != "le";
        let untied = |_: &String| false;
        let widened =
            widen_cut_short(&chosen, &readings, untied, best_of(0.45), spells).expect("widened");
        assert_eq!(widened.lifted.expressions, ["le regina", "villa la madone"]);
        // Too little better, or not the name's spelling, or tied: the head's span stays.
        assert_eq!(
            widen_cut_short(&chosen, &readings, untied, best_of(0.1), spells),
            None
        );
        assert_eq!(
            widen_cut_short(&chosen, &readings, untied, best_of(0.45), |_: &String| {
                false
            }),
            None
        );
        assert_eq!(
            widen_cut_short(&chosen, &readings, |_: &String| true, best_of(0.45), spells),
            None
        );
    }

    #[test]
    fn a_tied_restatement_of_another_place_is_dropped() {
        let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(
            r#"{"Valentino": {"shop": "clothes"},
                "La vita e stracciatella": {"amenity": "ice_cream"},
                "Pattaya": {"amenity": "ice_cream"}}"#,
        )
        .unwrap();
        let index = LandmarkIndex::build(map, None, None).unwrap();
        let command = "valentino avoid the ice cream place la vita e stracciatella";
        let (_, mut three) = reading(command, &[(0, 1), (3, 5), (6, 10)]);
        three.log_prob = -2.0;
        let (_, mut two) = reading(command, &[(0, 1), (6, 10)]);
        two.log_prob = -8.0;
        let candidate = |name: &str, score: f32| Candidate {
            name: name.into(),
            score,
        };
        let prepared = Prepared {
            resolver: ResolverKind::Hybrid,
            readings: vec![three, two],
            streets: vec![false; 2],
            splits: vec![false; 2],
            locators: vec![false; 2],
            turns: vec![false; 2],
            idle: vec![Vec::new(); 2],
            texts: vec![
                "valentino".into(),
                "ice cream".into(),
                "la vita e stracciatella".into(),
            ],
            tops: vec![
                vec![candidate("Valentino", 1.0)],
                vec![
                    candidate("Pattaya", 0.795),
                    candidate("La vita e stracciatella", 0.793),
                ],
                vec![candidate("La vita e stracciatella", 1.0)],
            ],
            scores: Vec::new(),
            tokens: tokenize(command),
            breaks: Vec::new(),
        };
        let grounding = prepared.choose(&index, &JOINT).expect("grounded");
        let said: Vec<&str> = grounding
            .expressions
            .iter()
            .map(|e| e.expression.as_str())
            .collect();
        assert_eq!(said, ["valentino", "la vita e stracciatella"]);
    }

    /// A `Prepared` over `map` with these readings (spans and log-probabilities) and, per
    /// expression text, every landmark's score in the map's order (best first as the tops).
    fn prepared_with(
        map: &str,
        command: &str,
        readings: &[(&[(usize, usize)], f32)],
        scores: &[(&str, &[f32])],
    ) -> (LandmarkIndex, Prepared) {
        let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(map).unwrap();
        let index = LandmarkIndex::build(map, None, None).unwrap();
        let (tokens, breaks) = crate::text::tokenize_with_breaks(command);
        let readings: Vec<Reading> = readings
            .iter()
            .map(|&(spans, log_prob)| Reading {
                log_prob,
                ..reading(command, spans).1
            })
            .collect();
        let n = readings.len();
        let tops = scores.iter().map(|(_, s)| top_k(&index, s, 3)).collect();
        let prepared = Prepared {
            resolver: ResolverKind::Hybrid,
            readings,
            streets: vec![false; n],
            splits: vec![false; n],
            locators: vec![false; n],
            turns: vec![false; n],
            idle: vec![Vec::new(); n],
            texts: scores.iter().map(|(t, _)| t.to_string()).collect(),
            tops,
            scores: scores.iter().map(|(_, s)| s.to_vec()).collect(),
            tokens,
            breaks,
        };
        (index, prepared)
    }

    fn said(grounding: &OutdoorGrounding) -> Vec<&str> {
        grounding
            .expressions
            .iter()
            .map(|e| e.expression.as_str())
            .collect()
    }

    #[test]
    fn a_place_said_twice_is_one_place_of_the_task() {
        // "64 waterman" is Robinson Hall's address: the reading that reads it as a second
        // place names one landmark twice, and beats the one that drops it.
        let map = r#"{"Robinson Hall": {"building": "university"},
                      "67 George": {"building": "yes"}}"#;
        let (index, prepared) = prepared_with(
            map,
            "robinson hall , 64 waterman",
            &[
                (&[(0, 2), (2, 4)], -1.0),
                (&[(0, 2), (2, 3)], -9.0),
                (&[(0, 2)], -12.0),
            ],
            &[
                ("robinson hall", &[0.3, 1.0]),
                ("64 waterman", &[0.2, 0.876]),
                ("64", &[0.377, 0.2]),
            ],
        );
        let grounding = prepared.choose(&index, &JOINT).expect("grounded");
        assert_eq!(said(&grounding), ["robinson hall"]);
    }

    #[test]
    fn a_reading_whose_landmark_only_locates_another_means_the_reading_without_it() {
        // "go to the school next to isabella's brick oven": the likeliest reading reads both,
        // the second only locating the first; without it, the school, though reading only
        // the pizzeria is likelier than reading only the school.
        let map = r#"{"Isabella's Brick Oven": {"amenity": "restaurant"},
                      "Saint Leos School": {"amenity": "school"}}"#;
        let (index, mut prepared) = prepared_with(
            map,
            "go to the school next to isabellas brick oven",
            &[
                (&[(3, 4), (6, 9)], -0.04),
                (&[(6, 9)], -7.5),
                (&[(3, 4)], -14.0),
            ],
            &[
                ("school", &[0.1, 0.89]),
                ("isabellas brick oven", &[1.0, 0.1]),
            ],
        );
        prepared.locators[0] = true;
        prepared.idle[0] = vec![(6, 9)];
        let grounding = prepared.choose(&index, &JOINT).expect("grounded");
        assert_eq!(said(&grounding), ["school"]);
    }

    #[test]
    fn a_kind_said_beside_a_name_over_a_comma_describes_it() {
        let map = r#"{"Angel Cakes": {"amenity": "cafe"},
                      "Café de Paris": {"amenity": "cafe"},
                      "Zara": {"shop": "clothes"},
                      "Pretty You": {"shop": "clothes"}}"#;
        // Landmarks in name order: Angel Cakes, Café de Paris, Pretty You, Zara.
        let (index, prepared) = prepared_with(
            map,
            "fly to angel cakes, the cafe",
            &[(&[(2, 4), (5, 6)], -1.0), (&[(2, 4)], -3.0)],
            &[
                ("angel cakes", &[1.0, 0.4, 0.1, 0.1]),
                ("cafe", &[0.66, 0.72, 0.1, 0.1]),
            ],
        );
        let grounding = prepared.choose(&index, &JOINT).expect("grounded");
        assert_eq!(said(&grounding), ["angel cakes"]);
        // Two names over a comma are two places.
        let (index, prepared) = prepared_with(
            map,
            "zara, pretty you",
            &[(&[(0, 1), (1, 3)], -1.0), (&[(0, 1)], -3.0)],
            &[
                ("zara", &[0.1, 0.1, 0.2, 1.0]),
                ("pretty you", &[0.1, 0.1, 1.0, 0.2]),
            ],
        );
        let grounding = prepared.choose(&index, &JOINT).expect("grounded");
        assert_eq!(said(&grounding), ["zara", "pretty you"]);
        // The kind said first, then the name: the park is Le Parc Spélugues, though "park"
        // resolves best to another park.
        let map = r#"{"La Pinède": {"leisure": "garden"},
                      "Le Parc Spélugues": {"leisure": "park"}}"#;
        let (index, prepared) = prepared_with(
            map,
            "stay away from the park, le parc spelugues",
            &[(&[(4, 5), (5, 8)], -1.0), (&[(5, 8)], -3.0)],
            &[("park", &[0.8, 0.5]), ("le parc spelugues", &[0.3, 1.0])],
        );
        let grounding = prepared.choose(&index, &JOINT).expect("grounded");
        assert_eq!(said(&grounding), ["le parc spelugues"]);
    }

    #[test]
    fn two_pieces_that_spell_one_resolved_name_split_it() {
        let candidate = |name: &str| Candidate {
            name: name.into(),
            score: 0.7,
        };
        let (tokens, r) = reading("swing by galilé da sé do porto please", &[(2, 5), (6, 7)]);
        let tops = [
            vec![candidate("Galilé da Sé do Porto")],
            vec![candidate("Porto.")],
        ];
        let top_of = |e: &String| &tops[r.lifted.expressions.iter().position(|x| x == e).unwrap()];
        assert!(splits_a_name(&tokens, &r, top_of));
        // Two places said one after the other spell no one name together.
        let (tokens, r) = reading("go to porto then the sé", &[(2, 3), (5, 6)]);
        let tops = [vec![candidate("Porto.")], vec![candidate("Sé")]];
        let top_of = |e: &String| &tops[r.lifted.expressions.iter().position(|x| x == e).unwrap()];
        assert!(!splits_a_name(&tokens, &r, top_of));
    }

    #[test]
    fn a_name_said_with_its_kind_after_it_ties_with_no_other_place_of_that_kind() {
        let map = crate::outdoor::language::names::landmark_map::LandmarkMap::from_json(
            r#"{"The Coffee Room": {"amenity": "cafe"}, "Costa Coffee": {"amenity": "cafe"}}"#,
        )
        .unwrap();
        let index = LandmarkIndex::build(map, None, None).unwrap();
        let candidates = [
            Candidate {
                name: "The Coffee Room".into(),
                score: 1.0,
            },
            Candidate {
                name: "Costa Coffee".into(),
                score: 0.95,
            },
        ];
        assert_eq!(
            ties(&index, "coffee room cafe", &candidates, 0.005).len(),
            1
        );
        // Said only by its kind, the two cafes tie.
        let kind_only = [
            Candidate {
                name: "The Coffee Room".into(),
                score: 0.6,
            },
            Candidate {
                name: "Costa Coffee".into(),
                score: 0.59,
            },
        ];
        assert_eq!(ties(&index, "the cafe", &kind_only, 0.005).len(), 2);
    }
}
