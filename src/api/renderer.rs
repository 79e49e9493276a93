//! The library API: a [`Renderer`] that lives across frames.
//!
//! ```no_run
//! use tilelight::{Renderer, RendererOptions, View};
//! let scene = tilelight::scene::load("examples/lecture.toml".as_ref())?;
//! let mut renderer = Renderer::new(&RendererOptions::default())?;   // device objects, once
//! let gpu_scene = renderer.upload(&scene)?;                          // scene data, once
//! let mut view = View::of(&scene);
//! for i in 0..36 {
//!     // Only the view changes between frames; no Vulkan object is created.
//!     view.camera.eye = glam::Quat::from_rotation_y((i as f32 * 10.0).to_radians()) * scene.camera.eye;
//!     let frame = renderer.render(&gpu_scene, &view)?;
//!     tilelight::output::write_png(format!("turntable-{i:02}.png").as_ref(), &frame)?;
//! }
//! # Ok::<(), tilelight::Error>(())
//! ```
//!
//! What lives how long:
//! - the **renderer** holds the device objects (context, pipelines, layouts, command
//!   buffer, timestamp queries, the view-constants buffer), built by [`Renderer::new`];
//! - a [`GpuScene`] holds the scene data (geometry, materials, lights), uploaded once by
//!   [`Renderer::upload`] and usable only with the renderer that uploaded it;
//! - the renderer's **targets** (images and intermediate buffers) are made at the first
//!   frame that needs them and kept while they fit: they follow the extent, the outputs
//!   asked for and the SSAA factor, and grow with the largest scene and tile-path load
//!   so far (`backend/compute/targets.rs`);
//! - an upload whose lights cast shadows renders the shadow maps into slim targets of
//!   their own, freed before it returns;
//! - a [`View`] (camera and image size) is the only per-frame upload.
//!
//! The CPU backend offers the same API, with host memory in place of the device.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use crate::backend::compute::ComputeRenderer;
use crate::backend::cpu::CpuScene;
use crate::backend::pipeline::PipelineRenderer;
use crate::backend::upload::VulkanScene;
use crate::backend::Backend;
use crate::error::{Error, Result, Setting};
use crate::gpu::frame::{Frame, FrameOutputs};
use crate::scene::{Scene, View};
use crate::vulkan::{Context, ContextDesc, DeviceSelector};

/// How to make a [`Renderer`].
#[derive(Clone, Debug)]
pub struct RendererOptions {
    pub backend: Backend,
    /// Enable the Khronos validation layers and record their messages
    /// ([`Renderer::take_messages`]).
    pub validation: bool,
    /// Which Vulkan device; the automatic choice ranks discrete, integrated, virtual, CPU.
    pub device: Option<DeviceSelector>,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions { backend: Backend::Compute, validation: false, device: None }
    }
}

enum Inner {
    Compute(Box<ComputeRenderer>),
    Pipeline(Box<PipelineRenderer>),
    Cpu,
}

/// Renders frames of uploaded scenes with one backend.
pub struct Renderer {
    id: u64,
    backend: Backend,
    ctx: Option<Arc<Context>>,
    inner: Inner,
    outputs: FrameOutputs,
    ssaa: u32,
    /// The frames begun and not finished, oldest first.
    begun: Vec<Begun>,
    next_ticket: u64,
    /// The cpu backend's frames to render into, kept from the frames finished.
    spare_frames: Vec<Frame>,
}

/// The most frames a renderer holds begun and not finished ([`Renderer::begin_frame`]).
pub const MAX_FRAMES_BEGUN: usize = 4;

/// A frame begun by [`Renderer::begin_frame`]: [`Renderer::finish_frame`] reads it back,
/// [`Renderer::cancel_frame`] drops it. Until then it holds its readback buffers (a frame
/// of them) on the renderer.
#[must_use = "a begun frame holds its buffers until it is finished or cancelled"]
#[derive(Debug)]
pub struct FrameTicket {
    renderer: u64,
    serial: u64,
}

/// A frame begun, as its renderer keeps it.
struct Begun {
    serial: u64,
    /// The uploaded scene it renders ([`GpuScene`]'s serial).
    scene: u64,
    ssaa: u32,
    /// The view's image size, for messages.
    size: (u32, u32),
    work: BegunWork,
}

