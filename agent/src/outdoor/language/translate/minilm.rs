//! The default translator: all-MiniLM-L6-v2's contextual word vectors, frozen, under two small
//! heads trained here. The *span head* tags each word B/I/O (a word's vector is the mean of
//! its pieces', seen beside its neighbours'); decoding is Viterbi with I never after O, so
//! every expression is a contiguous span of the command. The *role head* reads each distinct
//! expression (its words, the words either side, the whole sentence) and says whether it is
//! visited first, second, third or avoided; the roles are chosen jointly so that the visits
//! form one order and at least one place is visited, and `structure::formula_of` builds the
//! formula, which therefore can only be one of the task family's shapes, each atom once.
//!
//! A pretrained encoder reads words the heads never saw in training ("pharmacy", "tealuxe")
//! much as it reads seen ones, which a vocabulary trained from scratch cannot.

use crate::outdoor::language::encoder::bert_forward::softmax;
use crate::outdoor::language::encoder::embed::{minilm_dir, EmbedError, SentenceEncoder, WordStates, Words, EMBEDDING_DIM};
use crate::outdoor::language::names::gazetteer::NameMark;
use crate::outdoor::language::translate::model_io::{
    load_meta, load_weights, optimizer, save_model, seeded_init, Batches, LtlModelError,
};
use crate::outdoor::language::encoder::panel_linear::PanelLinear;
use crate::outdoor::language::translate::structure::{formula_of, Role};
use crate::outdoor::language::translate::tagger::LiftedTranslation;
use crate::text::Break;
use candle_core::{DType, Device, Module, Tensor, D};
use candle_nn::{Linear, Optimizer, VarBuilder, VarMap};
use serde::{Deserialize, Serialize};
use std::path::Path;

const O: usize = 0;
const B: usize = 1;
const I: usize = 2;
/// A word's vector and its neighbours', the punctuation cut before and after it, and where
/// it stands in a name of the map.
const TAG_INPUT: usize = 3 * EMBEDDING_DIM + 6;
const ROLE_EXTRA: usize = 14;
/// Words read one by one on each side of an expression, articles skipped.
const BEFORE_WORDS: usize = 3;
const AFTER_WORDS: usize = 2;
const ROLE_INPUT: usize = (8 + BEFORE_WORDS + AFTER_WORDS) * EMBEDDING_DIM + ROLE_EXTRA;
/// The most distinct expressions a command may hold (4^n role assignments are tried).
pub const MAX_EXPRESSIONS: usize = 5;
/// How many words a span's variants may widen it by, after it and before it.
const WIDEST_RIGHT: usize = 4;
const WIDEST_LEFT: usize = 2;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MinilmMeta {
    pub hidden: usize,
    pub seed: u64,
    pub epochs: usize,
    /// How many pairs of heads, each trained from its own seed, are averaged.
    #[serde(default = "one_member")]
    pub members: usize,
    /// What the heads were trained on, for the record.
    pub trained_on: String,
}

struct Mlp {
    first: Linear,
    second: Linear,
}

impl Mlp {
    fn new(
        input: usize,
        hidden: usize,
        output: usize,
        vb: VarBuilder,
    ) -> candle_core::Result<Self> {
        Ok(Self {
            first: candle_nn::linear(input, hidden, vb.pp("l1"))?,
            second: candle_nn::linear(hidden, output, vb.pp("l2"))?,
        })
    }

    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        self.second.forward(&self.first.forward(x)?.relu()?)
    }
}

/// An [`Mlp`] for inference: the same weights in panels (`panel_linear`), so a command's
/// few rows stream each weight once, in order.
struct PanelMlp {
    first: PanelLinear,
    second: PanelLinear,
}

impl PanelMlp {
    fn of(mlp: &Mlp) -> candle_core::Result<Self> {
        let panels = |l: &Linear| -> candle_core::Result<PanelLinear> {
            let (outputs, inputs) = l.weight().dims2()?;
            let w = l.weight().flatten_all()?.to_vec1::<f32>()?;
            let b = l.bias().map(|b| b.to_vec1::<f32>()).transpose()?;
            Ok(PanelLinear::new(&w, b.as_deref(), outputs, inputs))
        };
        Ok(Self {
            first: panels(&mlp.first)?,
            second: panels(&mlp.second)?,
        })
    }

    /// `x` is rows of the first layer's width; returns each row's softmax.
    fn probs(&self, x: &[f32]) -> Vec<f32> {
        let mut h = self.first.forward(x);
        for v in &mut h {
            *v = v.max(0.0);
        }
        let mut logits = self.second.forward(&h);
        for row in logits.chunks_exact_mut(self.second.outputs()) {
            softmax(row);
        }
        logits
    }
}

fn one_member() -> usize {
    1
}

/// Which of a member's two heads.
#[derive(Clone, Copy)]
enum Head {
    Tag = 0,
    Role = 1,
}

/// One span head and one role head.
struct Member {
    tag: Mlp,
    role: Mlp,
}

/// The heads, without the encoder (what `train` makes and `save` writes): `meta.members`
/// pairs whose probabilities are averaged. Heads trained from different seeds err on
/// different commands; their mean errs less, and one retraining moves the figures less.
pub struct Heads {
    pub meta: MinilmMeta,
    members: Vec<Member>,
    /// Each member's span and role heads in panels, when loaded for inference (`load`);
    /// training reads `members`, whose weights it changes.
    frozen: Option<Vec<[PanelMlp; 2]>>,
    device: Device,
}

impl Heads {
    fn build(meta: MinilmMeta, vb: VarBuilder, device: Device) -> Result<Self, LtlModelError> {
        if meta.members == 0 {
            return Err(LtlModelError::Meta("minilm heads with no members".into()));
        }
        let members = (0..meta.members)
            .map(|m| {
                let vb = vb.pp(format!("m{m}"));
                Ok(Member {
                    tag: Mlp::new(TAG_INPUT, meta.hidden, 3, vb.pp("tag"))?,
                    role: Mlp::new(ROLE_INPUT, meta.hidden, Role::ALL.len(), vb.pp("role"))?,
                })
            })
            .collect::<Result<Vec<_>, LtlModelError>>()?;
        Ok(Self {
            members,
            meta,
            frozen: None,
            device,
        })
    }

    pub fn load(dir: &Path) -> Result<Self, LtlModelError> {
        let meta: MinilmMeta = load_meta(dir)?;
        let device = Device::Cpu;
        let vb = load_weights(dir, &device)?;
        let mut heads = Self::build(meta, vb, device)?;
        heads.frozen = Some(
            heads
                .members
                .iter()
                .map(|m| Ok([PanelMlp::of(&m.tag)?, PanelMlp::of(&m.role)?]))
                .collect::<candle_core::Result<_>>()?,
        );
        Ok(heads)
    }

