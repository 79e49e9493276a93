//! Descriptor sets derived from one table.
//!
//! A [`SetDesc`] lists a set's bindings (number, type, what it holds). From it come the
//! set layout ([`PipelineLayout::new`](super::PipelineLayout::new)), the pool sizes
//! ([`DescriptorPool::new`]) and the writes ([`write_set`], which checks that every
//! binding of the table gets a resource of the right kind). tilelight's own tables are
//! in `src/gpu/bindings.rs`; nothing else spells a descriptor type.

use std::sync::Arc;

use ash::vk;

use super::{Buffer, BufferView, Context, Image};
use crate::error::{Error, Result, VkResultExt};

/// One binding of a descriptor set.
#[derive(Clone, Copy, Debug)]
pub struct BindingDesc {
    pub binding: u32,
    pub ty: vk::DescriptorType,
    /// What the binding holds, for messages.
    pub what: &'static str,
}

/// A descriptor set: its number in the pipeline layout, its name, its bindings.
#[derive(Debug)]
pub struct SetDesc {
    pub set: u32,
    pub name: &'static str,
    pub bindings: &'static [BindingDesc],
}

impl SetDesc {
    pub(super) fn layout_bindings(&self, stages: vk::ShaderStageFlags) -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
        self.bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.ty)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect()
    }
}

/// What a binding is written with.
#[derive(Clone, Copy)]
pub enum Resource<'a> {
    Buffer(&'a Buffer),
    Image(&'a Image),
    Texels(&'a BufferView),
}

/// A pool with room for `count` sets of each listed kind; pool sizes come from the tables.
pub struct DescriptorPool {
    ctx: Arc<Context>,
    raw: vk::DescriptorPool,
}

impl DescriptorPool {
    pub fn new(ctx: &Arc<Context>, name: &str, sets: &[(&SetDesc, u32)]) -> Result<Self> {
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for (desc, count) in sets {
            for b in desc.bindings {
                match sizes.iter_mut().find(|s| s.ty == b.ty) {
                    Some(s) => s.descriptor_count += count,
                    None => sizes.push(vk::DescriptorPoolSize { ty: b.ty, descriptor_count: *count }),
                }
            }
        }
        let max_sets = sets.iter().map(|(_, n)| n).sum::<u32>().max(1);
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(&sizes);
        let raw = unsafe { ctx.device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        ctx.track(raw, name);
        Ok(DescriptorPool { ctx: ctx.clone(), raw })
    }

    pub fn allocate(&self, layout: &SetLayout, name: &str) -> Result<vk::DescriptorSet> {
        let layouts = [layout.raw];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.raw).set_layouts(&layouts);
        let set = unsafe { self.ctx.device.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
        self.ctx.track(set, name);
        Ok(set)
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_descriptor_pool(self.raw, None) };
    }
}

/// A descriptor set layout made from its table.
pub struct SetLayout {
    ctx: Arc<Context>,
    pub(super) raw: vk::DescriptorSetLayout,
}

impl SetLayout {
    pub fn new(ctx: &Arc<Context>, desc: &'static SetDesc, stages: vk::ShaderStageFlags) -> Result<Self> {
        let bindings = desc.layout_bindings(stages);
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        let raw = unsafe { ctx.device.create_descriptor_set_layout(&info, None) }.vk("vkCreateDescriptorSetLayout")?;
        ctx.track(raw, &format!("{} set layout", desc.name));
        Ok(SetLayout { ctx: ctx.clone(), raw })
    }
}

impl Drop for SetLayout {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_descriptor_set_layout(self.raw, None) };
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Buffer,
    Image,
    Texels,
}

/// Writes every binding of `desc` into `set`. `resources` must name each binding of the
/// table exactly once, with a buffer for buffer types and an image for image types.
pub fn write_set(ctx: &Context, set: vk::DescriptorSet, desc: &SetDesc, resources: &[(u32, Resource)]) -> Result<()> {
    let mismatch = |message: String| Error::Internal(format!("descriptor set `{}`: {message}", desc.name));
    let mut buffer_infos = Vec::with_capacity(desc.bindings.len());
    let mut image_infos = Vec::with_capacity(desc.bindings.len());
    let mut texel_views = Vec::with_capacity(desc.bindings.len());
    let mut order = Vec::with_capacity(desc.bindings.len());
    for b in desc.bindings {
        let mut given = resources.iter().filter(|(n, _)| *n == b.binding);
        let (Some((_, resource)), None) = (given.next(), given.next()) else {
            return Err(mismatch(format!("binding {} ({}) must be given exactly once", b.binding, b.what)));
        };
        let kind = match b.ty {
            vk::DescriptorType::STORAGE_IMAGE | vk::DescriptorType::SAMPLED_IMAGE => Kind::Image,
            vk::DescriptorType::UNIFORM_TEXEL_BUFFER | vk::DescriptorType::STORAGE_TEXEL_BUFFER => Kind::Texels,
            _ => Kind::Buffer,
        };
        match (resource, kind) {
            (Resource::Buffer(buffer), Kind::Buffer) => {
                buffer_infos.push([buffer.descriptor()]);
                order.push((b, kind, buffer_infos.len() - 1));
            }
            (Resource::Image(image), Kind::Image) => {
                image_infos.push([image.descriptor()]);
                order.push((b, kind, image_infos.len() - 1));
            }
            (Resource::Texels(view), Kind::Texels) => {
                texel_views.push([view.raw]);
                order.push((b, kind, texel_views.len() - 1));
            }
            _ => return Err(mismatch(format!("binding {} ({}) given the wrong kind of resource", b.binding, b.what))),
        }
    }
    if let Some((n, _)) = resources.iter().find(|(n, _)| desc.bindings.iter().all(|b| b.binding != *n)) {
        return Err(mismatch(format!("binding {n} is not in the table")));
    }
    let writes: Vec<vk::WriteDescriptorSet> = order
        .iter()
        .map(|&(b, kind, i)| {
            let write = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(b.binding).descriptor_type(b.ty);
            match kind {
                Kind::Image => write.image_info(&image_infos[i]),
                Kind::Buffer => write.buffer_info(&buffer_infos[i]),
                Kind::Texels => write.texel_buffer_view(&texel_views[i]),
            }
        })
        .collect();
    unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
    Ok(())
}
