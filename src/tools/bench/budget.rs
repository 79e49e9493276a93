//! What keeps a suite run bounded: a frame that would take far longer than the budget is
//! predicted, and skipped, before it starts.
//!
//! The budget (`--max-seconds`) stops a (scene, backend) pair between frames, but it
//! cannot stop a frame: one frame of the largest scenes takes minutes on a slow device.
//! So before a scene is measured, each backend's frame time is predicted from the last
//! scene *of the same group* it measured (scenes of a group grow in one size: triangles,
//! pixels, lights or samples):
//!
//! `predicted = median(last) × max(1, triangles ratio, samples ratio, lights ratio)`
//!
//! where each ratio is this scene's count over the last one's (samples are pixels × SSAA
//! samples a pixel; lights count at least 1). Taking the largest ratio, and never less
//! than 1, assumes a frame's time grows no faster than linearly in each size, which the
//! suite's scaling series show (README, "Against the targets"), so the prediction errs
//! long. A backend whose prediction exceeds `skip_factor` × the budget
//! (`--skip-factor`, default [`DEFAULT_SKIP_FACTOR`]) is not run on the scene: its result
//! says `"skipped": "predicted … > …"`, and the table and CSV show it. A scene every
//! backend skips is not even built. A later, larger scene of the group is predicted from
//! the same last measured scene, so it is skipped too.
//!
//! A backend with no earlier scene of the group in the run (each group's first scene,
//! a scene alone under `--only`, and every scene file) has no prediction and is measured.
//! So where the predictions hold, a pair takes at most about `(skip_factor + 1)` budgets:
//! the budget, then one more frame of at most `skip_factor` budgets.

use std::collections::HashMap;

/// Skip a frame predicted longer than this many budgets.
pub const DEFAULT_SKIP_FACTOR: f64 = 10.0;

/// The sizes a frame's time grows with: what the suite knows of a scene before building
/// it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneSize {
    pub triangles: u64,
    pub width: u32,
    pub height: u32,
    /// Samples a pixel along each axis (SSAA).
    pub ssaa: u32,
    pub lights: u32,
}

impl SceneSize {
    pub fn new(triangles: u64, width: u32, height: u32, ssaa: u32, lights: u32) -> SceneSize {
        SceneSize { triangles, width, height, ssaa, lights }
    }

    /// Pixels times samples a pixel (SSAA n × n gives n²).
    pub fn samples(&self) -> u64 {
        self.width as u64 * self.height as u64 * (self.ssaa as u64).pow(2)
    }
}

/// How much larger `to` is than `from`: the largest ratio of the three sizes, at least 1.
pub fn size_ratio(from: &SceneSize, to: &SceneSize) -> f64 {
    let ratio = |a: u64, b: u64| b.max(1) as f64 / a.max(1) as f64;
    1f64.max(ratio(from.triangles, to.triangles))
        .max(ratio(from.samples(), to.samples()))
        .max(ratio(from.lights as u64, to.lights as u64))
}

/// A prediction: the frame time, and the measurement it scaled.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    pub ms: f64,
    /// The scene it came from, its median and the ratio applied.
    pub from_scene: String,
    pub from_ms: f64,
    pub ratio: f64,
}

impl Prediction {
    /// Why the pair is skipped, if `self` exceeds `factor` budgets of `budget_s` seconds.
    pub fn skip_reason(&self, budget_s: f64, factor: f64) -> Option<String> {
        let limit_s = factor * budget_s;
        (self.ms / 1e3 > limit_s).then(|| {
            format!(
                "predicted {} > {factor} × the {} budget ({} on {} × {:.3})",
                seconds(self.ms / 1e3),
                seconds(budget_s),
                seconds(self.from_ms / 1e3),
                self.from_scene,
                self.ratio
            )
        })
    }
}

/// `600 s`, `2.5 s`, `0.04 s`: three significant digits, at most.
fn seconds(s: f64) -> String {
    let text = if s >= 100.0 {
        format!("{s:.0}")
    } else if s >= 10.0 {
        format!("{s:.1}")
    } else if s >= 1.0 {
        format!("{s:.2}")
    } else {
        format!("{s:.3}")
    };
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text };
    format!("{text} s")
}

/// The last measurement of each (group, backend) pair, to predict the next from.
#[derive(Clone, Debug, Default)]
pub struct Predictor {
    last: HashMap<(String, String), (String, SceneSize, f64)>,
}

impl Predictor {
    /// Remembers that `backend` measured `scene` of `group`, of `size`, at `median_ms`.
    /// Groups whose scenes are not a series (`file`) are not remembered.
    pub fn record(&mut self, group: &str, backend: &str, scene: &str, size: SceneSize, median_ms: f64) {
        if group != "file" && median_ms.is_finite() && median_ms > 0.0 {
            self.last.insert((group.into(), backend.into()), (scene.into(), size, median_ms));
        }
    }

