//! Many views of one scene in one run: the scene file's cameras, a turntable around the
//! first one, output paths that name each view, and shards that split a batch over
//! processes with no coordination.
//!
//! Every view of a batch has an index (its place in the whole batch, before sharding) and
//! a name; an output path pattern puts either into the file name, so that the files of
//! different views, and of different shards, never collide. An [`OutputPlan`] holds the
//! patterns of every file a view gets (the color image, depth, ids, debug views, ...),
//! checked against all the batch's views before anything renders: no two files of the
//! batch may be one file. It then encodes and writes each view's files.
//!
//! ```no_run
//! use tilelight::batch::{self, Output, OutputPlan};
//! let scene = tilelight::scene::load("examples/lecture.toml".as_ref())?;
//! let views = batch::views(&scene, 36);
//! let outputs = [(Output::Color, "out/{name}.png".as_ref()), (Output::Depth, "out/{name}.exr".as_ref())];
//! let plan = OutputPlan::new(&outputs, &views)?;
//! let mut renderer = tilelight::Renderer::new(&Default::default())?;
//! renderer.set_outputs(plan.frame_outputs(false))?;
//! let gpu_scene = renderer.upload(&scene)?;
//! let owners = plan.owners(&scene);
//! let mut frame = tilelight::Frame::default();
//! for view in &views {
//!     renderer.render_into(&gpu_scene, &view.view, &mut frame)?;
//!     plan.write(view, &frame, &owners)?;
//! }
//! # Ok::<(), tilelight::Error>(())
//! ```

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use glam::Quat;

use crate::api::output as out;
use crate::backend::cpu::{self, CpuScene};
use crate::error::{Error, Result};
use crate::gpu::frame::{DepthMeasure, Frame, FrameOutputs};
use crate::gpu::planes::{PlaneId, PlaneSet};
use crate::scene::camera_file::{self, CameraFormat, WrittenView};
use crate::scene::{Camera, NamedCamera, Scene, Source, View};
use crate::tools::debug_view::{self, DebugView};

/// One view of a batch.
#[derive(Clone, Debug)]
pub struct BatchView {
    /// Its place in the whole batch (the scene's cameras, then the turntable), from 0.
    pub index: usize,
    pub name: String,
    pub view: View,
}

/// The most views `--turntable` (or [`Batch::new`]) makes: a view every 0.0036°, far
/// more than any orbit needs, and few enough that checking every file of the batch
/// against every other takes a few megabytes.
pub const MAX_TURNTABLE: u32 = 100_000;

/// The views of a batch: the scene file's cameras in order (or the scene's one camera,
/// named `camera`), then `turntable` views orbiting the first camera's target (see
/// [`turntable`]), all at the scene's image size. Each view is made when it is asked for
/// ([`Batch::view`], [`Batch::views`], [`Batch::shard`]), so a shard makes only its own.
#[derive(Clone, Debug)]
pub struct Batch {
    /// Each camera with its image size.
    cameras: Vec<(NamedCamera, u32, u32)>,
    turntable: u32,
}

impl Batch {
    /// The batch of `scene` with `turntable` orbiting views, at most [`MAX_TURNTABLE`].
    pub fn new(scene: &Scene, turntable: u32) -> Result<Batch> {
        let mut cameras = scene.views.clone();
        if cameras.is_empty() {
            cameras.push(NamedCamera { name: "camera".into(), camera: scene.camera });
        }
        let views = cameras.into_iter().map(|c| BatchCamera { width: scene.width, height: scene.height, camera: c });
        Batch::of_cameras(views.collect(), turntable)
    }

    /// The batch of `cameras` (a camera file's views, say: each at its own size) in
    /// order, then `turntable` views orbiting the first, at its size. An empty list is an
    /// error.
    pub fn of_cameras(cameras: Vec<BatchCamera>, turntable: u32) -> Result<Batch> {
        if turntable > MAX_TURNTABLE {
            return Err(Error::Usage(format!(
                "a turntable of {turntable} views; allowed: at most {MAX_TURNTABLE} (a view every {:.4}°)",
                360.0 / MAX_TURNTABLE as f64
            )));
        }
        if cameras.is_empty() {
            return Err(Error::Usage("a batch of no cameras: it needs at least one".into()));
        }
        let cameras = cameras.into_iter().map(|c| (c.camera, c.width, c.height)).collect();
        Ok(Batch { cameras, turntable })
    }

    /// How many views: the cameras and the turntable.
    pub fn len(&self) -> usize {
        self.cameras.len() + self.turntable as usize
    }

    /// Never: a batch has at least the scene's camera.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// View `index` (below [`Batch::len`]).
    pub fn view(&self, index: usize) -> BatchView {
        let (named, width, height) = match self.cameras.get(index) {
            Some(c) => c.clone(),
            None => {
                let (first, width, height) = &self.cameras[0];
                (orbit_camera(&first.camera, (index - self.cameras.len()) as u32, self.turntable), *width, *height)
            }
        };
        BatchView { index, name: named.name, view: View { camera: named.camera, width, height } }
    }

    /// Every view, in order, each made as the iterator reaches it.
    pub fn views(&self) -> impl Iterator<Item = BatchView> + '_ {
        (0..self.len()).map(|i| self.view(i))
    }

    /// The views of `shard`, in order: only they are made.
    pub fn shard(&self, shard: Shard) -> impl Iterator<Item = BatchView> + '_ {
        (shard.k..self.len()).step_by(shard.n).map(|i| self.view(i))
    }
}

