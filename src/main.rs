//! The `tilelight` command line: `render` a scene file to a PNG, `compare` backends,
//! `bench` them, or show device `info`. It parses the arguments and hands them to the
//! library, one function per subcommand; what the library reports, it says in the
//! command line's words (a setting's flag, not its Rust name: [`cli_wording`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context as _};
use clap::{Parser, Subcommand};
use tilelight::batch::{Batch, BatchCamera, BatchView, Output, OutputPlan, Shard, MAX_TURNTABLE};
use tilelight::bench::check::{Against, CheckOptions};
use tilelight::bench::{BenchEntry, BenchOptions, Length, Stage};
use tilelight::compare::Tolerances;
use tilelight::constants::MAX_SSAA;
use tilelight::debug_view::DebugView;
use tilelight::planes::{Encoding, PlaneId};
use tilelight::scene::camera_file::CameraFormat;
use tilelight::scene::{NamedCamera, Scene, View, MAX_EXTENT};
use tilelight::vulkan::{self, ContextDesc, DeviceSelector};
use tilelight::{Backend, Frame, Renderer, Setting};

#[derive(Parser)]
#[command(name = "tilelight", version, about = "Headless Phong renderer in Vulkan compute shaders")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to a PNG image.
    Render(RenderArgs),
    /// Render a scene with several backends and report how they differ, pixel by pixel.
    Compare(CompareArgs),
    /// Measure warm frame times of several backends on the same scenes, interleaved.
    Bench(BenchArgs),
    /// Compare two `bench --json` reports: per scene, backend and pass, new ÷ old of the
    /// medians with a bootstrap interval and a verdict.
    BenchCompare(BenchCompareArgs),
    /// List the Vulkan devices and the one `render` would pick.
    Info(InfoArgs),
}

/// Which Vulkan device (`info` takes only this).
#[derive(clap::Args)]
struct DeviceArg {
    /// Device index (as listed by `tilelight info`) or part of its name.
    #[arg(long)]
    device: Option<DeviceSelector>,
}

/// The device arguments every rendering subcommand shares.
#[derive(clap::Args)]
struct DeviceArgs {
    #[command(flatten)]
    select: DeviceArg,
    /// Enable the Khronos validation layers; any message they report is an error.
    #[arg(long)]
    validation: bool,
    /// Seconds a frame may take on the device before it is an error (a hung device).
    #[arg(long, default_value_t = tilelight::vulkan::DEFAULT_FRAME_TIMEOUT.as_secs_f64(), value_parser = parse_seconds)]
    timeout: f64,
}

impl DeviceArgs {
    /// One renderer per backend on one shared device, with the frame timeout set.
    fn renderers(&self, backends: &[Backend]) -> anyhow::Result<Vec<Renderer>> {
        let desc = ContextDesc { validation: self.validation, device: self.select.device.clone() };
        let renderers = Renderer::for_backends(backends, &desc)?;
        for r in &renderers {
            r.set_frame_timeout(std::time::Duration::from_secs_f64(self.timeout));
        }
        Ok(renderers)
    }
}

/// The scene file and what the command line changes in it (`render` and `compare`).
#[derive(clap::Args)]
struct SceneArgs {
    /// The scene file (.toml), or a model file (.obj, .gltf, .glb, .ply, .stl) to render
    /// as it is: its own cameras and lights if it has them, else framed from `--view` and
    /// lit by the default rig (README, "Rendering a model file").
    scene: PathBuf,
    /// For a model file without cameras: the side the framing camera looks from, in the
    /// model's axes (+Y up, its front toward +Z).
    #[arg(long, value_parser = parse_direction, default_value = "front")]
    view: tilelight::scene::Direction,
    /// Image width in pixels (overrides [output] width).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_EXTENT)))]
    width: Option<u32>,
    /// Image height in pixels (overrides [output] height).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_EXTENT)))]
    height: Option<u32>,
    /// Draw no shadows, whatever the scene's lights say (`shadows = true`); the pipeline
    /// backend draws none.
    #[arg(long)]
    no_shadows: bool,
    #[command(flatten)]
    device: DeviceArgs,
}

impl SceneArgs {
    fn load(&self) -> anyhow::Result<Scene> {
        let framing = tilelight::scene::Framing { direction: self.view, width: self.width, height: self.height };
        let mut scene = tilelight::scene::load_with(&self.scene, &framing)?;
        print_warnings(&scene);
        if let Some(w) = self.width {
            scene.width = w;
        }
        if let Some(h) = self.height {
            scene.height = h;
        }
        if self.no_shadows {
            scene.remove_shadows();
        }
        Ok(scene)
    }
}

fn parse_depth_measure(name: &str) -> Result<tilelight::DepthMeasure, String> {
    let names = tilelight::DepthMeasure::NAMES;
    names
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, m)| m)
        .ok_or_else(|| format!("unknown depth measure `{name}`; allowed: {}", names.map(|(n, _)| n).join(", ")))
}

fn parse_direction(name: &str) -> Result<tilelight::scene::Direction, String> {
    let names = tilelight::scene::Direction::NAMES;
    names
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, d)| d)
        .ok_or_else(|| format!("unknown view `{name}`; allowed: {}", names.map(|(n, _)| n).join(", ")))
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Where to write the PNG. Nothing is written if the render fails. With several
    /// views, a pattern: `{name}` is the view's name, `{index}` or `{index:04}` its index.
    #[arg(short, long)]
    output: PathBuf,
    /// Add N views orbiting the first camera's target, at its distance and height, after
    /// the scene file's own cameras (so the batch has those and N more; turntable view 0
    /// is the first camera itself). N at most 100000.
    #[arg(long, value_name = "N", default_value_t = 0,
          value_parser = clap::value_parser!(u32).range(0..=i64::from(MAX_TURNTABLE)))]
    turntable: u32,
    /// Render only the views whose index is K modulo N (0 <= K < N), to split one batch
    /// over N processes or machines.
    #[arg(long, value_name = "K/N", default_value = "0/1")]
    shard: Shard,
    /// Render the views of a camera file in place of the scene file's cameras: a NeRF
    /// `transforms.json`, a .json of views with K and a pose, or a .csv (README, "Camera
    /// files"); each view at the file's image size unless --width or --height says.
    #[arg(long, value_name = "FILE")]
    cameras: Option<PathBuf>,
    /// After the batch, write the views rendered (each naming its PNG, relative to FILE's
    /// folder) as a camera file: `transforms*.json` as NeRF's transforms.json, another
    /// .json as views with K and a pose, .csv as CSV (README, "Camera files").
    #[arg(long, value_name = "FILE")]
    write_cameras: Option<PathBuf>,
    /// Skip the views whose every file exists already (files appear whole or not at
    /// all, so such a view was finished): reruns a stopped or preempted batch from where
    /// it stopped.
    #[arg(long)]
    skip_existing: bool,
    /// Go on with the other views when one fails; the exit status is then the number
    /// of views that failed (at most 125).
    #[arg(long)]
    keep_going: bool,
    /// compute (tiled compute shaders), pipeline (Vulkan's graphics pipeline) or cpu
    /// (the reference renderer, no Vulkan needed).
    #[arg(long, default_value = "compute")]
    backend: Backend,
    /// Print the GPU time of each pass (and, for compute, what its tile path and shading
    /// did: primitives, jobs, shaded segments and submissions).
    #[arg(long)]
    timings: bool,
    #[command(flatten)]
    images: ImageArgs,
}