enum BegunWork {
    /// The Vulkan backends' readback slot.
    Slot(usize),
    /// The cpu backend's frame, rendered when it was begun.
    Rendered(Box<Frame>),
}

enum SceneData {
    Vulkan(Box<VulkanScene>),
    Cpu(Box<CpuScene>),
}

impl SceneData {
    /// The scene's shadow maps (none for a scene without shadows, or on the pipeline
    /// backend, which refuses them).
    fn shadow_plan(&self) -> &crate::gpu::shadow::ShadowPlan {
        match self {
            SceneData::Vulkan(s) => &s.shadows,
            SceneData::Cpu(s) => &s.shadows,
        }
    }
}

/// A scene uploaded by one renderer, for that renderer's frames.
pub struct GpuScene {
    owner: u64,
    /// Unique to this upload: the frames begun of it name it.
    serial: u64,
    triangles: u64,
    lights: u32,
    /// Each object's world-space bounding box, for the per-view reach check
    /// (`scene::limits::check_reach`).
    corners: Vec<Option<[glam::Vec3; 8]>>,
    /// What the shadow maps cannot resolve whatever the view (compute and cpu backends).
    warnings: Vec<String>,
    /// Each object's mesh bounds in its own space (for `corners` after a move) and
    /// whether its back faces are culled.
    objects: Vec<(Option<[glam::Vec3; 2]>, bool)>,
    /// Whether some light casts shadows (their maps depend on where the objects are).
    shadows: bool,
    data: SceneData,
}

impl GpuScene {
    pub fn triangle_count(&self) -> u64 {
        self.triangles
    }

    /// What the scene's shadows will get wrong in every view, one line per light, naming
    /// the light and the object: an object nearer a light than its maps reach
    /// (`gpu::shadow::ShadowPlan::warnings`). Empty where nothing is expected to go wrong.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// What the shadows will get wrong in `view`, at most one per light: an object in
    /// view whose shadow map texels, there, are more than a quarter of its size and more
    /// than a pixel (`gpu::shadow::ShadowPlan::view_warnings`), with the maps fitted to
    /// the view as its frame fits them. Empty on the pipeline backend, which draws no
    /// shadows.
    pub fn view_warnings(&self, view: &View) -> Vec<crate::gpu::shadow::ShadowWarning> {
        let plan = self.data.shadow_plan();
        plan.view_warnings(&plan.fit(view), view)
    }

    pub fn light_count(&self) -> u32 {
        self.lights
    }
}

/// A mesh's bounds in its own space: the lowest and highest corner, or none for no
/// positions.
fn mesh_bounds(mesh: &crate::scene::Mesh) -> Option<[glam::Vec3; 2]> {
    let first = *mesh.positions.first()?;
    Some(mesh.positions.iter().fold([first, first], |[lo, hi], p| [lo.min(*p), hi.max(*p)]))
}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

impl Renderer {
    /// A renderer with its own Vulkan context (none for the cpu backend). When no device
    /// can be had, the error suggests the cpu backend.
    pub fn new(options: &RendererOptions) -> Result<Self> {
        let ctx = if options.backend.needs_vulkan() {
            let desc = ContextDesc { validation: options.validation, device: options.device.clone() };
            Some(Arc::new(Context::new(&desc).map_err(suggest_cpu)?))
        } else {
            None
        };
        Renderer::with_context(options.backend, ctx.as_ref())
    }

    /// A renderer on an existing context, so that several backends share one device.
    /// `ctx` may be `None` only for the cpu backend ([`Error::Misuse`] otherwise).
    pub fn with_context(backend: Backend, ctx: Option<&Arc<Context>>) -> Result<Self> {
        let need = || Error::Misuse(format!("backend `{backend}` needs a Vulkan context, and none was given"));
        let inner = match backend {
            Backend::Compute => Inner::Compute(Box::new(ComputeRenderer::new(ctx.ok_or_else(need)?)?)),
            Backend::Pipeline => Inner::Pipeline(Box::new(PipelineRenderer::new(ctx.ok_or_else(need)?)?)),
            Backend::Cpu => Inner::Cpu,
        };
        let ctx = if backend.needs_vulkan() { ctx.cloned() } else { None };
        Ok(Renderer {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            backend,
            ctx,
            inner,
            outputs: FrameOutputs::default(),
            ssaa: 1,
            begun: Vec::new(),
            next_ticket: 1,
            spare_frames: Vec::new(),
        })
    }