/// A camera of a batch and the size of its images.
#[derive(Clone, Debug)]
pub struct BatchCamera {
    pub camera: NamedCamera,
    pub width: u32,
    pub height: u32,
}

/// Every view of the batch of `scene` with `turntable` orbiting views ([`Batch`]), made
/// at once; `turntable` is capped at [`MAX_TURNTABLE`].
pub fn views(scene: &Scene, turntable: u32) -> Vec<BatchView> {
    match Batch::new(scene, turntable.min(MAX_TURNTABLE)) {
        Ok(batch) => batch.views().collect(),
        Err(_) => Vec::new(),
    }
}

/// `n` cameras orbiting `camera`'s target: the eye turned about the axis through the
/// target along `up`, by 360°·k/n for k = 0 … n − 1, so that each keeps the first
/// camera's distance from the target and its height along `up`. Named `turntable-K`,
/// K zero-padded to the digits of n − 1. View 0 is `camera` itself, exactly.
pub fn turntable(camera: &Camera, n: u32) -> Vec<NamedCamera> {
    (0..n).map(|k| orbit_camera(camera, k, n)).collect()
}

/// View `k` of an `n`-view orbit ([`turntable`]).
fn orbit_camera(camera: &Camera, k: u32, n: u32) -> NamedCamera {
    let digits = n.saturating_sub(1).max(1).ilog10() as usize + 1;
    let eye = match k {
        // No turn: the camera's own eye, not one rounded through a rotation.
        0 => camera.eye,
        _ => {
            let turn = Quat::from_axis_angle(camera.up.normalize(), std::f32::consts::TAU * k as f32 / n as f32);
            camera.target + turn * (camera.eye - camera.target)
        }
    };
    // A posed camera's axes turn with it (the turn is the identity at view 0).
    let orientation = camera.orientation.map(|o| match k {
        0 => o,
        _ => {
            let turn = Quat::from_axis_angle(camera.up.normalize(), std::f32::consts::TAU * k as f32 / n as f32);
            crate::scene::Orientation { right: turn * o.right, up: turn * o.up, forward: turn * o.forward }
        }
    });
    NamedCamera { name: format!("turntable-{k:0digits$}"), camera: Camera { eye, orientation, ..*camera } }
}

/// Shard `k` of `n`: the views whose index is ≡ k (mod n).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole batch.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `K/N` with 0 ≤ K < N.
    fn from_str(s: &str) -> std::result::Result<Shard, String> {
        let parse = |part: &str| part.trim().parse::<usize>().ok();
        match s.split_once('/').map(|(k, n)| (parse(k), parse(n))) {
            Some((Some(k), Some(n))) if n >= 1 && k < n => Ok(Shard { k, n }),
            _ => Err(format!("`{s}` is not a shard; allowed: K/N with 0 <= K < N, e.g. 0/4")),
        }
    }
}

/// An output path in which `{name}` stands for the view's name and `{index}` (or
/// `{index:0W}`, zero-padded to W digits) for its index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputPattern {
    text: String,
}

impl OutputPattern {
    /// Checks the placeholders: anything else between braces is an error that lists them.
    pub fn new(text: &str) -> Result<OutputPattern> {
        let pattern = OutputPattern { text: text.to_string() };
        pattern.expand("x", 0)?;
        Ok(pattern)
    }

    /// Whether the pattern names each view's file differently.
    pub fn varies(&self) -> bool {
        self.expand("a", 0).ok() != self.expand("b", 1).ok()
    }

    /// The path of view `index`, named `name`.
    pub fn expand(&self, name: &str, index: usize) -> Result<PathBuf> {
        let bad = |what: &str| {
            Error::Usage(format!(
                "output path `{}`: {what}; allowed: {{name}}, {{index}}, {{index:0W}} (zero-padded to W digits, W \
                 1 to 20, e.g. {{index:04}}), and {{{{ or }}}} for a literal brace",
                self.text
            ))
        };
        let mut out = String::new();
        let mut rest = self.text.as_str();
        while let Some(at) = rest.find(['{', '}']) {
            out.push_str(&rest[..at]);
            let tail = &rest[at..];
            if tail.starts_with("{{") || tail.starts_with("}}") {
                out.push_str(&tail[..1]);
                rest = &tail[2..];
                continue;
            }
            if tail.starts_with('}') {
                return Err(bad("a `}` has no `{` (write `}}` for a literal one)"));
            }
            let close = tail.find('}').ok_or_else(|| bad("a `{` is not closed (write `{{` for a literal one)"))?;
            match &tail[1..close] {
                "name" => out.push_str(name),
                "index" => out.push_str(&index.to_string()),
                spec => match spec.strip_prefix("index:0").and_then(|w| w.parse::<usize>().ok()) {
                    Some(width) if (1..=20).contains(&width) => out.push_str(&format!("{index:0width$}")),
                    _ => return Err(bad(&format!("`{{{spec}}}` is not a placeholder"))),
                },
            }
            rest = &tail[close + 1..];
        }
        out.push_str(rest);
        Ok(PathBuf::from(out))
    }
}