/// What `render` writes besides the color PNG (docs: README, "Outputs").
#[derive(clap::Args)]
struct ImageArgs {
    /// Anti-aliasing: N×N samples a pixel (1 to 4), box-filtered in linear color; depth,
    /// normals and ids take the sample nearest the pixel centre (compute and cpu backends).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SSAA)))]
    ssaa: u32,
    /// Encode the color PNG with the sRGB transfer curve (default: the spec's linear values).
    #[arg(long)]
    srgb: bool,
    #[command(flatten)]
    planes: PlaneArgs,
    /// Write the eye depth (distance along the viewing direction; 0: background) as a
    /// one-channel (`Z`) 32-bit float OpenEXR.
    #[arg(long, value_name = "OUT.exr")]
    depth: Option<PathBuf>,
    /// What --depth measures: `axis` (depth along the optical axis, the default, as
    /// pyrender and Open3D give it) or `ray` (distance from the eye along the pixel's ray).
    #[arg(long, value_name = "MEASURE", default_value = "axis", value_parser = parse_depth_measure, requires = "depth")]
    depth_along: tilelight::DepthMeasure,
    /// Write the world-space shading normals as a PNG of 0.5·n + 0.5 (black: background).
    #[arg(long, value_name = "OUT.png")]
    normals: Option<PathBuf>,
    /// Write object ids as a 16-bit grey PNG: 0 background, k for the k-th [[object]].
    #[arg(long, value_name = "OUT.png")]
    object_ids: Option<PathBuf>,
    /// Write material ids as a 16-bit grey PNG: 0 background, 1 + the material's index.
    #[arg(long, value_name = "OUT.png")]
    material_ids: Option<PathBuf>,
    /// Write the coverage mask as an 8-bit grey PNG: 255 where a triangle is visible.
    #[arg(long, value_name = "OUT.png")]
    mask: Option<PathBuf>,
    /// Write a debug view of the rasterizer: `tiles` (triangles binned per 16×16 tile),
    /// `overdraw` (primitives covering each pixel centre) or `triangles` (each triangle
    /// id in a stable color). May be given once per kind.
    #[arg(long = "debug-view", num_args = 2, value_names = ["KIND", "OUT.png"], action = clap::ArgAction::Append)]
    debug_view: Vec<String>,
}

impl ImageArgs {
    /// Every file to write with `color` as the color PNG: what it holds and its path.
    fn outputs<'a>(&'a self, color: &'a Path) -> anyhow::Result<Vec<(Output, &'a Path)>> {
        let named = [
            (Output::Color, Some(color)),
            (Output::Depth, self.depth.as_deref()),
            (Output::Normals, self.normals.as_deref()),
            (Output::ObjectIds, self.object_ids.as_deref()),
            (Output::MaterialIds, self.material_ids.as_deref()),
            (Output::Mask, self.mask.as_deref()),
        ];
        let planes = self.planes.0.iter().map(|(id, path)| (Output::Plane(*id), Some(path.as_path())));
        let debug = self.debug_views()?.into_iter().map(|(kind, path)| (Output::Debug(kind), Some(Path::new(path))));
        Ok(named
            .into_iter()
            .chain(planes)
            .chain(debug)
            .filter_map(|(output, path)| path.map(|p| (output, p)))
            .collect())
    }

    /// The `--debug-view KIND OUT` pairs: each kind at most once.
    fn debug_views(&self) -> anyhow::Result<Vec<(DebugView, &str)>> {
        use clap::ValueEnum;
        let mut views: Vec<(DebugView, &str)> = Vec::new();
        for pair in self.debug_view.chunks(2) {
            let kind = DebugView::from_str(&pair[0], false).map_err(|_| {
                let kinds: Vec<String> = DebugView::value_variants()
                    .iter()
                    .filter_map(|k| k.to_possible_value().map(|v| v.get_name().to_string()))
                    .collect();
                anyhow!("--debug-view `{}`: allowed kinds: {}", pair[0], kinds.join(", "))
            })?;
            if views.iter().any(|(k, _)| *k == kind) {
                bail!("--debug-view {}: given twice", pair[0]);
            }
            views.push((kind, &pair[1]));
        }
        Ok(views)
    }
}

#[derive(clap::Args)]
struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Comma-separated backends to compare pairwise, each once.
    #[arg(long, value_delimiter = ',', default_value = "compute,pipeline,cpu")]
    backends: Vec<Backend>,
    /// The camera to render, by name, when the scene file has several (`[[camera]]`).
    #[arg(long, value_name = "NAME")]
    camera: Option<String>,
    /// Write each backend's image and a heat map per pair into this directory.
    #[arg(long)]
    diff_out: Option<PathBuf>,
    /// Fail if more pixels than this differ in coverage (triangle id) for any pair.
    #[arg(long)]
    max_coverage_diff: Option<usize>,
    /// Fail if any channel differs by more than this many 1/255 steps for any pair.
    #[arg(long)]
    max_color_diff: Option<u8>,
    /// Fail if a larger share (0 to 1) of pixels differs by more than 1/255 for any pair.
    #[arg(long)]
    max_share_over_one: Option<f64>,
}

