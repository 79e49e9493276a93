//! The compute backend: tiled rasterization and per-pixel Phong shading, all in
//! compute shaders. [`ComputeRenderer::render`] reads top to bottom as its passes:
//!
//! 1. transform: vertices to clip and world space;
//! 2. setup: clip, snap, cull, count triangles per tile;
//! 3. scan: tile-list lengths to list starts;
//! 4. scatter: triangle indices into the tile lists;
//! 5. raster: one workgroup per tile, nearest triangle per pixel into the visibility image;
//! 6. shade: Phong lighting per pixel from the visibility image into the color image;
//!
//! then both images are copied to host memory, all in one submission. The tile lists keep
//! their capacity from frame to frame; when setup counts more entries than they hold, the
//! scatter and raster skip their work, the host grows the lists and renders the frame
//! again, so no triangle is ever dropped. See ARCHITECTURE.md for the data between passes.

mod passes;
mod targets;

use std::sync::Arc;

use ash::vk;

use crate::bindings;
use crate::error::{Error, Result};
use crate::gpu_scene::{ViewBuffer, VulkanScene};
use crate::layout::ViewConstants;
use crate::render::Frame;
use crate::scene::View;
use crate::vulkan::commands;
use crate::vulkan::{Commands, ComputePipeline, Context, DescriptorPool, PipelineLayout, Timestamps};
use targets::Targets;

/// Tile-list entries a new renderer has room for before its first frame grows them.
const INITIAL_LIST_CAPACITY: u64 = 1 << 16;

/// The device objects of the compute path (built once) and the targets it renders into
/// (kept across frames).
pub struct ComputeRenderer {
    ctx: Arc<Context>,
    layout: PipelineLayout,
    transform: ComputePipeline,
    setup: ComputePipeline,
    scan: ComputePipeline,
    scatter: ComputePipeline,
    raster: ComputePipeline,
    shade: ComputePipeline,
    commands: Commands,
    timestamps: Timestamps,
    view: ViewBuffer,
    targets: Targets,
    _target_pool: DescriptorPool,
    target_set: vk::DescriptorSet,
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
            setup: passes::setup::pipeline(ctx, &layout)?,
            scan: passes::scan::pipeline(ctx, &layout)?,
            scatter: passes::scatter::pipeline(ctx, &layout)?,
            raster: passes::raster::pipeline(ctx, &layout)?,
            shade: passes::shade::pipeline(ctx, &layout)?,
            commands: Commands::new(ctx, "compute commands")?,
            timestamps: Timestamps::new(ctx, 8)?,
            view: ViewBuffer::new(ctx, layout.set(bindings::VIEW.set))?,
            targets: Targets::new(ctx, INITIAL_LIST_CAPACITY)?,
            _target_pool: target_pool,
            target_set,
            layout,
            ctx: ctx.clone(),
        })
    }

    /// Uploads a scene for this renderer.
    pub fn upload(&mut self, scene: &crate::scene::Scene) -> Result<VulkanScene> {
        VulkanScene::upload(&self.ctx, &mut self.commands, self.layout.set(bindings::SCENE.set), scene)
    }

    /// Renders `view` of `scene` into `frame`, reusing the frame's arrays.
    pub fn render(&mut self, scene: &VulkanScene, view: &View, frame: &mut Frame) -> Result<()> {
        self.ctx.check_extent(view.width, view.height)?;
        let constants = ViewConstants::new(view);
        self.targets.prepare(constants.extent, scene.vertex_count(), scene.triangle_count())?;
        self.view.write(&constants)?;
        let mut submissions = 0;
        let entries = loop {
            submissions += 1;
            self.targets.write_set(self.target_set)?;
            self.record_and_submit(scene, &constants)?;
            let (entries, wrapped) = self.targets.binning()?;
            if wrapped {
                return Err(Error::TooLarge(format!(
                    "the scene puts more than 2^32 (triangle, tile) pairs into the tile lists at {}x{}; \
                     render a smaller image or fewer large triangles",
                    view.width, view.height
                )));
            }
            if entries <= self.targets.list_capacity() {
                break entries;
            }
            if submissions >= 2 {
                return Err(Error::Internal(format!(
                    "the tile lists were grown for {entries} entries and still overflowed"
                )));
            }
            self.targets.grow_lists(entries)?;
        };
        self.targets.readback()?.fill(frame)?;
        frame.timings.clear();
        frame.timings.extend(self.timestamps.read()?);
        frame.stats = crate::render::FrameStats {
            submissions,
            list_entries: entries,
            list_capacity: self.targets.list_capacity(),
        };
        Ok(())
    }

    /// The frame's one submission: clears, the six passes, the readback copies.
    fn record_and_submit(&mut self, scene: &VulkanScene, view: &ViewConstants) -> Result<()> {
        let (vertices, triangles) = (scene.vertex_count(), scene.triangle_count());
        let rec = self.commands.begin()?;
        let ts = &mut self.timestamps;
        ts.reset(&rec);
        self.targets.record_clear(&rec)?;
        rec.bind_sets(vk::PipelineBindPoint::COMPUTE, &self.layout, 0, &[scene.set, self.view.set, self.target_set]);
        let pass_barrier = || rec.barrier(commands::COMPUTE_WRITE, commands::COMPUTE_READ_WRITE);
        ts.mark(&rec, "start");
        passes::transform::record(&rec, &self.transform, vertices);
        pass_barrier();
        ts.mark(&rec, "transform");
        passes::setup::record(&rec, &self.setup, triangles);
        pass_barrier();
        ts.mark(&rec, "setup");
        passes::scan::record(&rec, &self.scan);
        pass_barrier();
        ts.mark(&rec, "scan");
        passes::scatter::record(&rec, &self.scatter, triangles);
        pass_barrier();
        ts.mark(&rec, "scatter");
        passes::raster::record(&rec, &self.raster, view.tiles);
        pass_barrier();
        ts.mark(&rec, "raster");
        passes::shade::record(&rec, &self.shade, view.extent);
        ts.mark(&rec, "shade");
        self.targets.record_readback(&rec)?;
        ts.mark(&rec, "readback");
        self.commands.submit_and_wait()?;
        self.targets.submitted();
        Ok(())
    }
}