/// One file a batch writes for each view: what it holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Output {
    /// The 8-bit color PNG.
    Color,
    /// An output plane (`gpu/planes.rs`: the unclamped linear color, the albedo, ...),
    /// as its row encodes it (frames with the plane in [`FrameOutputs::planes`]).
    Plane(PlaneId),
    /// The eye depth, one-channel (`Z`) 32-bit float OpenEXR (frames with
    /// [`FrameOutputs::surface`]).
    Depth,
    /// The world-space shading normals as a PNG of 0.5·n + 0.5 (frames with
    /// [`FrameOutputs::surface`]).
    Normals,
    /// Object ids, a 16-bit grey PNG: 0 background, k for the k-th object.
    ObjectIds,
    /// Material ids, a 16-bit grey PNG: 0 background, 1 + the material's index.
    MaterialIds,
    /// The coverage mask, an 8-bit grey PNG: 255 where a triangle is visible.
    Mask,
    /// A debug view of the rasterizer ([`debug_view`]); the overdraw view needs frames
    /// that count coverage ([`OutputPlan::counts_coverage`]).
    Debug(DebugView),
}

impl std::fmt::Display for Output {
    /// Its Rust name, in backticks, as [`PlanError`]'s messages name it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Output::Debug(kind) => write!(f, "`Output::Debug(DebugView::{kind:?})`"),
            Output::Plane(id) => write!(f, "`Output::Plane({})`", id.plane().api.trim_matches('`')),
            other => write!(f, "`Output::{other:?}`"),
        }
    }
}

/// Which output of which view of a batch a file holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileOwner {
    pub output: Output,
    /// The view's name and index ([`BatchView`]).
    pub view: String,
    pub index: usize,
}

/// Why an [`OutputPlan`] cannot write a batch's files, before anything renders. The
/// outputs are typed, so that a front end can name each its own way
/// ([`PlanError::describe`]); `Display` names them as Rust does ([`Output`]'s `Display`).
#[derive(Debug)]
pub enum PlanError {
    /// An output is listed twice.
    Repeated(Output),
    /// An output's path is not UTF-8 (a pattern is text).
    NotUtf8(Output),
    /// An output's path is not a valid pattern ([`OutputPattern::new`]'s error).
    Pattern { output: Output, source: Error },
    /// The batch has several views, and an output's path names the same file for all.
    SameFile { output: Output, path: String, views: usize },
    /// Two files of the batch are one file: two outputs of one view, or outputs of two
    /// views; `views` is the number of views in the batch.
    Collision { path: PathBuf, first: FileOwner, second: FileOwner, views: usize },
    /// Two paths that differ as text name one file (`a.png`, `./a.png`, a link to it,
    /// `/dev/stdout` and `-`), found by [`OutputPlan::check_files`].
    SameIdentity(Box<SameIdentity>),
    /// A file of the batch is one the scene was read from.
    Input { owner: FileOwner, path: PathBuf, input: Source },
    /// A file cannot be written: its directory is missing, not a directory or not
    /// writable, or the path is a directory.
    Destination { owner: FileOwner, path: PathBuf, problem: String },
}

/// Two files of a batch that are one file ([`PlanError::SameIdentity`]): which output of
/// which view each is, and its path as given.
#[derive(Debug)]
pub struct SameIdentity {
    pub first: FileOwner,
    pub first_path: PathBuf,
    pub second: FileOwner,
    pub second_path: PathBuf,
}

impl PlanError {
    /// The message, with each output named by `name` (the command line names its flag).
    pub fn describe(&self, name: impl Fn(Output) -> String) -> String {
        match self {
            PlanError::Repeated(output) => format!("{}: given twice", name(*output)),
            PlanError::NotUtf8(output) => format!("{}: the path is not UTF-8", name(*output)),
            PlanError::Pattern { output, source } => format!("{}: {source}", name(*output)),
            PlanError::SameFile { output, path, views } => format!(
                "{} `{path}`: the batch has {views} views, which would all write this one file; put {{name}} or \
                 {{index:04}} in the path",
                name(*output)
            ),
            PlanError::Collision { path, first, second, views: 1 } => format!(
                "{} and {} both name `{}`; give each output its own file",
                name(first.output),
                name(second.output),
                path.display()
            ),
            PlanError::Collision { path, first, second, .. } => format!(
                "{} of view `{}` and {} of view `{}` both name `{}`; give each output its own file",
                name(first.output),
                first.view,
                name(second.output),
                second.view,
                path.display()
            ),
            PlanError::SameIdentity(same) => {
                let SameIdentity { first, first_path, second, second_path } = same.as_ref();
                let of = |o: &FileOwner| {
                    if first.index == second.index {
                        String::new()
                    } else {
                        format!(" of view `{}`", o.view)
                    }
                };
                format!(
                    "{} `{}`{} and {} `{}`{} are the same file; give each output its own file",
                    name(first.output),
                    first_path.display(),
                    of(first),
                    name(second.output),
                    second_path.display(),
                    of(second)
                )
            }
            PlanError::Input { owner, path, input } => format!(
                "{} `{}` is {} (`{}`), which this run reads; refusing to overwrite an input",
                name(owner.output),
                path.display(),
                input.role,
                input.path.display()
            ),
            PlanError::Destination { owner, path, problem } => {
                format!("{} `{}`: {problem}; nothing was written", name(owner.output), path.display())
            }
        }
    }
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(|output| output.to_string()))
    }
}

impl std::error::Error for PlanError {}

impl From<PlanError> for Error {
    fn from(e: PlanError) -> Error {
        Error::Usage(e.to_string())
    }
}