#[derive(clap::Args)]
struct BenchArgs {
    /// Scene files to measure (or `--suite standard`).
    scenes: Vec<PathBuf>,
    /// A built-in suite of procedural scenes instead of files: `standard`.
    #[arg(long, conflicts_with = "scenes")]
    suite: Option<Suite>,
    /// With `--suite`: only these of its scenes (comma-separated names, as the table
    /// prints them), in the suite's order.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Turn every light's shadows off in the scenes measured (the pipeline backend
    /// draws none, and reports a scene with shadows as an error).
    #[arg(long)]
    no_shadows: bool,
    /// Comma-separated backends, all on the same device.
    #[arg(long, value_delimiter = ',', default_value = "compute,pipeline,cpu")]
    backends: Vec<Backend>,
    /// Timed frames per scene and backend, after warm-up (at least 1).
    #[arg(long, default_value_t = tilelight::bench::DEFAULT_FRAMES, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Instead of --frames: render timed frames until their times add up to S seconds
    /// per scene and backend (at least one frame; warm-up not counted). The budget
    /// (--max-seconds) then defaults to S + 3 and may not be below S.
    #[arg(long, value_name = "S", conflicts_with = "frames", value_parser = parse_seconds)]
    duration: Option<f64>,
    /// Untimed frames first (shader variants are compiled at the first dispatch).
    #[arg(long, default_value_t = tilelight::bench::DEFAULT_WARMUP)]
    warmup: u32,
    /// Time budget per scene and backend in seconds, warm-up included (default 3, with
    /// --duration S: S + 3); a backend whose first frame alone takes longer is measured
    /// on that frame and marked over budget.
    #[arg(long, value_name = "S", value_parser = parse_seconds)]
    max_seconds: Option<f64>,
    /// Skip a backend on a suite scene when its frame, predicted from the last scene of
    /// the group it measured scaled by the size ratio, would take more than F budgets
    /// (at least 1; `inf` never skips).
    #[arg(long, value_name = "F", default_value_t = tilelight::bench::budget::DEFAULT_SKIP_FACTOR, value_parser = parse_skip_factor)]
    skip_factor: f64,
    /// Check each backend's last frame against the cpu backend's image of the scene
    /// (at most 1 % of the pixels over 1/255; with shadows, not counting pixels between
    /// the reference's colors within 4 pixels, soft shadow edges); with DIR, against
    /// DIR/<scene>.png written by --save-references. A frame outside the tolerance fails
    /// the run (status 1).
    #[arg(long, value_name = "DIR", num_args = 0..=1)]
    check: Option<Option<PathBuf>>,
    /// Write each scene's cpu-backend image as DIR/<scene>.png, the references of
    /// `--check DIR`.
    #[arg(long, value_name = "DIR")]
    save_references: Option<PathBuf>,
    /// Compare the results with an earlier `bench --json` report, as `bench-compare`
    /// does (on stdout after the table; on stderr with --json).
    #[arg(long, value_name = "OLD.json")]
    baseline: Option<PathBuf>,
    /// With --baseline: fail (status 1) if a comparison is significantly slower by more
    /// than PCT percent (its interval's lower end above 1 + PCT/100).
    #[arg(long, value_name = "PCT", requires = "baseline", value_parser = parse_percent)]
    fail_if_slower: Option<f64>,
    /// Print the results as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Also write the results as CSV, one row per scene and backend.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Also write PNG plots of time against triangles, pixels and lights into DIR: of
    /// the suite's scaling series and many-lights group (`--suite standard`).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(clap::Args)]
struct BenchCompareArgs {
    /// The earlier report (`bench --json`; files without per-frame times compare
    /// medians only).
    old: PathBuf,
    /// The later report.
    new: PathBuf,
    /// Print the comparison as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Fail (status 1) if a comparison is significantly slower by more than PCT percent
    /// (its interval's lower end above 1 + PCT/100).
    #[arg(long, value_name = "PCT", value_parser = parse_percent)]
    fail_if_slower: Option<f64>,
}

#[derive(clap::Args)]
struct InfoArgs {
    #[command(flatten)]
    device: DeviceArg,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Suite {
    /// lecture, medium, micro, large, many-lights and the scaling series.
    Standard,
}

/// `--<name> OUT` for each output plane, made from the planes' table (`tilelight::planes`):
/// its file, by plane.
#[derive(Clone, Debug, Default)]
struct PlaneArgs(Vec<(PlaneId, PathBuf)>);

impl clap::FromArgMatches for PlaneArgs {
    fn from_arg_matches(matches: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let files = PlaneId::all().filter_map(|id| Some((id, matches.get_one::<PathBuf>(id.plane().name)?.clone())));
        Ok(PlaneArgs(files.collect()))
    }

