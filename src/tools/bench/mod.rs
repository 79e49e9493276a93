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
//! A pair renders a number of timed frames ([`Length::Frames`]) or timed frames until
//! their times add up to a duration ([`Length::Duration`]). Each (scene, backend) pair
//! also has a time budget, warm-up included. A backend whose first warm-up frame alone
//! exceeds it is measured on that one frame and marked `over_budget`; one that runs out
//! of budget later stops with the frames it has (at least one timed frame). A frame that
//! would exceed the budget many times over is predicted and skipped before it starts
//! ([`budget`]). Nothing is dropped: a backend that cannot render a scene at all gets a
//! result with its error, a skipped one a result that says why.
//!
//! Around the loop: [`stats`] summarizes the frames, [`meta`] says what the run ran on,
//! [`check`] compares the frames with the cpu backend's, and [`baseline`] compares two
//! runs.

pub mod baseline;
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

use crate::api::renderer::{GpuScene, Renderer, RendererOptions};
use crate::backend::Backend;
use crate::error::{Error, Result};
use crate::gpu::frame::Frame;
use crate::scene::{Scene, View};
use budget::{Predictor, SceneSize};
use check::{Against, CheckInfo, CheckOptions, CheckOutcome};
pub use result::{BenchError, BenchResult, Stage};
use stats::Times;

/// How many timed frames a (scene, backend) pair renders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Length {
    /// This many (at least 1).
    Frames(u32),
    /// Until the timed frames' times add up to this many seconds (at least one frame).
    Duration(f64),
}

/// How a benchmark runs.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Timed frames per (scene, backend), after warm-up.
    pub length: Length,
    /// Untimed rounds first.
    pub warmup: u32,
    /// Time budget of each (scene, backend) pair, warm-up included, in seconds. With
    /// [`Length::Duration`], at least the duration.
    pub max_seconds: f64,
    /// Skip a frame predicted longer than this many budgets ([`budget`]); infinite: never.
    pub skip_factor: f64,
    /// The correctness gate, and the references to save ([`check`]).
    pub check: CheckOptions,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            length: Length::Frames(DEFAULT_FRAMES),
            warmup: DEFAULT_WARMUP,
            max_seconds: DEFAULT_MAX_SECONDS,
            skip_factor: budget::DEFAULT_SKIP_FACTOR,
            check: CheckOptions::default(),
        }
    }
}

pub const DEFAULT_FRAMES: u32 = 5;
pub const DEFAULT_WARMUP: u32 = 1;
pub const DEFAULT_MAX_SECONDS: f64 = 3.0;

impl BenchOptions {
    /// Refuses values a run cannot go by, naming the option and what is allowed.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(Error::InvalidOption(what));
        match self.length {
            Length::Frames(0) => return bad("frames must be at least 1".into()),
            Length::Duration(s) if !(s.is_finite() && s > 0.0) => {
                return bad(format!("duration {s}: allowed: a positive, finite number of seconds"))
            }
            Length::Duration(s) if self.max_seconds < s => {
                return bad(format!(
                    "duration {s} s is longer than the budget of {} s (max seconds, warm-up included), which would \
                     end every measurement first; allowed: a budget of at least the duration",
                    self.max_seconds
                ))
            }
            _ => {}
        }
        if !(self.max_seconds.is_finite() && self.max_seconds > 0.0) {
            return bad(format!("max seconds {}: allowed: a positive, finite number of seconds", self.max_seconds));
        }
        if self.skip_factor.is_nan() || self.skip_factor < 1.0 {
            return bad(format!("skip factor {}: allowed: 1 or more (inf: never skip)", self.skip_factor));
        }
        Ok(())
    }
}

/// A scene to measure, built when its turn comes (only one is in memory at a time), with
/// what is known of it before: its name and group, and for the suite's scenes their
/// size, from which [`budget`] predicts frame times.
pub struct BenchEntry {
    pub name: String,
    /// Family of scenes, for plots and predictions: see [`BenchResult::group`].
    pub group: String,
    /// Samples a pixel along each axis (SSAA); 1 for one sample.
    pub ssaa: u32,
    /// The scene's size before it is built; `None` (scene files) predicts nothing.
    pub size: Option<SceneSize>,
    build: Box<dyn FnOnce() -> Result<Scene>>,
}

impl BenchEntry {
    pub fn new(
        name: impl Into<String>,
        group: impl Into<String>,
        ssaa: u32,
        size: Option<SceneSize>,
        build: impl FnOnce() -> Result<Scene> + 'static,
    ) -> BenchEntry {
        BenchEntry { name: name.into(), group: group.into(), ssaa, size, build: Box::new(build) }
    }