/// The files a batch writes for each view: one path pattern per output, checked against
/// every view of the batch ([`OutputPlan::new`]).
#[derive(Clone, Debug)]
pub struct OutputPlan {
    outputs: Vec<(Output, OutputPattern)>,
    /// What the depth output measures.
    depth: DepthMeasure,
}

impl OutputPlan {
    /// The plan for `outputs`, each with its path pattern, for the batch of `views` (all
    /// of them, not one shard's: the files of all shards must differ). Each output may be
    /// listed once; with more than one view each path must name every view's file
    /// differently (`{name}`, `{index}`); and no two files of the batch may be one file.
    pub fn new(outputs: &[(Output, &Path)], views: &[BatchView]) -> std::result::Result<OutputPlan, PlanError> {
        OutputPlan::for_views(outputs, views.len(), views.iter().cloned())
    }

    /// [`OutputPlan::new`] for every view of `batch`, made one at a time: only the files'
    /// paths are kept while they are checked.
    pub fn for_batch(outputs: &[(Output, &Path)], batch: &Batch) -> std::result::Result<OutputPlan, PlanError> {
        OutputPlan::for_views(outputs, batch.len(), batch.views())
    }

    fn for_views(
        outputs: &[(Output, &Path)],
        count: usize,
        views: impl Iterator<Item = BatchView>,
    ) -> std::result::Result<OutputPlan, PlanError> {
        let mut planned: Vec<(Output, OutputPattern)> = Vec::new();
        for &(output, path) in outputs {
            if planned.iter().any(|(o, _)| *o == output) {
                return Err(PlanError::Repeated(output));
            }
            let text = path.to_str().ok_or(PlanError::NotUtf8(output))?;
            let pattern = OutputPattern::new(text).map_err(|source| PlanError::Pattern { output, source })?;
            if count > 1 && !pattern.varies() && path != Path::new("/dev/null") {
                return Err(PlanError::SameFile { output, path: text.to_string(), views: count });
            }
            planned.push((output, pattern));
        }
        let plan = OutputPlan { outputs: planned, depth: DepthMeasure::Axis };
        // Every file of the batch, once: two outputs of one view, or of two views, naming
        // the same file would overwrite one with the other. The map keeps each path with
        // its output and view index; names are made again only for a message.
        let mut owners: HashMap<PathBuf, (usize, usize)> = HashMap::new();
        let mut names: HashMap<usize, String> = HashMap::new();
        for view in views {
            for (k, (output, pattern)) in plan.outputs.iter().enumerate() {
                let path = pattern
                    .expand(&view.name, view.index)
                    .map_err(|source| PlanError::Pattern { output: *output, source })?;
                // A view's name alone must not turn a file into standard output.
                if path == Path::new("-") && pattern.varies() {
                    let message = format!(
                        "for view `{}` the path is `-`, which is standard output; rename the view or put more \
                         than {{name}} in the path",
                        view.name
                    );
                    return Err(PlanError::Pattern { output: *output, source: Error::Usage(message) });
                }
                // The null device may take any number of outputs.
                if path == Path::new("/dev/null") {
                    continue;
                }
                if let Some((first_k, first_index)) = owners.insert(path.clone(), (k, view.index)) {
                    let first_name = names.get(&first_index).cloned().unwrap_or_else(|| view.name.clone());
                    let first = FileOwner { output: plan.outputs[first_k].0, view: first_name, index: first_index };
                    let second = FileOwner { output: *output, view: view.name.clone(), index: view.index };
                    return Err(PlanError::Collision { path, first, second, views: count });
                }
            }
            names.insert(view.index, view.name);
        }
        Ok(plan)
    }

    /// Checks every file that `views` will write against the file system, before
    /// anything renders: that it can be written (its directory exists and is writable,
    /// and it is not a directory), that no two of them are one file however their paths
    /// are spelled (by device and inode, or by canonical directory and name for a file
    /// that does not exist yet; `-` is standard output), and that none is one of the
    /// scene's `inputs`. The null and full devices may be named by several outputs.
    pub fn check_files(&self, views: &[BatchView], inputs: &[Source]) -> std::result::Result<(), PlanError> {
        // The null and full devices keep nothing, so any number of outputs may name them.
        let sinks: Vec<FileId> =
            ["/dev/null", "/dev/full"].iter().filter_map(|p| file_identity(Path::new(p)).ok()).collect();
        let inputs: Vec<(FileId, &Source)> =
            inputs.iter().filter_map(|s| Some((file_identity(&s.path).ok()?, s))).collect();
        let mut writable: HashSet<PathBuf> = HashSet::new();
        let mut seen: HashMap<FileId, (PathBuf, FileOwner)> = HashMap::new();
        let files = self.files(views).map_err(|(output, source)| PlanError::Pattern { output, source })?;
        for (path, owner) in files {
            let id = destination(&path, &mut writable).map_err(|problem| PlanError::Destination {
                owner: owner.clone(),
                path: path.clone(),
                problem,
            })?;
            if sinks.contains(&id) {
                continue;
            }
            if let Some((_, input)) = inputs.iter().find(|(i, _)| *i == id) {
                return Err(PlanError::Input { owner, path, input: (*input).clone() });
            }
            if let Some((first_path, first)) = seen.get(&id) {
                return Err(PlanError::SameIdentity(Box::new(SameIdentity {
                    first: first.clone(),
                    first_path: first_path.clone(),
                    second: owner,
                    second_path: path,
                })));
            }
            seen.insert(id, (path, owner));
        }
        Ok(())
    }

