//! Pipeline layouts and compute pipelines.
//!
//! A renderer's compute passes share one pipeline layout, made from the binding tables
//! the caller hands in (tilelight's are in `src/gpu/bindings.rs`). A shader declares only what it uses; bindings it never touches need
//! no valid descriptor.

use std::ffi::CStr;
use std::sync::Arc;

use ash::vk;

use super::descriptors::{SetDesc, SetLayout};
use super::{shader, Context};
use crate::error::{Error, Result, VkResultExt};

/// A pipeline layout and its set layouts, made from the binding tables.
pub struct PipelineLayout {
    ctx: Arc<Context>,
    pub(super) raw: vk::PipelineLayout,
    sets: Vec<SetLayout>,
}

impl PipelineLayout {
    /// One set layout per table, visible to `stages`; table `i` must describe set `i`.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        stages: vk::ShaderStageFlags,
        sets: &[&'static SetDesc],
    ) -> Result<Self> {
        let mut layouts = Vec::with_capacity(sets.len());
        for (i, desc) in sets.iter().enumerate() {
            if desc.set != i as u32 {
                return Err(Error::Internal(format!("set `{}` is set {}, listed as set {i}", desc.name, desc.set)));
            }
            layouts.push(SetLayout::new(ctx, desc, stages)?);
        }
        let raw_sets: Vec<vk::DescriptorSetLayout> = layouts.iter().map(|l| l.raw).collect();
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&raw_sets);
        let raw = unsafe { ctx.device.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
        ctx.track(raw, name);
        Ok(PipelineLayout { ctx: ctx.clone(), raw, sets: layouts })
    }

    /// The layout of set `index`.
    pub fn set(&self, index: u32) -> &SetLayout {
        &self.sets[index as usize]
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_pipeline_layout(self.raw, None) };
    }
}

pub struct ComputePipeline {
    ctx: Arc<Context>,
    pub(super) raw: vk::Pipeline,
    /// The shader's own workgroup size, read from its SPIR-V.
    pub local_size: [u32; 3],
}

const ENTRY: &CStr = c"main";

impl ComputePipeline {
    /// Builds the pipeline and checks that the shader's workgroup size is `expected`,
    /// the size the host dispatches for.
    pub fn new(
        ctx: &Arc<Context>,
        name: &'static str,
        spirv: &[u8],
        layout: &PipelineLayout,
        expected: [u32; 3],
    ) -> Result<Self> {
        Self::specialized(ctx, name, spirv, layout, expected, &[], false)
    }

    /// The same, with the shader's specialization constants `(constant_id, value)` set
    /// (32-bit each); the others keep their defaults.
    /// `full_subgroups`: the pipeline requires full subgroups
    /// (`VK_PIPELINE_SHADER_STAGE_CREATE_REQUIRE_FULL_SUBGROUPS_BIT`; only where
    /// [`DeviceInfo::full_subgroups`](crate::vulkan::DeviceInfo::full_subgroups), and for a
    /// workgroup whose x size is a multiple of the subgroup size).
    pub fn specialized(
        ctx: &Arc<Context>,
        name: &'static str,
        spirv: &[u8],
        layout: &PipelineLayout,
        expected: [u32; 3],
        constants: &[(u32, u32)],
        full_subgroups: bool,
    ) -> Result<Self> {
        let words = shader::words(name, spirv)?;
        let local_size = shader::local_size(&words)
            .ok_or_else(|| Error::Shader { name: name.into(), message: "no LocalSize execution mode".into() })?;
        if local_size != expected {
            return Err(Error::Shader {
                name: name.into(),
                message: format!("workgroup size {local_size:?} differs from the host's {expected:?}"),
            });
        }
        let module_info = vk::ShaderModuleCreateInfo::default().code(&words);
        let module = unsafe { ctx.device.create_shader_module(&module_info, None) }.vk("vkCreateShaderModule")?;
        ctx.track(module, &format!("{name} shader"));
        let size = std::mem::size_of::<u32>();
        let entries: Vec<vk::SpecializationMapEntry> = (0..constants.len())
            .map(|k| {
                vk::SpecializationMapEntry::default().constant_id(constants[k].0).offset((k * size) as u32).size(size)
            })
            .collect();
        let data: Vec<u8> = constants.iter().flat_map(|c| c.1.to_ne_bytes()).collect();
        let specialization = vk::SpecializationInfo::default().map_entries(&entries).data(&data);
        let flags = match full_subgroups {
            true => vk::PipelineShaderStageCreateFlags::REQUIRE_FULL_SUBGROUPS,
            false => vk::PipelineShaderStageCreateFlags::empty(),
        };
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .flags(flags)
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module)
            .name(ENTRY)
            .specialization_info(&specialization);
        let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw)];
        let result = unsafe { ctx.device.create_compute_pipelines(vk::PipelineCache::null(), &info, None) };
        unsafe { ctx.device.destroy_shader_module(module, None) };
        let raw = result.map_err(|(_, e)| e).vk("vkCreateComputePipelines")?[0];
        ctx.track(raw, name);
        Ok(ComputePipeline { ctx: ctx.clone(), raw, local_size })
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_pipeline(self.raw, None) };
    }
}