    /// log of the members' mean probabilities.
    fn log_probs(
        &self,
        head: Head,
        rows: Vec<f32>,
        width: usize,
    ) -> Result<Vec<Vec<f32>>, LtlModelError> {
        if let Some(frozen) = &self.frozen {
            let mut sum: Vec<f32> = Vec::new();
            for member in frozen {
                let p = member[head as usize].probs(&rows);
                if sum.is_empty() {
                    sum = p;
                } else {
                    sum.iter_mut().zip(&p).for_each(|(s, p)| *s += p);
                }
            }
            let classes = frozen[0][head as usize].second.outputs();
            let n = frozen.len() as f32;
            return Ok(sum
                .chunks_exact(classes)
                .map(|row| row.iter().map(|s| (s / n).clamp(1e-30, 1.0).ln()).collect())
                .collect());
        }
        let head: fn(&Member) -> &Mlp = match head {
            Head::Tag => |m: &Member| &m.tag,
            Head::Role => |m: &Member| &m.role,
        };
        let n = rows.len() / width;
        let x = Tensor::from_vec(rows, (n, width), &self.device)?;
        let mut sum: Option<Tensor> = None;
        for m in &self.members {
            let p = candle_nn::ops::softmax(&head(m).forward(&x)?, D::Minus1)?;
            sum = Some(match sum {
                Some(s) => (s + p)?,
                None => p,
            });
        }
        let mean = (sum.expect("at least one member") / self.members.len() as f64)?;
        Ok(mean.clamp(1e-30, 1.0)?.log()?.to_vec2()?)
    }

    /// log P(O), log P(B), log P(I) of every word.
    pub fn tag_log_probs(&self, states: &WordStates) -> Result<Vec<Vec<f32>>, LtlModelError> {
        if states.words == 0 {
            return Ok(Vec::new());
        }
        let rows = (0..states.words)
            .flat_map(|i| tag_features(states, i))
            .collect();
        self.log_probs(Head::Tag, rows, TAG_INPUT)
    }

    /// log P(role) of each span (`spans` are the distinct expressions, in order).
    pub fn role_log_probs(
        &self,
        tokens: &[String],
        states: &WordStates,
        spans: &[(usize, usize)],
    ) -> Result<Vec<Vec<f32>>, LtlModelError> {
        if spans.is_empty() {
            return Ok(Vec::new());
        }
        let rows = (0..spans.len())
            .flat_map(|k| role_features(tokens, states, spans, k))
            .collect();
        self.log_probs(Head::Role, rows, ROLE_INPUT)
    }
}

fn push_mean(out: &mut Vec<f32>, states: &WordStates, from: usize, to: usize) {
    let start = out.len();
    out.resize(start + EMBEDDING_DIM, 0.0);
    if to <= from {
        return;
    }
    for w in from..to {
        for (o, x) in out[start..].iter_mut().zip(states.word(w)) {
            *o += x;
        }
    }
    let n = (to - from) as f32;
    out[start..].iter_mut().for_each(|o| *o /= n);
}

/// Two flags for a cut: a comma (or dash, arrow, colon), a sentence's end.
fn push_cut(out: &mut Vec<f32>, cut: Break) {
    out.extend_from_slice(&[
        f32::from(cut == Break::Comma),
        f32::from(cut == Break::Stop),
    ]);
}

/// A word's vector beside its neighbours' (zeros past either end), the punctuation before
/// and after it, and the gazetteer's mark.
fn tag_features(states: &WordStates, i: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(TAG_INPUT);
    push_mean(&mut out, states, i, i + 1);
    push_mean(&mut out, states, i.saturating_sub(1), i);
    push_mean(&mut out, states, i + 1, (i + 2).min(states.words));
    push_cut(&mut out, states.cut(i));
    push_cut(&mut out, states.cut(i + 1));
    let mark = states.name_mark(i);
    out.extend_from_slice(&[
        f32::from(mark == NameMark::Begin),
        f32::from(mark == NameMark::Inside),
    ]);
    out
}

/// Articles, skipped when the words beside an expression are read one by one: "go around
/// the X" and "go around X" say the same.
const ARTICLES: [&str; 3] = ["the", "a", "an"];

/// An expression's words, up to three words either side (as means, and the nearest ones one
/// by one, articles skipped: "around", "go" for "go around the X"), the words between it and
/// the expressions beside it (the connectives: "but before that", "on your way to"), the
/// rest of its sentence either side, the command, and where it sits: its place among the
/// expressions, the punctuation right before and after it, whether a sentence ends between
/// it and its neighbours, and whether it is in the command's first or last sentence ("hope
/// club. wayland is off limits").
fn role_features(
    tokens: &[String],
    states: &WordStates,
    spans: &[(usize, usize)],
    k: usize,
) -> Vec<f32> {
    let (start, end) = spans[k];
    let n = states.words.max(1) as f32;
    let before = if k == 0 { 0 } else { spans[k - 1].1.min(start) };
    let after = spans.get(k + 1).map_or(states.words, |s| s.0.max(end));
    let telling = |i: &usize| {
        tokens
            .get(*i)
            .is_none_or(|t| !ARTICLES.contains(&t.as_str()))
    };
    let mut out = Vec::with_capacity(ROLE_INPUT);
    push_mean(&mut out, states, start, end);
    push_mean(&mut out, states, start.saturating_sub(3), start);
    push_mean(&mut out, states, end, (end + 3).min(states.words));
    push_mean(&mut out, states, before, start);
    push_mean(&mut out, states, end, after);
    // The rest of the expression's sentence either side: "buddha bar. nikki beach has a
    // private party tonight so stay well away from it" says what nikki beach is for words
    // after it, past the nearest ones.
    let sentence_start = (1..=start)
        .rev()
        .find(|&i| states.cut(i) == Break::Stop)
        .unwrap_or(0);
    let sentence_end = (end..states.words)
        .find(|&i| states.cut(i) == Break::Stop)
        .unwrap_or(states.words);
    push_mean(&mut out, states, sentence_start, start);
    push_mean(&mut out, states, end, sentence_end);
    let nearest_before: Vec<usize> = (0..start)
        .rev()
        .filter(telling)
        .take(BEFORE_WORDS)
        .collect();
    let nearest_after: Vec<usize> = (end..states.words)
        .filter(telling)
        .take(AFTER_WORDS)
        .collect();
    for slot in 0..BEFORE_WORDS {
        match nearest_before.get(slot) {
            Some(&w) => push_mean(&mut out, states, w, w + 1),
            None => out.resize(out.len() + EMBEDDING_DIM, 0.0),
        }
    }
    for slot in 0..AFTER_WORDS {
        match nearest_after.get(slot) {
            Some(&w) => push_mean(&mut out, states, w, w + 1),
            None => out.resize(out.len() + EMBEDDING_DIM, 0.0),
        }
    }
    out.extend_from_slice(&states.sentence);
    out.extend_from_slice(&[
        start as f32 / n,
        end as f32 / n,
        k as f32 / spans.len() as f32,
        f32::from(spans.len() == 1),
        f32::from(spans.len() == 2),
        f32::from(spans.len() >= 3),
    ]);
    push_cut(&mut out, states.cut(start));
    push_cut(&mut out, states.cut(end));
    let stop_in = |from: usize, to: usize| (from + 1..to).any(|i| states.cut(i) == Break::Stop);
    out.extend_from_slice(&[
        f32::from(k > 0 && stop_in(spans[k - 1].1.saturating_sub(1), start + 1)),
        f32::from(k + 1 < spans.len() && stop_in(end - 1, after + 1)),
        f32::from(!stop_in(0, start + 1)),
        f32::from(!stop_in(end - 1, states.words)),
    ]);
    out
}