    /// An entry of a scene already built.
    pub fn of_scene(name: impl Into<String>, group: impl Into<String>, scene: Scene, ssaa: u32) -> BenchEntry {
        BenchEntry::new(name, group, ssaa, None, move || Ok(scene))
    }

    /// The same entry, with `change` applied to the scene once it is built.
    pub fn map_scene(self, change: impl FnOnce(&mut Scene) + 'static) -> BenchEntry {
        let build = self.build;
        BenchEntry {
            build: Box::new(move || {
                let mut scene = build()?;
                change(&mut scene);
                Ok(scene)
            }),
            ..self
        }
    }
}

/// Everything a run measured, as `--json` prints it (docs/bench-schema.md). Every field
/// has a default when reading, so reports of earlier versions load.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct BenchReport {
    /// The JSON layout's version ([`meta::SCHEMA_VERSION`]); reports written before the
    /// field existed read as version 1.
    #[serde(default = "meta::unversioned")]
    pub schema_version: u32,
    /// The Vulkan device's name, or `host CPU` for the cpu backend alone.
    pub device: String,
    /// `driverName driverInfo`, or `cpu backend only`.
    pub driver: String,
    /// When the run started, as a UTC date (YYYY-MM-DD).
    pub date: String,
    /// The version, the commit, the time, the device's ids and driver version, the CPU.
    #[serde(flatten)]
    pub run: meta::RunInfo,
    /// Timed frames per pair (`None` with a duration).
    pub frames: Option<u32>,
    /// Seconds of timed frames per pair (`None` with a frame count).
    pub duration_s: Option<f64>,
    pub warmup: u32,
    pub max_seconds: f64,
    /// Frames predicted longer than this many budgets are skipped; `None`: never.
    pub skip_factor: Option<f64>,
    /// What `--check` compared with, and its tolerance; `None` without it.
    pub check: Option<CheckInfo>,
    pub results: Vec<BenchResult>,
}

impl BenchReport {
    /// The results whose check failed.
    pub fn failed_checks(&self) -> Vec<&BenchResult> {
        self.results.iter().filter(|r| r.check.as_ref().is_some_and(|c| !c.passed)).collect()
    }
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
    /// The timed frames' times added up, in seconds.
    timed_s: f64,
    passes: BTreeMap<String, Vec<f64>>,
    spent_s: f64,
    /// Frames rendered so far, warm-up included.
    rendered: u32,
    over_budget: bool,
    done: bool,
    error: Option<BenchError>,
    skipped: Option<String>,
    upload_ms: f64,
    check: Option<CheckOutcome>,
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
            timed_s: 0.0,
            passes: BTreeMap::new(),
            spent_s: 0.0,
            rendered: 0,
            over_budget: false,
            error,
            skipped: None,
            upload_ms: 0.0,
            check: None,
        }
    }

    /// A backend that does not render the scene: its frame was predicted too long.
    fn skipped(backend: Backend, why: String) -> Run {
        let mut run = Run::new(backend, Err(BenchError::new(Stage::Frame, "skipped")));
        (run.error, run.skipped) = (None, Some(why));
        run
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
        self.timed_s += ms * 1e-3;
        for &(pass, t) in &self.frame.timings {
            self.passes.entry(pass.to_string()).or_default().push(t);
        }
    }

    /// Whether the last frame rendered is a measured one, to check or save.
    fn has_frame(&self) -> bool {
        !self.times_ms.is_empty() && self.error.is_none()
    }
}

