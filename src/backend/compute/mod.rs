//! The compute backend: rasterization and per-pixel Phong shading, all in compute
//! shaders. [`ComputeRenderer::record_and_submit`] reads top to bottom as its passes:
//!
//! 1. transform: vertices to clip and world space;
//! 2. setup: snap, cull; a small triangle that needs no clipping is rasterized right there
//!    (one invocation walks its few pixels), any other is listed for the large setup,
//!    which (dispatched indirectly over the list) clips, snaps and culls it, rasterizes it
//!    if it is small after clipping, and else queues it as a primitive with jobs of up to
//!    `JOB_TILES` tiles;
//! 3. queue: the number of jobs becomes the tile path's indirect dispatch;
//! 4. tiles: one workgroup per job, one invocation per pixel of each of its tiles (per
//!    column of a tile on a CPU device, [`ComputeRenderer::tile_columns`]);
//! 5. cull (only for scenes with more lights than the uniform block holds): per screen
//!    tile, the point and spot lights that can reach what it shows;
//! 6. segments: every run of `SEGMENT_PIXELS` pixels of a row is listed as showing a
//!    triangle or not, and the two lists' lengths become two indirect dispatches;
//! 7. shade: Phong lighting per pixel of the listed segments that show a triangle, from
//!    the visibility buffer into the color image; background: the others' pixels get the
//!    background;
//! 8. resolve (SSAA only): every earlier pass worked on N×N samples a pixel as if they
//!    were pixels; each pixel's samples are box-filtered in linear color, then quantized;
//! 9. readback: the image, the visibility and the queue's counts are copied to host
//!    memory;
//!
//! all in one submission.
//! A scene whose lights cast shadows gets its lights' own shadow maps once, at upload:
//! passes 1 to 4 from each map's view, then the shadow store, one submission per map
//! ([`ComputeRenderer::render_shadow_maps`]). A frame whose view needs a light's detail
//! map renders it the same way before its own passes, where the view changed
//! ([`ComputeRenderer::fit_shadow_maps`]).
//! Both raster paths record a hit as a 64-bit atomic minimum of (depth bits, triangle id)
//! per pixel, so neither order nor path changes the result. The tile path's buffers keep
//! their capacity from frame to frame; when setup queues more than they hold, the tile
//! path does nothing, the host grows them and renders the frame again, so no triangle is
//! ever dropped. See ARCHITECTURE.md for the data between passes.

mod passes;
mod targets;

use std::collections::hash_map::{Entry, HashMap};
use std::sync::Arc;

use ash::vk;

use crate::backend::upload::{Readback, Readbacks, ViewBuffer, VulkanScene};
use crate::error::{Error, Result};
use crate::gpu::bindings;
use crate::gpu::constants::VIEW_SRGB;
use crate::gpu::frame::{Frame, FrameOutputs};
use crate::gpu::planes;
use crate::gpu::structs::{ShadowLayer, ViewConstants};
use crate::scene::View;
use crate::vulkan::commands;
use crate::vulkan::{Commands, ComputePipeline, Context, DescriptorPool, PipelineLayout, Timestamps};
use targets::{QueueStatus, Targets};

/// What one submission renders.
#[derive(Clone, Copy, Debug)]
enum Work {
    /// A frame of the view, copied into the readback set of slot `readback`, counting the
    /// primitives that cover each pixel where `count_coverage`.
    Frame { readback: usize, count_coverage: bool },
    /// One shadow map (the view constants are its light's view), of `texels` texels.
    ShadowMap { texels: u32 },
}

/// A frame begun and not yet finished.
struct Begun {
    view: View,
    outputs: FrameOutputs,
    ssaa: u32,
    count_coverage: bool,
    /// What it made, once it has completed.
    completion: Option<Result<Completion>>,
}

