//! What `tilelight bench` measures for one (scene, backend) pair, in the shape its JSON
//! and CSV outputs take.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::check::CheckOutcome;
use super::stats::Times;

/// One scene rendered by one backend: warm frame times, GPU pass times, throughput.
/// Every field has a default when reading JSON, so reports written before a field
/// existed still load (docs/bench-schema.md says which came when).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BenchResult {
    /// The scene's name: a suite name such as `medium` or `scaling-tris-1000000`, or the
    /// file stem of a scene file.
    pub scene: String,
    /// Which family the scene belongs to, for plots: `lecture`, `medium`, `micro`, `large`,
    /// `many-lights`, `scaling-triangles`, `scaling-pixels`, or `file`.
    pub group: String,
    pub backend: String,
    pub width: u32,
    pub height: u32,
    pub triangles: u64,
    pub lights: u32,
    /// Timed frames (after warm-up). 1 when `over_budget`: then the warm-up frame is the
    /// only measurement.
    pub frames: u32,
    /// The frame times' median, least and most: `None` (JSON `null`, an empty CSV cell)
    /// when no frame was measured.
    pub median_ms: Option<f64>,
    pub min_ms: Option<f64>,
    pub max_ms: Option<f64>,
    /// The 90th and 99th nearest-rank percentiles of the frame times
    /// ([`stats`](super::stats)): with few frames, the slowest.
    pub p90_ms: Option<f64>,
    pub p99_ms: Option<f64>,
    /// The frame times' sample standard deviation; `None` below two frames.
    pub sd_ms: Option<f64>,
    /// Every timed frame's time, in the order rendered (what `bench-compare` resamples).
    pub frames_ms: Vec<f64>,
    /// Wall-clock time of the scene's upload, once: its arrays to the device and, for a
    /// scene with shadows, its shadow maps (compute) or its ray-casting hierarchy (cpu).
    #[serde(default)]
    pub upload_ms: f64,
    /// Median GPU time per pass, from timestamps (wall-clock per stage for `cpu`).
    pub passes_ms: BTreeMap<String, f64>,
    /// Per pass, the same statistics as the frame's and every timed frame's time.
    pub passes: BTreeMap<String, Times>,
    /// Triangles of the scene divided by the median frame time (`None` without one).
    pub triangles_per_s: Option<f64>,
    /// Pixels of the image divided by the median frame time (`None` without one).
    pub pixels_per_s: Option<f64>,
    /// This backend's median divided by the compute backend's median on the same scene,
    /// when compute was measured too.
    pub ratio_to_compute: Option<f64>,
    /// The warm-up frame alone took longer than the time budget, so that one frame is
    /// the measurement.
    pub over_budget: bool,
    /// Why this backend did not render the scene at all: its frame was predicted to take
    /// longer than the skip limit ([`budget`](super::budget)), e.g. `predicted 124 s > 10
    /// × the 3 s budget (31 s on many-lights-256 × 4.000)`. `None` when it was measured.
    pub skipped: Option<String>,
    /// `bench --check`: this frame against the reference ([`check`](super::check));
    /// `None` without `--check`, or without a frame to check.
    pub check: Option<CheckOutcome>,
    /// What went wrong, if anything: the scene could not be built, the backend refused
    /// its SSAA, its upload failed, or a frame failed. With no frame measured every time is
    /// 0; a failure after some frames keeps their times.
    pub error: Option<BenchError>,
}

/// Why a (scene, backend) pair has no measurement, or fewer frames than asked for: at
/// which stage it failed, and the error's message. In JSON `{"stage": "upload",
/// "message": "…"}`; in the CSV and the table `stage: message` ([`Display`](std::fmt::Display)).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BenchError {
    pub stage: Stage,
    pub message: String,
}

impl BenchError {
    pub fn new(stage: Stage, message: impl Into<String>) -> BenchError {
        BenchError { stage, message: message.into() }
    }
}

impl std::fmt::Display for BenchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.stage.name(), self.message)
    }
}

/// Where a (scene, backend) pair failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// The scene could not be loaded or built: every backend's result has this error.
    Scene,
    /// The backend refused the scene's SSAA ([`Renderer::set_ssaa`](crate::Renderer::set_ssaa)).
    Ssaa,
    /// The backend could not upload the scene (too large for the device, shadows on the
    /// pipeline backend, ...).
    Upload,
    /// A frame failed, or none was measured.
    Frame,
}

impl Stage {
    /// Its name in JSON, the CSV and the table.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Scene => "scene",
            Stage::Ssaa => "ssaa",
            Stage::Upload => "upload",
            Stage::Frame => "frame",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_is_its_stage_and_message_in_json_and_stage_colon_message_in_text() {
        let failed = BenchResult {
            scene: "medium-shadows".into(),
            backend: "pipeline".into(),
            error: Some(BenchError::new(Stage::Upload, "light[0] casts shadows")),
            ..BenchResult::default()
        };
        let json = serde_json::to_value(&failed).unwrap();
        assert_eq!(json["error"], serde_json::json!({"stage": "upload", "message": "light[0] casts shadows"}));
        assert_eq!(failed.error.as_ref().unwrap().to_string(), "upload: light[0] casts shadows");
        let back: BenchResult = serde_json::from_value(json).unwrap();
        assert_eq!(back, failed);
        // No error is null, as in the reports already written.
        assert!(serde_json::to_value(BenchResult::default()).unwrap()["error"].is_null());
        for (stage, name) in
            [(Stage::Scene, "scene"), (Stage::Ssaa, "ssaa"), (Stage::Upload, "upload"), (Stage::Frame, "frame")]
        {
            assert_eq!(serde_json::to_value(stage).unwrap(), name);
            assert_eq!(stage.name(), name);
        }
    }
}
