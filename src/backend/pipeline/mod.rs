//! The pipeline backend: the same scene through Vulkan's graphics pipeline, headless.
//!
//! A vertex shader with the compute transform's arithmetic, the driver's own rasterizer
//! with a depth attachment, and a fragment shader that calls the same `lighting.glsl` as
//! the compute shading pass, so only rasterization (and attribute interpolation) differs.
//! It writes two images: color, and visibility with depth and triangle id (and the eye
//! depth and normal), as the compute backend's buffers hold them; the coverage count is 0
//! here, as the fixed-function raster does not report it. On lavapipe the rasterizer is llvmpipe's: an implementation of Vulkan's
//! rasterization rules written by other people, and so the oracle for coverage.
//!
//! Like the compute backend it keeps its device objects (render pass, pipeline, command
//! buffer, timestamps, view buffer) for its whole life, its targets (attachments,
//! framebuffer) for as long as the extent stays the same, and a readback set for each
//! frame begun and not finished (reused by later frames).

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use crate::backend::upload::{Readback, Readbacks, ViewBuffer, VulkanScene};
use crate::error::{Error, Result};
use crate::gpu::bindings;
use crate::gpu::constants as sc;
use crate::gpu::frame::{Frame, FrameOutputs, FrameStats};
use crate::gpu::shaders as spirv;
use crate::gpu::structs::ViewConstants;
use crate::scene::View;
use crate::vulkan::commands;
use crate::vulkan::graphics::{Framebuffer, GraphicsPipeline, RenderPass};
use crate::vulkan::{Commands, Context, Image, PipelineLayout, Timestamps};

const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UINT;
const VISIBILITY_FORMAT: vk::Format = vk::Format::R32G32B32A32_UINT;
const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The attachments of one extent.
struct Targets {
    // The framebuffer goes first: it refers to the images' views.
    framebuffer: Framebuffer,
    color: Image,
    visibility: Image,
    _depth: Image,
    extent: vk::Extent2D,
}

impl Targets {
    fn new(ctx: &Arc<Context>, pass: &RenderPass, extent: vk::Extent2D) -> Result<Self> {
        let attachment = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = Image::new(ctx, "pipeline color", extent, COLOR_FORMAT, attachment)?;
        let visibility = Image::new(ctx, "pipeline visibility", extent, VISIBILITY_FORMAT, attachment)?;
        let depth =
            Image::new(ctx, "pipeline depth", extent, DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT)?;
        Ok(Targets {
            framebuffer: Framebuffer::new(ctx, pass, &[&color, &visibility, &depth], extent)?,
            extent,
            color,
            visibility,
            _depth: depth,
        })
    }
}

pub struct PipelineRenderer {
    ctx: Arc<Context>,
    layout: PipelineLayout,
    pass: RenderPass,
    pipeline: GraphicsPipeline,
    commands: Commands,
    timestamps: Timestamps,
    view: ViewBuffer,
    targets: Option<Targets>,
    /// The readback sets of the frames begun and not finished, by slot.
    readbacks: Readbacks,
    /// The slot of the frame submitted and not yet waited for, and the frames completed
    /// and not finished: their timings, or the error.
    in_flight: Option<usize>,
    completed: HashMap<usize, Result<Vec<(&'static str, f64)>>>,
}

impl PipelineRenderer {
    pub fn new(ctx: &Arc<Context>) -> Result<Self> {
        if !ctx.info().graphics {
            return Err(Error::NoDevice(format!("device {} has no graphics queue", ctx.info().name)));
        }
        if !ctx.supports_optimal(DEPTH_FORMAT, vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT) {
            return Err(Error::NoDevice(format!("device {} has no D32_SFLOAT depth attachment", ctx.info().name)));
        }
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let layout = PipelineLayout::new(ctx, "graphics pipeline", stages, &[&bindings::SCENE, &bindings::VIEW])?;
        let pass = RenderPass::new(ctx, "scene pass", &[COLOR_FORMAT, VISIBILITY_FORMAT], DEPTH_FORMAT)?;
        let pipeline = GraphicsPipeline::new(
            ctx,
            "scene pipeline",
            &layout,
            &pass,
            2,
            spirv::PIPELINE_VERT,
            spirv::PIPELINE_FRAG,
        )?;
        Ok(PipelineRenderer {
            commands: Commands::new(ctx, "pipeline commands")?,
            timestamps: Timestamps::new(ctx, 3)?,
            view: ViewBuffer::new(ctx, layout.set(bindings::VIEW.set))?,
            targets: None,
            readbacks: Readbacks::default(),
            in_flight: None,
            completed: HashMap::new(),
            ctx: ctx.clone(),
            layout,
            pass,
            pipeline,
        })
    }

    /// Uploads a scene; one whose lights cast shadows is refused: this backend has no
    /// shadow maps (the compute backend draws them, the cpu backend casts rays).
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
        if let Some(i) = scene.lights.iter().position(|l| crate::gpu::shadow::layer_count(l) > 0) {
            return Err(Error::Unsupported(format!(
                "light[{i}] of the scene casts shadows (`shadows = true`), and the pipeline backend draws no \
                 shadows; render with the compute or cpu backend, or turn them off ({})",
                crate::error::Setting::NoShadows
            )));
        }
        self.complete();
        VulkanScene::upload(&self.ctx, &mut self.commands, self.layout.set(bindings::SCENE.set), scene, false)
    }