/// Whether word `at` may continue the span of the word before it: no punctuation cut them
/// apart. `breaks` may be empty (nothing known of the punctuation).
fn joined(breaks: &[Break], at: usize) -> bool {
    breaks.get(at).is_none_or(|b| *b == Break::None)
}

/// Whether no punctuation cuts the span `s..e`.
fn uncut(breaks: &[Break], (s, e): (usize, usize)) -> bool {
    (s + 1..e).all(|at| joined(breaks, at))
}

/// The best B/I/O path (no I after O, at the start, or after a punctuation cut) as spans,
/// and its log-probability.
pub fn viterbi(log_probs: &[Vec<f32>], breaks: &[Break]) -> (Vec<(usize, usize)>, f32) {
    let n = log_probs.len();
    if n == 0 {
        return (Vec::new(), 0.0);
    }
    let allowed =
        |t: usize, from: usize, to: usize| !(to == I && (from == O || !joined(breaks, t)));
    let mut score = vec![[f32::NEG_INFINITY; 3]; n];
    let mut back = vec![[0usize; 3]; n];
    score[0][O] = log_probs[0][O];
    score[0][B] = log_probs[0][B];
    for t in 1..n {
        for to in 0..3 {
            for from in 0..3 {
                let s = score[t - 1][from] + log_probs[t][to];
                if allowed(t, from, to) && s > score[t][to] {
                    score[t][to] = s;
                    back[t][to] = from;
                }
            }
        }
    }
    let mut tag = (0..3)
        .max_by(|&a, &b| score[n - 1][a].total_cmp(&score[n - 1][b]))
        .expect("three tags");
    let best = score[n - 1][tag];
    let mut tags = vec![O; n];
    for t in (0..n).rev() {
        tags[t] = tag;
        tag = back[t][tag];
    }
    (spans_of(&tags), best)
}

fn spans_of(tags: &[usize]) -> Vec<(usize, usize)> {
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for (i, &t) in tags.iter().enumerate() {
        match t {
            B => spans.push((i, i + 1)),
            I => {
                if let Some(last) = spans.last_mut() {
                    last.1 = i + 1;
                }
            }
            _ => {}
        }
    }
    spans
}

/// log-probability of the tags that `spans` stand for.
pub fn path_log_prob(log_probs: &[Vec<f32>], spans: &[(usize, usize)]) -> f32 {
    let mut tags = vec![O; log_probs.len()];
    for &(s, e) in spans {
        tags[s] = B;
        tags[s + 1..e].iter_mut().for_each(|t| *t = I);
    }
    tags.iter().zip(log_probs).map(|(&t, lp)| lp[t]).sum()
}

/// The best joint roles for the distinct expressions: visits ranked 0..k without gaps, at
/// least one visit. Returns the roles and their summed log-probability.
pub fn assign_roles(log_probs: &[Vec<f32>]) -> Option<(Vec<Role>, f32)> {
    assign_roles_with(log_probs, &vec![Order::Free; log_probs.len()])
}

/// What the words before a place say of its turn among the visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    Free,
    /// "before x": another place is visited before x.
    NotFirst,
    /// "after x": another place is visited after x.
    NotLast,
}

/// What breaking an `Order` costs a reading, in nats of the role head: the head weighs the
/// words near each place and sometimes reads "before harkness house go to diman house" in
/// the words' order.
const ORDER_COST: f32 = 10.0;

/// Words right before a place (an article between aside) that say another place is visited
/// before it: "before the concert pavilion, check out the lighthouse", "stop at the 7-eleven
/// on your way to subway", "the last stop is faunce house", "and finally the bank".
const SAID_LATER: [&[&str]; 35] = [
    &["before"],
    &["before", "going", "to"],
    &["before", "heading", "to"],
    &["before", "flying", "to"],
    &["before", "visiting"],
    &["before", "stopping", "at"],
    &["before", "checking", "out"],
    &["before", "arriving", "at"],
    &["before", "landing", "at"],
    &["before", "ending", "up", "at"],
    &["before", "you", "go", "to"],
    &["before", "you", "head", "to"],
    &["before", "you", "fly", "to"],
    &["before", "you", "visit"],
    &["before", "you", "stop", "at"],
    &["before", "you", "check", "out"],
    &["before", "you", "get", "to"],
    &["before", "you", "reach"],
    &["before", "you", "arrive", "at"],
    &["before", "you", "land", "at"],
    &["before", "you", "end", "up", "at"],
    &["on", "the", "way", "to"],
    &["on", "your", "way", "to"],
    &["on", "my", "way", "to"],
    &["on", "our", "way", "to"],
    &["end", "at"],
    &["end", "with"],
    &["finish", "at"],
    &["finish", "with"],
    &["finally"],
    &["lastly"],
    &["last", "stop", "is"],
    &["final", "stop", "is"],
    &["final", "destination", "is"],
    &["last", "place", "is"],
];

/// Words right before a place that say another place is visited after it: "go to the cafe
/// after the museum", "after you check out the urban environmental lab, go to the john hay",
/// "leave from the fernol and go to correio azul". ("end up at" is not among the later
/// ones: "end up at the bar and after the gnr post" goes to the bar first.)
const SAID_EARLIER: [&[&str]; 38] = [
    &["after"],
    &["after", "visiting"],
    &["after", "seeing"],
    &["after", "stopping", "at"],
    &["after", "stopping", "by"],
    &["after", "going", "to"],
    &["after", "flying", "to"],
    &["after", "getting", "to"],
    &["after", "reaching"],
    &["after", "arriving", "at"],
    &["after", "landing", "at"],
    &["after", "checking", "out"],
    &["after", "leaving"],
    &["after", "you", "visit"],
    &["after", "you", "see"],
    &["after", "you", "check", "out"],
    &["after", "you", "go", "to"],
    &["after", "you", "fly", "to"],
    &["after", "you", "get", "to"],
    &["after", "you", "reach"],
    &["after", "you", "arrive", "at"],
    &["after", "you", "stop", "at"],
    &["after", "you", "leave"],
    &["after", "you", "have", "been", "to"],
    &["once", "you", "have", "been", "to"],
    &["once", "you", "are", "done", "at"],
    &["when", "you", "are", "done", "at"],
    &["start", "at"],
    &["start", "from"],
    &["start", "with"],
    &["starting", "at"],
    &["starting", "from"],
    &["begin", "at"],
    &["begin", "with"],
    &["leave", "from"],
    &["depart", "from"],
    &["take", "off", "from"],
    &["first", "stop", "is"],
];

/// Words right after a place that say another place is visited after it: "visit the marques
/// beforehand", "millennium is the first stop, then viela", "quiet green first", "the
/// watson institute is the first".
const FIRST_SAID_AFTER: [&[&str]; 11] = [
    &["first"],
    &["1st"],
    &["beforehand"],
    &["before", "anything", "else"],
    &["is", "first"],
    &["is", "the", "first"],
    &["is", "the", "first", "stop"],
    &["is", "your", "first", "stop"],
    &["as", "the", "first", "stop"],
    &["as", "your", "first", "stop"],
    &["to", "start", "with"],
];