/// What a frame's submission made.
struct Completion {
    /// What it queued for the tile path; none where that overflowed the tile path's
    /// buffers (grown since), so the frame renders again.
    status: Option<QueueStatus>,
    timings: Vec<(&'static str, f64)>,
    submissions: u32,
}

/// Tile-path primitives and jobs a new renderer has room for before a frame grows them.
const INITIAL_PRIMS: u64 = 1 << 8;
const INITIAL_JOBS: u64 = 1 << 10;

/// The device objects of the compute path (built once) and the targets it renders into
/// (kept across frames).
pub struct ComputeRenderer {
    ctx: Arc<Context>,
    layout: PipelineLayout,
    transform: ComputePipeline,
    /// Setup and the tile path's two variants (an invocation per pixel of a tile, and per
    /// column), each by coverage counting and cutout.
    setup: passes::Raster,
    /// The large setup (the triangles setup listed: to clip, or large) and its queue.
    setup_large: passes::Raster,
    large_queue: ComputePipeline,
    queue: ComputePipeline,
    tiles: passes::Raster,
    tiles_columns: passes::Raster,
    cull: ComputePipeline,
    segments: ComputePipeline,
    segment_queue: ComputePipeline,
    background: ComputePipeline,
    resolve: ComputePipeline,
    shadow_store: ComputePipeline,
    /// One shading pipeline per variant an uploaded scene needed (made at upload).
    shade: HashMap<passes::shade::Variant, ComputePipeline>,
    commands: Commands,
    timestamps: Timestamps,
    view: ViewBuffer,
    targets: Targets,
    /// The readback sets of the frames begun and not finished, by slot.
    readbacks: Readbacks,
    begun: HashMap<usize, Begun>,
    /// The slot of the frame submitted and not yet waited for.
    in_flight: Option<usize>,
    /// The targets shadow maps are rendered with, made by the first upload with shadows
    /// and kept for the detail maps that frames render.
    map_targets: Option<Targets>,
    _target_pool: DescriptorPool,
    target_set: vk::DescriptorSet,
    /// Whether frames count the primitives covering each pixel (`Frame::coverage`).
    pub count_coverage: bool,
    /// Whether shading may use the subgroup variant where the device's subgroups serve it.
    pub subgroup_shading: bool,
    /// Whether the tile path runs an invocation per column of a tile rather than per
    /// pixel (the same image; by default on CPU devices, where it is the faster).
    pub tile_columns: bool,
    /// Whether the view of the frame being rendered gives some light detail shadow maps
    /// (set by [`ComputeRenderer::fit_shadow_maps`]): its shading compiles their lookup in.
    detail_maps: bool,
}

impl ComputeRenderer {
    /// Builds every pipeline, the command buffer, the timestamp queries and the view
    /// buffer once; frames then create nothing.
    pub fn new(ctx: &Arc<Context>) -> Result<Self> {
        let layout = PipelineLayout::new(
            ctx,
            "compute passes",
            vk::ShaderStageFlags::COMPUTE,
            &[&bindings::SCENE, &bindings::VIEW, &bindings::TARGETS],
        )?;
        let target_pool = DescriptorPool::new(ctx, "target descriptors", &[(&bindings::TARGETS, 1)])?;
        let target_set = target_pool.allocate(layout.set(bindings::TARGETS.set), "target set")?;
        Ok(ComputeRenderer {
            transform: passes::transform::pipeline(ctx, &layout)?,
            setup: passes::setup::pipelines(ctx, &layout)?,
            setup_large: passes::setup::large_pipelines(ctx, &layout)?,
            large_queue: passes::setup::large_queue_pipeline(ctx, &layout)?,
            queue: passes::queue::pipeline(ctx, &layout)?,
            tiles: passes::tiles::pipelines(ctx, &layout, false)?,
            tiles_columns: passes::tiles::pipelines(ctx, &layout, true)?,
            cull: passes::cull::pipeline(ctx, &layout)?,
            segments: passes::segments::pipeline(ctx, &layout)?,
            segment_queue: passes::segments::queue_pipeline(ctx, &layout)?,
            background: passes::background::pipeline(ctx, &layout)?,
            resolve: passes::resolve::pipeline(ctx, &layout)?,
            shadow_store: passes::shadow_store::pipeline(ctx, &layout)?,
            shade: HashMap::new(),
            commands: Commands::new(ctx, "compute commands")?,
            timestamps: Timestamps::new(ctx, 12)?,
            view: ViewBuffer::new(ctx, layout.set(bindings::VIEW.set))?,
            targets: Targets::new(ctx, INITIAL_PRIMS, INITIAL_JOBS)?,
            readbacks: Readbacks::default(),
            begun: HashMap::new(),
            in_flight: None,
            map_targets: None,
            _target_pool: target_pool,
            target_set,
            count_coverage: false,
            subgroup_shading: true,
            tile_columns: passes::tiles::columns_serve(ctx),
            detail_maps: false,
            layout,
            ctx: ctx.clone(),
        })
    }