    fn update_from_arg_matches(&mut self, matches: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = PlaneArgs::from_arg_matches(matches)?;
        Ok(())
    }
}

impl clap::Args for PlaneArgs {
    fn augment_args(command: clap::Command) -> clap::Command {
        PlaneId::all().fold(command, |command, id| {
            let plane = id.plane();
            let file = match plane.encoding {
                Encoding::Exr { .. } => "OUT.exr",
                Encoding::Png8 => "OUT.png",
            };
            let arg = clap::Arg::new(plane.name).long(plane.name).value_name(file);
            command.arg(arg.value_parser(clap::value_parser!(PathBuf)).help(plane.help))
        })
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        PlaneArgs::augment_args(command)
    }
}

/// The flag that names `output`'s file.
fn output_flag(output: Output) -> String {
    let flag = match output {
        Output::Plane(id) => return format!("--{}", id.plane().name),
        Output::Color => "--output",
        Output::Depth => "--depth",
        Output::Normals => "--normals",
        Output::ObjectIds => "--object-ids",
        Output::MaterialIds => "--material-ids",
        Output::Mask => "--mask",
        Output::Debug(DebugView::Tiles) => "--debug-view tiles",
        Output::Debug(DebugView::Overdraw) => "--debug-view overdraw",
        Output::Debug(DebugView::Triangles) => "--debug-view triangles",
    };
    flag.to_string()
}

/// The flag that changes `setting`, as the command line's messages name it in place of
/// the library's name for it.
fn setting_flag(setting: Setting) -> &'static str {
    match setting {
        Setting::Device => "`--device`",
        Setting::FrameTimeout => "`--timeout`",
        Setting::Ssaa => "`--ssaa`",
        Setting::CpuBackend => "`--backend cpu`",
        Setting::NoShadows => "`--no-shadows`",
    }
}

/// A library message in the command line's words: each setting it names as the API sets
/// it (`Renderer::set_ssaa`) named by its flag (`--ssaa`), and so each output plane
/// (`planes::HDR`: `--hdr`).
fn cli_wording(message: &str) -> String {
    let text = Setting::ALL.iter().fold(message.to_string(), |text, &s| text.replace(s.api_name(), setting_flag(s)));
    PlaneId::all().fold(text, |text, id| text.replace(id.plane().api, &format!("`--{}`", id.plane().name)))
}

/// Catches SIGINT and SIGTERM (how Slurm and Kubernetes stop a job): the number of the
/// first one to arrive is stored, and the batch stops before its next view. A second
/// SIGINT ends the process at once.
fn stop_on_signals() -> anyhow::Result<std::sync::Arc<std::sync::atomic::AtomicUsize>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let asked = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    signal_hook::flag::register_conditional_shutdown(SIGINT, 128 + SIGINT, asked.clone())
        .and_then(|_| signal_hook::flag::register(SIGINT, asked))
        .and_then(|_| signal_hook::flag::register_usize(SIGINT, stop.clone(), SIGINT as usize))
        .and_then(|_| signal_hook::flag::register_usize(SIGTERM, stop.clone(), SIGTERM as usize))
        .context("installing the SIGINT and SIGTERM handlers")?;
    Ok(stop)
}

/// The signal that asked the batch to stop, by name, if one did.
fn stopped(stop: &std::sync::atomic::AtomicUsize) -> Option<&'static str> {
    match stop.load(std::sync::atomic::Ordering::SeqCst) as i32 {
        0 => None,
        signal_hook::consts::SIGINT => Some("SIGINT"),
        _ => Some("SIGTERM"),
    }
}

/// Standard output was closed by its reader (`tilelight info | head -1`): the run ends
/// there, quietly and successfully, as other command-line tools do.
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed")]
struct ClosedStdout;

/// `println!` that returns an error instead of panicking when standard output fails:
/// [`ClosedStdout`] for a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err(stdout_error)?;
    }};
}

fn stdout_error(e: std::io::Error) -> anyhow::Error {
    match e.kind() {
        std::io::ErrorKind::BrokenPipe => ClosedStdout.into(),
        _ => anyhow::Error::from(e).context("writing to standard output"),
    }
}

/// The largest exit status `--keep-going` gives for failed views: above it, statuses
/// mean the shell's own failures (126 not executable, 127 not found, 128 + N a signal).
const MAX_FAILED_STATUS: usize = 125;

/// The longest `--timeout`, far beyond any frame, well within what a `Duration` holds.
const MAX_SECONDS: f64 = 1e9;

/// With `--keep-going`, how many views failed (each already reported): the exit status.
#[derive(Debug, thiserror::Error)]
#[error("{0} views failed")]
struct ViewsFailed(usize);

/// A progress bar of views on stderr: views done, views per second, time left. Hidden
/// when stderr is not a terminal (a log file, a batch job's output).
fn views_progress(views: usize) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if views < 2 || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(views as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{pos}/{len} views [{bar:30}] {rate}, {eta} left")
            .expect("valid template")
            .with_key("rate", |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = w.write_str(&views_rate(state.per_sec()));
            })
            .progress_chars("=> "),
    );
    bar
}

/// The progress bar's rate: one decimal, whatever the rate.
fn views_rate(per_sec: f64) -> String {
    format!("{per_sec:.1} views/s")
}

fn print_timings(renderer: &Renderer, scene: &Scene, view: &BatchView, frame: &Frame) -> anyhow::Result<()> {
    let backend = renderer.backend();
    out!(
        "{backend}: view `{}`, {} triangles, {} lights, {}x{} pixels",
        view.name,
        scene.triangle_count(),
        scene.lights.len(),
        frame.width,
        frame.height
    );
    for (pass, ms) in &frame.timings {
        out!("{pass:>10}: {ms:8.3} ms");
    }
    if backend == Backend::Compute {
        let stats = frame.stats;
        out!(
            "large setup: {} triangles; tile path ({}): {} primitives in {} jobs; shading: {} segments; {} submission(s)",
            stats.large_setup,
            if renderer.tile_columns() { "an invocation per column of a tile" } else { "an invocation per pixel" },
            stats.tile_prims,
            stats.tile_jobs,
            stats.shaded_segments,
            stats.submissions
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if closed_stdout(&e) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<ViewsFailed>().is_some() => {
            let failed = e.downcast_ref::<ViewsFailed>().map_or(1, |f| f.0);
            ExitCode::from(failed.min(MAX_FAILED_STATUS) as u8)
        }
        Err(e) => {
            eprintln!("error: {}", cli_wording(&chain_text(&e)));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes on one line, each cause once (an error whose message
/// already includes its cause's text does not repeat it).
/// Whether `e` is standard output closed by its reader: from this program's own output,
/// or from the library writing an image to `-`.
fn closed_stdout(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause.downcast_ref::<ClosedStdout>().is_some()
            || matches!(cause.downcast_ref::<tilelight::Error>(),
                Some(tilelight::Error::Io { path, source }) if path.as_os_str() == "-" && source.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn chain_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&cause);
        }
    }
    text
}

/// What loading tolerated, on stderr, one `warning: FILE[:LINE]: MESSAGE` line each.
fn print_warnings(scene: &Scene) {
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
}

/// A positive, finite number of seconds, under [`MAX_SECONDS`].
fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s < MAX_SECONDS => Ok(s),
        Ok(s) if s >= MAX_SECONDS => Err(format!("{text} seconds is too long; allowed: at most {MAX_SECONDS:e}")),
        Ok(_) => Err(format!("{text} is not a positive number of seconds; allowed: above 0, e.g. 600 or 0.5")),
        Err(_) => Err(format!("`{text}` is not a number of seconds; allowed: a positive number, e.g. 600 or 0.5")),
    }
}

/// `--skip-factor`: 1 or more, `inf` for never.
fn parse_skip_factor(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(f) if f >= 1.0 => Ok(f),
        Ok(f) if !f.is_nan() => {
            Err(format!("{text} is below 1; allowed: a number of budgets, 1 or more, or `inf` to never skip"))
        }
        _ => Err(format!("`{text}` is not a number; allowed: 1 or more, or `inf` to never skip")),
    }
}

