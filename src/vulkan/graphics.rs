//! The graphics-pipeline objects the pipeline backend needs: a render pass, a
//! framebuffer, and a pipeline with vertex and fragment stages.

use std::sync::Arc;

use ash::vk;

use super::{shader, Context, Image, PipelineLayout};
use crate::error::{Result, VkResultExt};

/// A single-subpass render pass: color attachments cleared, stored and left in
/// `TRANSFER_SRC_OPTIMAL` for readback, plus a cleared, discarded depth attachment.
pub struct RenderPass {
    ctx: Arc<Context>,
    pub(super) raw: vk::RenderPass,
}

impl RenderPass {
    pub fn new(ctx: &Arc<Context>, name: &str, colors: &[vk::Format], depth: vk::Format) -> Result<Self> {
        let mut attachments: Vec<vk::AttachmentDescription> = colors
            .iter()
            .map(|&format| {
                vk::AttachmentDescription::default()
                    .format(format)
                    .samples(vk::SampleCountFlags::TYPE_1)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                    .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                    .initial_layout(vk::ImageLayout::UNDEFINED)
                    .final_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
            })
            .collect();
        attachments.push(
            vk::AttachmentDescription::default()
                .format(depth)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
        );
        let color_refs: Vec<vk::AttachmentReference> = (0..colors.len() as u32)
            .map(|i| vk::AttachmentReference { attachment: i, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL })
            .collect();
        let depth_ref = vk::AttachmentReference {
            attachment: colors.len() as u32,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let subpass = [vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs)
            .depth_stencil_attachment(&depth_ref)];
        let fragment_tests = vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
        let dependencies = [
            // Uploads and the previous frame's readback copies (transfer), and its
            // attachment writes, before this frame's clears, tests and shader reads.
            vk::SubpassDependency::default()
                .src_subpass(vk::SUBPASS_EXTERNAL)
                .dst_subpass(0)
                .src_stage_mask(
                    vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT | fragment_tests,
                )
                .dst_stage_mask(
                    vk::PipelineStageFlags::VERTEX_SHADER
                        | vk::PipelineStageFlags::FRAGMENT_SHADER
                        | vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                        | fragment_tests,
                )
                .src_access_mask(
                    vk::AccessFlags::TRANSFER_WRITE
                        | vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
                )
                .dst_access_mask(
                    vk::AccessFlags::SHADER_READ
                        | vk::AccessFlags::UNIFORM_READ
                        | vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ,
                ),
            // Color writes before the readback copies.
            vk::SubpassDependency::default()
                .src_subpass(0)
                .dst_subpass(vk::SUBPASS_EXTERNAL)
                .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
                .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
                .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
                .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
        ];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpass)
            .dependencies(&dependencies);
        let raw = unsafe { ctx.device.create_render_pass(&info, None) }.vk("vkCreateRenderPass")?;
        ctx.track(raw, name);
        Ok(RenderPass { ctx: ctx.clone(), raw })
    }
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_render_pass(self.raw, None) };
    }
}

pub struct Framebuffer {
    ctx: Arc<Context>,
    pub(super) raw: vk::Framebuffer,
}

impl Framebuffer {
    pub fn new(ctx: &Arc<Context>, pass: &RenderPass, attachments: &[&Image], extent: vk::Extent2D) -> Result<Self> {
        let views: Vec<vk::ImageView> = attachments.iter().map(|a| a.view).collect();
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(pass.raw)
            .attachments(&views)
            .width(extent.width)
            .height(extent.height)
            .layers(1);
        let raw = unsafe { ctx.device.create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")?;
        ctx.track(raw, "framebuffer");
        Ok(Framebuffer { ctx: ctx.clone(), raw })
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_framebuffer(self.raw, None) };
    }
}

pub struct GraphicsPipeline {
    ctx: Arc<Context>,
    pub(super) raw: vk::Pipeline,
}

impl GraphicsPipeline {
    /// Triangle lists without vertex buffers (the vertex shader pulls its data), no
    /// culling, depth test `LESS` with writes, no blending, dynamic viewport and scissor.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        layout: &PipelineLayout,
        pass: &RenderPass,
        color_attachments: u32,
        vertex_spirv: &[u8],
        fragment_spirv: &[u8],
    ) -> Result<Self> {
        let module = |stage: &str, bytes: &[u8]| -> Result<vk::ShaderModule> {
            let words = shader::words(&format!("{name} {stage}"), bytes)?;
            let info = vk::ShaderModuleCreateInfo::default().code(&words);
            let module = unsafe { ctx.device.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?;
            ctx.track(module, &format!("{name} {stage} shader"));
            Ok(module)
        };
        let vertex = module("vertex", vertex_spirv)?;
        let fragment = match module("fragment", fragment_spirv) {
            Ok(m) => m,
            Err(e) => {
                unsafe { ctx.device.destroy_shader_module(vertex, None) };
                return Err(e);
            }
        };
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment)
                .name(c"main"),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(vk::CompareOp::LESS);
        let blend: Vec<vk::PipelineColorBlendAttachmentState> = (0..color_attachments)
            .map(|_| vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA))
            .collect();
        let blend_state = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let info = [vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend_state)
            .dynamic_state(&dynamic)
            .layout(layout.raw)
            .render_pass(pass.raw)
            .subpass(0)];
        let result = unsafe { ctx.device.create_graphics_pipelines(vk::PipelineCache::null(), &info, None) };
        unsafe {
            ctx.device.destroy_shader_module(vertex, None);
            ctx.device.destroy_shader_module(fragment, None);
        }
        let raw = result.map_err(|(_, e)| e).vk("vkCreateGraphicsPipelines")?[0];
        ctx.track(raw, name);
        Ok(GraphicsPipeline { ctx: ctx.clone(), raw })
    }
}

impl Drop for GraphicsPipeline {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_pipeline(self.raw, None) };
    }
}