/// Words right after a place that say another place is visited before it: "ri hall second",
/// "missopo last", "faunce house is the last stop", "kassar house is the second stop".
const LAST_SAID_AFTER: [&[&str]; 16] = [
    &["last"],
    &["second"],
    &["2nd"],
    &["third"],
    &["3rd"],
    &["is", "last"],
    &["is", "second"],
    &["is", "the", "last"],
    &["is", "the", "second"],
    &["at", "the", "end"],
    &["to", "finish"],
    &["is", "the", "last", "stop"],
    &["is", "your", "last", "stop"],
    &["is", "the", "final", "stop"],
    &["is", "the", "final", "destination"],
    &["is", "your", "final", "destination"],
];

/// Words that put the visit said a few words after them first: "go to b and on the way
/// stop at a", "go to b, but before that check out a", "go to b, first though get to a",
/// "the last stop is b. before it, go to a". ("a first and then b" puts b last: "first"
/// must open the clause, "but first".) A comma may follow them ("before that, a").
const EARLIER_AFTER: [&[&str]; 13] = [
    &["on", "the", "way"],
    &["along", "the", "way"],
    &["before", "that"],
    &["before", "it"],
    &["before", "then"],
    &["beforehand"],
    &["prior", "to", "that"],
    &["before", "you", "do", "that"],
    &["before", "you", "get", "there"],
    &["before", "you", "go", "there"],
    &["before", "going", "there"],
    &["but", "first"],
    &["first", "though"],
];

/// Words that put the visit said a few words after them after another: "terrazino. after
/// that, l'imperator", "go to the bank and afterwards fly over to the park".
const LATER_AFTER: [&[&str]; 5] = [
    &["after", "that"],
    &["after", "this"],
    &["afterwards"],
    &["afterward"],
    &["then"],
];

/// How many words (a verb of visiting: "stop at", "take off for") may stand between an
/// `EARLIER_AFTER` or `LATER_AFTER` phrase and the place.
const EARLIER_GAP: usize = 4;

/// The order a place's words around it give it (`SAID_LATER`, `SAID_EARLIER`,
/// `EARLIER_AFTER`, `LATER_AFTER` before it, with an article before the place and no
/// punctuation inside; `FIRST_SAID_AFTER`, `LAST_SAID_AFTER` right after it). "after you get
/// there go to x" and "go to park palace. after, la costa properties" say no place's turn. A
/// `LATER_AFTER` phrase only puts a place after another of `others` (the command's other
/// places) said before the phrase: "turn left then reach x" says no turn.
fn order_said(
    tokens: &[String],
    breaks: &[Break],
    (start, end): (usize, usize),
    others: &[(usize, usize)],
) -> Order {
    let mut at = start;
    if at > 0 && ARTICLES.contains(&tokens[at - 1].as_str()) && joined(breaks, at) {
        at -= 1;
    }
    let said = |phrase: &[&str]| phrase_ends_at(tokens, breaks, at, phrase);
    // "end up at a and after the b": a bare "after" after "and" is "and afterwards".
    let afterwards = |phrase: &[&str]| {
        phrase == ["after"] && at >= 2 && ["and", "then"].contains(&tokens[at - 2].as_str())
    };
    // "on the way fly out to a" but not "on the way to b": a "to" only ends a longer verb.
    let said_before = |phrases: &[&[&str]], place_before: bool| {
        (0..=EARLIER_GAP.min(at)).any(|gap| {
            let verb = &tokens[at - gap..at];
            let lone_to = verb.len() == 1 && verb[0] == "to";
            // "on the way back stop at b" is after.
            let back = verb
                .first()
                .is_some_and(|w| ["back", "home"].contains(&w.as_str()));
            !lone_to
                && !back
                && !verb[..gap.saturating_sub(1)].iter().any(|w| w == "to")
                && (at - gap + 1..=at).all(|i| joined(breaks, i))
                && phrases.iter().any(|phrase| {
                    (phrase_ends_at(tokens, breaks, at - gap, phrase)
                        || phrase_then_comma(tokens, breaks, at - gap, phrase))
                        && (!place_before
                            || others.iter().any(|&(_, e)| e + phrase.len() <= at - gap))
                })
        })
    };
    let earlier_after = said_before(&EARLIER_AFTER, false);
    let after = |phrase: &[&str]| phrase_starts_at(tokens, breaks, end, phrase);
    if SAID_LATER.iter().any(|p| said(p)) || LAST_SAID_AFTER.iter().any(|p| after(p)) {
        Order::NotFirst
    } else if SAID_EARLIER.iter().any(|p| said(p) && !afterwards(p))
        || earlier_after
        || FIRST_SAID_AFTER.iter().any(|p| after(p))
    {
        Order::NotLast
    } else if said_before(&LATER_AFTER, true) {
        Order::NotFirst
    } else {
        Order::Free
    }
}

/// Whether `phrase` is said right before word `end`, with no punctuation inside it or between
/// it and that word.
fn phrase_ends_at(tokens: &[String], breaks: &[Break], end: usize, phrase: &[&str]) -> bool {
    end >= phrase.len()
        && (end - phrase.len() + 1..=end).all(|i| joined(breaks, i))
        && tokens[end - phrase.len()..end]
            .iter()
            .zip(phrase)
            .all(|(t, p)| t == p)
}

/// Whether `phrase` is said right before word `end` with a comma between them and none
/// inside it ("before that, stop at the bank").
fn phrase_then_comma(tokens: &[String], breaks: &[Break], end: usize, phrase: &[&str]) -> bool {
    end >= phrase.len()
        && breaks.get(end) == Some(&Break::Comma)
        && uncut(breaks, (end - phrase.len(), end))
        && tokens[end - phrase.len()..end]
            .iter()
            .zip(phrase)
            .all(|(t, p)| t == p)
}

/// Whether `phrase` is said from word `start` on, with no punctuation inside it or between
/// the word before and it.
fn phrase_starts_at(tokens: &[String], breaks: &[Break], start: usize, phrase: &[&str]) -> bool {
    start + phrase.len() <= tokens.len()
        && (start..start + phrase.len()).all(|i| joined(breaks, i))
        && tokens[start..start + phrase.len()]
            .iter()
            .zip(phrase)
            .all(|(t, p)| t == p)
}