    /// Uploads a scene for this renderer.
    /// Moves object `index` of `scene` (uploaded by this renderer): its entry of the
    /// objects array becomes `object`.
    pub fn write_object(
        &mut self,
        scene: &VulkanScene,
        index: usize,
        object: &crate::gpu::structs::Object,
    ) -> Result<()> {
        self.complete();
        scene.write_object(&self.ctx, &mut self.commands, index, object)
    }

    pub fn upload(&mut self, scene: &crate::scene::Scene) -> Result<VulkanScene> {
        self.complete();
        let uploaded =
            VulkanScene::upload(&self.ctx, &mut self.commands, self.layout.set(bindings::SCENE.set), scene, true)?;
        if uploaded.constants.flags & crate::gpu::constants::SCENE_CUTOUT != 0 {
            for raster in [&mut self.setup, &mut self.setup_large, &mut self.tiles, &mut self.tiles_columns] {
                raster.prepare_cutout(&self.ctx, &self.layout)?;
            }
        }
        // Both shading variants of a scene with shadows, with and without the detail maps'
        // lookup, so that no frame makes a pipeline whichever its view needs.
        for detail_maps in [false, uploaded.constants.flags & crate::gpu::constants::SCENE_SHADOWS != 0] {
            self.shading_pipeline(&uploaded, detail_maps)?;
        }
        let own: Vec<usize> = (0..uploaded.shadows.own_layers().len()).collect();
        self.render_shadow_maps(&uploaded, uploaded.shadows.layers(), &own)?;
        Ok(uploaded)
    }

    /// The shading pipeline for `scene`'s variant (for a view with detail shadow maps where
    /// `detail_maps`), made where this renderer has none yet (at upload, or at a frame after
    /// [`ComputeRenderer::subgroup_shading`] changed).
    fn shading_pipeline(&mut self, scene: &VulkanScene, detail_maps: bool) -> Result<&ComputePipeline> {
        let variant = self.shading_variant(scene, detail_maps);
        Ok(match self.shade.entry(variant) {
            Entry::Occupied(slot) => slot.into_mut(),
            Entry::Vacant(slot) => slot.insert(passes::shade::pipeline(&self.ctx, &self.layout, variant)?),
        })
    }

    /// Whether `scene`'s frames shade with the subgroup variant.
    pub fn shades_with_subgroups(&self, scene: &VulkanScene) -> bool {
        self.shading_variant(scene, false).subgroups()
    }

    /// The shading variant of `scene` with this renderer's settings, for a view that gives
    /// some light detail shadow maps where `detail_maps`.
    fn shading_variant(&self, scene: &VulkanScene, detail_maps: bool) -> passes::shade::Variant {
        passes::shade::Variant::of(&self.ctx, &scene.constants, self.subgroup_shading, detail_maps)
    }

