//! `tilelight bench-compare OLD.json NEW.json` (and `bench --baseline OLD.json`): how two
//! runs differ, per scene, backend and pass, with a confidence interval and a verdict.
//!
//! - The **change** is the ratio of the medians, new ÷ old (above 1: slower).
//! - Its **interval** is a percentile bootstrap: [`RESAMPLES`] times, each run's frames
//!   are resampled with replacement (as many as it has), and the ratio of the two
//!   resamples' medians is taken; the interval runs from the 2.5th to the 97.5th
//!   nearest-rank percentile of those ratios: a [`CONFIDENCE`] (95 %) interval. The
//!   resampling draws from a fixed-seed generator ([`SEED`]), restarted for every
//!   comparison, so the same files always give the same intervals.
//! - The **verdict**: `slower` when the whole interval lies above 1 and the ratio is at
//!   least 1 + [`MIN_EFFECT`] (2 %); `faster` when it lies below 1 and the ratio is at
//!   most 1 − 2 %; otherwise `no significant change` (the interval contains 1, or the
//!   change is under 2 %).
//! - Without per-frame times in either file (reports written before they were kept, such
//!   as `docs/bench/lavapipe-2026-12-13.json`), the medians are compared with no
//!   interval and the verdict is `not tested`, saying so.
//! - `--fail-if-slower PCT` fails when a comparison is `slower` with the interval's
//!   lower end above 1 + PCT/100: significantly slower by more than PCT percent.
//!
//! A (scene, backend) pair or a pass found in one file only is listed as such, and a pair
//! without a measurement in one of them (an error, a skip) is listed with the reason.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::result::BenchResult;
use super::stats::{median, percentile_sorted};
use super::suite::Lcg;
use super::BenchReport;
use crate::error::{Error, Result};

/// Bootstrap resamples per comparison.
pub const RESAMPLES: usize = 2_000;
/// The interval's confidence level.
pub const CONFIDENCE: f64 = 0.95;
/// The smallest change that counts, as a fraction of the old median.
pub const MIN_EFFECT: f64 = 0.02;
/// The bootstrap's seed.
pub const SEED: u64 = 20_261_217;

/// What a comparison found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Faster,
    Slower,
    NoSignificantChange,
    /// No per-frame times in one of the files: the medians' ratio alone.
    NotTested,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Faster => "faster",
            Verdict::Slower => "slower",
            Verdict::NoSignificantChange => "no significant change",
            Verdict::NotTested => "not tested",
        }
    }
}

/// One scene, backend and pass (`frame` for the whole frame) compared.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Change {
    pub scene: String,
    pub backend: String,
    /// `frame`, or a pass's name.
    pub pass: String,
    pub old_median_ms: f64,
    pub new_median_ms: f64,
    /// new ÷ old.
    pub ratio: f64,
    /// The bootstrap interval of the ratio: `[low, high]`, `None` without per-frame times.
    pub interval: Option<[f64; 2]>,
    pub verdict: Verdict,
    /// Why there is no interval, if there is none.
    pub note: Option<String>,
}

/// A pair or pass that could not be compared.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unmatched {
    pub scene: String,
    pub backend: String,
    /// `frame`, or a pass's name.
    pub pass: String,
    /// `only in old`, `only in new`, or what is missing (`new: skipped: …`).
    pub why: String,
}

/// Two runs compared, as `bench-compare --json` prints it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunComparison {
    pub old: String,
    pub new: String,
    pub resamples: usize,
    pub confidence: f64,
    pub min_effect: f64,
    pub seed: u64,
    pub changes: Vec<Change>,
    pub unmatched: Vec<Unmatched>,
}

impl RunComparison {
    /// The comparisons significantly slower by more than `pct` percent: the interval's
    /// lower end above `1 + pct / 100`.
    pub fn slower_than(&self, pct: f64) -> Vec<&Change> {
        let limit = 1.0 + pct / 100.0;
        self.changes
            .iter()
            .filter(|c| c.verdict == Verdict::Slower && c.interval.is_some_and(|[lo, _]| lo > limit))
            .collect()
    }
}