    /// One renderer per backend, the GPU ones sharing one Vulkan context (made only if a
    /// GPU backend is asked for).
    pub fn for_backends(backends: &[Backend], desc: &ContextDesc) -> Result<Vec<Renderer>> {
        let ctx = if backends.iter().any(|b| b.needs_vulkan()) {
            Some(Arc::new(Context::new(desc).map_err(suggest_cpu)?))
        } else {
            None
        };
        backends.iter().map(|&b| Renderer::with_context(b, ctx.as_ref())).collect()
    }

    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The Vulkan context (none for the cpu backend).
    pub fn context(&self) -> Option<&Arc<Context>> {
        self.ctx.as_ref()
    }

    /// Whether frames fill `Frame::coverage` (the primitives covering each pixel centre,
    /// before the depth test). The compute backend pays one more atomic per covered pixel
    /// for it, so it is off by default there (the counts are then 0); the cpu backend
    /// always counts, the pipeline backend never can (0).
    pub fn set_count_coverage(&mut self, on: bool) {
        if let Inner::Compute(r) = &mut self.inner {
            r.count_coverage = on;
        }
    }

    /// Whether the compute backend may shade with its subgroup variant (on by default):
    /// where the device's subgroups can shuffle and the pipeline can require them full,
    /// each light is read once per subgroup and handed round by shuffles; off, every
    /// invocation reads each light itself (the plain variant, which devices without
    /// those subgroups get anyway). Both give the same image; this is for comparing them.
    /// The next frame makes the pipeline it needs. Other backends ignore it.
    pub fn set_subgroup_shading(&mut self, on: bool) {
        if let Inner::Compute(r) = &mut self.inner {
            r.subgroup_shading = on;
        }
    }

    /// Whether the compute backend's tile path (the raster of large triangles) runs an
    /// invocation per column of a 16×16 tile rather than per pixel. The default is per
    /// column on CPU devices (lavapipe), which run a workgroup eight invocations at a time
    /// and repeat a tile's loop for each eight, and per pixel on GPUs, whose many lanes
    /// want many invocations. Both give the same image; this is for comparing them. Other
    /// backends ignore it.
    pub fn set_tile_columns(&mut self, on: bool) {
        if let Inner::Compute(r) = &mut self.inner {
            r.tile_columns = on;
        }
    }

    /// Whether the compute backend's tile path runs an invocation per column of a tile
    /// ([`Renderer::set_tile_columns`]); false on the other backends.
    pub fn tile_columns(&self) -> bool {
        matches!(&self.inner, Inner::Compute(r) if r.tile_columns)
    }

    /// Whether the compute backend shades `scene`'s frames with its subgroup variant
    /// ([`Renderer::set_subgroup_shading`]); false on the other backends.
    pub fn shades_with_subgroups(&self, scene: &GpuScene) -> bool {
        match (&self.inner, &scene.data) {
            (Inner::Compute(r), SceneData::Vulkan(s)) => r.shades_with_subgroups(s),
            _ => false,
        }
    }

    /// What the following frames produce besides the color image: eye depth and normals,
    /// the output planes (`gpu::planes`: the linear float color, the albedo, ...), the
    /// sRGB curve. The pipeline backend makes only the planes marked
    /// [`Plane::pipeline`](crate::planes::Plane::pipeline) (none yet: it has no float
    /// color targets), so asking it for another fails. Targets for them are made at the
    /// next frame.
    pub fn set_outputs(&mut self, outputs: FrameOutputs) -> Result<()> {
        if self.backend == Backend::Pipeline {
            if let Some(id) = outputs.planes.iter().find(|id| !id.plane().pipeline) {
                let plane = id.plane();
                return Err(Error::Unsupported(format!(
                    "the pipeline backend does not make the {} ({}); use the compute or cpu backend",
                    plane.what, plane.api
                )));
            }
        }
        self.outputs = outputs;
        Ok(())
    }