/// `--fail-if-slower`: a percentage, 0 or more and finite.
fn parse_percent(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(p) if p.is_finite() && p >= 0.0 => Ok(p),
        _ => Err(format!("`{text}` is not a percentage; allowed: a finite number, 0 or more, e.g. 5")),
    }
}

/// A usage error (status 2, with the usage), as clap reports its own.
fn usage_error(message: String) -> ! {
    use clap::CommandFactory;
    Cli::command().error(clap::error::ErrorKind::ArgumentConflict, message).exit()
}

/// `bench --plot DIR`: the directory is made if missing, so it must be a directory or
/// have a writable parent.
fn check_plot_dir(dir: &Path) -> anyhow::Result<()> {
    match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => tilelight::output::check_destination(&dir.join("plot.png")),
        Ok(_) => bail!("--plot `{}`: not a directory", dir.display()),
        Err(_) => tilelight::output::check_destination(dir),
    }
    .context("--plot")
}

/// `--backends` names each backend once.
fn check_distinct(backends: &[Backend]) -> anyhow::Result<()> {
    if let Some(b) = backends.iter().enumerate().find_map(|(i, b)| backends[..i].contains(b).then_some(b)) {
        bail!("--backends lists `{b}` twice");
    }
    Ok(())
}

fn check_validation(renderers: &[Renderer]) -> anyhow::Result<()> {
    // Renderers share one context, so its messages are taken once.
    let messages = renderers.iter().find(|r| r.context().is_some()).map(|r| r.take_messages()).unwrap_or_default();
    if !messages.is_empty() {
        bail!("the validation layers reported {} message(s):\n{}", messages.len(), messages.join("\n"));
    }
    Ok(())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Render(args) => render(args),
        Command::Compare(args) => compare(args),
        Command::Bench(args) => bench(args),
        Command::BenchCompare(args) => bench_compare(args),
        Command::Info(args) => info(args),
    }
}

/// `render`: every view of the batch (or of its shard), each view's files written as soon
/// as it is rendered.
fn render(args: RenderArgs) -> anyhow::Result<()> {
    let file = &args.scene.scene;
    let mut scene = args.scene.load()?;
    let all = match &args.cameras {
        None => Batch::new(&scene, args.turntable)?,
        Some(path) => {
            let size = (scene.width, scene.height);
            let file = tilelight::scene::camera_file::read(path, &scene.camera, size)?;
            for w in &file.warnings {
                eprintln!("warning: {w}");
            }
            let cameras = file.views.into_iter().map(|v| {
                let (width, height) = (args.scene.width.unwrap_or(v.width), args.scene.height.unwrap_or(v.height));
                BatchCamera { camera: NamedCamera { name: v.name, camera: v.camera }, width, height }
            });
            scene.sources.push(tilelight::scene::Source { path: path.clone(), role: "the camera file".into() });
            Batch::of_cameras(cameras.collect(), args.turntable)?
        }
    };
    let outputs = args.images.outputs(&args.output)?;
    let plan = OutputPlan::for_batch(&outputs, &all).map_err(|e| anyhow!(e.describe(output_flag)))?;
    let plan = plan.with_depth(args.images.depth_along);
    let batch = all.len() > 1;
    // Only this shard's views are made, and each is checked before the first frame.
    let views: Vec<BatchView> = all.shard(args.shard).collect();
    // The camera file to write: its layout and every view in it checked now.
    let camera_file = match &args.write_cameras {
        None => None,
        Some(path) => {
            let format = CameraFormat::of(path).map_err(|e| anyhow!("--write-cameras {}: {e}", path.display()))?;
            plan.camera_file(path, format, &views)?;
            tilelight::output::check_destination(path).map_err(|e| anyhow!("--write-cameras: {e}"))?;
            let files = plan.files(&views).map_err(|(o, e)| anyhow!("{}: {e}", output_flag(o)))?;
            if let Some((_, owner)) = files.iter().find(|(p, _)| p == path) {
                bail!(
                    "--write-cameras {}: is also {} of view `{}`",
                    path.display(),
                    output_flag(owner.output),
                    owner.view
                );
            }
            Some((path, format))
        }
    };
    let shard_views = views.clone();
    let corners = tilelight::scene::limits::object_corners(&scene);
    for v in &views {
        let reach = tilelight::scene::limits::check_reach(&corners, &v.view.camera);
        reach.map_err(|e| anyhow!("view `{}` (index {}): {e}", v.name, v.index))?;
    }
    plan.check_files(&views, &scene.sources).map_err(|e| anyhow!(e.describe(output_flag)))?;
    let views: Vec<BatchView> = match args.skip_existing {
        true => views
            .into_iter()
            .filter_map(|v| plan.view_written(&v).map(|done| (!done).then_some(v)).transpose())
            .collect::<tilelight::Result<_>>()?,
        false => views,
    };
    let stop = stop_on_signals()?;
    let mut renderers = args.scene.device.renderers(&[args.backend])?;
    let renderer = &mut renderers[0];
    renderer.set_outputs(plan.frame_outputs(args.images.srgb))?;
    renderer.set_ssaa(args.images.ssaa)?;
    if plan.counts_coverage() {
        if args.backend == Backend::Pipeline {
            bail!(
                "{}: the pipeline backend cannot count the primitives covering a pixel; use the compute or cpu backend",
                output_flag(Output::Debug(DebugView::Overdraw))
            );
        }
        renderer.set_count_coverage(true);
    }
    let gpu_scene = renderer.upload(&scene).with_context(|| format!("uploading {}", file.display()))?;
    for w in gpu_scene.warnings() {
        eprintln!("warning: {}: {w}", file.display());
    }
    let owners = plan.owners(&scene);
    let bar = views_progress(views.len());
    let mut frame = Frame::default();
    let mut failed = Vec::new();
    // A shadow a view cannot resolve is told once per light and object, at its first view.
    let mut warned = std::collections::HashSet::new();
    // The next view's frame, begun while this one's is read back and its files written.
    let mut ahead: Option<tilelight::Result<tilelight::FrameTicket>> = None;
    for (done, view) in views.iter().enumerate() {
        if let Some(signal) = stopped(&stop) {
            bar.finish_and_clear();
            tilelight::output::remove_temp_files();
            eprintln!(
                "tilelight: stopped by {signal} after {done} of {} views; every file written is whole, and \
                 `--skip-existing` resumes the batch",
                views.len()
            );
            std::process::exit(128 + stop.load(std::sync::atomic::Ordering::SeqCst) as i32);
        }
        for w in gpu_scene.view_warnings(&view.view) {
            if warned.insert((w.light, w.object)) {
                bar.suspend(|| eprintln!("warning: {}: view `{}`: {}", file.display(), view.name, w.text));
            }
        }
        let begun = ahead.take().unwrap_or_else(|| renderers[0].begin_frame(&gpu_scene, &view.view));
        let finished = begun
            .and_then(|ticket| renderers[0].finish_frame(&gpu_scene, ticket, &mut frame))
            .map_err(anyhow::Error::from);
        // This view's validation messages, taken whether it rendered or not, so that none
        // is charged to the next.
        let validated = check_validation(&renderers);
        let finished = finished.and(validated);
        // The next view renders while this one's files are encoded and written (unless
        // this one failed and the batch stops at it).
        let going_on = finished.is_ok() || (batch && args.keep_going);
        if let Some(next) = views.get(done + 1).filter(|_| going_on) {
            ahead = Some(renderers[0].begin_frame(&gpu_scene, &next.view));
        }
        let result = finished.and_then(|()| plan.write(view, &frame, &owners).map_err(anyhow::Error::from));
        bar.inc(1);
        let Err(e) = result else {
            if args.timings {
                print_timings(&renderers[0], &scene, view, &frame)?;
            }
            continue;
        };
        // A frame begun for the next view is waited for (at most the frame timeout) and
        // dropped before the batch stops.
        let mut stop_ahead = || {
            if let Some(Ok(ticket)) = ahead.take() {
                let _ = renderers[0].cancel_frame(ticket);
            }
        };
        if !batch {
            stop_ahead();
            bar.finish_and_clear();
            return Err(e.context(format!("rendering {}", file.display())));
        }
        let text = cli_wording(&chain_text(&e));
        bar.suspend(|| eprintln!("error: view `{}` (index {}): {text}", view.name, view.index));
        failed.push(view.name.clone());
        if !args.keep_going {
            stop_ahead();
            bar.finish_and_clear();
            bail!("stopped at view `{}`; --keep-going renders the other views", view.name);
        }
    }
    bar.finish_and_clear();
    // The views whose files exist now: rendered, or skipped as already written.
    if let Some((path, format)) = camera_file {
        let written: Vec<BatchView> = shard_views.into_iter().filter(|v| !failed.contains(&v.name)).collect();
        let text = plan.camera_file(path, format, &written)?;
        tilelight::output::write_file(path, text.as_bytes()).map_err(|e| anyhow!("--write-cameras: {e}"))?;
    }
    if !failed.is_empty() {
        eprintln!("error: {} of {} views failed: {}", failed.len(), views.len(), failed.join(", "));
        return Err(ViewsFailed(failed.len()).into());
    }
    Ok(())
}