/// Runs the benchmark over `entries` (each built when its turn comes, so only one is in
/// memory) with `renderers`, which should share one device.
pub fn run(
    renderers: &mut [Renderer],
    entries: Vec<BenchEntry>,
    options: &BenchOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<BenchReport> {
    options.validate()?;
    let names: Vec<String> = entries.iter().map(|e| e.name.clone()).collect();
    if let Some(Against::Saved(dir)) = &options.check.against {
        check::check_references(dir, &names, false)?;
    }
    if let Some(dir) = &options.check.save {
        check::check_references(dir, &names, true)?;
    }
    let device = renderers.iter().find_map(|r| r.context());
    let (device_name, driver) = device
        .map(|c| (c.info().name.clone(), c.info().driver.clone()))
        .unwrap_or_else(|| ("host CPU".into(), "cpu backend only".into()));
    let cpu_measured = renderers.iter().any(|r| r.backend() == Backend::Cpu);
    let (frames, duration_s) = match options.length {
        Length::Frames(n) => (Some(n), None),
        Length::Duration(s) => (None, Some(s)),
    };
    let run = meta::RunInfo::now(device.map(|c| c.info()), cpu_measured);
    let mut report = BenchReport {
        schema_version: meta::SCHEMA_VERSION,
        device: device_name,
        driver,
        // The start's date, from the same clock reading as its time.
        date: run.started_utc.get(..10).unwrap_or_default().to_string(),
        run,
        frames,
        duration_s,
        warmup: options.warmup,
        max_seconds: options.max_seconds,
        skip_factor: options.skip_factor.is_finite().then_some(options.skip_factor),
        check: (!options.check.is_empty()).then(|| CheckInfo {
            against: match &options.check.against {
                Some(Against::Cpu) => "cpu".into(),
                Some(Against::Saved(dir)) => dir.display().to_string(),
                None => "nothing (references saved only)".into(),
            },
            max_share_over_one: check::MAX_SHARE_OVER_ONE,
            shadow_edge_radius: check::SHADOW_EDGE_RADIUS,
            saved_to: options.check.save.as_ref().map(|d| d.display().to_string()),
        }),
        results: Vec::new(),
    };
    let mut scene_context = SceneContext { predictor: Predictor::default(), cpu: None };
    let count = entries.len();
    for (index, entry) in entries.into_iter().enumerate() {
        let results = measure_scene(renderers, entry, index, count, options, &mut scene_context, progress)?;
        for r in &results {
            progress(Progress::Result(r));
        }
        report.results.extend(results);
    }
    Ok(report)
}

/// What lasts from scene to scene: the predictions, and the cpu renderer that renders
/// references when the cpu backend is not measured.
struct SceneContext {
    predictor: Predictor,
    cpu: Option<Renderer>,
}

/// The result of every backend on a scene that could not be built.
fn scene_error(renderers: &[Renderer], name: &str, group: &str, e: &Error) -> Vec<BenchResult> {
    renderers
        .iter()
        .map(|r| BenchResult {
            scene: name.into(),
            group: group.into(),
            backend: r.backend().name().into(),
            error: Some(BenchError::new(Stage::Scene, e.to_string())),
            ..BenchResult::default()
        })
        .collect()
}

fn measure_scene(
    renderers: &mut [Renderer],
    entry: BenchEntry,
    index: usize,
    count: usize,
    options: &BenchOptions,
    context: &mut SceneContext,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<BenchResult>> {
    // Which backends' frames are predicted too long, before anything is built.
    let skips: Vec<Option<String>> = renderers
        .iter()
        .map(|r| {
            let size = entry.size.as_ref()?;
            let prediction = context.predictor.predict(&entry.group, r.backend().name(), size)?;
            prediction.skip_reason(options.max_seconds, options.skip_factor)
        })
        .collect();
    progress(Progress::Scene { name: &entry.name, index, count });
    if skips.iter().all(Option::is_some) && options.check.save.is_none() {
        // Nothing would be rendered: the scene is not even built.
        let size = entry.size.expect("a prediction needs a size");
        return Ok(renderers
            .iter()
            .zip(skips)
            .map(|(r, why)| BenchResult {
                scene: entry.name.clone(),
                group: entry.group.clone(),
                backend: r.backend().name().into(),
                width: size.width,
                height: size.height,
                triangles: size.triangles,
                lights: size.lights,
                skipped: why,
                ..BenchResult::default()
            })
            .collect());
    }
    let (name, group, ssaa) = (entry.name.clone(), entry.group.clone(), entry.ssaa);
    let scene = match (entry.build)() {
        Ok(scene) => scene,
        Err(e) => {
            // A scene that cannot be built is a result of every backend, not the end of the run.
            return Ok(scene_error(renderers, &name, &group, &e));
        }
    };
    let view = View::of(&scene);
    let mut runs: Vec<Run> = renderers
        .iter_mut()
        .zip(skips)
        .map(|(r, skip)| {
            if let Some(why) = skip {
                return Run::skipped(r.backend(), why);
            }
            // SSAA first: a backend without it (the pipeline) reports that, not an upload.
            let start = Instant::now();
            let uploaded = r
                .set_ssaa(ssaa)
                .map_err(|e| BenchError::new(Stage::Ssaa, e.to_string()))
                .and_then(|()| r.upload(&scene).map_err(|e| BenchError::new(Stage::Upload, e.to_string())));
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
                let enough = match options.length {
                    Length::Frames(frames) => run.times_ms.len() as u32 >= frames,
                    Length::Duration(seconds) => run.timed_s >= seconds,
                };
                run.done = enough || run.spent_s > options.max_seconds;
            }
        }
        if runs.iter().all(|r| r.done) {
            break;
        }
    }
    check_and_save(&name, &scene, &view, ssaa, &mut runs, options, context)?;
    let mut results: Vec<BenchResult> =
        runs.into_iter().map(|run| summarize(&name, &group, &scene, &view, run)).collect();
    let compute =
        results.iter().find(|r| r.backend == Backend::Compute.name() && r.error.is_none()).and_then(|r| r.median_ms);
    let size = SceneSize::new(scene.triangle_count() as u64, view.width, view.height, ssaa, scene.lights.len() as u32);
    for r in &mut results {
        if r.error.is_none() {
            r.ratio_to_compute = compute.zip(r.median_ms).map(|(c, m)| m / c);
            if let Some(median) = r.median_ms {
                context.predictor.record(&group, &r.backend, &name, size, median);
            }
        }
    }
    Ok(results)
}

/// `--check` and `--save-references` for one scene, after its measurement: the cpu
/// image (the cpu backend's last frame, or one rendered for the purpose), saved, and
/// each backend's last frame compared with it or with the saved reference.
fn check_and_save(
    name: &str,
    scene: &Scene,
    view: &View,
    ssaa: u32,
    runs: &mut [Run],
    options: &BenchOptions,
    context: &mut SceneContext,
) -> Result<()> {
    if options.check.is_empty() {
        return Ok(());
    }
    // The cpu image: the measured one, or a frame of a renderer of its own.
    let rendered;
    let cpu_image: Option<std::result::Result<&Frame, String>> = if options.check.needs_cpu() {
        match runs.iter().find(|r| r.backend == Backend::Cpu && r.has_frame()) {
            Some(run) => Some(Ok(&run.frame)),
            None => {
                rendered = reference_frame(&mut context.cpu, scene, view, ssaa);
                Some(rendered.as_ref().map_err(|e| e.to_string()))
            }
        }
    } else {
        None
    };
    if let (Some(dir), Some(image)) = (&options.check.save, &cpu_image) {
        match image {
            Ok(frame) => {
                check::save_reference(dir, name, frame)?;
            }
            Err(e) => {
                return Err(Error::Usage(format!(
                    "scene `{name}`: the cpu backend could not render its reference for --save-references: {e}"
                )))
            }
        }
    }
    let shadows = scene.has_shadows();
    let outcomes: Vec<Option<CheckOutcome>> = match &options.check.against {
        None => return Ok(()),
        Some(Against::Cpu) => runs
            .iter()
            .map(|run| {
                run.has_frame().then(|| match &cpu_image {
                    Some(Ok(reference)) => check::check_frame(&run.frame, reference, "cpu", shadows),
                    Some(Err(e)) => CheckOutcome::unchecked("cpu", format!("no cpu reference: {e}")),
                    None => CheckOutcome::unchecked("cpu", "no cpu reference"),
                })
            })
            .collect(),
        Some(Against::Saved(dir)) => {
            let path = check::reference_path(dir, name);
            let reference = check::load_reference(&path);
            let label = path.display().to_string();
            runs.iter()
                .map(|run| {
                    run.has_frame().then(|| match &reference {
                        Ok(reference) => check::check_frame(&run.frame, reference, &label, shadows),
                        Err(e) => CheckOutcome::unchecked(&label, e.to_string()),
                    })
                })
                .collect()
        }
    };
    for (run, outcome) in runs.iter_mut().zip(outcomes) {
        run.check = outcome;
    }
    Ok(())
}

/// One untimed cpu frame of `scene`, from the renderer kept for references (made at the
/// first need).
fn reference_frame(cpu: &mut Option<Renderer>, scene: &Scene, view: &View, ssaa: u32) -> Result<Frame> {
    if cpu.is_none() {
        *cpu = Some(Renderer::new(&RendererOptions { backend: Backend::Cpu, ..Default::default() })?);
    }
    let renderer = cpu.as_mut().expect("made above");
    renderer.set_ssaa(ssaa)?;
    let uploaded = renderer.upload(scene)?;
    renderer.render(&uploaded, view)
}

fn summarize(name: &str, group: &str, scene: &Scene, view: &View, mut run: Run) -> BenchResult {
    let mut result = BenchResult {
        scene: name.to_string(),
        group: group.to_string(),
        backend: run.backend.name().to_string(),
        width: view.width,
        height: view.height,
        triangles: scene.triangle_count() as u64,
        lights: scene.lights.len() as u32,
        over_budget: run.over_budget,
        upload_ms: run.upload_ms,
        check: run.check.take(),
        ..BenchResult::default()
    };
    if let Some(why) = run.skipped.take() {
        result.skipped = Some(why);
        return result;
    }
    if run.times_ms.is_empty() {
        result.error = Some(run.error.take().unwrap_or_else(|| BenchError::new(Stage::Frame, "no frame was measured")));
        return result;
    }
    // An error after some frames were measured still belongs in the result.
    result.error = run.error.take();
    result.frames = run.times_ms.len() as u32;
    let times = Times::of(std::mem::take(&mut run.times_ms));
    let median_ms = times.median_ms.unwrap_or(f64::NAN);
    result.median_ms = times.median_ms;
    result.min_ms = times.min_ms;
    result.max_ms = times.max_ms;
    result.p90_ms = times.p90_ms;
    result.p99_ms = times.p99_ms;
    result.sd_ms = times.sd_ms;
    result.frames_ms = times.frames_ms;
    result.passes = run.passes.into_iter().map(|(pass, t)| (pass, Times::of(t))).collect();
    result.passes_ms = result.passes.iter().filter_map(|(pass, t)| Some((pass.clone(), t.median_ms?))).collect();
    let seconds = median_ms * 1e-3;
    if seconds > 0.0 {
        result.triangles_per_s = Some(result.triangles as f64 / seconds);
        result.pixels_per_s = Some(view.pixels() as f64 / seconds);
    }
    result
}

/// The standard suite's entries named in `only` (all of them when it is empty), in the
/// suite's order, each built when its turn comes; a name the suite lacks is an error
/// that lists them.
pub fn standard_suite(only: &[String]) -> Result<Vec<BenchEntry>> {
    let entries = suite::standard();
    if let Some(unknown) = only.iter().find(|n| !entries.iter().any(|e| &e.name == *n)) {
        let all: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
        return Err(Error::InvalidOption(format!(
            "the standard suite has no scene `{unknown}`; it has {}",
            all.join(", ")
        )));
    }
    Ok(entries
        .into_iter()
        .filter(|e| only.is_empty() || only.contains(&e.name))
        .map(|entry| {
            let (name, group, ssaa, size) = (entry.name.clone(), entry.group, entry.ssaa, entry.size);
            BenchEntry::new(name, group, ssaa, Some(size), move || entry.build())
        })
        .collect())
}

/// Scene files, each named by its file stem, in group `file`, each loaded when its turn
/// comes.
pub fn scene_files(paths: &[PathBuf]) -> Vec<BenchEntry> {
    paths
        .iter()
        .map(|path| {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| path.display().to_string());
            let path = path.clone();
            BenchEntry::new(name, "file", 1, None, move || Ok(crate::scene::load(&path)?))
        })
        .collect()
}