    /// Samples a pixel along each axis (SSAA), 1 to 4; 1 (one sample at the pixel centre)
    /// unless set. With N > 1 the frame renders N×N samples a pixel, on a regular grid at
    /// the centres of the pixel's N×N sub-squares, and a resolve pass box-filters their
    /// linear colors before quantizing; the triangle id, depths, normal and coverage count
    /// are the sample nearest the pixel centre's (sample (N/2, N/2) of the block), never
    /// averaged. The pipeline backend has no linear color to filter, so asking it for
    /// N > 1 fails.
    pub fn set_ssaa(&mut self, n: u32) -> Result<()> {
        let max = crate::gpu::constants::MAX_SSAA;
        if !(1..=max).contains(&n) {
            return Err(Error::Usage(format!(
                "SSAA of {n} ({}): allowed 1 to {max} samples a pixel along each axis",
                Setting::Ssaa
            )));
        }
        if n > 1 && self.backend == Backend::Pipeline {
            return Err(Error::Unsupported(format!(
                "the pipeline backend does not do SSAA ({}): it has no linear color to filter; use the compute or cpu \
                 backend",
                Setting::Ssaa
            )));
        }
        self.ssaa = n;
        Ok(())
    }

    /// What frames produce besides the color image ([`Renderer::set_outputs`]).
    pub fn outputs(&self) -> FrameOutputs {
        self.outputs
    }

    /// How long a frame (or an upload) may take on the device before it fails with
    /// [`crate::Error::Timeout`]; [`DEFAULT_FRAME_TIMEOUT`](crate::vulkan::DEFAULT_FRAME_TIMEOUT)
    /// unless set. Renderers made together by [`Renderer::for_backends`] share it. After
    /// a timeout the device may still be busy: the next frame (or dropping the renderer)
    /// first waits for that work, again up to the timeout; if it never finishes, the device
    /// is treated as lost, every later frame fails, and the Vulkan objects are left to the
    /// process's exit. The cpu backend has no device and no timeout.
    pub fn set_frame_timeout(&self, timeout: std::time::Duration) {
        if let Some(ctx) = &self.ctx {
            ctx.set_frame_timeout(timeout);
        }
    }

    /// Validation messages recorded since the last call (none without a context).
    pub fn take_messages(&self) -> Vec<String> {
        self.ctx.as_ref().map(|c| c.take_messages()).unwrap_or_default()
    }

    /// Puts the scene's geometry, materials and lights on the device, once. Its camera and
    /// output size are not part of it: they come with each [`View`]. For lights that cast
    /// shadows the compute backend renders their shadow maps here (they depend on the
    /// scene alone), the cpu backend builds its ray-casting hierarchy, and the pipeline
    /// backend refuses the scene ([`crate::Error::Unsupported`]).
    pub fn upload(&mut self, scene: &Scene) -> Result<GpuScene> {
        crate::scene::limits::check_scene(scene).map_err(crate::Error::TooLarge)?;
        let data = match &mut self.inner {
            Inner::Compute(r) => SceneData::Vulkan(Box::new(
                r.upload(scene).map_err(|e| e.while_waiting_for("the upload (its copies and shadow maps)"))?,
            )),
            Inner::Pipeline(r) => {
                SceneData::Vulkan(Box::new(r.upload(scene).map_err(|e| e.while_waiting_for("the upload"))?))
            }
            Inner::Cpu => SceneData::Cpu(Box::new(CpuScene::new(scene))),
        };
        let warnings = data.shadow_plan().warnings();
        Ok(GpuScene {
            owner: self.id,
            serial: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            triangles: scene.triangle_count() as u64,
            lights: scene.lights.len() as u32,
            corners: crate::scene::limits::object_corners(scene),
            warnings,
            objects: scene.objects.iter().map(|o| (mesh_bounds(&o.mesh), o.cull_back_faces)).collect(),
            shadows: scene.lights.iter().any(|l| l.casts_shadows()),
            data,
        })
    }