/// `compare`: one frame of the scene's own view from each backend, every pair compared.
fn compare(args: CompareArgs) -> anyhow::Result<()> {
    let CompareArgs {
        scene: scene_args,
        backends,
        camera,
        diff_out,
        max_coverage_diff,
        max_color_diff,
        max_share_over_one,
    } = args;
    if backends.len() < 2 {
        bail!("--backends needs at least two backends to compare, got {}", backends.len());
    }
    check_distinct(&backends)?;
    if max_share_over_one.is_some_and(|m| !(0.0..=1.0).contains(&m)) {
        bail!("--max-share-over-one must be between 0 and 1");
    }
    let tolerances = Tolerances { max_coverage_diff, max_color_diff, max_share_over_one };
    let mut scene = scene_args.load()?;
    let names = || scene.views.iter().map(|v| format!("`{}`", v.name)).collect::<Vec<_>>().join(", ");
    match (&camera, scene.views.len()) {
        (Some(name), _) => match scene.views.iter().find(|v| &v.name == name) {
            Some(view) => scene.camera = view.camera,
            None => bail!("--camera `{name}`: the scene has no camera of that name; its cameras: {}", names()),
        },
        (None, n) if n > 1 => bail!("the scene has {n} cameras ({}); pick one with --camera NAME", names()),
        (None, _) => {}
    }
    let mut renderers = scene_args.device.renderers(&backends)?;
    let mut images = Vec::new();
    for renderer in &mut renderers {
        let b = renderer.backend();
        let image = render_once(renderer, &scene).with_context(|| format!("rendering with {b}"))?;
        images.push((b, image));
    }
    check_validation(&renderers)?;
    if let Some(dir) = &diff_out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for (b, image) in &images {
            tilelight::output::write_png(&dir.join(format!("{b}.png")), image)?;
        }
    }
    out!("{} ({}x{}, {} pixels)", scene_args.scene.display(), scene.width, scene.height, scene.width * scene.height);
    out!("{:<20} {:>14} {:>10} {:>10} {:>12}", "pair", "coverage diff", "max diff", "mean diff", "> 1/255");
    let mut failures = Vec::new();
    for i in 0..images.len() {
        for j in i + 1..images.len() {
            let ((a, ia), (b, ib)) = (&images[i], &images[j]);
            let c = tilelight::compare::compare(ia, ib);
            let pair = format!("{a} vs {b}");
            out!(
                "{pair:<20} {:>14} {:>10} {:>10.4} {:>11.4}%",
                c.coverage_differs,
                c.max_diff,
                c.mean_diff,
                100.0 * c.share_over_one()
            );
            if let Some(dir) = &diff_out {
                let heat = tilelight::compare::heat_map(ia, ib);
                tilelight::output::write_png(&dir.join(format!("diff-{a}-{b}.png")), &heat)?;
            }
            failures.extend(tolerances.violations(&pair, &c));
        }
    }
    if !failures.is_empty() {
        bail!("tolerance exceeded:\n  {}", failures.join("\n  "));
    }
    Ok(())
}