/// The bootstrap interval of median(new) ÷ median(old): both non-empty.
pub fn bootstrap_interval(old: &[f64], new: &[f64], resamples: usize, seed: u64) -> [f64; 2] {
    let mut rng = Lcg::new(seed);
    let mut draw = |values: &[f64], into: &mut Vec<f64>| {
        into.clear();
        into.extend((0..values.len()).map(|_| values[rng.below(values.len() as u32) as usize]));
    };
    let (mut a, mut b) = (Vec::with_capacity(old.len()), Vec::with_capacity(new.len()));
    let mut ratios: Vec<f64> = (0..resamples)
        .map(|_| {
            draw(old, &mut a);
            draw(new, &mut b);
            median(&b).unwrap_or(f64::NAN) / median(&a).unwrap_or(f64::NAN)
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    let tail = 100.0 * (1.0 - CONFIDENCE) / 2.0;
    [percentile_sorted(&ratios, tail).unwrap_or(f64::NAN), percentile_sorted(&ratios, 100.0 - tail).unwrap_or(f64::NAN)]
}

/// The verdict on `ratio` with `interval` (see the module's rule).
pub fn verdict(ratio: f64, interval: Option<[f64; 2]>) -> Verdict {
    match interval {
        None => Verdict::NotTested,
        Some([lo, _]) if lo > 1.0 && ratio >= 1.0 + MIN_EFFECT => Verdict::Slower,
        Some([_, hi]) if hi < 1.0 && ratio <= 1.0 - MIN_EFFECT => Verdict::Faster,
        Some(_) => Verdict::NoSignificantChange,
    }
}

/// One set of frame times (or a median without them) compared with another.
fn change(
    (scene, backend, pass): (&str, &str, &str),
    old: (Option<f64>, &[f64]),
    new: (Option<f64>, &[f64]),
) -> Option<Change> {
    let (old_median, new_median) = (old.0?, new.0?);
    let interval = (!old.1.is_empty() && !new.1.is_empty()).then(|| bootstrap_interval(old.1, new.1, RESAMPLES, SEED));
    let note = match (old.1.is_empty(), new.1.is_empty()) {
        (false, false) => None,
        (true, true) => Some("no per-frame times in either file: medians only, no interval".to_string()),
        (true, false) => Some("no per-frame times in the old file: medians only, no interval".to_string()),
        (false, true) => Some("no per-frame times in the new file: medians only, no interval".to_string()),
    };
    let ratio = new_median / old_median;
    Some(Change {
        scene: scene.into(),
        backend: backend.into(),
        pass: pass.into(),
        old_median_ms: old_median,
        new_median_ms: new_median,
        ratio,
        interval,
        verdict: verdict(ratio, interval),
        note,
    })
}

/// Why `r` has no measurement to compare, if it has none.
fn unmeasured(r: &BenchResult) -> Option<String> {
    if let Some(why) = &r.skipped {
        return Some(format!("skipped: {why}"));
    }
    match (&r.error, r.median_ms) {
        (Some(e), None) => Some(format!("error: {e}")),
        (None, None) => Some("no frame measured".into()),
        _ => None,
    }
}

/// Compares every (scene, backend) pair and pass of `new` with `old`.
pub fn compare_runs(old: &BenchReport, new: &BenchReport, old_name: &str, new_name: &str) -> RunComparison {
    let index = |report: &BenchReport| -> BTreeMap<(String, String), usize> {
        let mut map = BTreeMap::new();
        for (i, r) in report.results.iter().enumerate() {
            map.entry((r.scene.clone(), r.backend.clone())).or_insert(i);
        }
        map
    };
    let (old_index, new_index) = (index(old), index(new));
    let mut out = RunComparison {
        old: old_name.into(),
        new: new_name.into(),
        resamples: RESAMPLES,
        confidence: CONFIDENCE,
        min_effect: MIN_EFFECT,
        seed: SEED,
        changes: Vec::new(),
        unmatched: Vec::new(),
    };
    let unmatched = |scene: &str, backend: &str, pass: &str, why: String| Unmatched {
        scene: scene.into(),
        backend: backend.into(),
        pass: pass.into(),
        why,
    };
    // In the new run's order, then what only the old run has.
    for (j, n) in new.results.iter().enumerate() {
        let key = (n.scene.clone(), n.backend.clone());
        if new_index[&key] != j {
            out.unmatched.push(unmatched(&n.scene, &n.backend, "frame", "listed twice in the new file".into()));
            continue;
        }
        let Some(&i) = old_index.get(&key) else {
            out.unmatched.push(unmatched(&n.scene, &n.backend, "frame", "only in the new file".into()));
            continue;
        };
        let o = &old.results[i];
        match (unmeasured(o), unmeasured(n)) {
            (None, None) => {}
            (why_old, why_new) => {
                let why = [why_old.map(|w| format!("old: {w}")), why_new.map(|w| format!("new: {w}"))]
                    .into_iter()
                    .flatten()
                    .collect::<Vec<_>>()
                    .join("; ");
                out.unmatched.push(unmatched(&n.scene, &n.backend, "frame", why));
                continue;
            }
        }
        let names = (n.scene.as_str(), n.backend.as_str());
        out.changes.extend(change(
            (names.0, names.1, "frame"),
            (o.median_ms, &o.frames_ms),
            (n.median_ms, &n.frames_ms),
        ));
        let pass_names =
            |r: &BenchResult| super::in_pass_order(r.passes_ms.keys().chain(r.passes.keys()).cloned().collect());
        let (old_passes, new_passes) = (pass_names(o), pass_names(n));
        for pass in &new_passes {
            if !old_passes.contains(pass) {
                out.unmatched.push(unmatched(names.0, names.1, pass, "only in the new file".into()));
                continue;
            }
            let times = |r: &BenchResult| -> (Option<f64>, Vec<f64>) {
                let t = r.passes.get(pass);
                let median = t.and_then(|t| t.median_ms).or_else(|| r.passes_ms.get(pass).copied());
                (median, t.map(|t| t.frames_ms.clone()).unwrap_or_default())
            };
            let (ot, nt) = (times(o), times(n));
            out.changes.extend(change((names.0, names.1, pass), (ot.0, &ot.1), (nt.0, &nt.1)));
        }
        for pass in old_passes.iter().filter(|p| !new_passes.contains(p)) {
            out.unmatched.push(unmatched(names.0, names.1, pass, "only in the old file".into()));
        }
    }
    for (key, _) in old_index.iter().filter(|(k, _)| !new_index.contains_key(*k)) {
        out.unmatched.push(unmatched(&key.0, &key.1, "frame", "only in the old file".into()));
    }
    out
}

/// The comparison as a table.
pub fn write_comparison(out: &mut dyn Write, c: &RunComparison) -> std::io::Result<()> {
    writeln!(out, "old: {}", c.old)?;
    writeln!(out, "new: {}", c.new)?;
    writeln!(
        out,
        "change: new ÷ old of the medians; {:.0} % interval from {} bootstrap resamples of the frames (seed {}); \
         a change under {:.0} % is no change",
        100.0 * c.confidence,
        c.resamples,
        c.seed,
        100.0 * c.min_effect
    )?;
    writeln!(
        out,
        "{:<22} {:<9} {:<10} {:>10} {:>10} {:>8}  {:<17} verdict",
        "scene", "backend", "pass", "old ms", "new ms", "new÷old", "95% interval"
    )?;
    let mut untested = false;
    for ch in &c.changes {
        let interval = ch.interval.map(|[lo, hi]| format!("[{lo:.3}, {hi:.3}]")).unwrap_or_else(|| "-".into());
        untested |= ch.interval.is_none();
        writeln!(
            out,
            "{:<22} {:<9} {:<10} {:>10.3} {:>10.3} {:>8.3}  {:<17} {}",
            ch.scene,
            ch.backend,
            ch.pass,
            ch.old_median_ms,
            ch.new_median_ms,
            ch.ratio,
            interval,
            ch.verdict.text()
        )?;
    }
    if untested {
        let notes: Vec<&str> = c.changes.iter().filter_map(|ch| ch.note.as_deref()).collect::<Vec<_>>();
        let mut notes = notes;
        notes.dedup();
        for note in notes {
            writeln!(out, "not tested: {note}")?;
        }
    }
    for u in &c.unmatched {
        let what = if u.pass == "frame" { String::new() } else { format!(" pass {}", u.pass) };
        writeln!(out, "not compared: {} {}{what}: {}", u.scene, u.backend, u.why)?;
    }
    Ok(())
}

/// Reads a report `bench --json` wrote (of this version or an earlier one), checking the
/// fields a comparison reads; an error names the file, the field and what it must be.
pub fn load_report(path: &Path) -> Result<BenchReport> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    let bad = |what: String| Error::Usage(format!("{}: {what}", path.display()));
    let value: Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("not JSON ({e}); expected the output of `bench --json`")))?;
    check_shape(&value).map_err(bad)?;
    serde_json::from_value(value).map_err(|e| bad(format!("{e}; expected the output of `bench --json`")))
}