    /// Moves object `object` (its index in the scene's `objects`) of a scene this renderer
    /// uploaded to `model` (object to world), without uploading anything else: the next
    /// frames see it there. The compute and pipeline backends rewrite the object's
    /// transform on the device; the cpu backend rebuilds its prepared scene (its shadow
    /// rays' hierarchy is in world space). A scene whose lights cast shadows keeps its
    /// shadow maps from the upload on the compute backend, so there moving an object is
    /// [`Error::Unsupported`]: upload the scene again. A transform that is not finite or
    /// not invertible, or that puts the object beyond the world's limits, is an error.
    pub fn set_transform(&mut self, scene: &mut GpuScene, object: usize, model: glam::Mat4) -> Result<()> {
        if scene.owner != self.id {
            return Err(Error::Misuse(
                "this scene was uploaded by another renderer; move its objects with the one that renders it".into(),
            ));
        }
        if self.frames_begun(scene) > 0 {
            return Err(Error::Misuse(format!(
                "{} frames of this scene are begun and not finished; finish (or cancel) them before moving an \
                 object, or they would not render what they were begun with",
                self.frames_begun(scene)
            )));
        }
        let Some(&(bounds, cull_back_faces)) = scene.objects.get(object) else {
            return Err(Error::Usage(format!(
                "object {object}; the scene has {} objects (0 to {})",
                scene.objects.len(),
                scene.objects.len() as i64 - 1
            )));
        };
        if !model.is_finite() || model.determinant().abs() < 1e-30 {
            return Err(Error::Usage(format!(
                "object {object}: the transform {model} is not finite, or not invertible"
            )));
        }
        let corners = bounds.map(|[lo, hi]| {
            std::array::from_fn(|k| {
                let c = glam::Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                model.transform_point3(c)
            })
        });
        if let Some(c) = &corners {
            for p in c {
                crate::scene::limits::check_point("a corner of the moved object", *p)
                    .map_err(|e| Error::Usage(format!("object {object}: {e}")))?;
            }
        }
        match (&mut self.inner, &mut scene.data) {
            (Inner::Compute(_), SceneData::Vulkan(_)) if scene.shadows => {
                return Err(Error::Unsupported(
                    "moving an object of a scene whose lights cast shadows: the shadow maps were drawn at the upload;                      upload the scene again"
                        .into(),
                ))
            }
            (Inner::Compute(r), SceneData::Vulkan(s)) => {
                let entry = crate::gpu::pack::object_to_gpu(&crate::scene::Object {
                    mesh: Default::default(),
                    model,
                    cull_back_faces,
                });
                r.write_object(s, object, &entry).map_err(|e| e.while_waiting_for("the object's transform"))?;
            }
            (Inner::Pipeline(r), SceneData::Vulkan(s)) => {
                let entry = crate::gpu::pack::object_to_gpu(&crate::scene::Object {
                    mesh: Default::default(),
                    model,
                    cull_back_faces,
                });
                r.write_object(s, object, &entry).map_err(|e| e.while_waiting_for("the object's transform"))?;
            }
            (Inner::Cpu, SceneData::Cpu(s)) => {
                let mut moved = s.scene().clone();
                moved.objects[object].model = model;
                **s = CpuScene::new(&moved);
            }
            _ => return Err(Error::Internal("scene and renderer backends differ".into())),
        }
        scene.corners[object] = corners;
        Ok(())
    }

    /// Renders one view of a scene this renderer uploaded (one another renderer uploaded
    /// is [`Error::Misuse`]).
    pub fn render(&mut self, scene: &GpuScene, view: &View) -> Result<Frame> {
        let mut frame = Frame::default();
        self.render_into(scene, view, &mut frame)?;
        Ok(frame)
    }

    /// Renders one view into `frame`, reusing its arrays: with the same view size, a
    /// frame in the steady state creates no Vulkan object and allocates no device memory
    /// (on the host, only small per-frame vectors such as the pass timings, and the cpu
    /// backend's own work arrays). It is [`Renderer::begin_frame`] and
    /// [`Renderer::finish_frame`] at once, and may come between them.
    pub fn render_into(&mut self, scene: &GpuScene, view: &View, frame: &mut Frame) -> Result<()> {
        let ticket = self.begin_frame(scene, view)?;
        self.finish_frame(scene, ticket, frame)
    }