/// The passes every result lists, in the order the backends run them.
fn pass_columns(results: &[BenchResult]) -> Vec<String> {
    in_pass_order(results.iter().flat_map(|r| r.passes_ms.keys().cloned()).collect())
}

/// Pass names, each once, in the order the backends run them (others last, by name).
fn in_pass_order(mut names: Vec<String>) -> Vec<String> {
    const ORDER: [&str; 12] = [
        "transform",
        "setup",
        "setup large",
        "tiles",
        "cull",
        "segments",
        "raster",
        "shade",
        "background",
        "resolve",
        "draw",
        "readback",
    ];
    names.sort_by_key(|n| (ORDER.iter().position(|o| o == n).unwrap_or(ORDER.len()), n.clone()));
    names.dedup();
    names
}

/// The CSV's columns of what the run ran on: the same in every row, so rows of several
/// runs put together still say where each came from.
fn csv_meta(report: &BenchReport) -> Vec<(&'static str, String)> {
    let run = &report.run;
    let opt = |v: &Option<String>| v.clone().unwrap_or_default();
    vec![
        ("device", report.device.clone()),
        ("device_type", run.device_type.clone()),
        ("vendor_id", run.vendor_id.map(|v| format!("0x{v:04x}")).unwrap_or_default()),
        ("device_id", run.device_id.map(|v| format!("0x{v:04x}")).unwrap_or_default()),
        ("driver", report.driver.clone()),
        ("driver_version", opt(&run.driver_version)),
        ("vulkan_version", opt(&run.vulkan_version)),
        ("cpu_model", opt(&run.cpu_model)),
        ("tilelight_version", run.tilelight_version.clone()),
        ("git_commit", run.git_commit.clone()),
        ("started_utc", run.started_utc.clone()),
    ]
}

