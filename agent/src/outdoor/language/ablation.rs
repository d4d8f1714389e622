//! The ablation of the hand-written rule families (`rules`): one evaluation with every family
//! on, then one with each family off in turn, over the same rows, maps and models. A family's
//! gain is what the full system scores above the system without it; a family that gains
//! nothing on a fresh set is a candidate to cut (`docs/ablation.md`).

use crate::outdoor::language::eval::{evaluate, EvalData, MapCache, Report};
use crate::outdoor::language::resolve::ResolverKind;
use crate::outdoor::language::rules::{self, Family};
use crate::outdoor::language::translate::Translator;

/// One line of the ablation: the family turned off (`None`: the full system) and its report.
#[derive(Debug, Clone)]
pub struct AblationRow {
    pub off: Option<Family>,
    pub report: Report,
}

impl AblationRow {
    /// Rows the full system gets right that this system does not (negative: it does better
    /// without the family).
    pub fn gain_over(&self, full: &Report) -> i64 {
        full.correct() as i64 - self.report.correct() as i64
    }
}

/// The full system, then each of `families` off alone. The switches are left as they were
/// found (every family on) when it returns.
pub fn ablate(
    data: &EvalData,
    translator: &Translator,
    resolver: ResolverKind,
    maps: &mut MapCache,
    families: &[Family],
) -> Vec<AblationRow> {
    let mut rows = Vec::with_capacity(families.len() + 1);
    for off in std::iter::once(None).chain(families.iter().copied().map(Some)) {
        rules::set_off(off.as_slice());
        let report = evaluate(data, translator, resolver, maps, |_, _, _| {});
        rows.push(AblationRow { off, report });
    }
    rules::set_off(&[]);
    rows
}

/// The table `eval landmarks --ablation` prints: each family's gain in rows and in accuracy,
/// and the system's accuracy without it.
pub fn ablation_table(rows: &[AblationRow]) -> String {
    let Some(full) = rows.iter().find(|r| r.off.is_none()) else {
        return String::new();
    };
    let n = full.report.n.max(1) as f64;
    let mut out = format!(
        "| family off | correct | accuracy | gain of the family |\n|---|---|---|---|\n| none (full system) | {} / {} | {:.4} | |\n",
        full.report.correct(),
        full.report.n,
        full.report.accuracy()
    );
    for r in rows.iter().filter(|r| r.off.is_some()) {
        let gain = r.gain_over(&full.report);
        out += &format!(
            "| {} | {} / {} | {:.4} | {gain:+} rows ({:+.4}) |\n",
            r.off.map_or("", Family::label),
            r.report.correct(),
            r.report.n,
            r.report.accuracy(),
            gain as f64 / n
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outdoor::language::eval::Outcome;

    fn report(correct: usize, n: usize) -> Report {
        let mut r = Report {
            n,
            ..Report::default()
        };
        r.outcomes.insert(Outcome::Correct, correct);
        r.outcomes.insert(Outcome::WrongLandmark, n - correct);
        r
    }

    #[test]
    fn the_table_gives_each_familys_gain_against_the_full_system() {
        let rows = [
            AblationRow {
                off: None,
                report: report(8, 10),
            },
            AblationRow {
                off: Some(Family::Turns),
                report: report(6, 10),
            },
            AblationRow {
                off: Some(Family::Order),
                report: report(9, 10),
            },
        ];
        assert_eq!(rows[1].gain_over(&rows[0].report), 2);
        assert_eq!(rows[2].gain_over(&rows[0].report), -1);
        let table = ablation_table(&rows);
        assert!(
            table.contains("| none (full system) | 8 / 10 | 0.8000 |"),
            "{table}"
        );
        assert!(
            table.contains("| turns | 6 / 10 | 0.6000 | +2 rows (+0.2000) |"),
            "{table}"
        );
        assert!(
            table.contains("| order | 9 / 10 | 0.9000 | -1 rows (-0.1000) |"),
            "{table}"
        );
    }
}