    /// Whether every file of `view` exists already as a regular file (`--skip-existing`):
    /// files appear whole or not at all, so such a view was written completely. A view
    /// with an output to a stream or a device is never done.
    pub fn view_written(&self, view: &BatchView) -> Result<bool> {
        for (_, path) in self.paths(view)? {
            let target = out::follow_links(&path).map_err(|source| Error::Io { path: path.clone(), source })?;
            if path == Path::new("-") || !std::fs::metadata(&target).is_ok_and(|m| m.is_file()) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The outputs, in the order given.
    pub fn outputs(&self) -> impl Iterator<Item = Output> + '_ {
        self.outputs.iter().map(|(o, _)| *o)
    }

    pub fn contains(&self, output: Output) -> bool {
        self.outputs().any(|o| o == output)
    }

    /// What the frames must produce for these outputs ([`Renderer::set_outputs`]), the
    /// color PNG with the sRGB curve when `srgb`.
    ///
    /// [`Renderer::set_outputs`]: crate::Renderer::set_outputs
    pub fn frame_outputs(&self, srgb: bool) -> FrameOutputs {
        FrameOutputs {
            surface: self.contains(Output::Depth) || self.contains(Output::Normals),
            planes: PlaneSet::of(
                &self
                    .outputs()
                    .filter_map(|o| if let Output::Plane(id) = o { Some(id) } else { None })
                    .collect::<Vec<_>>(),
            ),
            srgb,
        }
    }

    /// Whether the frames must count the primitives covering each pixel (the overdraw
    /// debug view; [`Renderer::set_count_coverage`], which the pipeline backend cannot).
    ///
    /// [`Renderer::set_count_coverage`]: crate::Renderer::set_count_coverage
    pub fn counts_coverage(&self) -> bool {
        self.contains(Output::Debug(DebugView::Overdraw))
    }

    /// The plan with its depth output measuring `depth` (along the axis unless set).
    pub fn with_depth(self, depth: DepthMeasure) -> OutputPlan {
        OutputPlan { depth, ..self }
    }

    /// The text of a camera file at `path` in `format` holding `views`
    /// ([`camera_file::encode`]), each naming its color image relative to the file's
    /// folder (none where the image goes to standard output or the null device).
    pub fn camera_file(&self, path: &Path, format: CameraFormat, views: &[BatchView]) -> Result<String> {
        let folder = path.parent().unwrap_or(Path::new(""));
        let mut images = Vec::with_capacity(views.len());
        for view in views {
            let color = self.paths(view)?.into_iter().find(|(o, _)| *o == Output::Color).map(|(_, p)| p);
            let image = color
                .filter(|p| p != Path::new("-") && p != Path::new("/dev/null"))
                .map(|p| relative_path(&p, folder).to_string_lossy().into_owned());
            images.push(image);
        }
        let written: Vec<WrittenView> = views
            .iter()
            .zip(&images)
            .map(|(v, image)| WrittenView {
                name: &v.name,
                image: image.as_deref(),
                camera: &v.view.camera,
                width: v.view.width,
                height: v.view.height,
            })
            .collect();
        camera_file::encode(format, &written).map_err(|e| Error::Usage(format!("{}: {e}", path.display())))
    }

    /// The files of `view`, one per output, in the outputs' order.
    pub fn paths(&self, view: &BatchView) -> Result<Vec<(Output, PathBuf)>> {
        self.outputs.iter().map(|(output, pattern)| Ok((*output, pattern.expand(&view.name, view.index)?))).collect()
    }

    /// Every file of the batch of `views`, view by view, each with the output and view it
    /// belongs to.
    pub fn files(&self, views: &[BatchView]) -> std::result::Result<Vec<(PathBuf, FileOwner)>, (Output, Error)> {
        let mut files = Vec::with_capacity(views.len() * self.outputs.len());
        for view in views {
            for (output, pattern) in &self.outputs {
                let path = pattern.expand(&view.name, view.index).map_err(|e| (*output, e))?;
                files.push((path, FileOwner { output: *output, view: view.name.clone(), index: view.index }));
            }
        }
        Ok(files)
    }

    /// What the outputs need from `scene`, made once for the whole batch (empty where
    /// not asked for).
    pub fn owners(&self, scene: &Scene) -> Owners {
        Owners {
            objects: if self.contains(Output::ObjectIds) { scene.triangle_objects() } else { Vec::new() },
            materials: if self.contains(Output::MaterialIds) { scene.triangle_materials() } else { Vec::new() },
            binning: self.contains(Output::Debug(DebugView::Tiles)).then(|| CpuScene::new(scene)),
        }
    }

    /// Every file of `view`, encoded from `frame` (rendered with
    /// [`OutputPlan::frame_outputs`], and counting coverage where
    /// [`OutputPlan::counts_coverage`]): each path and its bytes. `owners` is
    /// [`OutputPlan::owners`] of the scene.
    pub fn encode(&self, view: &BatchView, frame: &Frame, owners: &Owners) -> Result<Vec<(PathBuf, Vec<u8>)>> {
        let mut files = Vec::with_capacity(self.outputs.len());
        for (output, path) in self.paths(view)? {
            let bytes = match output {
                Output::Color => out::encode_png(frame, &path)?,
                Output::Plane(id) => out::encode_plane(&path, frame, id)?,
                Output::Depth => match self.depth {
                    DepthMeasure::Axis => out::encode_depth_exr(&path, frame)?,
                    DepthMeasure::Ray => out::encode_ray_distance_exr(&path, frame, &view.view.camera)?,
                },
                Output::Normals => out::encode_normals_png(&path, frame)?,
                Output::ObjectIds => out::encode_id_png(&path, frame, &owners.objects, "object")?,
                Output::MaterialIds => out::encode_id_png(&path, frame, &owners.materials, "material")?,
                Output::Mask => out::encode_mask_png(&path, frame)?,
                Output::Debug(DebugView::Tiles) => {
                    let binning = owners.binning.as_ref().ok_or_else(|| {
                        Error::Misuse(format!(
                            "{}: the owners were made without the scene prepared for binning (by another plan?)",
                            path.display()
                        ))
                    })?;
                    let (counts, tiles) = cpu::tile_counts(binning, &view.view);
                    out::encode_rgb_png(&path, &debug_view::tiles(frame, &counts, tiles)?)?
                }
                Output::Debug(DebugView::Overdraw) => out::encode_rgb_png(&path, &debug_view::overdraw(frame)?)?,
                Output::Debug(DebugView::Triangles) => out::encode_rgb_png(&path, &debug_view::triangles(frame))?,
            };
            files.push((path, bytes));
        }
        Ok(files)
    }

    /// Encodes every file of `view` first ([`OutputPlan::encode`]), then writes them as
    /// one ([`output::write_files`](crate::output::write_files)): every temporary file is
    /// written before any is renamed over its target, so that an encoding or write error
    /// leaves every target as it was.
    pub fn write(&self, view: &BatchView, frame: &Frame, owners: &Owners) -> Result<()> {
        out::write_files(self.encode(view, frame, owners)?)
    }
}

/// `path` relative to the folder `dir`, by their components once both are absolute (no
/// link is followed): `out/a.png` from `out/` is `a.png`, from `cams/` `../out/a.png`.
pub fn relative_path(path: &Path, dir: &Path) -> PathBuf {
    use std::path::Component;
    let absolute = |p: &Path| {
        let p = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let mut parts: Vec<Component> = Vec::new();
        for c in p.components() {
            match c {
                Component::CurDir => {}
                Component::ParentDir if matches!(parts.last(), Some(Component::Normal(_))) => {
                    parts.pop();
                }
                c => parts.push(c),
            }
        }
        parts.into_iter().map(|c| c.as_os_str().to_owned()).collect::<Vec<_>>()
    };
    let (p, d) = (absolute(path), absolute(if dir.as_os_str().is_empty() { Path::new(".") } else { dir }));
    let common = p.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for part in &p[common..] {
        rel.push(part);
    }
    rel
}

/// What makes two paths one file: the device and inode of one that exists, else its
/// directory's canonical path and its name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum FileId {
    Inode(u64, u64),
    Path(PathBuf),
}