/// Writes one row per result: the frame statistics, the outcome (`over_budget`,
/// `skipped`, `error`, `check`), a `<pass>_ms` (median), `<pass>_p90_ms`, `<pass>_p99_ms`
/// and `<pass>_sd_ms` column per pass, and last the run's metadata, the same in every row.
pub fn write_csv(path: &Path, report: &BenchReport) -> Result<()> {
    let io = |e: std::io::Error| Error::Io { path: path.to_path_buf(), source: e };
    let csv_err = |e: csv::Error| io(std::io::Error::other(e));
    let results = &report.results;
    let passes = pass_columns(results);
    let meta = csv_meta(report);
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
            "p90_ms",
            "p99_ms",
            "min_ms",
            "max_ms",
            "sd_ms",
            "upload_ms",
            "triangles_per_s",
            "pixels_per_s",
            "ratio_to_compute",
            "over_budget",
            "skipped",
            "error",
            "check",
            "check_share_over_one",
            "check_share_outside_edges",
            "check_max_diff",
        ]
        .map(String::from)
        .to_vec();
        for p in &passes {
            header.extend([format!("{p}_ms"), format!("{p}_p90_ms"), format!("{p}_p99_ms"), format!("{p}_sd_ms")]);
        }
        header.extend(meta.iter().map(|(k, _)| k.to_string()));
        w.write_record(&header).map_err(csv_err)?;
        for r in results {
            let check = r.check.as_ref();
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
                cell(r.p90_ms, 3),
                cell(r.p99_ms, 3),
                cell(r.min_ms, 3),
                cell(r.max_ms, 3),
                cell(r.sd_ms, 3),
                format!("{:.3}", r.upload_ms),
                cell(r.triangles_per_s, 0),
                cell(r.pixels_per_s, 0),
                r.ratio_to_compute.map(|x| format!("{x:.3}")).unwrap_or_default(),
                r.over_budget.to_string(),
                r.skipped.clone().unwrap_or_default(),
                r.error.as_ref().map(|e| e.to_string()).unwrap_or_default(),
                check.map(|c| if c.passed { "passed".to_string() } else { c.summary() }).unwrap_or_default(),
                cell(check.and_then(|c| c.share_over_one), 6),
                cell(check.and_then(|c| c.share_outside_edges), 6),
                check.and_then(|c| c.max_diff).map(|d| d.to_string()).unwrap_or_default(),
            ];
            for p in &passes {
                let t = r.passes.get(p);
                row.push(r.passes_ms.get(p).map(|t| format!("{t:.3}")).unwrap_or_default());
                row.push(cell(t.and_then(|t| t.p90_ms), 3));
                row.push(cell(t.and_then(|t| t.p99_ms), 3));
                row.push(cell(t.and_then(|t| t.sd_ms), 3));
            }
            row.extend(meta.iter().map(|(_, v)| v.clone()));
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