    /// Renders the maps `which` of `layers` (the views of `scene`'s shadow maps, as its
    /// view buffer holds them) into its atlas, one submission a map: the raster passes from
    /// the map's view into the visibility buffer, then the shadow store. They are rendered
    /// with targets of their own (the visibility at the map's size, placeholders for what
    /// frames alone read), so the frames' targets stay as they are.
    fn render_shadow_maps(&mut self, scene: &VulkanScene, layers: &[ShadowLayer], which: &[usize]) -> Result<()> {
        if which.is_empty() {
            return Ok(());
        }
        let mut maps = match self.map_targets.take() {
            Some(maps) => maps,
            None => Targets::for_shadow_maps(&self.ctx, INITIAL_PRIMS, INITIAL_JOBS)?,
        };
        std::mem::swap(&mut self.targets, &mut maps);
        // The target set points at the frames' targets (or at nothing yet): write it for
        // the maps' targets.
        self.targets.invalidate_set();
        let rendered = (|| {
            for &index in which {
                let layer = &layers[index];
                let size = layer.size;
                let constants = ViewConstants::shadow_map(layer, index as u32);
                self.ctx.check_extent(size, size)?;
                self.targets.prepare(
                    constants.extent,
                    scene.vertex_count(),
                    scene.triangle_count(),
                    FrameOutputs::default(),
                    1,
                    false,
                )?;
                self.view.write(&constants)?;
                self.submit_until_fits(scene, &constants, Work::ShadowMap { texels: size * size })?;
            }
            Ok(())
        })();
        std::mem::swap(&mut self.targets, &mut maps);
        self.map_targets = Some(maps);
        // The target set pointed at the maps' targets: the next frame writes it again.
        self.targets.invalidate_set();
        rendered
    }

    /// Fits `scene`'s detail shadow maps to `view` and renders those whose view changed
    /// since the last frame (none where the view is the same, or needs none).
    fn fit_shadow_maps(&mut self, scene: &VulkanScene, view: &View) -> Result<()> {
        self.detail_maps = false;
        if scene.shadows.own_layers().is_empty() {
            return Ok(());
        }
        let layers = scene.shadows.fit(view);
        self.detail_maps = layers[..scene.shadows.own_layers().len()].iter().any(|l| l.detail != 0);
        let lock = || scene.shadow_views.lock().map_err(|_| Error::Internal("the shadow views' lock".into()));
        let changed = lock()?.update(&layers)?;
        let rendered = self.render_shadow_maps(scene, &layers, &changed);
        if rendered.is_err() {
            lock()?.forget(&changed);
        }
        rendered
    }

    /// Begins a frame of `view` (`ssaa`: samples a pixel along each axis; the passes then
    /// render the view at `ssaa` times its size, and the resolve pass filters the samples
    /// into the image). It waits for the frame in flight (if any), then records and
    /// submits this one without waiting for it; its copies land in a readback set of its
    /// own, whose slot [`ComputeRenderer::finish`] takes. The next frame may begin before
    /// this one is finished: it renders while the host reads this one back.
    pub fn begin(&mut self, scene: &VulkanScene, view: &View, outputs: FrameOutputs, ssaa: u32) -> Result<usize> {
        self.complete();
        // A frame that timed out may still use what this one writes: wait for it (up to the
        // frame timeout) first.
        self.ctx.settle()?;
        let count_coverage = self.count_coverage;
        let slot = self.start(scene, view, outputs, ssaa, count_coverage, None)?;
        let begun = Begun { view: *view, outputs, ssaa, count_coverage, completion: None };
        self.begun.insert(slot, begun);
        self.in_flight = Some(slot);
        Ok(slot)
    }