fn file_identity(path: &Path) -> std::io::Result<FileId> {
    use std::os::unix::fs::MetadataExt;
    let meta = std::fs::metadata(path)?;
    Ok(FileId::Inode(meta.dev(), meta.ino()))
}

/// The identity of the file that writing `path` would write, once it is known that it
/// can be written ([`out::destination`]); else what is wrong. `writable` holds the
/// directories already found writable.
fn destination(path: &Path, writable: &mut HashSet<PathBuf>) -> std::result::Result<FileId, String> {
    match out::destination(path, writable)? {
        out::Destination::Stdout => {
            Ok(file_identity(Path::new("/dev/stdout")).unwrap_or(FileId::Path(PathBuf::from("-"))))
        }
        out::Destination::Existing(target) => file_identity(&target).map_err(|e| e.to_string()),
        out::Destination::New(canonical) => Ok(FileId::Path(canonical)),
    }
}

/// What a plan's outputs need from the scene, made once for the whole batch
/// ([`OutputPlan::owners`]): per triangle the object and the material that own it (for
/// the id outputs), and the scene prepared for binning (for the tiles debug view).
pub struct Owners {
    objects: Vec<u32>,
    materials: Vec<u32>,
    binning: Option<CpuScene>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn relative_paths_walk_up_and_down_from_the_folder() {
        let p = |s: &'static str| Path::new(s);
        assert_eq!(relative_path(p("/data/out/a.png"), p("/data/out")), p("a.png"));
        assert_eq!(relative_path(p("/data/out/img/a.png"), p("/data/out")), p("img/a.png"));
        assert_eq!(relative_path(p("/data/out/a.png"), p("/data/cams")), p("../out/a.png"));
        assert_eq!(relative_path(p("/data/./x/../out/a.png"), p("/data/cams/")), p("../out/a.png"));
        assert_eq!(relative_path(p("out/a.png"), p("")), p("out/a.png"));
        assert_eq!(relative_path(p("out/a.png"), p("out")), p("a.png"));
    }