/// The human-readable table `bench` prints without `--json`: the run's metadata and
/// settings, then a line per result (median, p90, p99 and standard deviation of the
/// frames; a mark for what was over budget, skipped, failed or checked).
pub fn write_table(out: &mut dyn Write, report: &BenchReport) -> std::io::Result<()> {
    for line in report.run.header_lines(&report.device) {
        writeln!(out, "{line}")?;
    }
    if report.run.driver_version.is_none() {
        writeln!(out, "driver: {}", report.driver)?;
    }
    let length = match (report.frames, report.duration_s) {
        (_, Some(s)) => format!("timed frames for {s} s"),
        (Some(n), None) => format!("{n} timed frames"),
        (None, None) => "timed frames".into(),
    };
    let skip = match report.skip_factor {
        Some(f) => format!(", frames predicted over {f} budgets skipped"),
        None => String::new(),
    };
    writeln!(
        out,
        "{length} after {} warm-up, budget {} s per scene and backend{skip}; p90/p99 by nearest rank, sd the sample \
         standard deviation",
        report.warmup, report.max_seconds
    )?;
    if let Some(c) = &report.check {
        writeln!(
            out,
            "check: against {}, at most {} % of pixels over 1/255 (with shadows: and outside the reference's \
             colors within {} pixels){}",
            c.against,
            100.0 * c.max_share_over_one,
            c.shadow_edge_radius,
            c.saved_to.as_ref().map(|d| format!("; references saved to {d}")).unwrap_or_default()
        )?;
    }
    writeln!(
        out,
        "{:<22} {:<9} {:>11} {:>9} {:>10} {:>9} {:>9} {:>8} {:>8} {:>10}  passes (median ms)",
        "scene", "backend", "size", "tris", "median ms", "p90 ms", "p99 ms", "sd ms", "÷compute", "upload ms"
    )?;
    for r in &report.results {
        let size = format!("{}x{}", r.width, r.height);
        if let Some(why) = &r.skipped {
            writeln!(out, "{:<22} {:<9} {:>11} {:>9}  [skipped: {why}]", r.scene, r.backend, size, r.triangles)?;
            continue;
        }
        if let (Some(e), 0) = (&r.error, r.frames) {
            writeln!(out, "{:<22} {:<9} {:>11} {:>9}  error: {e}", r.scene, r.backend, size, r.triangles)?;
            continue;
        }
        let ratio = r.ratio_to_compute.map(|x| format!("{x:.2}")).unwrap_or_default();
        let sd = r.sd_ms.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into());
        let passes: Vec<String> =
            pass_columns(std::slice::from_ref(r)).iter().map(|p| format!("{p} {:.1}", r.passes_ms[p])).collect();
        let mut mark = if r.over_budget { "  [over budget: one frame]".to_string() } else { String::new() };
        if let Some(e) = &r.error {
            mark += &format!("  [error after {} frames: {e}]", r.frames);
        }
        if let Some(c) = &r.check {
            mark += &format!("  [check {}]", c.summary());
        }
        writeln!(
            out,
            "{:<22} {:<9} {:>11} {:>9} {:>10.2} {:>9.2} {:>9.2} {:>8} {:>8} {:>10.1}  {}{mark}",
            r.scene,
            r.backend,
            size,
            r.triangles,
            r.median_ms.unwrap_or(f64::NAN),
            r.p90_ms.unwrap_or(f64::NAN),
            r.p99_ms.unwrap_or(f64::NAN),
            sd,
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

    fn cpu_renderer() -> Renderer {
        Renderer::new(&crate::RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap()
    }

    fn cube(size: u32) -> Scene {
        let mut scene =
            crate::scene::parse("[[object]]\nshape = \"cube\"\n", Path::new("cube.toml")).expect("a cube scene");
        (scene.width, scene.height) = (size, size);
        scene
    }

    fn options(length: Length, warmup: u32, max_seconds: f64) -> BenchOptions {
        BenchOptions { length, warmup, max_seconds, ..BenchOptions::default() }
    }

    #[test]
    fn a_scene_that_cannot_be_built_is_a_scene_error_of_every_backend() {
        let mut renderers = vec![cpu_renderer(), cpu_renderer()];
        let entries = scene_files(&[PathBuf::from("no-such-scene.toml")]);
        let report = run(&mut renderers, entries, &options(Length::Frames(1), 0, 1.0), &mut |_| {}).unwrap();
        assert_eq!(report.results.len(), 2);
        for r in &report.results {
            let e = r.error.as_ref().expect("an error");
            assert_eq!(e.stage, Stage::Scene, "{e}");
            assert!(e.message.contains("no-such-scene.toml"), "{e}");
            assert_eq!((r.frames, r.scene.as_str()), (0, "no-such-scene"));
        }
    }

    #[test]
    fn a_refused_ssaa_is_an_ssaa_error_and_the_csv_says_so() {
        let mut renderers = vec![cpu_renderer()];
        let entry = BenchEntry::of_scene("cube", "file", cube(8), 9);
        let report = run(&mut renderers, vec![entry], &options(Length::Frames(1), 0, 1.0), &mut |_| {}).unwrap();
        let e = report.results[0].error.as_ref().expect("SSAA 9 refused");
        assert_eq!(e.stage, Stage::Ssaa, "{e}");
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("r.csv");
        write_csv(&csv, &report).unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.contains("ssaa: SSAA of 9"), "{text}");
    }

    /// With a duration, timed frames are rendered until their times add up to it, and
    /// not one frame more; every frame's time is in the result, and the statistics are
    /// those of those frames.
    #[test]
    fn a_duration_renders_until_the_timed_frames_add_up_to_it() {
        let mut renderers = vec![cpu_renderer()];
        let entry = BenchEntry::of_scene("cube", "file", cube(16), 1);
        let seconds = 0.05;
        let report =
            run(&mut renderers, vec![entry], &options(Length::Duration(seconds), 0, 5.0), &mut |_| {}).unwrap();
        assert_eq!((report.frames, report.duration_s), (None, Some(seconds)));
        let r = &report.results[0];
        assert!(r.error.is_none() && !r.over_budget, "{r:?}");
        let frames = &r.frames_ms;
        assert_eq!(frames.len() as u32, r.frames);
        let total: f64 = frames.iter().sum();
        let before_last: f64 = frames[..frames.len() - 1].iter().sum();
        assert!(total >= seconds * 1e3 * (1.0 - 1e-9) && before_last < seconds * 1e3, "{frames:?}");
        let times = Times::of(frames.clone());
        assert_eq!(
            (r.median_ms, r.p90_ms, r.p99_ms, r.sd_ms),
            (times.median_ms, times.p90_ms, times.p99_ms, times.sd_ms)
        );
        for (pass, t) in &r.passes {
            assert_eq!(t.frames_ms.len(), frames.len(), "{pass}");
            assert_eq!(r.passes_ms[pass], t.median_ms.unwrap());
        }
        assert!(!r.passes.is_empty());
    }

    /// A report from before the statistics, the metadata and the schema version loads:
    /// version 1, its medians, no per-frame times.
    #[test]
    fn an_old_report_still_loads() {
        let text = include_str!("../../../docs/bench/lavapipe-2026-12-13.json");
        let report: BenchReport = serde_json::from_str(text).unwrap();
        assert_eq!((report.schema_version, report.frames, report.results.len()), (1, Some(5), 57));
        assert_eq!(report.device, "llvmpipe (LLVM 15.0.6, 256 bits)");
        assert!(report.run.git_commit.is_empty() && report.run.vendor_id.is_none());
        let lecture = &report.results[0];
        assert_eq!((lecture.scene.as_str(), lecture.median_ms), ("lecture", Some(45.463871000000005)));
        assert!(lecture.frames_ms.is_empty() && lecture.passes.is_empty() && lecture.skipped.is_none());
        assert_eq!(lecture.passes_ms["shade"], 28.184372999999997);
        // And what is written now reads back as written.
        let now = BenchReport { schema_version: meta::SCHEMA_VERSION, ..report };
        let back: BenchReport = serde_json::from_str(&serde_json::to_string(&now).unwrap()).unwrap();
        assert_eq!(back.schema_version, meta::SCHEMA_VERSION);
        assert_eq!(back.results, now.results);
    }

    #[test]
    fn bad_options_are_refused_by_name() {
        for (o, message) in [
            (options(Length::Frames(0), 0, 1.0), "frames must be at least 1"),
            (options(Length::Duration(0.0), 0, 1.0), "duration 0"),
            (options(Length::Duration(f64::NAN), 0, 1.0), "duration NaN"),
            (options(Length::Duration(-1.0), 0, 1.0), "duration -1"),
            (options(Length::Duration(2.0), 0, 1.0), "longer than the budget"),
            (options(Length::Frames(1), 0, 0.0), "max seconds 0"),
            (BenchOptions { skip_factor: 0.5, ..BenchOptions::default() }, "skip factor 0.5"),
        ] {
            let e = o.validate().unwrap_err().to_string();
            assert!(e.contains(message), "{e}");
        }
        BenchOptions { skip_factor: f64::INFINITY, ..BenchOptions::default() }.validate().unwrap();
    }

    /// A larger scene of a group whose frame is predicted past the skip limit is skipped
    /// with the reason, not built, and still has a result of every backend.
    #[test]
    fn a_frame_predicted_past_the_limit_is_skipped_and_its_scene_not_built() {
        let mut renderers = vec![cpu_renderer()];
        let small = SceneSize::new(12, 8, 8, 1, 0);
        let huge = SceneSize { triangles: 12_000_000_000_000, ..small };
        let entries = vec![
            BenchEntry::new("small", "series", 1, Some(small), || Ok(cube(8))),
            BenchEntry::new("huge", "series", 1, Some(huge), || Err(Error::Internal("built".into()))),
            // Another group has no prediction: measured.
            BenchEntry::new("other", "other", 1, Some(huge), || Ok(cube(8))),
        ];
        let report = run(&mut renderers, entries, &options(Length::Frames(2), 0, 0.5), &mut |_| {}).unwrap();
        let [small, huge, other] = &report.results[..] else { panic!("{:?}", report.results) };
        assert!(small.skipped.is_none() && small.median_ms.is_some(), "{small:?}");
        let why = huge.skipped.as_deref().expect("skipped");
        assert!(
            why.starts_with("predicted ")
                && why.contains("> 10 × the 0.5 s budget")
                && why.contains("on small × 1000000000000"),
            "{why}"
        );
        assert!(huge.error.is_none() && huge.median_ms.is_none(), "not built: {huge:?}");
        assert_eq!((huge.triangles, huge.width, huge.height), (12_000_000_000_000, 8, 8));
        assert!(other.skipped.is_none() && other.median_ms.is_some(), "{other:?}");
        // The table and the CSV say so.
        let mut table = Vec::new();
        write_table(&mut table, &report).unwrap();
        let table = String::from_utf8(table).unwrap();
        assert!(table.contains("[skipped: predicted "), "{table}");
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("r.csv");
        write_csv(&csv, &report).unwrap();
        let mut rows = csv::Reader::from_path(&csv).unwrap();
        let column = rows.headers().unwrap().iter().position(|h| h == "skipped").unwrap();
        let skipped: Vec<String> = rows.records().map(|r| r.unwrap()[column].to_string()).collect();
        assert_eq!(skipped, ["", why, ""]);
    }
}