/// `assign_roles` with each expression's `Order` weighed: a visit that breaks it costs
/// `ORDER_COST`.
pub fn assign_roles_with(log_probs: &[Vec<f32>], orders: &[Order]) -> Option<(Vec<Role>, f32)> {
    let n = log_probs.len();
    if n == 0 || n > MAX_EXPRESSIONS {
        return None;
    }
    let mut best: Option<(Vec<Role>, f32)> = None;
    let mut roles = vec![Role::First; n];
    for code in 0..Role::ALL.len().pow(n as u32) {
        let mut c = code;
        for r in roles.iter_mut() {
            *r = Role::ALL[c % Role::ALL.len()];
            c /= Role::ALL.len();
        }
        let mut ranks: Vec<usize> = roles.iter().filter_map(|r| r.rank()).collect();
        ranks.sort();
        if ranks.is_empty() || ranks.iter().enumerate().any(|(i, &r)| i != r) {
            continue;
        }
        let last = ranks.last().copied();
        let broken = roles
            .iter()
            .zip(orders)
            .filter(|(r, o)| match (r.rank(), o) {
                (Some(k), Order::NotFirst) => k == 0,
                (Some(k), Order::NotLast) => Some(k) == last,
                _ => false,
            })
            .count();
        let score: f32 = roles
            .iter()
            .zip(log_probs)
            .map(|(r, lp)| lp[r.index()])
            .sum::<f32>()
            - ORDER_COST * broken as f32;
        if best.as_ref().is_none_or(|b| score > b.1) {
            best = Some((roles.clone(), score));
        }
    }
    best
}

/// One way to read a command: its expressions and formula, and how likely the heads find it.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    pub lifted: LiftedTranslation,
    /// Token span of each expression (the first mention).
    pub spans: Vec<(usize, usize)>,
    /// log P(tags) + log P(roles).
    pub log_prob: f32,
}

/// A command read once by the encoder; readings of any spans come from it cheaply.
pub struct Analysis {
    pub tokens: Vec<String>,
    /// The punctuation before each token (`Words::breaks`; empty when none is known).
    pub breaks: Vec<Break>,
    pub states: WordStates,
    pub tag_log_probs: Vec<Vec<f32>>,
}

pub struct MinilmTranslator {
    pub heads: Heads,
    encoder: SentenceEncoder,
}

impl MinilmTranslator {
    /// Heads from `dir`, the encoder from its cache (`embed::minilm_dir`).
    pub fn load(dir: &Path) -> Result<Self, LtlModelError> {
        let heads = Heads::load(dir)?;
        let encoder = SentenceEncoder::load(&minilm_dir()).map_err(encoder_error)?;
        Ok(Self { heads, encoder })
    }

    pub fn analyse(&self, words: &Words) -> Result<Analysis, LtlModelError> {
        let tokens = &words.tokens;
        let states = self
            .encoder
            .word_states(std::slice::from_ref(words))
            .map_err(encoder_error)?
            .remove(0);
        let tag_log_probs = self.heads.tag_log_probs(&states)?;
        Ok(Analysis {
            tokens: tokens.to_vec(),
            breaks: words.breaks.clone(),
            states,
            tag_log_probs,
        })
    }

    /// The reading of `spans`: equal expressions share one atom, roles chosen jointly.
    pub fn read(&self, a: &Analysis, spans: &[(usize, usize)]) -> Result<Reading, LtlModelError> {
        if spans.is_empty() {
            return Err(LtlModelError::NoExpression);
        }
        let mut expressions: Vec<String> = Vec::new();
        let mut firsts = Vec::new();
        for &(s, e) in spans {
            let text = a.tokens[s..e].join(" ");
            if !expressions.contains(&text) {
                expressions.push(text);
                firsts.push((s, e));
            }
        }
        if expressions.len() > MAX_EXPRESSIONS {
            return Err(LtlModelError::TooManyExpressions(MAX_EXPRESSIONS));
        }
        let mut role_lp = self.heads.role_log_probs(&a.tokens, &a.states, &firsts)?;
        if firsts.len() > 1 {
            for (lp, &(s, _)) in role_lp.iter_mut().zip(&firsts) {
                if goes_around(&a.tokens[..s]) {
                    for visit in [Role::First, Role::Second, Role::Third] {
                        lp[visit.index()] -= AROUND_VISIT_COST;
                    }
                }
            }
        }
        // "before x" and "after x" say x's turn outright, when another place is visited.
        let orders: Vec<Order> = if firsts.len() > 1 {
            firsts
                .iter()
                .map(|&span| {
                    let others: Vec<(usize, usize)> =
                        firsts.iter().copied().filter(|&o| o != span).collect();
                    order_said(&a.tokens, &a.breaks, span, &others)
                })
                .collect()
        } else {
            vec![Order::Free; firsts.len()]
        };
        let (roles, role_score) = assign_roles_with(&role_lp, &orders)
            .ok_or(LtlModelError::NoTemplate(expressions.len()))?;
        let slots: Vec<(String, Role)> = roles
            .iter()
            .enumerate()
            .map(|(i, &r)| (crate::outdoor::language::lifted::SLOTS[i].to_string(), r))
            .collect();
        let formula = formula_of(&slots).ok_or(LtlModelError::NoTemplate(expressions.len()))?;
        Ok(Reading {
            lifted: LiftedTranslation {
                expressions,
                formula,
            },
            spans: firsts,
            log_prob: path_log_prob(&a.tag_log_probs, spans) + role_score,
        })
    }

    /// The best reading, then readings of its spans' variants (`span_variants`), best first.
    /// The punctuation (`words.breaks`) keeps every span inside one stretch of words
    /// between cuts; where none is known, it constrains nothing.
    pub fn readings(&self, words: &Words) -> Result<Vec<Reading>, LtlModelError> {
        let (tokens, breaks) = (&words.tokens, &words.breaks);
        let mut a = self.analyse(words)?;
        let mut best = without_connectives(tokens, &viterbi(&a.tag_log_probs, breaks).0);
        // The map's names the head left out ("land on college green, keep clear of quiet
        // green": the head read one place): readings with them are weighed too, each such
        // name costing `UNREAD_NAME_COST` nats whatever the head said of its words, so that
        // only the resolver and the roles decide whether it is a place of the task.
        let unread: Vec<(usize, usize)> = name_spans(&words.names)
            .into_iter()
            .filter(|&(s, e)| best.iter().all(|&(bs, be)| e <= bs || be <= s))
            .collect();
        if !unread.is_empty() && best.len() + unread.len() <= MAX_EXPRESSIONS {
            for &(s, e) in &unread {
                for (i, lp) in a.tag_log_probs[s..e].iter_mut().enumerate() {
                    let (tag, cost) = if i == 0 {
                        (B, UNREAD_NAME_COST)
                    } else {
                        (I, 0.0)
                    };
                    lp[tag] = lp[tag].max(lp[O] - cost);
                }
            }
            best.extend(&unread);
            best.sort_unstable();
        }
        let mut variants = span_variants(tokens, breaks, &best);
        // An unread name is a name as the map writes it: its reading is weighed whole or not
        // at all, never widened or trimmed (each new span's text costs an embedding).
        variants.retain(|v| {
            v.iter().all(|&(s, e)| {
                unread.contains(&(s, e)) || unread.iter().all(|&(us, ue)| e <= us || ue <= s)
            })
        });
        let mut out = Vec::new();
        for v in variants {
            match self.read(&a, &v) {
                Ok(r) => out.push(r),
                Err(e) if out.is_empty() && v == best => return Err(e),
                Err(_) => {}
            }
        }
        out.sort_by(|x, y| y.log_prob.total_cmp(&x.log_prob));
        out.dedup_by(|x, y| x.spans == y.spans && x.lifted == y.lifted);
        Ok(out)
    }