    /// Finishes the frame begun in `slot`: waits for it if it is still in flight, renders
    /// it again where the tile path's buffers were too small for it (they have grown
    /// since), and fills `frame` from its readback set, which is then free.
    pub fn finish(&mut self, scene: &VulkanScene, slot: usize, frame: &mut Frame) -> Result<()> {
        if self.in_flight == Some(slot) {
            self.complete();
        }
        let finished = self.finished(scene, slot, frame);
        self.begun.remove(&slot);
        self.readbacks.release(slot);
        finished
    }

    /// Drops the frame begun in `slot`, waiting for it where it is in flight (the error its
    /// completion met, if any: a failed wait, or on compute the tile path's).
    pub fn cancel(&mut self, slot: usize) -> Result<()> {
        if self.in_flight == Some(slot) {
            self.complete();
        }
        let begun = self.begun.remove(&slot);
        self.readbacks.release(slot);
        match begun.and_then(|b| b.completion) {
            Some(Err(e)) => Err(e),
            _ => Ok(()),
        }
    }

    fn finished(&mut self, scene: &VulkanScene, slot: usize, frame: &mut Frame) -> Result<()> {
        let begun = self.begun.get_mut(&slot).ok_or_else(|| Error::Internal(format!("no frame in slot {slot}")))?;
        let (view, outputs, ssaa, count_coverage) = (begun.view, begun.outputs, begun.ssaa, begun.count_coverage);
        let mut completion = begun
            .completion
            .take()
            .ok_or_else(|| Error::Internal(format!("the frame of slot {slot} finished before it completed")))??;
        if completion.status.is_none() {
            // The tile path overflowed (and has grown): render the frame again, alone.
            self.complete();
            self.ctx.settle()?;
            self.start(scene, &view, outputs, ssaa, count_coverage, Some(slot))?;
            self.in_flight = Some(slot);
            self.complete();
            let again = self.begun.get_mut(&slot).and_then(|b| b.completion.take());
            let again = again.ok_or_else(|| Error::Internal("the frame rendered again did not complete".into()))??;
            let status = again.status.ok_or_else(|| {
                Error::Internal("the tile path was grown for the frame's load and still overflowed".into())
            })?;
            completion = Completion { status: Some(status), submissions: 2, ..again };
        }
        let Some(status) = completion.status else {
            return Err(Error::Internal("a frame finished that overflowed the tile path".into()));
        };
        self.readbacks.get(slot)?.fill(frame)?;
        frame.timings.clear();
        frame.timings.extend(completion.timings);
        frame.stats = crate::gpu::frame::FrameStats {
            submissions: completion.submissions,
            large_setup: status.large,
            tile_prims: status.prims,
            tile_jobs: status.jobs,
            shaded_segments: status.shaded_segments,
        };
        Ok(())
    }

    /// Records and submits the frame of `view` into readback slot `slot` (none: a free one
    /// it takes, once the targets are made, so that their limits are met first), without
    /// waiting; the slot.
    fn start(
        &mut self,
        scene: &VulkanScene,
        view: &View,
        outputs: FrameOutputs,
        ssaa: u32,
        count_coverage: bool,
        slot: Option<usize>,
    ) -> Result<usize> {
        let samples = View { width: view.width * ssaa, height: view.height * ssaa, ..*view };
        self.ctx.check_extent(samples.width, samples.height)?;
        self.fit_shadow_maps(scene, view)?;
        self.shading_pipeline(scene, self.detail_maps)?;
        let mut constants = ViewConstants::new(&samples);
        constants.flags |= outputs.view_flags();
        constants.ssaa = ssaa;
        if ssaa > 1 {
            // The resolve filters the samples' linear color into the image, and each plane
            // asked for into its resolved image.
            constants.flags |= crate::gpu::planes::HDR.store_flag();
            constants.flags |= outputs.planes.iter().fold(0, |bits, id| bits | id.resolve_flag());
        }
        let culled = scene.constants.flags & crate::gpu::constants::SCENE_CULLED != 0;
        self.targets.prepare(constants.extent, scene.vertex_count(), scene.triangle_count(), outputs, ssaa, culled)?;
        self.view.write(&constants)?;
        self.targets.write_set(self.target_set)?;
        let (ctx, [w, h]) = (self.ctx.clone(), [view.width, view.height]);
        let taken = match slot {
            Some(slot) => slot,
            None => self.readbacks.take(w, h, outputs, || Readback::packed(&ctx, w, h, outputs))?,
        };
        let submitted = self.record_and_submit(scene, &constants, Work::Frame { readback: taken, count_coverage });
        match submitted {
            Ok(()) => Ok(taken),
            Err(e) => {
                if slot.is_none() {
                    self.readbacks.release(taken);
                }
                Err(e)
            }
        }
    }