/// `bench`: the scene files or the suite, measured with every backend; the report on
/// stdout (and in the CSV and plots), then any validation messages, unloaded scenes,
/// failed checks or slower results than the baseline fail the run.
fn bench(args: BenchArgs) -> anyhow::Result<()> {
    if args.scenes.is_empty() && args.suite.is_none() {
        bail!("bench needs scene files or `--suite standard`");
    }
    // Options of the suite alone (clap's `requires` does not see through the positional
    // scene list): usage errors, status 2.
    if args.suite.is_none() {
        let flag = if !args.only.is_empty() { Some("--only") } else { args.plot.as_ref().map(|_| "--plot") };
        if let Some(flag) = flag {
            use clap::CommandFactory;
            Cli::command()
                .error(
                    clap::error::ErrorKind::MissingRequiredArgument,
                    format!("{flag} applies to the built-in suite only: add `--suite standard`, or drop {flag}"),
                )
                .exit();
        }
    }
    let length = match args.duration {
        Some(seconds) => Length::Duration(seconds),
        None => Length::Frames(args.frames),
    };
    let max_seconds = match (args.max_seconds, args.duration) {
        (Some(max), Some(duration)) if max < duration => usage_error(format!(
            "--duration {duration} is longer than --max-seconds {max}, the budget of each scene and backend \
             (warm-up included), which would end every measurement first; raise --max-seconds to at least \
             {duration}, or leave it out (with --duration S it is S + {})",
            tilelight::bench::DEFAULT_MAX_SECONDS
        )),
        (Some(max), _) => max,
        (None, Some(duration)) => duration + tilelight::bench::DEFAULT_MAX_SECONDS,
        (None, None) => tilelight::bench::DEFAULT_MAX_SECONDS,
    };
    let against = match &args.check {
        None => None,
        Some(None) => Some(Against::Cpu),
        Some(Some(dir)) => {
            if dir.is_file() {
                usage_error(format!(
                    "--check `{}`: a file, not a directory of references; to check against the cpu backend, give \
                     the scene files before --check (or write --check=DIR for a directory)",
                    dir.display()
                ));
            }
            if args.save_references.is_some() {
                usage_error(
                    "--check DIR compares with references saved earlier, --save-references writes new ones: give \
                     one of them (--check without DIR compares with the cpu image it saves)"
                        .into(),
                );
            }
            Some(Against::Saved(dir.clone()))
        }
    };
    let check = CheckOptions { against, save: args.save_references.clone() };
    // The baseline and the files come first: a bad baseline or an unwritable destination
    // fails before anything is measured.
    let baseline = match &args.baseline {
        Some(path) => Some(tilelight::bench::baseline::load_report(path).context("--baseline")?),
        None => None,
    };
    if let Some(path) = &args.csv {
        tilelight::output::check_destination(path).context("--csv")?;
    }
    if let Some(dir) = &args.plot {
        check_plot_dir(dir)?;
    }
    let backends = &args.backends;
    check_distinct(backends)?;
    let options = BenchOptions { length, warmup: args.warmup, max_seconds, skip_factor: args.skip_factor, check };
    options.validate()?;
    let mut renderers = args.device.renderers(backends)?;
    let mut entries = match args.suite {
        Some(Suite::Standard) => {
            let only = &args.only;
            tilelight::bench::standard_suite(only).with_context(|| format!("--only {}", only.join(",")))?
        }
        None => tilelight::bench::scene_files(&args.scenes),
    };
    if args.no_shadows {
        entries = entries.into_iter().map(|e| e.map_scene(|s| s.remove_shadows())).collect();
    }
    let mut report = bench_with_progress(&mut renderers, entries, &options)?;
    for e in report.results.iter_mut().filter_map(|r| r.error.as_mut()) {
        e.message = cli_wording(&e.message);
    }
    // The report comes first: validation messages fail the run, but what was
    // measured is still shown.
    if args.json {
        out!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        tilelight::bench::write_table(&mut std::io::stdout().lock(), &report).map_err(stdout_error)?;
    }
    if let Some(path) = &args.csv {
        tilelight::bench::write_csv(path, &report)?;
    }
    if let Some(dir) = &args.plot {
        let title = format!("{}, {}", report.device, report.date);
        let written = tilelight::bench::plot::write_plots(dir, &report.results, &title)?;
        for path in &written {
            eprintln!("wrote {}", path.display());
        }
        if written.is_empty() {
            bail!(
                "--plot: no plot to draw; the plots show the suite's scaling-triangles, scaling-pixels and \
                 many-lights groups, and none of their scenes was measured (see --only)"
            );
        }
    }
    let mut slower = Vec::new();
    if let (Some(old), Some(path)) = (&baseline, &args.baseline) {
        let comparison =
            tilelight::bench::baseline::compare_runs(old, &report, &path.display().to_string(), "this run");
        if args.json {
            tilelight::bench::baseline::write_comparison(&mut std::io::stderr().lock(), &comparison)?;
        } else {
            out!();
            let mut stdout = std::io::stdout().lock();
            tilelight::bench::baseline::write_comparison(&mut stdout, &comparison).map_err(stdout_error)?;
        }
        if let Some(pct) = args.fail_if_slower {
            slower = slower_lines(&comparison, pct);
        }
    }
    check_validation(&renderers)?;
    // Scenes that could not be loaded are in the report, and fail the run.
    let mut unloaded: Vec<&str> = report
        .results
        .iter()
        .filter_map(|r| r.error.as_ref().filter(|e| e.stage == Stage::Scene).map(|e| e.message.as_str()))
        .collect();
    unloaded.dedup();
    if !unloaded.is_empty() {
        bail!("{} scene(s) could not be loaded:\n{}", unloaded.len(), unloaded.join("\n"));
    }
    let failed = report.failed_checks();
    if !failed.is_empty() {
        let lines: Vec<String> = failed
            .iter()
            .map(|r| {
                format!("{} {}: {}", r.scene, r.backend, r.check.as_ref().map(|c| c.summary()).unwrap_or_default())
            })
            .collect();
        bail!("--check: {} result(s) failed:\n  {}", failed.len(), lines.join("\n  "));
    }
    if !slower.is_empty() {
        bail!("--fail-if-slower: {} comparison(s) significantly slower:\n  {}", slower.len(), slower.join("\n  "));
    }
    Ok(())
}