    /// `backend`'s predicted frame time on a scene of `group` of `size`, if it measured
    /// an earlier scene of the group.
    pub fn predict(&self, group: &str, backend: &str, size: &SceneSize) -> Option<Prediction> {
        let (scene, from, ms) = self.last.get(&(group.to_string(), backend.to_string()))?;
        let ratio = size_ratio(from, size);
        Some(Prediction { ms: ms * ratio, from_scene: scene.clone(), from_ms: *ms, ratio })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lights(n: u32) -> SceneSize {
        SceneSize::new(500_000, 1920, 1080, 1, n)
    }

    #[test]
    fn the_largest_ratio_of_the_three_sizes_and_never_below_one() {
        let base = SceneSize::new(1_000, 100, 100, 1, 2);
        assert_eq!(size_ratio(&base, &SceneSize::new(10_000, 100, 100, 1, 2)), 10.0);
        assert_eq!(size_ratio(&base, &SceneSize::new(1_000, 200, 300, 1, 2)), 6.0);
        assert_eq!(size_ratio(&base, &SceneSize::new(1_000, 100, 100, 2, 2)), 4.0, "2×2 samples a pixel");
        assert_eq!(size_ratio(&base, &SceneSize::new(2_000, 100, 100, 1, 16)), 8.0);
        assert_eq!(size_ratio(&base, &SceneSize::new(10, 10, 10, 1, 1)), 1.0, "a smaller scene: 1");
        assert_eq!(size_ratio(&SceneSize::new(0, 1, 1, 1, 0), &SceneSize::new(0, 1, 1, 1, 3)), 3.0, "no lights as 1");
    }

    /// The many-lights series with synthetic medians: each backend's frame predicted from
    /// its last measured scene of the group, skipped past 10 budgets of 3 s, and once
    /// skipped, the larger scenes after it too.
    #[test]
    fn a_series_is_predicted_from_its_last_measured_scene_and_skipped_past_the_limit() {
        let mut p = Predictor::default();
        let (budget, factor) = (3.0, 10.0);
        assert_eq!(p.predict("many-lights", "cpu", &lights(1)), None, "nothing measured yet");
        p.record("many-lights", "cpu", "many-lights-1", lights(1), 600.0);
        p.record("many-lights", "compute", "many-lights-1", lights(1), 400.0);
        // 8 lights: 600 ms × 8 = 4.8 s, under 30 s.
        let cpu8 = p.predict("many-lights", "cpu", &lights(8)).unwrap();
        assert_eq!((cpu8.ms, cpu8.ratio, cpu8.from_scene.as_str()), (600.0 * 8.0, 8.0, "many-lights-1"));
        assert_eq!(cpu8.skip_reason(budget, factor), None);
        // Measured at 2 s; 64 lights: 2 s × 8 = 16 s, measured; 256: 7 s × 4 = 28 s, run.
        p.record("many-lights", "cpu", "many-lights-8", lights(8), 2_000.0);
        assert_eq!(p.predict("many-lights", "cpu", &lights(64)).unwrap().ms, 16_000.0);
        p.record("many-lights", "cpu", "many-lights-64", lights(64), 7_000.0);
        let cpu256 = p.predict("many-lights", "cpu", &lights(256)).unwrap();
        assert_eq!(cpu256.ms, 28_000.0);
        assert_eq!(cpu256.skip_reason(budget, factor), None);
        p.record("many-lights", "cpu", "many-lights-256", lights(256), 31_000.0);
        // 1024: 31 s × 4 = 124 s > 30 s: skipped, and the reason says so.
        let cpu1024 = p.predict("many-lights", "cpu", &lights(1024)).unwrap();
        assert_eq!(cpu1024.ms, 124_000.0);
        let why = cpu1024.skip_reason(budget, factor).expect("skipped");
        assert_eq!(why, "predicted 124 s > 10 × the 3 s budget (31 s on many-lights-256 × 4.000)");
        // Not recorded (skipped): a larger scene still scales from many-lights-256.
        let cpu4096 = p.predict("many-lights", "cpu", &lights(4096)).unwrap();
        assert_eq!((cpu4096.ms, cpu4096.ratio), (31_000.0 * 16.0, 16.0));
        assert!(cpu4096.skip_reason(budget, factor).is_some());
        // Each backend and group is its own series.
        assert_eq!(p.predict("many-lights", "compute", &lights(1024)).unwrap().ms, 400.0 * 1024.0);
        assert_eq!(p.predict("many-lights", "pipeline", &lights(8)), None);
        assert_eq!(p.predict("scaling-pixels", "cpu", &lights(8)), None);
        // A larger factor lets it run; scene files are never a series.
        assert_eq!(cpu1024.skip_reason(budget, 50.0), None);
        p.record("file", "cpu", "a", lights(1), 10.0);
        assert_eq!(p.predict("file", "cpu", &lights(2)), None);
    }

    #[test]
    fn seconds_are_short() {
        assert_eq!(seconds(600.0), "600 s");
        assert_eq!(seconds(2.5), "2.5 s");
        assert_eq!(seconds(3.0), "3 s");
        assert_eq!(seconds(0.04), "0.04 s");
        assert_eq!(seconds(12.345), "12.3 s");
    }
}