    /// Begins rendering one view of a scene this renderer uploaded, with its outputs and
    /// SSAA as they are now, without waiting for the device: the frame's work is submitted
    /// and [`Renderer::finish_frame`] reads it back. Beginning the next frame before
    /// finishing this one overlaps this one's readback (the host's copies out of mapped
    /// memory, and whatever the caller does with the frame) with the next one's rendering:
    ///
    /// ```no_run
    /// # use tilelight::{Frame, Renderer, RendererOptions, View};
    /// # let scene = tilelight::scene::load("examples/lecture.toml".as_ref())?;
    /// # let mut renderer = Renderer::new(&RendererOptions::default())?;
    /// # let gpu_scene = renderer.upload(&scene)?;
    /// # let views = vec![View::of(&scene); 8];
    /// let mut frame = Frame::default();
    /// let mut next = renderer.begin_frame(&gpu_scene, &views[0])?;
    /// for i in 0..views.len() {
    ///     let this = next;
    ///     if i + 1 < views.len() {
    ///         next = renderer.begin_frame(&gpu_scene, &views[i + 1])?; // renders meanwhile
    ///     }
    ///     renderer.finish_frame(&gpu_scene, this, &mut frame)?;
    ///     tilelight::output::write_png(format!("view-{i}.png").as_ref(), &frame)?;
    ///     # break;
    /// }
    /// # Ok::<(), tilelight::Error>(())
    /// ```
    ///
    /// One frame's work is on the device at a time: beginning a frame first waits for the
    /// one begun before it (not for its readback). At most [`MAX_FRAMES_BEGUN`] frames are
    /// begun and not finished ([`Error::Misuse`] beyond). The cpu backend renders the
    /// frame here, so there nothing overlaps. The view's errors (size, reach) come from
    /// here, and so does a timeout of an earlier frame (waited for again first), or of the
    /// detail shadow maps the view needs (rendered here, waited for); the frame's own
    /// device errors (a timeout, the device lost) come from its `finish_frame`.
    pub fn begin_frame(&mut self, scene: &GpuScene, view: &View) -> Result<FrameTicket> {
        if let Some(ctx) = &self.ctx {
            // A frame that timed out may still use the targets: wait for it (up to the
            // frame timeout) before anything touches them.
            ctx.settle()?;
        }
        if scene.owner != self.id {
            return Err(Error::Misuse(
                "this scene was uploaded by another renderer; upload it with the one that renders it".into(),
            ));
        }
        if self.begun.len() >= MAX_FRAMES_BEGUN {
            return Err(Error::Misuse(format!(
                "{MAX_FRAMES_BEGUN} frames are begun and not finished; finish (or cancel) one before beginning another"
            )));
        }
        view.check()?;
        crate::scene::limits::check_reach(&scene.corners, &view.camera).map_err(Error::InvalidView)?;
        let n = self.ssaa;
        let side = crate::scene::MAX_EXTENT;
        if n > 1 && (view.width * n > side || view.height * n > side) {
            return Err(Error::TooLarge(format!(
                "SSAA of {n} ({}) at {}x{} renders {}x{} samples; at most {side} samples a side",
                Setting::Ssaa,
                view.width,
                view.height,
                view.width * n,
                view.height * n
            )));
        }
        let outputs = self.outputs;
        let work = match (&mut self.inner, &scene.data) {
            (Inner::Compute(r), SceneData::Vulkan(s)) => {
                r.begin(s, view, outputs, n).map(BegunWork::Slot).map_err(|e| e.while_waiting_for("the frame"))
            }
            (Inner::Pipeline(r), SceneData::Vulkan(s)) => {
                r.begin(s, view, outputs).map(BegunWork::Slot).map_err(|e| e.while_waiting_for("the frame"))
            }
            (Inner::Cpu, SceneData::Cpu(s)) => {
                let mut frame = Box::new(self.spare_frames.pop().unwrap_or_default());
                crate::backend::cpu::render_view_ssaa(s, view, outputs, n, &mut frame);
                Ok(BegunWork::Rendered(frame))
            }
            _ => Err(Error::Internal("scene and renderer backends differ".into())),
        }
        .map_err(|e| samples_said(e, n, (view.width, view.height)))?;
        let serial = self.next_ticket;
        self.next_ticket += 1;
        let size = (view.width, view.height);
        self.begun.push(Begun { serial, scene: scene.serial, ssaa: n, size, work });
        Ok(FrameTicket { renderer: self.id, serial })
    }