    /// Waits for the frame in flight, if any, and keeps what it made for its finish: its
    /// timings and the tile path's status, or that the tile path overflowed (it is grown
    /// now, so the frame renders again at its finish), or the error.
    fn complete(&mut self) {
        let Some(slot) = self.in_flight.take() else { return };
        let completion = (|| {
            self.commands.wait()?;
            self.targets.submitted();
            let status = self.targets.status()?;
            let extent = self.begun.get(&slot).map_or([0, 0], |b| [b.view.width, b.view.height]);
            if status.wrapped {
                return Err(Error::TooLarge(format!(
                    "the scene queues more than 2^32 tile-path jobs at {}x{}; render a smaller image or fewer \
                     large triangles",
                    extent[0], extent[1]
                )));
            }
            let timings = self.timestamps.read()?;
            if self.targets.fits(&status) {
                return Ok(Completion { status: Some(status), timings, submissions: 1 });
            }
            self.targets.grow(&status)?;
            Ok(Completion { status: None, timings, submissions: 1 })
        })();
        if let Some(begun) = self.begun.get_mut(&slot) {
            begun.completion = Some(completion);
        }
    }

    /// Submits a shadow map until the tile path's buffers held everything setup queued
    /// (growing them in between, at most once), waiting for each submission.
    fn submit_until_fits(&mut self, scene: &VulkanScene, view: &ViewConstants, work: Work) -> Result<()> {
        let mut submissions = 0;
        loop {
            submissions += 1;
            self.targets.write_set(self.target_set)?;
            self.record_and_submit(scene, view, work)?;
            self.commands.wait()?;
            self.targets.submitted();
            let status = self.targets.status()?;
            if status.wrapped {
                return Err(Error::TooLarge(format!(
                    "a shadow map of {}x{} texels queues more than 2^32 tile-path jobs; fewer large triangles",
                    view.extent[0], view.extent[1]
                )));
            }
            if self.targets.fits(&status) {
                return Ok(());
            }
            if submissions >= 2 {
                return Err(Error::Internal(format!("the tile path was grown for {status:?} and still overflowed")));
            }
            self.targets.grow(&status)?;
        }
    }

