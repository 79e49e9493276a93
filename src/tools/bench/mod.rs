//! `tilelight bench`: warm frame times of every backend on the same scenes, in one
//! process, on one device.
//!
//! For each scene, every backend uploads it once. Then frames are rendered in rounds:
//! each round renders one frame with every backend still running, starting with a
//! different backend each round, so machine noise (another process, a frequency change)
//! hits them alike. The first `warmup` rounds are not timed (lavapipe compiles shader
//! variants at the first dispatch). A frame's time is the wall-clock time of
//! [`Renderer::render_into`](crate::Renderer::render_into): the view upload, the
//! submission, the wait, and the readback into host arrays. Pass times come from GPU
//! timestamps (wall-clock per stage for the cpu backend).
//!
//! Each (scene, backend) pair has a time budget. A backend whose first warm-up frame
//! alone exceeds it is measured on that one frame and marked `over_budget`; one that
//! runs out of budget later stops with the frames it has (at least one timed frame).
//! Nothing is dropped: a backend that cannot render a scene at all gets a result with
//! its error.

pub mod budget;
pub mod check;
pub mod meta;
pub mod plot;
pub mod result;
pub mod stats;
pub mod suite;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::api::renderer::{GpuScene, Renderer};
use crate::backend::Backend;
use crate::error::{Error, Result};
use crate::gpu::frame::Frame;
use crate::scene::{Scene, View};
pub use result::{BenchError, BenchResult, Stage};

/// How a benchmark runs.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Timed frames per (scene, backend), after warm-up.
    pub frames: u32,
    /// Untimed rounds first.
    pub warmup: u32,
    /// Time budget of each (scene, backend) pair, warm-up included, in seconds.
    pub max_seconds: f64,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions { frames: DEFAULT_FRAMES, warmup: DEFAULT_WARMUP, max_seconds: DEFAULT_MAX_SECONDS }
    }
}

pub const DEFAULT_FRAMES: u32 = 5;
pub const DEFAULT_WARMUP: u32 = 1;
pub const DEFAULT_MAX_SECONDS: f64 = 3.0;

/// A scene to measure.
pub struct BenchScene {
    pub name: String,
    /// Family of scenes, for plots: see [`BenchResult::group`].
    pub group: String,
    pub scene: Scene,
    /// Samples a pixel along each axis (SSAA); 1 for one sample.
    pub ssaa: u32,
}

/// Everything a run measured, as `--json` prints it.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BenchReport {
    pub device: String,
    pub driver: String,
    /// When the run started, as a UTC date (YYYY-MM-DD).
    pub date: String,
    pub frames: u32,
    pub warmup: u32,
    pub max_seconds: f64,
    pub results: Vec<BenchResult>,
}

