//! What `tilelight bench` measures for one (scene, backend) pair, in the shape its JSON
//! and CSV outputs take.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// One scene rendered by one backend: warm frame times, GPU pass times, throughput.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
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
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    /// Wall-clock time of the scene's upload, once: its arrays to the device and, for a
    /// scene with shadows, its shadow maps (compute) or its ray-casting hierarchy (cpu).
    #[serde(default)]
    pub upload_ms: f64,
    /// Median GPU time per pass, from timestamps (wall-clock per stage for `cpu`).
    pub passes_ms: BTreeMap<String, f64>,
    /// Triangles of the scene divided by the median frame time.
    pub triangles_per_s: f64,
    /// Pixels of the image divided by the median frame time.
    pub pixels_per_s: f64,
    /// This backend's median divided by the compute backend's median on the same scene,
    /// when compute was measured too.
    pub ratio_to_compute: Option<f64>,
    /// The warm-up frame alone took longer than the time budget, so that one frame is
    /// the measurement.
    pub over_budget: bool,
    /// What went wrong, if anything: the scene could not be built or uploaded, or a frame
    /// failed. With no frame measured every time is 0; a failure after some frames keeps
    /// their times.
    pub error: Option<String>,
}