    pub fn translate(&self, tokens: &[String]) -> Result<LiftedTranslation, LtlModelError> {
        let a = self.analyse(&Words::bare(tokens))?;
        let (best, _) = viterbi(&a.tag_log_probs, &[]);
        Ok(self.read(&a, &best)?.lifted)
    }

    /// The encoder the translator runs, for precomputing training features.
    pub fn encoder(&self) -> &SentenceEncoder {
        &self.encoder
    }
}

/// What reading a place said right after "around" as a visit costs, in nats of the role
/// head, when the command names another place: "go around x to get to y", "swing around x
/// to reach y" and "make a loop around x before heading to y" keep away from x, and the role
/// head, which weighs the words near each place, reads the order of the words instead.
const AROUND_VISIT_COST: f32 = 5.0;

/// Whether `before` (the words before a place) ends in "around", with an article after it
/// ("go around the ratty"); "around the corner from" and "turn around at" end otherwise.
fn goes_around(before: &[String]) -> bool {
    let before = match before.split_last() {
        Some((last, rest)) if ARTICLES.contains(&last.as_str()) => rest,
        _ => before,
    };
    before.last().is_some_and(|w| w == "around")
}

/// What a name of the map that the span head did not read costs a reading that reads it, in
/// nats of the tag path: the head's own doubt is not counted, since it has never met most of
/// a new city's names. Chosen on the tuning sets (`eval landmarks` over `assets/blindset-v3`
/// to `-v5` and `assets/devset-crowd`).
const UNREAD_NAME_COST: f32 = 2.0;

/// Connectives that end no name: a span the head let run into one ("180 george then 333
/// brook", "pretty you pls") reads as the place it names once they are cut off.
const TRAILING_CONNECTIVES: [&str; 12] = [
    "then",
    "and",
    "but",
    "or",
    "pls",
    "plz",
    "please",
    "first",
    "next",
    "after",
    "before",
    "afterwards",
];

/// Connectives that begin no name ("and then quiet green").
const LEADING_CONNECTIVES: [&str; 7] = ["then", "and", "but", "or", "pls", "plz", "please"];

/// `spans` with `LEADING_CONNECTIVES` cut from their starts and `TRAILING_CONNECTIVES` from
/// their ends; a span that held nothing else is dropped.
fn without_connectives(tokens: &[String], spans: &[(usize, usize)]) -> Vec<(usize, usize)> {
    spans
        .iter()
        .filter_map(|&span| trimmed_of_connectives(tokens, span))
        .collect()
}

/// `span` with its connectives cut off (`without_connectives`); `None` when nothing is left.
fn trimmed_of_connectives(
    tokens: &[String],
    (mut s, mut e): (usize, usize),
) -> Option<(usize, usize)> {
    while s < e && LEADING_CONNECTIVES.contains(&tokens[s].as_str()) {
        s += 1;
    }
    while s < e && TRAILING_CONNECTIVES.contains(&tokens[e - 1].as_str()) {
        e -= 1;
    }
    (s < e).then_some((s, e))
}

/// The spans the gazetteer marked, in order.
fn name_spans(marks: &[NameMark]) -> Vec<(usize, usize)> {
    let tags: Vec<usize> = marks
        .iter()
        .map(|m| match m {
            NameMark::Begin => B,
            NameMark::Inside => I,
            NameMark::Outside => O,
        })
        .collect();
    spans_of(&tags)
}

/// The best spans, then their variants: each span trimmed by a word, widened by one to
/// `WIDEST_RIGHT` words after it and one to `WIDEST_LEFT` before it (never over another
/// span), two neighbours joined over the word between them, and any of them left out; none
/// reaches over a punctuation cut (`breaks`).
pub fn span_variants(
    tokens: &[String],
    breaks: &[Break],
    best: &[(usize, usize)],
) -> Vec<Vec<(usize, usize)>> {
    let mut variants = vec![best.to_vec()];
    let n = tokens.len();
    for k in 0..best.len() {
        let (s, e) = best[k];
        let lo = if k == 0 { 0 } else { best[k - 1].1 };
        let hi = if k + 1 == best.len() {
            n
        } else {
            best[k + 1].0
        };
        let mut with = |span: (usize, usize)| {
            let mut v = best.to_vec();
            v[k] = span;
            variants.push(v);
        };
        if e - s >= 2 {
            with((s + 1, e));
            with((s, e - 1));
        }
        if s > lo {
            with((s - 1, e));
        }
        if e < hi {
            with((s, e + 1));
        }
        // A name the head cut short ("rua" of "rua da bataria da vitória", "escola" of
        // "escola primária de são miguel") ties several landmarks; the grounder takes a
        // reading that only widens a tied span when it tells them apart, so the wider
        // spans must be among the readings.
        for w in 2..=WIDEST_RIGHT.min(hi - e) {
            with((s, e + w));
        }
        for w in 2..=WIDEST_LEFT.min(s - lo) {
            with((s - w, e));
        }
        if k + 1 < best.len() && best[k + 1].0 - e <= 1 {
            let mut v = best.to_vec();
            v[k] = (s, best[k + 1].1);
            v.remove(k + 1);
            variants.push(v);
        }
    }
    // Every non-empty subset of the spans (one left out, two, ...): a command may hold
    // several words that are no place ("pick up new cleats at city sports, then pembroke
    // field for a pickup game"), and only the resolver can tell which. Subsets reuse the
    // spans' texts, so they cost role-head passes, no new embeddings.
    if (2..=MAX_EXPRESSIONS).contains(&best.len()) {
        for mask in 1..(1u32 << best.len()) - 1 {
            let v: Vec<(usize, usize)> = best
                .iter()
                .enumerate()
                .filter(|(i, _)| mask & (1 << i) != 0)
                .map(|(_, s)| *s)
                .collect();
            variants.push(v);
        }
    }
    variants.retain(|v| {
        v.iter()
            .all(|&span| uncut(breaks, span) && trimmed_of_connectives(tokens, span) == Some(span))
    });
    variants
}

fn encoder_error(e: EmbedError) -> LtlModelError {
    LtlModelError::Meta(format!("the MiniLM encoder: {e}"))
}

/// One training sentence: words and each expression's span and role.
#[derive(Debug, Clone)]
pub struct TrainingExample {
    pub tokens: Vec<String>,
    /// The punctuation cuts (`text::tokenize_with_breaks`); empty where none are known.
    pub breaks: Vec<Break>,
    /// The gazetteer's marks over the example's own map; empty where none are known.
    pub names: Vec<NameMark>,
    pub spans: Vec<(usize, usize, Role)>,
}

impl TrainingExample {
    fn tags(&self) -> Vec<usize> {
        let mut tags = vec![O; self.tokens.len()];
        for &(s, e, _) in &self.spans {
            tags[s] = B;
            tags[s + 1..e].iter_mut().for_each(|t| *t = I);
        }
        tags
    }

    /// The distinct expressions' spans and roles, as `read` sees them.
    fn distinct(&self) -> (Vec<(usize, usize)>, Vec<Role>) {
        let mut texts: Vec<String> = Vec::new();
        let mut spans = Vec::new();
        let mut roles = Vec::new();
        for &(s, e, r) in &self.spans {
            let text = self.tokens[s..e].join(" ");
            if !texts.contains(&text) {
                texts.push(text);
                spans.push((s, e));
                roles.push(r);
            }
        }
        (spans, roles)
    }
}