    #[test]
    fn patterns_put_name_and_index_into_the_path() {
        let p = OutputPattern::new("out/{name}-{index:04}.png").unwrap();
        assert_eq!(p.expand("side", 7).unwrap(), PathBuf::from("out/side-0007.png"));
        assert!(p.varies());
        assert_eq!(OutputPattern::new("{index}").unwrap().expand("a", 12).unwrap(), PathBuf::from("12"));
        assert!(!OutputPattern::new("out.png").unwrap().varies());
        for bad in ["{nam}.png", "{index:4}.png", "{name.png", "a}.png", "{index:00}.png", "{index:021}.png"] {
            let e = OutputPattern::new(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains("{name}"), "{e}");
            // The message lists every form that is allowed, the widths and the escapes.
            assert!(e.contains("{index:0W}") && e.contains("W 1 to 20") && e.contains("{{ or }}"), "{e}");
        }
        // Literal braces, doubled.
        let p = OutputPattern::new("{{set}}-{index:02}.png").unwrap();
        assert_eq!(p.expand("a", 3).unwrap(), PathBuf::from("{set}-03.png"));
        assert!(p.varies());
    }

    fn batch(names: &[&str]) -> Vec<BatchView> {
        let view = View { camera: Camera::default(), width: 8, height: 8 };
        names.iter().enumerate().map(|(index, name)| BatchView { index, name: name.to_string(), view }).collect()
    }

    fn plan(outputs: &[(Output, &str)], views: &[BatchView]) -> std::result::Result<OutputPlan, PlanError> {
        let outputs: Vec<(Output, &Path)> = outputs.iter().map(|(o, p)| (*o, Path::new(*p))).collect();
        OutputPlan::new(&outputs, views)
    }

    #[test]
    fn a_plan_names_each_view_s_files_by_its_patterns() {
        let views = batch(&["front", "side"]);
        let plan = plan(&[(Output::Color, "{name}.png"), (Output::Depth, "depth/{index:04}.exr")], &views).unwrap();
        assert_eq!(
            plan.paths(&views[1]).unwrap(),
            vec![(Output::Color, PathBuf::from("side.png")), (Output::Depth, PathBuf::from("depth/0001.exr"))]
        );
        let files = plan.files(&views).unwrap();
        assert_eq!(files.len(), 4);
        assert_eq!(files[2].0, PathBuf::from("side.png"));
        assert_eq!(files[2].1, FileOwner { output: Output::Color, view: "side".into(), index: 1 });
        assert_eq!(plan.outputs().collect::<Vec<_>>(), vec![Output::Color, Output::Depth]);
        // One view may write a plain path.
        assert!(OutputPlan::new(&[(Output::Color, Path::new("out.png"))], &views[..1]).is_ok());
    }

    #[test]
    fn a_batch_refuses_a_path_that_names_one_file_for_every_view() {
        let views = batch(&["a", "b", "c"]);
        let e = plan(&[(Output::Color, "{name}.png"), (Output::Depth, "depth.exr")], &views).unwrap_err();
        assert!(matches!(&e, PlanError::SameFile { output: Output::Depth, views: 3, .. }), "{e:?}");
        let text = e.to_string();
        assert!(text.contains("`Output::Depth` `depth.exr`") && text.contains("3 views") && text.contains("{name}"));
        // The command line names its flag instead.
        let flagged = e.describe(|o| if o == Output::Depth { "--depth".into() } else { o.to_string() });
        assert!(flagged.starts_with("--depth `depth.exr`: the batch has 3 views"), "{flagged}");
    }

    #[test]
    fn two_outputs_of_one_view_naming_one_file_collide() {
        let views = batch(&["only"]);
        let e =
            plan(&[(Output::Color, "a.png"), (Output::Normals, "b.png"), (Output::Mask, "a.png")], &views).unwrap_err();
        let PlanError::Collision { path, first, second, views: 1 } = &e else { panic!("{e:?}") };
        assert_eq!(path, &PathBuf::from("a.png"));
        assert_eq!((first.output, second.output), (Output::Color, Output::Mask));
        assert_eq!(
            e.to_string(),
            "`Output::Color` and `Output::Mask` both name `a.png`; give each output its own file"
        );
    }

    #[test]
    fn outputs_of_two_views_naming_one_file_collide() {
        // A camera named like a turntable view: `{name}` gives both one file.
        let views = batch(&["turntable-0", "b", "turntable-0"]);
        let e = plan(&[(Output::Color, "{name}.png")], &views).unwrap_err();
        let PlanError::Collision { first, second, views: 3, .. } = &e else { panic!("{e:?}") };
        assert_eq!((first.index, second.index), (0, 2));
        let text = e.to_string();
        assert!(text.contains("of view `turntable-0`") && text.contains("both name `turntable-0.png`"), "{text}");
        // With the index in the path they differ.
        assert!(plan(&[(Output::Color, "{index}-{name}.png")], &views).is_ok());
        // And an output of one view may collide with another output of another view.
        let views = batch(&["x", "y"]);
        let apart = [(Output::Color, "{name}.png"), (Output::Mask, "{index}.png"), (Output::Depth, "y{index}.exr")];
        assert!(plan(&apart, &views).is_ok(), "x.png, 0.png, y0.exr, y.png, 1.png, y1.exr differ");
        let e = plan(&[(Output::Color, "{name}.png"), (Output::Mask, "{index}.png")], &batch(&["1", "0"])).unwrap_err();
        let PlanError::Collision { first, second, .. } = &e else { panic!("{e:?}") };
        assert_eq!(
            (first.output, first.index, second.output, second.index),
            (Output::Mask, 0, Output::Color, 1),
            "{e}"
        );
    }