    /// Begins a frame of `view`: waits for the frame in flight (if any), then records and
    /// submits this one without waiting; its copies land in a readback set of its own,
    /// whose slot [`PipelineRenderer::finish`] takes.
    pub fn begin(&mut self, scene: &VulkanScene, view: &View, outputs: FrameOutputs) -> Result<usize> {
        self.complete();
        // A frame that timed out may still use what this one writes: wait for it (up to the
        // frame timeout) first.
        self.ctx.settle()?;
        let ctx = self.ctx.clone();
        ctx.check_extent(view.width, view.height)?;
        let [max_w, max_h] = ctx.info().max_framebuffer;
        if view.width > max_w || view.height > max_h {
            return Err(Error::TooLarge(format!(
                "{}x{} pixels: device {} renders framebuffers up to {max_w}x{max_h}",
                view.width,
                view.height,
                ctx.info().name
            )));
        }
        let extent = vk::Extent2D { width: view.width, height: view.height };
        if self.targets.as_ref().is_none_or(|t| t.extent != extent) {
            self.targets = None; // free the old ones first
            self.targets = Some(Targets::new(&ctx, &self.pass, extent)?);
        }
        let (w, h) = (extent.width, extent.height);
        let slot = self.readbacks.take(w, h, outputs, || Readback::image(&ctx, w, h, outputs))?;
        if let Err(e) = self.start(scene, view, outputs, slot) {
            self.readbacks.release(slot);
            return Err(e);
        }
        self.in_flight = Some(slot);
        Ok(slot)
    }

    /// Finishes the frame begun in `slot`: waits for it if it is still in flight, and fills
    /// `frame` from its readback set, which is then free.
    pub fn finish(&mut self, slot: usize, frame: &mut Frame) -> Result<()> {
        if self.in_flight == Some(slot) {
            self.complete();
        }
        let finished = (|| {
            let timings = self
                .completed
                .remove(&slot)
                .ok_or_else(|| Error::Internal(format!("the frame of slot {slot} finished before it completed")))??;
            self.readbacks.get(slot)?.fill(frame)?;
            frame.timings.clear();
            frame.timings.extend(timings);
            frame.stats = FrameStats { submissions: 1, ..FrameStats::default() };
            Ok(())
        })();
        self.completed.remove(&slot);
        self.readbacks.release(slot);
        finished
    }

    /// Drops the frame begun in `slot`, waiting for it where it is in flight (the error its
    /// completion met, if any: a failed wait, or on compute the tile path's).
    pub fn cancel(&mut self, slot: usize) -> Result<()> {
        if self.in_flight == Some(slot) {
            self.complete();
        }
        self.readbacks.release(slot);
        match self.completed.remove(&slot) {
            Some(Err(e)) => Err(e),
            _ => Ok(()),
        }
    }

    /// Waits for the frame in flight, if any, and keeps its timings (or the error) for its
    /// finish.
    fn complete(&mut self) {
        let Some(slot) = self.in_flight.take() else { return };
        let completion = self.commands.wait().and_then(|()| self.timestamps.read());
        self.completed.insert(slot, completion);
    }

    /// Records and submits the frame of `view` into readback slot `slot`, without waiting.
    fn start(&mut self, scene: &VulkanScene, view: &View, outputs: FrameOutputs, slot: usize) -> Result<()> {
        let targets = self.targets.as_ref().ok_or_else(|| Error::Internal("no pipeline targets".into()))?;
        let readback = self.readbacks.get(slot)?;
        let extent = targets.extent;
        let mut constants = ViewConstants::new(view);
        constants.flags |= outputs.view_flags();
        self.view.write(&constants)?;

        let background = scene.background_rgba8(outputs.srgb);
        let clears = [
            vk::ClearValue { color: vk::ClearColorValue { uint32: background } },
            vk::ClearValue { color: vk::ClearColorValue { uint32: [1.0f32.to_bits(), sc::NO_TRIANGLE, 0, 0] } },
            vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } },
        ];
        let rec = self.commands.begin()?;
        let ts = &mut self.timestamps;
        ts.reset(&rec);
        ts.mark(&rec, "start");
        rec.render_pass(&self.pass, &targets.framebuffer, &self.pipeline, extent, &clears, |rec| {
            rec.bind_sets(vk::PipelineBindPoint::GRAPHICS, &self.layout, 0, &[scene.set, self.view.set]);
            rec.draw(3 * scene.triangle_count());
        });
        ts.mark(&rec, "draw");
        let layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
        rec.copy_image_to_buffer(&targets.color, layout, &readback.color);
        rec.copy_image_to_buffer(&targets.visibility, layout, &readback.visibility);
        rec.barrier(commands::TRANSFER_WRITE, commands::HOST_READ);
        ts.mark(&rec, "readback");
        self.commands.submit()
    }
}

impl Drop for PipelineRenderer {
    /// A frame begun and not finished may still be rendering: it completes before the
    /// pipelines and buffers it uses go.
    fn drop(&mut self) {
        self.complete();
    }
}