/// Training settings; the defaults are what the shipped heads were trained with.
#[derive(Debug, Clone)]
pub struct MinilmTraining {
    pub hidden: usize,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
    /// Pairs of heads trained, each from its own seed, and averaged.
    pub members: usize,
}

impl Default for MinilmTraining {
    fn default() -> Self {
        Self {
            hidden: 192,
            epochs: 4,
            batch: 128,
            learning_rate: 1e-3,
            seed: 17,
            // Six, not three: on the hand-written tuning sets six heads averaged (three of
            // one training and three of another) read 11 to 13 more commands of 1,624 right than
            // either three alone.
            members: 6,
        }
    }
}

/// Trains both heads on precomputed word states (`states[i]` for `examples[i]`); `report`
/// hears (step, loss) now and then.
pub fn train(
    examples: &[TrainingExample],
    states: &[WordStates],
    settings: &MinilmTraining,
    trained_on: String,
    mut report: impl FnMut(usize, f32),
) -> Result<(Heads, VarMap), LtlModelError> {
    let device = Device::Cpu;
    let varmap = VarMap::new();
    let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
    let meta = MinilmMeta {
        hidden: settings.hidden,
        seed: settings.seed,
        epochs: settings.epochs,
        members: settings.members,
        trained_on,
    };
    let heads = Heads::build(meta, vb, device.clone())?;
    seeded_init(&varmap, settings.seed)?;
    let words: Vec<(usize, usize, usize)> = examples
        .iter()
        .enumerate()
        .flat_map(|(i, ex)| {
            ex.tags()
                .into_iter()
                .enumerate()
                .map(move |(w, t)| (i, w, t))
        })
        .collect();
    let spans: Vec<(usize, usize, Role)> = examples
        .iter()
        .enumerate()
        .flat_map(|(i, ex)| {
            let (_, roles) = ex.distinct();
            roles.into_iter().enumerate().map(move |(k, r)| (i, k, r))
        })
        .collect();
    let distinct: Vec<Vec<(usize, usize)>> = examples.iter().map(|e| e.distinct().0).collect();
    let steps = settings.epochs * words.len().div_ceil(settings.batch);
    let span_batch = (settings.batch * spans.len() / words.len().max(1)).max(8);
    // Each member in turn, on batches of its own order; the optimiser only moves the
    // variables the member's loss reaches.
    for (m, member) in heads.members.iter().enumerate() {
        let seed = settings.seed.wrapping_add(1000 * m as u64);
        let mut opt = optimizer(&varmap, settings.learning_rate)?;
        let mut word_batches = Batches::new(words.len(), seed);
        let mut span_batches = Batches::new(spans.len(), seed ^ 1);
        for step in 0..steps {
            let picked = word_batches.next(settings.batch);
            let rows: Vec<f32> = picked
                .iter()
                .flat_map(|&j| tag_features(&states[words[j].0], words[j].1))
                .collect();
            let targets: Vec<u32> = picked.iter().map(|&j| words[j].2 as u32).collect();
            let x = Tensor::from_vec(rows, (picked.len(), TAG_INPUT), &device)?;
            let y = Tensor::from_vec(targets, picked.len(), &device)?;
            let tag_loss = candle_nn::loss::cross_entropy(&member.tag.forward(&x)?, &y)?;
            let picked = span_batches.next(span_batch);
            let rows: Vec<f32> = picked
                .iter()
                .flat_map(|&j| {
                    let i = spans[j].0;
                    role_features(&examples[i].tokens, &states[i], &distinct[i], spans[j].1)
                })
                .collect();
            let targets: Vec<u32> = picked.iter().map(|&j| spans[j].2.index() as u32).collect();
            let x = Tensor::from_vec(rows, (picked.len(), ROLE_INPUT), &device)?;
            let y = Tensor::from_vec(targets, picked.len(), &device)?;
            let role_loss = candle_nn::loss::cross_entropy(&member.role.forward(&x)?, &y)?;
            let loss = (tag_loss + role_loss)?;
            opt.backward_step(&loss)?;
            if step % 500 == 0 || step + 1 == steps {
                report(m * steps + step, loss.to_scalar::<f32>()?);
            }
        }
    }
    Ok((heads, varmap))
}

