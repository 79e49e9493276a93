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
//! buffer, timestamps, view buffer) for its whole life and its targets (attachments,
//! framebuffer, readback buffers) for as long as the extent and the outputs stay the same.

use std::sync::Arc;

use ash::vk;

use crate::backend::upload::{Readback, ViewBuffer, VulkanScene};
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

/// The attachments and readback buffers of one extent.
struct Targets {
    // The framebuffer goes first: it refers to the images' views.
    framebuffer: Framebuffer,
    color: Image,
    visibility: Image,
    _depth: Image,
    readback: Readback,
}

impl Targets {
    fn new(ctx: &Arc<Context>, pass: &RenderPass, extent: vk::Extent2D, outputs: FrameOutputs) -> Result<Self> {
        let attachment = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = Image::new(ctx, "pipeline color", extent, COLOR_FORMAT, attachment)?;
        let visibility = Image::new(ctx, "pipeline visibility", extent, VISIBILITY_FORMAT, attachment)?;
        let depth =
            Image::new(ctx, "pipeline depth", extent, DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT)?;
        Ok(Targets {
            framebuffer: Framebuffer::new(ctx, pass, &[&color, &visibility, &depth], extent)?,
            readback: Readback::image(ctx, extent.width, extent.height, outputs)?,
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
        VulkanScene::upload(&self.ctx, &mut self.commands, self.layout.set(bindings::SCENE.set), scene, false)
    }

    pub fn render(&mut self, scene: &VulkanScene, view: &View, outputs: FrameOutputs, frame: &mut Frame) -> Result<()> {
        let ctx = &self.ctx;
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
        if self.targets.as_ref().is_none_or(|t| !t.readback.fits(extent.width, extent.height, outputs)) {
            self.targets = None; // free the old ones first
            self.targets = Some(Targets::new(ctx, &self.pass, extent, outputs)?);
        }
        let targets = self.targets.as_ref().expect("just made");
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
        rec.copy_image_to_buffer(&targets.color, layout, &targets.readback.color);
        rec.copy_image_to_buffer(&targets.visibility, layout, &targets.readback.visibility);
        rec.barrier(commands::TRANSFER_WRITE, commands::HOST_READ);
        ts.mark(&rec, "readback");
        self.commands.submit_and_wait()?;
        targets.readback.fill(frame)?;
        frame.timings.clear();
        frame.timings.extend(self.timestamps.read()?);
        frame.stats = FrameStats { submissions: 1, ..FrameStats::default() };
        Ok(())
    }
}