/// What the caller hears while a run goes on.
pub enum Progress<'a> {
    /// A scene is being built and uploaded.
    Scene { name: &'a str, index: usize, count: usize },
    /// One frame (warm-up or timed) was rendered.
    Frame,
    /// A (scene, backend) pair is finished.
    Result(&'a BenchResult),
}

/// The frames one backend has rendered of the current scene.
struct Run {
    backend: Backend,
    scene: Option<GpuScene>,
    frame: Frame,
    times_ms: Vec<f64>,
    passes: BTreeMap<String, Vec<f64>>,
    spent_s: f64,
    /// Frames rendered so far, warm-up included.
    rendered: u32,
    over_budget: bool,
    done: bool,
    error: Option<BenchError>,
    upload_ms: f64,
}

impl Run {
    /// A backend's run on one scene: `scene` is the uploaded scene, or why the backend
    /// cannot render it (the run then reports that error and renders nothing).
    fn new(backend: Backend, scene: std::result::Result<GpuScene, BenchError>) -> Run {
        let (scene, error) = match scene {
            Ok(s) => (Some(s), None),
            Err(e) => (None, Some(e)),
        };
        Run {
            backend,
            done: error.is_some(),
            scene,
            frame: Frame::default(),
            times_ms: Vec::new(),
            passes: BTreeMap::new(),
            spent_s: 0.0,
            rendered: 0,
            over_budget: false,
            error,
            upload_ms: 0.0,
        }
    }

    /// Renders one frame; returns its wall-clock time in milliseconds.
    fn frame(&mut self, renderer: &mut Renderer, view: &View) -> Option<f64> {
        let scene = self.scene.as_ref()?;
        let start = Instant::now();
        let result = renderer.render_into(scene, view, &mut self.frame);
        let seconds = start.elapsed().as_secs_f64();
        self.spent_s += seconds;
        if let Err(e) = result {
            self.error = Some(BenchError::new(Stage::Frame, e.to_string()));
            self.done = true;
            return None;
        }
        Some(seconds * 1e3)
    }

    fn record(&mut self, ms: f64) {
        self.times_ms.push(ms);
        for &(pass, t) in &self.frame.timings {
            self.passes.entry(pass.to_string()).or_default().push(t);
        }
    }
}

/// Runs the benchmark over `scenes` (built one at a time, so only one is in memory) with
/// `renderers`, which should share one device.
pub fn run<I>(
    renderers: &mut [Renderer],
    scenes: I,
    options: &BenchOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<BenchReport>
where
    I: ExactSizeIterator<Item = Result<BenchScene>>,
{
    if options.frames == 0 {
        return Err(Error::InvalidOption("frames must be at least 1".into()));
    }
    let (device, driver) = renderers
        .iter()
        .find_map(|r| r.context())
        .map(|c| (c.info().name.clone(), c.info().driver.clone()))
        .unwrap_or_else(|| ("host CPU".into(), "cpu backend only".into()));
    let mut report = BenchReport {
        device,
        driver,
        date: jiff::Timestamp::now().strftime("%Y-%m-%d").to_string(),
        frames: options.frames,
        warmup: options.warmup,
        max_seconds: options.max_seconds,
        results: Vec::new(),
    };
    let count = scenes.len();
    for (index, entry) in scenes.enumerate() {
        let entry = match entry {
            Ok(entry) => entry,
            Err(e) => {
                // A scene that cannot be built is a result of every backend, not the end of the run.
                for r in renderers.iter() {
                    let result = BenchResult {
                        scene: format!("#{}", index + 1),
                        group: "file".into(),
                        backend: r.backend().name().into(),
                        error: Some(BenchError::new(Stage::Scene, e.to_string())),
                        ..BenchResult::default()
                    };
                    progress(Progress::Result(&result));
                    report.results.push(result);
                }
                continue;
            }
        };
        progress(Progress::Scene { name: &entry.name, index, count });
        let results = measure_scene(renderers, &entry, options, progress);
        for r in &results {
            progress(Progress::Result(r));
        }
        report.results.extend(results);
    }
    Ok(report)
}

fn measure_scene(
    renderers: &mut [Renderer],
    entry: &BenchScene,
    options: &BenchOptions,
    progress: &mut dyn FnMut(Progress),
) -> Vec<BenchResult> {
    let view = View::of(&entry.scene);
    let mut runs: Vec<Run> = renderers
        .iter_mut()
        .map(|r| {
            // SSAA first: a backend without it (the pipeline) reports that, not an upload.
            let start = std::time::Instant::now();
            let uploaded = r
                .set_ssaa(entry.ssaa)
                .map_err(|e| BenchError::new(Stage::Ssaa, e.to_string()))
                .and_then(|()| r.upload(&entry.scene).map_err(|e| BenchError::new(Stage::Upload, e.to_string())));
            let mut run = Run::new(r.backend(), uploaded);
            run.upload_ms = start.elapsed().as_secs_f64() * 1e3;
            run
        })
        .collect();
    let n = runs.len();
    for round in 0.. {
        for k in 0..n {
            // Rotate who goes first, so no backend always follows the same one.
            let i = (round + k) % n;
            let run = &mut runs[i];
            if run.done {
                continue;
            }
            let first = run.rendered == 0;
            // Warm-up ends early when the budget is spent: at least one frame is timed.
            let timed = run.rendered >= options.warmup || run.spent_s > options.max_seconds;
            let Some(ms) = run.frame(&mut renderers[i], &view) else { continue };
            run.rendered += 1;
            progress(Progress::Frame);
            if first && run.spent_s > options.max_seconds {
                // The first frame alone is over budget: it is the measurement.
                run.over_budget = true;
                run.record(ms);
                run.done = true;
                continue;
            }
            if timed {
                run.record(ms);
                run.done = run.times_ms.len() as u32 >= options.frames || run.spent_s > options.max_seconds;
            }
        }
        if runs.iter().all(|r| r.done) {
            break;
        }
    }
    let mut results: Vec<BenchResult> = runs.into_iter().map(|run| summarize(entry, &view, run)).collect();
    let compute =
        results.iter().find(|r| r.backend == Backend::Compute.name() && r.error.is_none()).and_then(|r| r.median_ms);
    for r in &mut results {
        if r.error.is_none() {
            r.ratio_to_compute = compute.zip(r.median_ms).map(|(c, m)| m / c);
        }
    }
    results
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => 0.0,
        n if n % 2 == 1 => values[n / 2],
        n => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

fn summarize(entry: &BenchScene, view: &View, mut run: Run) -> BenchResult {
    let mut result = BenchResult {
        scene: entry.name.clone(),
        group: entry.group.clone(),
        backend: run.backend.name().to_string(),
        width: view.width,
        height: view.height,
        triangles: entry.scene.triangle_count() as u64,
        lights: entry.scene.lights.len() as u32,
        over_budget: run.over_budget,
        upload_ms: run.upload_ms,
        ..BenchResult::default()
    };
    if run.times_ms.is_empty() {
        result.error = Some(run.error.take().unwrap_or_else(|| BenchError::new(Stage::Frame, "no frame was measured")));
        return result;
    }
    // An error after some frames were measured still belongs in the result.
    result.error = run.error.take();
    result.frames = run.times_ms.len() as u32;
    let median_ms = median(&mut run.times_ms);
    result.median_ms = Some(median_ms);
    result.min_ms = Some(run.times_ms.iter().copied().fold(f64::INFINITY, f64::min));
    result.max_ms = Some(run.times_ms.iter().copied().fold(0.0, f64::max));
    result.passes_ms = run.passes.into_iter().map(|(pass, mut t)| (pass, median(&mut t))).collect();
    let seconds = median_ms * 1e-3;
    if seconds > 0.0 {
        result.triangles_per_s = Some(result.triangles as f64 / seconds);
        result.pixels_per_s = Some(view.pixels() as f64 / seconds);
    }
    result
}

/// The standard suite's entries named in `only` (all of them when it is empty), in the
/// suite's order, each built when the iterator reaches it; a name the suite lacks is an
/// error that lists them.
pub fn standard_suite(only: &[String]) -> Result<impl ExactSizeIterator<Item = Result<BenchScene>>> {
    let entries = suite::standard();
    if let Some(unknown) = only.iter().find(|n| !entries.iter().any(|e| &e.name == *n)) {
        let all: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
        return Err(Error::InvalidOption(format!(
            "the standard suite has no scene `{unknown}`; it has {}",
            all.join(", ")
        )));
    }
    let chosen: Vec<suite::SuiteEntry> =
        entries.into_iter().filter(|e| only.is_empty() || only.contains(&e.name)).collect();
    Ok(chosen.into_iter().map(|entry| {
        Ok(BenchScene {
            scene: entry.build()?,
            name: entry.name.clone(),
            group: entry.group.to_string(),
            ssaa: entry.ssaa,
        })
    }))
}

/// Scene files, each named by its file stem, in group `file`.
pub fn scene_files(paths: &[PathBuf]) -> impl ExactSizeIterator<Item = Result<BenchScene>> + '_ {
    paths.iter().map(|path| {
        let scene = crate::scene::load(path)?;
        let name =
            path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| path.display().to_string());
        Ok(BenchScene { name, group: "file".into(), scene, ssaa: 1 })
    })
}

/// The passes every result lists, in the order the backends run them.
fn pass_columns(results: &[BenchResult]) -> Vec<String> {
    const ORDER: [&str; 8] = ["transform", "setup", "tiles", "cull", "raster", "shade", "draw", "readback"];
    let mut names: Vec<String> = results.iter().flat_map(|r| r.passes_ms.keys().cloned()).collect();
    names.sort_by_key(|n| (ORDER.iter().position(|o| o == n).unwrap_or(ORDER.len()), n.clone()));
    names.dedup();
    names
}

/// Writes one row per result, with a `<pass>_ms` column per pass.
pub fn write_csv(path: &Path, results: &[BenchResult]) -> Result<()> {
    let io = |e: std::io::Error| Error::Io { path: path.to_path_buf(), source: e };
    let csv_err = |e: csv::Error| io(std::io::Error::other(e));
    let passes = pass_columns(results);
    let mut bytes = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut bytes);
        let mut header: Vec<String> = [
            "scene",
            "group",
            "backend",
            "width",
            "height",
            "triangles",
            "lights",
            "frames",
            "median_ms",
            "min_ms",
            "max_ms",
            "upload_ms",
            "triangles_per_s",
            "pixels_per_s",
            "ratio_to_compute",
            "over_budget",
            "error",
        ]
        .map(String::from)
        .to_vec();
        header.extend(passes.iter().map(|p| format!("{p}_ms")));
        w.write_record(&header).map_err(csv_err)?;
        for r in results {
            let mut row = vec![
                r.scene.clone(),
                r.group.clone(),
                r.backend.clone(),
                r.width.to_string(),
                r.height.to_string(),
                r.triangles.to_string(),
                r.lights.to_string(),
                r.frames.to_string(),
                cell(r.median_ms, 3),
                cell(r.min_ms, 3),
                cell(r.max_ms, 3),
                format!("{:.3}", r.upload_ms),
                cell(r.triangles_per_s, 0),
                cell(r.pixels_per_s, 0),
                r.ratio_to_compute.map(|x| format!("{x:.3}")).unwrap_or_default(),
                r.over_budget.to_string(),
                r.error.as_ref().map(|e| e.to_string()).unwrap_or_default(),
            ];
            row.extend(passes.iter().map(|p| r.passes_ms.get(p).map(|t| format!("{t:.3}")).unwrap_or_default()));
            w.write_record(&row).map_err(csv_err)?;
        }
        w.flush().map_err(io)?;
    }
    crate::api::output::write_file(path, &bytes)
}