/// The comparisons significantly slower than `pct` percent, one line each.
fn slower_lines(comparison: &tilelight::bench::baseline::RunComparison, pct: f64) -> Vec<String> {
    comparison
        .slower_than(pct)
        .iter()
        .map(|c| {
            let [lo, hi] = c.interval.unwrap_or([f64::NAN; 2]);
            format!(
                "{} {} {}: new ÷ old {:.3} [{lo:.3}, {hi:.3}], over 1 + {pct}%",
                c.scene, c.backend, c.pass, c.ratio
            )
        })
        .collect()
}

/// `bench-compare OLD NEW`: the comparison on stdout; `--fail-if-slower` fails the run.
fn bench_compare(args: BenchCompareArgs) -> anyhow::Result<()> {
    use tilelight::bench::baseline::{compare_runs, load_report, write_comparison};
    let old = load_report(&args.old)?;
    let new = load_report(&args.new)?;
    let comparison = compare_runs(&old, &new, &args.old.display().to_string(), &args.new.display().to_string());
    if args.json {
        out!("{}", serde_json::to_string_pretty(&comparison)?);
    } else {
        write_comparison(&mut std::io::stdout().lock(), &comparison).map_err(stdout_error)?;
    }
    if let Some(pct) = args.fail_if_slower {
        let slower = slower_lines(&comparison, pct);
        if !slower.is_empty() {
            bail!(
                "{} comparison(s) significantly slower by more than {pct}%:\n  {}",
                slower.len(),
                slower.join("\n  ")
            );
        }
    }
    Ok(())
}

/// Runs the benchmark with a progress bar on stderr (shown only on a terminal).
fn bench_with_progress(
    renderers: &mut [Renderer],
    scenes: Vec<BenchEntry>,
    options: &BenchOptions,
) -> anyhow::Result<tilelight::bench::BenchReport> {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some((scenes.len() * renderers.len()) as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let mut frames = 0u64;
    let mut scene_name = String::new();
    let report = tilelight::bench::run(renderers, scenes, options, &mut |p| match p {
        tilelight::bench::Progress::Scene { name, .. } => {
            scene_name = name.to_string();
            frames = 0;
            bar.set_message(format!("{scene_name}: building and uploading"));
        }
        tilelight::bench::Progress::Frame => {
            frames += 1;
            bar.set_message(format!("{scene_name}: {frames} frames"));
        }
        tilelight::bench::Progress::Result(_) => bar.inc(1),
    });
    bar.finish_and_clear();
    Ok(report?)
}

/// Uploads `scene` and renders it from its own camera, at its own size.
fn render_once(renderer: &mut Renderer, scene: &Scene) -> tilelight::Result<Frame> {
    let gpu_scene = renderer.upload(scene)?;
    renderer.render(&gpu_scene, &View::of(scene))
}

/// `info`: every device, what bounds it, and the one picked.
fn info(args: InfoArgs) -> anyhow::Result<()> {
    let (devices, picked) = vulkan::enumerate_devices(args.device.device.as_ref())?;
    for d in &devices {
        let status = match &d.unusable {
            Some(why) => format!("unusable: {why}"),
            None => "usable".to_string(),
        };
        out!("{}: {} ({}, Vulkan {}, {}) {status}", d.index, d.name, d.kind_name(), d.api_version_string(), d.driver);
        // What bounds the scenes it can render, and which shading variant it gets.
        out!(
            "   storage buffers up to {} MiB, texel buffers up to {} texels, images up to {}², subgroups of {}{}{}",
            d.max_storage_buffer_range / (1 << 20),
            d.max_texel_buffer_elements,
            d.max_image_dimension_2d,
            d.subgroup_size,
            if d.subgroup_shuffle { " with shuffles" } else { "" },
            if d.full_subgroups { ", full on request" } else { "" }
        );
        out!(
            "   allocations up to {} MiB, largest memory heap {} MiB{}",
            d.max_allocation_size >> 20,
            d.largest_heap >> 20,
            match d.loop_iteration_limit {
                Some(n) => format!(", loops stop after {n} iterations per invocation"),
                None => String::new(),
            }
        );
    }
    let picked = picked?;
    out!("picked: {}: {}", picked, devices[picked].name);
    out!("shaders compiled by {}", tilelight::SHADER_COMPILER);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The progress bar's rate has one decimal (it once showed "258.4459/s").
    #[test]
    fn the_progress_rate_has_one_decimal() {
        assert_eq!(views_rate(258.4459), "258.4 views/s");
        assert_eq!(views_rate(0.04), "0.0 views/s");
    }

    #[test]
    fn every_setting_the_library_names_is_worded_as_its_flag() {
        for s in Setting::ALL {
            let text = cli_wording(&format!("use {s}, or {s} again"));
            let flag = setting_flag(s);
            assert_eq!(text, format!("use {flag}, or {flag} again"));
            assert!(flag.contains("--"), "{flag}");
        }
        let timeout =
            tilelight::Error::Timeout { work: "the frame", limit: std::time::Duration::from_secs(2) }.to_string();
        assert!(timeout.contains("`Renderer::set_frame_timeout`"), "{timeout}");
        assert!(cli_wording(&timeout).contains("(the frame timeout; `--timeout` sets it)"), "{timeout}");
    }

    #[test]
    fn every_output_has_its_own_flag() {
        let outputs = [Output::Color, Output::Depth, Output::Normals, Output::ObjectIds]
            .into_iter()
            .chain([Output::MaterialIds, Output::Mask])
            .chain(PlaneId::all().map(Output::Plane))
            .chain(<DebugView as clap::ValueEnum>::value_variants().iter().map(|&k| Output::Debug(k)));
        let mut flags: Vec<String> = outputs.map(output_flag).collect();
        let count = flags.len();
        flags.sort();
        flags.dedup();
        assert_eq!(flags.len(), count, "{flags:?}");
    }
}