/// Writes `model.safetensors` and `meta.json` to `dir`.
pub fn save(heads: &Heads, varmap: &VarMap, dir: &Path) -> Result<(), LtlModelError> {
    save_model(varmap, &heads.meta, dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frozen_heads_give_what_the_trained_layers_give() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/models/ltl-minilm");
        let frozen = Heads::load(&dir).expect("the shipped heads");
        let mut layers = Heads::load(&dir).expect("the shipped heads");
        layers.frozen = None;
        for (head, width) in [(Head::Tag, TAG_INPUT), (Head::Role, ROLE_INPUT)] {
            for rows in [1usize, 5, 9] {
                // Features of the size and spread MiniLM gives (about ±0.3).
                let x: Vec<f32> = (0..rows * width)
                    .map(|i| ((i * 7919 % 1000) as f32 / 1000.0 - 0.5) * 0.6)
                    .collect();
                let a = frozen.log_probs(head, x.clone(), width).unwrap();
                let b = layers.log_probs(head, x, width).unwrap();
                assert_eq!((a.len(), a[0].len()), (b.len(), b[0].len()));
                let worst = a
                    .iter()
                    .flatten()
                    .zip(b.iter().flatten())
                    .map(|(p, q)| (p - q).abs())
                    .fold(0f32, f32::max);
                assert!(
                    worst < 1e-4,
                    "{rows} rows: log-probabilities differ by {worst}"
                );
            }
        }
    }

    fn lp(rows: &[[f32; 3]]) -> Vec<Vec<f32>> {
        rows.iter()
            .map(|r| r.iter().map(|p| p.ln()).collect())
            .collect()
    }

    #[test]
    fn viterbi_never_starts_a_span_with_i() {
        // "go tai pan bakery": the tagger likes I for "pan" after an O-ish "tai".
        let (spans, _) = viterbi(
            &lp(&[
                [0.9, 0.05, 0.05],
                [0.5, 0.1, 0.4],
                [0.2, 0.1, 0.7],
                [0.2, 0.1, 0.7],
            ]),
            &[],
        );
        assert_eq!(spans, vec![(1, 4)]);
    }

    #[test]
    fn the_gazetteers_names_are_read_as_spans() {
        use NameMark::{Begin as B, Inside as I, Outside as O};
        assert_eq!(name_spans(&[O, O, B, I, I, O, B]), vec![(2, 5), (6, 7)]);
        assert!(name_spans(&[O, O]).is_empty());
    }

    #[test]
    fn connectives_are_cut_from_the_edges_of_spans() {
        let tokens: Vec<String> = "180 george then 333 brook and then pls"
            .split(' ')
            .map(String::from)
            .collect();
        assert_eq!(
            without_connectives(&tokens, &[(0, 3), (3, 5), (5, 8)]),
            [(0, 2), (3, 5)]
        );
    }

    #[test]
    fn no_span_reaches_over_punctuation() {
        // "ruth's chris -> aquarium": the head runs the names together.
        let (tokens, breaks) = crate::text::tokenize_with_breaks("ruth's chris -> aquarium");
        let probs = lp(&[[0.1, 0.8, 0.1], [0.1, 0.1, 0.8], [0.1, 0.2, 0.7]]);
        assert_eq!(viterbi(&probs, &[]).0, vec![(0, 3)]);
        let (best, _) = viterbi(&probs, &breaks);
        assert_eq!(best, vec![(0, 2), (2, 3)]);
        let variants = span_variants(&tokens, &breaks, &best);
        assert!(variants.iter().flatten().all(|&span| uncut(&breaks, span)));
        assert!(!variants.contains(&vec![(0, 3)]));
    }

    #[test]
    fn a_span_cut_short_has_wider_variants_that_stop_short_of_other_spans() {
        let tokens = crate::text::tokenize("go to rua da bataria da vitória and avoid the arcos");
        assert_eq!(tokens[10], "arcos");
        let best = [(2, 3), (10, 11)];
        let variants = span_variants(&tokens, &[], &best);
        // The whole name, four words past the cut, and no further.
        assert!(variants.contains(&vec![(2, 7), (10, 11)]));
        assert!(variants.iter().all(|v| v[0] != (2, 8)));
        // Two words before a span, and its neighbour left as it was.
        assert!(variants.contains(&vec![(2, 3), (8, 11)]));
        for v in &variants {
            for w in v.windows(2) {
                assert!(w[0].1 <= w[1].0, "{v:?} overlaps");
            }
        }
    }

    #[test]
    fn roles_are_one_order_with_a_visit() {
        let l = |p: [f32; 4]| p.iter().map(|x| x.ln()).collect::<Vec<f32>>();
        // Both look like first visits: one must become the second.
        let (roles, _) =
            assign_roles(&[l([0.6, 0.3, 0.05, 0.05]), l([0.5, 0.4, 0.05, 0.05])]).unwrap();
        assert_eq!(roles, vec![Role::First, Role::Second]);
        // Both look like avoidances: the likelier visit is visited.
        let (roles, _) =
            assign_roles(&[l([0.3, 0.05, 0.05, 0.6]), l([0.1, 0.05, 0.05, 0.8])]).unwrap();
        assert_eq!(roles, vec![Role::First, Role::Avoid]);
    }

    #[test]
    fn before_and_after_a_place_say_its_turn() {
        let l = |p: [f32; 4]| p.iter().map(|x| x.ln()).collect::<Vec<f32>>();
        let words = |t: &str| Words::of(t, None);
        // "before harkness house go to diman house": the head reads the words' order.
        let w = words("before harkness house go to diman house");
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (1, 3), &[]),
            Order::NotFirst
        );
        let heads_order = [l([0.6, 0.3, 0.05, 0.05]), l([0.4, 0.5, 0.05, 0.05])];
        let orders = [Order::NotFirst, Order::Free];
        let (roles, _) = assign_roles_with(&heads_order, &orders).unwrap();
        assert_eq!(roles, vec![Role::Second, Role::First]);
        let w = words("go to the cafe after the museum");
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (6, 7), &[]),
            Order::NotLast
        );
        let (roles, _) = assign_roles_with(&heads_order, &[Order::Free, Order::NotLast]).unwrap();
        assert_eq!(roles, vec![Role::Second, Role::First]);
        let w = words("stop at the 7-eleven on your way to subway");
        let subway = w.tokens.iter().position(|t| t == "subway").unwrap();
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (subway, subway + 1), &[]),
            Order::NotFirst
        );
        let w = words("after you check out the urban environmental lab, go to the john hay");
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (5, 8), &[]),
            Order::NotLast
        );
        for text in [
            "go to the castle and on the way stop at the bank",
            "fly towards the castle and on the way fly out to the bank",
            "go to the castle but before that check out the bank",
            "go to the castle , but first stop at the bank",
        ] {
            let w = words(text);
            let bank = w.tokens.iter().position(|t| t == "bank").unwrap();
            assert_eq!(
                order_said(&w.tokens, &w.breaks, (bank, bank + 1), &[]),
                Order::NotLast,
                "{text}"
            );
        }
        // Words after a place, and the first or last stop named before it.
        for (text, place, want) in [
            (
                "take this bag to the nightclub and visit the marques beforehand",
                "marques",
                Order::NotLast,
            ),
            (
                "millennium is the first stop , then go visit viela",
                "millennium",
                Order::NotLast,
            ),
            (
                "quiet green first , ri hall second",
                "ri hall",
                Order::NotFirst,
            ),
            (
                "the last stop is faunce house . before it , go to the museum",
                "faunce house",
                Order::NotFirst,
            ),
            (
                "the last stop is faunce house . before it , go to the museum",
                "museum",
                Order::NotLast,
            ),
            (
                "go to the castle . before that , check out the bank",
                "bank",
                Order::NotLast,
            ),
            (
                "leave from the fernol and go to correio azul",
                "fernol",
                Order::NotLast,
            ),
            (
                "start at boucheron and end at tiffany",
                "tiffany",
                Order::NotFirst,
            ),
        ] {
            let w = words(text);
            let first = place.split(' ').next().unwrap();
            let at = w.tokens.iter().position(|t| t == first).unwrap();
            let span = (at, at + place.split(' ').count());
            assert_eq!(
                order_said(&w.tokens, &w.breaks, span, &[]),
                want,
                "{text}: {place}"
            );
        }
        // "after that" and "then" put the place after them after one said before them.
        let w = words("terrazino . after that , l'imperator on rue des iris");
        let at = w.tokens.iter().position(|t| t == "limperator").unwrap();
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (at, at + 1), &[(0, 1)]),
            Order::NotFirst
        );
        let w = words("turn left then reach the subestacao");
        assert_eq!(order_said(&w.tokens, &w.breaks, (5, 6), &[]), Order::Free);
        // "on the way to" names the later place, not the earlier.
        let w = words("stop at the bank on the way to la costa");
        assert_eq!(
            order_said(&w.tokens, &w.breaks, (8, 10), &[]),
            Order::NotFirst
        );
        // Punctuation, "that" or other words between: no place's turn is said.
        for (text, start) in [
            ("go to park palace . after , la costa properties", 5),
            ("go to park palace after you get there go to la costa", 10),
            ("go to park palace and after that la costa", 7),
            ("go to park palace first and then la costa", 7),
            ("end up at the bar and after the gnr post", 8),
            ("park palace , and on the way back stop at la costa", 9),
        ] {
            let w = words(text);
            assert_eq!(
                order_said(&w.tokens, &w.breaks, (start, w.tokens.len()), &[]),
                Order::Free,
                "{text}"
            );
        }
    }

    #[test]
    fn a_place_said_after_around_is_gone_around() {
        let t = |s: &str| crate::text::tokenize(s);
        assert!(goes_around(&t("swing around")));
        assert!(goes_around(&t("go around the")));
        assert!(!goes_around(&t("turn around at")));
        assert!(!goes_around(&t("around the corner from")));
    }
}