/// A CSV cell of a time or rate: empty when there is none.
fn cell(value: Option<f64>, decimals: usize) -> String {
    value.map(|v| format!("{v:.decimals$}")).unwrap_or_default()
}

/// The human-readable table `bench` prints without `--json`.
pub fn write_table(out: &mut dyn Write, report: &BenchReport) -> std::io::Result<()> {
    writeln!(out, "device: {} ({})", report.device, report.driver)?;
    writeln!(
        out,
        "{:<22} {:<9} {:>11} {:>9} {:>10} {:>10} {:>10} {:>8} {:>10}  passes (median ms)",
        "scene", "backend", "size", "tris", "median ms", "min ms", "max ms", "÷compute", "upload ms"
    )?;
    for r in &report.results {
        let size = format!("{}x{}", r.width, r.height);
        if let (Some(e), 0) = (&r.error, r.frames) {
            writeln!(out, "{:<22} {:<9} {:>11} {:>9}  error: {e}", r.scene, r.backend, size, r.triangles)?;
            continue;
        }
        let ratio = r.ratio_to_compute.map(|x| format!("{x:.2}")).unwrap_or_default();
        let passes: Vec<String> =
            pass_columns(std::slice::from_ref(r)).iter().map(|p| format!("{p} {:.1}", r.passes_ms[p])).collect();
        let mut mark = if r.over_budget { "  [over budget: one frame]".to_string() } else { String::new() };
        if let Some(e) = &r.error {
            mark += &format!("  [error after {} frames: {e}]", r.frames);
        }
        writeln!(
            out,
            "{:<22} {:<9} {:>11} {:>9} {:>10.2} {:>10.2} {:>10.2} {:>8} {:>10.1}  {}{mark}",
            r.scene,
            r.backend,
            size,
            r.triangles,
            r.median_ms.unwrap_or(f64::NAN),
            r.min_ms.unwrap_or(f64::NAN),
            r.max_ms.unwrap_or(f64::NAN),
            ratio,
            r.upload_ms,
            passes.join(", ")
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_that_cannot_be_built_is_a_scene_error_of_every_backend() {
        let mut renderers = vec![
            Renderer::new(&crate::RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap(),
            Renderer::new(&crate::RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap(),
        ];
        let missing = crate::scene::load(Path::new("no-such-scene.toml"))
            .map_err(Error::from)
            .map(|scene| BenchScene { name: "missing".into(), group: "file".into(), scene, ssaa: 1 });
        let options = BenchOptions { frames: 1, warmup: 0, max_seconds: 1.0 };
        let report = run(&mut renderers, vec![missing].into_iter(), &options, &mut |_| {}).unwrap();
        assert_eq!(report.results.len(), 2);
        for r in &report.results {
            let e = r.error.as_ref().expect("an error");
            assert_eq!(e.stage, Stage::Scene, "{e}");
            assert!(e.message.contains("no-such-scene.toml"), "{e}");
            assert_eq!(r.frames, 0);
        }
    }

    #[test]
    fn a_refused_ssaa_is_an_ssaa_error_and_the_csv_says_so() {
        let mut renderers =
            vec![Renderer::new(&crate::RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap()];
        let mut scene =
            crate::scene::parse("[[object]]\nshape = \"cube\"\n", Path::new("cube.toml")).expect("a cube scene");
        (scene.width, scene.height) = (8, 8);
        let entry = BenchScene { name: "cube".into(), group: "file".into(), scene, ssaa: 9 };
        let options = BenchOptions { frames: 1, warmup: 0, max_seconds: 1.0 };
        let report = run(&mut renderers, vec![Ok(entry)].into_iter(), &options, &mut |_| {}).unwrap();
        let e = report.results[0].error.as_ref().expect("SSAA 9 refused");
        assert_eq!(e.stage, Stage::Ssaa, "{e}");
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("r.csv");
        write_csv(&csv, &report.results).unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.contains("ssaa: SSAA of 9"), "{text}");
    }
}