    #[test]
    fn a_plan_refuses_bad_patterns_and_repeated_outputs() {
        let views = batch(&["a"]);
        let hdr = Output::Plane(crate::planes::HDR);
        let e = plan(&[(Output::Color, "a.png"), (hdr, "{nme}.exr")], &views).unwrap_err();
        assert!(matches!(&e, PlanError::Pattern { output, .. } if *output == hdr), "{e:?}");
        assert!(e.to_string().starts_with("`Output::Plane(planes::HDR)`: output path `{nme}.exr`"), "{e}");
        let tiles = Output::Debug(DebugView::Tiles);
        let e = plan(&[(tiles, "t.png"), (Output::Color, "a.png"), (tiles, "u.png")], &views).unwrap_err();
        assert!(matches!(e, PlanError::Repeated(o) if o == tiles), "{e:?}");
        assert_eq!(e.to_string(), "`Output::Debug(DebugView::Tiles)`: given twice");
        // Into the library's error, as a usage error.
        assert!(matches!(Error::from(e), Error::Usage(_)));
    }

    #[test]
    fn a_plan_asks_frames_for_what_its_outputs_need() {
        let views = batch(&["a"]);
        let color = plan(&[(Output::Color, "a.png")], &views).unwrap();
        assert_eq!(color.frame_outputs(true), FrameOutputs { surface: false, planes: PlaneSet::EMPTY, srgb: true });
        assert!(!color.counts_coverage());
        let all = plan(
            &[
                (Output::Color, "a.png"),
                (Output::Normals, "n.png"),
                (Output::Plane(crate::planes::HDR), "h.exr"),
                (Output::Debug(DebugView::Overdraw), "o.png"),
            ],
            &views,
        )
        .unwrap();
        let hdr = PlaneSet::of(&[crate::planes::HDR]);
        assert_eq!(all.frame_outputs(false), FrameOutputs { surface: true, planes: hdr, srgb: false });
        assert!(all.counts_coverage());
        let depth = plan(&[(Output::Depth, "d.exr")], &views).unwrap();
        assert!(depth.frame_outputs(false).surface);
    }

    #[test]
    fn owners_are_made_only_for_the_outputs_that_need_them() {
        let mut scene = crate::scene::parse(
            "[[object]]\nshape = \"cube\"\n[[object]]\nshape = \"sphere\"\nsegments = 4\n",
            Path::new("s.toml"),
        )
        .unwrap();
        scene.width = 8;
        scene.height = 8;
        let views = batch(&["a"]);
        let none = plan(&[(Output::Color, "a.png")], &views).unwrap().owners(&scene);
        assert!(none.objects.is_empty() && none.materials.is_empty() && none.binning.is_none());
        let ids = plan(&[(Output::ObjectIds, "o.png"), (Output::Debug(DebugView::Tiles), "t.png")], &views)
            .unwrap()
            .owners(&scene);
        assert_eq!(ids.objects.len(), scene.triangle_count());
        assert_eq!((ids.objects[0], *ids.objects.last().unwrap()), (0, 1));
        assert!(ids.materials.is_empty() && ids.binning.is_some());
    }

    #[test]
    fn a_plan_encodes_every_file_of_a_view_or_none() {
        let views = batch(&["a"]);
        let frame = Frame {
            width: 2,
            height: 1,
            rgb: vec![0; 6],
            triangle: vec![crate::gpu::constants::NO_TRIANGLE; 2],
            depth: vec![1.0; 2],
            coverage: vec![0; 2],
            ..Frame::default()
        };
        let plan = plan(&[(Output::Color, "c.png"), (Output::Mask, "m.png")], &views).unwrap();
        let files =
            plan.encode(&views[0], &frame, &Owners { objects: vec![], materials: vec![], binning: None }).unwrap();
        assert_eq!(
            files.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>(),
            vec![PathBuf::from("c.png"), PathBuf::from("m.png")]
        );
        assert!(files.iter().all(|(_, bytes)| bytes.starts_with(b"\x89PNG")));
        // Depth the frame was not rendered with: the caller's mistake, and nothing encoded.
        let depth =
            OutputPlan::new(&[(Output::Color, Path::new("c.png")), (Output::Depth, Path::new("d.exr"))], &views)
                .unwrap();
        let e =
            depth.encode(&views[0], &frame, &Owners { objects: vec![], materials: vec![], binning: None }).unwrap_err();
        assert!(matches!(e, Error::Misuse(_)), "{e}");
    }

    #[test]
    fn shards_split_indices_without_overlap() {
        let shards: Vec<Shard> = (0..3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for i in 0..30 {
            assert_eq!(shards.iter().filter(|s| s.contains(i)).count(), 1);
        }
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().unwrap_err().contains("K/N"), "{bad}");
        }
    }

    #[test]
    fn a_turntable_keeps_distance_and_height() {
        let camera = Camera { eye: Vec3::new(3.0, 2.0, 4.0), target: Vec3::new(0.0, 1.0, 0.0), ..Camera::default() };
        let views = turntable(&camera, 12);
        assert_eq!(views.len(), 12);
        assert_eq!((views[0].name.as_str(), views[11].name.as_str()), ("turntable-00", "turntable-11"));
        for v in &views {
            let d = v.camera.eye - camera.target;
            assert!((d.length() - (camera.eye - camera.target).length()).abs() < 1e-5);
            assert!((v.camera.eye.y - camera.eye.y).abs() < 1e-5, "height along up");
        }
        // A quarter turn about +y takes +z to +x (right-handed).
        let quarter = views[3].camera.eye - camera.target;
        assert!((quarter - Vec3::new(4.0, 1.0, -3.0)).length() < 1e-4, "{quarter}");
    }
}