    /// Reads the frame of `ticket` back into `frame`, reusing its arrays, after waiting for
    /// it where it is still rendering. `scene` is the one it was begun with (another is
    /// [`Error::Misuse`], and the frame is dropped). Frames may be finished in any order.
    pub fn finish_frame(&mut self, scene: &GpuScene, ticket: FrameTicket, frame: &mut Frame) -> Result<()> {
        let begun = self.take_begun(ticket)?;
        if begun.scene != scene.serial {
            let _ = self.drop_work(begun.work);
            return Err(Error::Misuse(
                "this frame was begun with another scene; finish it with the scene it renders".into(),
            ));
        }
        let n = begun.ssaa;
        let finished = match (&mut self.inner, &scene.data, begun.work) {
            (Inner::Compute(r), SceneData::Vulkan(s), BegunWork::Slot(slot)) => {
                r.finish(s, slot, frame).map_err(|e| e.while_waiting_for("the frame"))
            }
            (Inner::Pipeline(r), _, BegunWork::Slot(slot)) => {
                r.finish(slot, frame).map_err(|e| e.while_waiting_for("the frame"))
            }
            (Inner::Cpu, _, BegunWork::Rendered(mut rendered)) => {
                std::mem::swap(frame, &mut *rendered);
                self.spare_frames.push(*rendered);
                Ok(())
            }
            _ => Err(Error::Internal("scene and renderer backends differ".into())),
        };
        frame.ssaa = n;
        finished.map_err(|e| samples_said(e, n, begun.size))
    }

    /// Drops the frame of `ticket` unread, waiting for it where it is still rendering (so
    /// that its buffers are free after).
    pub fn cancel_frame(&mut self, ticket: FrameTicket) -> Result<()> {
        let begun = self.take_begun(ticket)?;
        self.drop_work(begun.work).map_err(|e| e.while_waiting_for("the frame"))
    }

    /// Drops every frame begun and not finished, those whose tickets were lost too,
    /// waiting for the one still rendering.
    pub fn cancel_frames(&mut self) -> Result<()> {
        let mut waited = Ok(());
        for begun in std::mem::take(&mut self.begun) {
            waited = waited.and(self.drop_work(begun.work));
        }
        waited.map_err(|e| e.while_waiting_for("the frame"))
    }

    /// How many frames are begun and not finished, of every scene.
    pub fn frames_begun_in_all(&self) -> usize {
        self.begun.len()
    }

    /// How many frames of `scene` are begun and not finished.
    pub fn frames_begun(&self, scene: &GpuScene) -> usize {
        self.begun.iter().filter(|b| b.scene == scene.serial).count()
    }

    fn take_begun(&mut self, ticket: FrameTicket) -> Result<Begun> {
        let index = (ticket.renderer == self.id)
            .then(|| self.begun.iter().position(|b| b.serial == ticket.serial))
            .flatten()
            .ok_or_else(|| Error::Misuse("this frame was begun by another renderer; finish it with that one".into()))?;
        Ok(self.begun.remove(index))
    }

    /// Drops a begun frame's work; the error of the wait for it, if that failed.
    fn drop_work(&mut self, work: BegunWork) -> Result<()> {
        match (&mut self.inner, work) {
            (Inner::Compute(r), BegunWork::Slot(slot)) => r.cancel(slot),
            (Inner::Pipeline(r), BegunWork::Slot(slot)) => r.cancel(slot),
            (_, BegunWork::Rendered(frame)) => {
                self.spare_frames.push(*frame);
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// An error of a frame rendered with SSAA: a limit met at the samples' size says so.
fn samples_said(e: Error, n: u32, (width, height): (u32, u32)) -> Error {
    match e {
        Error::TooLarge(what) if n > 1 => Error::TooLarge(format!(
            "{what}; with SSAA of {n} ({}) the passes render {n}x{n} samples a pixel: {}x{}",
            Setting::Ssaa,
            width * n,
            height * n
        )),
        e => e,
    }
}

fn suggest_cpu(e: Error) -> Error {
    match e {
        Error::NoLoader(_) | Error::NoDevice(_) => Error::NoDevice(format!(
            "{e}\nto render without Vulkan, use the cpu backend ({}), the CPU reference renderer",
            Setting::CpuBackend
        )),
        other => other,
    }
}