    /// One submission: clears, the raster passes, then for a frame the shading passes and
    /// the readback copies, for a shadow map the shadow store.
    fn record_and_submit(&mut self, scene: &VulkanScene, view: &ViewConstants, work: Work) -> Result<()> {
        let (vertices, triangles) = (scene.vertex_count(), scene.triangle_count());
        let variant = self.shading_variant(scene, self.detail_maps);
        let count_coverage = matches!(work, Work::Frame { count_coverage: true, .. });
        let cutout = scene.constants.flags & crate::gpu::constants::SCENE_CUTOUT != 0;
        let setup = self.setup.get(count_coverage, cutout)?;
        let setup_large = self.setup_large.get(count_coverage, cutout)?;
        let tiles = if self.tile_columns { &self.tiles_columns } else { &self.tiles }.get(count_coverage, cutout)?;
        let rec = self.commands.begin()?;
        let ts = &mut self.timestamps;
        ts.reset(&rec);
        let background =
            matches!(work, Work::Frame { .. }).then(|| scene.background_rgba8(view.flags & VIEW_SRGB != 0));
        self.targets.record_clear(&rec, count_coverage, background)?;
        rec.bind_sets(vk::PipelineBindPoint::COMPUTE, &self.layout, 0, &[scene.set, self.view.set, self.target_set]);
        let pass_barrier = || rec.barrier(commands::COMPUTE_WRITE, commands::COMPUTE_AND_INDIRECT);
        ts.mark(&rec, "start");
        passes::transform::record(&rec, &self.transform, vertices);
        pass_barrier();
        ts.mark(&rec, "transform");
        passes::setup::record(&rec, setup, triangles);
        pass_barrier();
        ts.mark(&rec, "setup");
        // The queue buffer: the counts and indirect dispatches the passes hand on.
        let queue = self.targets.queue();
        passes::setup::record_large(&rec, &self.large_queue, setup_large, queue, targets::LARGE_DISPATCH_OFFSET);
        pass_barrier();
        ts.mark(&rec, "setup large");
        passes::queue::record(&rec, &self.queue);
        pass_barrier();
        passes::tiles::record(&rec, tiles, queue, targets::DISPATCH_OFFSET);
        pass_barrier();
        ts.mark(&rec, "tiles");
        if let Work::ShadowMap { texels } = work {
            passes::shadow_store::record(&rec, &self.shadow_store, texels);
            // The frames that follow read the map, the next submission clears the visibility,
            // and the queue's counters are copied for the host.
            let later = (
                vk::PipelineStageFlags::ALL_COMMANDS,
                vk::AccessFlags::from_raw(
                    vk::AccessFlags::SHADER_READ.as_raw() | vk::AccessFlags::TRANSFER_READ.as_raw(),
                ),
            );
            rec.barrier(commands::COMPUTE_WRITE, later);
            ts.mark(&rec, "shadow store");
            self.targets.record_queue_copy(&rec);
            rec.barrier(commands::TRANSFER_WRITE, commands::HOST_READ);
            return self.commands.submit();
        }
        if scene.constants.flags & crate::gpu::constants::SCENE_CULLED != 0 {
            passes::cull::record(&rec, &self.cull, view.tile_total);
            pass_barrier();
            ts.mark(&rec, "cull");
        }
        let shade = self
            .shade
            .get(&variant)
            .ok_or_else(|| Error::Internal("a frame recorded before its shading pipeline was made".into()))?;
        passes::segments::record(&rec, &self.segments, &self.segment_queue, view.extent);
        pass_barrier();
        ts.mark(&rec, "segments");
        // Shading and the background write different pixels: no barrier between them.
        passes::shade::record(&rec, shade, queue, targets::SHADE_DISPATCH_OFFSET);
        ts.mark(&rec, "shade");
        // The color image was cleared to the background, and the host reads the surface
        // (eye depth, normal) of hit pixels only: only a view that stores an output plane
        // needs the background pass.
        if view.flags & planes::STORE_FLAGS != 0 {
            passes::background::record(&rec, &self.background, queue, targets::BACKGROUND_DISPATCH_OFFSET);
            ts.mark(&rec, "background");
        }
        if view.ssaa > 1 {
            pass_barrier();
            passes::resolve::record(&rec, &self.resolve, [view.extent[0] / view.ssaa, view.extent[1] / view.ssaa]);
            ts.mark(&rec, "resolve");
        }
        let Work::Frame { readback, .. } = work else {
            return Err(Error::Internal("a shadow map recorded as a frame".into()));
        };
        self.targets.record_readback(&rec, count_coverage, self.readbacks.get(readback)?)?;
        ts.mark(&rec, "readback");
        self.commands.submit()
    }
}

impl Drop for ComputeRenderer {
    /// A frame begun and not finished may still be rendering: it completes before the
    /// pipelines and buffers it uses go.
    fn drop(&mut self) {
        self.complete();
    }
}