/// The fields a comparison reads, each of the type it must have: the message names the
/// field (`results[3].frames_ms[2]`) and what is allowed.
fn check_shape(value: &Value) -> std::result::Result<(), String> {
    let root = value.as_object().ok_or("the top level is not an object; expected the output of `bench --json`")?;
    let results = root.get("results").ok_or("no `results` field; expected the output of `bench --json`")?;
    let results = results.as_array().ok_or("`results` is not an array of results")?;
    let times = |v: &Value, field: &str| -> std::result::Result<(), String> {
        let list = v.as_array().ok_or(format!("{field}: not an array; allowed: frame times in ms"))?;
        for (k, t) in list.iter().enumerate() {
            if !t.as_f64().is_some_and(|t| t.is_finite() && t >= 0.0) {
                return Err(format!("{field}[{k}]: {t} is not a time; allowed: numbers of ms, 0 or more"));
            }
        }
        Ok(())
    };
    let number = |v: Option<&Value>, field: &str| -> std::result::Result<(), String> {
        match v {
            None | Some(Value::Null) => Ok(()),
            Some(v) if v.as_f64().is_some_and(|x| x.is_finite() && x >= 0.0) => Ok(()),
            Some(v) => Err(format!("{field}: {v} is not a time; allowed: a number of ms, 0 or more, or null")),
        }
    };
    for (i, r) in results.iter().enumerate() {
        let at = |field: &str| format!("results[{i}].{field}");
        let r = r.as_object().ok_or(format!("results[{i}]: not an object"))?;
        for key in ["scene", "backend"] {
            if !r.get(key).is_some_and(Value::is_string) {
                return Err(format!("{}: missing or not a string; every result names its scene and backend", at(key)));
            }
        }
        number(r.get("median_ms"), &at("median_ms"))?;
        if let Some(v) = r.get("frames_ms") {
            times(v, &at("frames_ms"))?;
        }
        if let Some(v) = r.get("passes_ms") {
            let map = v.as_object().ok_or(format!("{}: not an object of pass medians", at("passes_ms")))?;
            for (pass, t) in map {
                number(Some(t), &at(&format!("passes_ms.{pass}")))?;
            }
        }
        if let Some(v) = r.get("passes") {
            let map = v.as_object().ok_or(format!("{}: not an object of passes", at("passes")))?;
            for (pass, p) in map {
                let p = p.as_object().ok_or(format!("{}: not an object", at(&format!("passes.{pass}"))))?;
                number(p.get("median_ms"), &at(&format!("passes.{pass}.median_ms")))?;
                if let Some(f) = p.get("frames_ms") {
                    times(f, &at(&format!("passes.{pass}.frames_ms")))?;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 40 frame times around 10 ms with a spread of ±1 ms, in a scrambled order.
    fn frames(scale: f64) -> Vec<f64> {
        (0..40).map(|i| scale * (10.0 + ((i * 17) % 21) as f64 / 10.0 - 1.0)).collect()
    }

    #[test]
    fn constant_frames_give_an_interval_of_exactly_their_ratio() {
        let [lo, hi] = bootstrap_interval(&[10.0; 7], &[15.0; 9], RESAMPLES, SEED);
        assert_eq!((lo, hi), (1.5, 1.5));
    }

    #[test]
    fn the_interval_is_reproducible_and_brackets_the_true_ratio() {
        let (old, new) = (frames(1.0), frames(1.5));
        let a = bootstrap_interval(&old, &new, RESAMPLES, SEED);
        assert_eq!(a, bootstrap_interval(&old, &new, RESAMPLES, SEED), "the same seed, the same interval");
        assert!(a[0] < 1.5 && 1.5 < a[1] && a[0] > 1.3 && a[1] < 1.7, "{a:?}");
        let same = bootstrap_interval(&old, &frames(1.0), RESAMPLES, SEED);
        assert!(same[0] < 1.0 && 1.0 < same[1], "{same:?}");
    }

    #[test]
    fn verdicts_follow_the_interval_and_the_minimum_effect() {
        assert_eq!(verdict(1.5, Some([1.4, 1.6])), Verdict::Slower);
        assert_eq!(verdict(0.5, Some([0.45, 0.55])), Verdict::Faster);
        assert_eq!(verdict(1.01, Some([0.98, 1.04])), Verdict::NoSignificantChange, "contains 1");
        assert_eq!(verdict(1.01, Some([1.005, 1.015])), Verdict::NoSignificantChange, "under 2 %");
        assert_eq!(verdict(0.99, Some([0.985, 0.995])), Verdict::NoSignificantChange, "under 2 %");
        assert_eq!(verdict(1.5, None), Verdict::NotTested);
    }

    fn report(results: Vec<BenchResult>) -> BenchReport {
        BenchReport { results, ..BenchReport::default() }
    }

    fn measured(scene: &str, backend: &str, frames_ms: Vec<f64>) -> BenchResult {
        let t = super::super::stats::Times::of(frames_ms.clone());
        BenchResult {
            scene: scene.into(),
            backend: backend.into(),
            frames: frames_ms.len() as u32,
            median_ms: t.median_ms,
            frames_ms,
            ..BenchResult::default()
        }
    }

    #[test]
    fn pairs_and_passes_in_one_file_only_are_listed() {
        let mut a = measured("s", "compute", frames(1.0));
        a.passes_ms.insert("shade".into(), 5.0);
        a.passes_ms.insert("old-pass".into(), 1.0);
        let mut b = measured("s", "compute", frames(1.0));
        b.passes_ms.insert("shade".into(), 5.0);
        b.passes.insert("shade".into(), super::super::stats::Times::of(vec![5.0; 4]));
        let old = report(vec![a, measured("gone", "cpu", vec![1.0])]);
        let new = report(vec![b, measured("fresh", "cpu", vec![1.0])]);
        let c = compare_runs(&old, &new, "old.json", "new.json");
        let keys: Vec<(&str, &str)> = c.changes.iter().map(|ch| (ch.scene.as_str(), ch.pass.as_str())).collect();
        assert_eq!(keys, [("s", "frame"), ("s", "shade")]);
        // The old shade pass has a median only: compared without an interval.
        assert_eq!(c.changes[1].verdict, Verdict::NotTested);
        assert!(c.changes[1].note.as_deref().unwrap().contains("old file"));
        let why: Vec<String> = c.unmatched.iter().map(|u| format!("{} {} {}", u.scene, u.pass, u.why)).collect();
        assert_eq!(
            why,
            ["s old-pass only in the old file", "fresh frame only in the new file", "gone frame only in the old file"]
        );
    }

    #[test]
    fn bad_files_name_the_file_and_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            path
        };
        let cases = [
            ("a.json", "{", "not JSON"),
            ("b.json", "[]", "top level is not an object"),
            ("c.json", "{\"results\": 3}", "`results` is not an array"),
            ("d.json", "{\"results\": [{\"scene\": \"x\"}]}", "results[0].backend: missing"),
            (
                "e.json",
                "{\"results\": [{\"scene\": \"x\", \"backend\": \"cpu\", \"frames_ms\": [1, \"2\"]}]}",
                "results[0].frames_ms[1]: \"2\" is not a time",
            ),
            (
                "f.json",
                "{\"results\": [{\"scene\": \"x\", \"backend\": \"cpu\", \"median_ms\": -1}]}",
                "results[0].median_ms: -1 is not a time",
            ),
        ];
        for (name, text, message) in cases {
            let e = load_report(&write(name, text)).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains(message), "{name}: {e}");
        }
        let e = load_report(&dir.path().join("missing.json")).unwrap_err().to_string();
        assert!(e.contains("missing.json"), "{e}");
    }
}
