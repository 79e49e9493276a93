//! Buffers and images, each owning its gpu-allocator memory and freeing it on drop.
//!
//! Memory domains are an enum, so location flags live here and nowhere else:
//! `GpuOnly` for data the passes produce and consume, `Upload` for host-written inputs
//! (also used as staging), `Readback` for results the host reads.

use std::sync::Arc;

use ash::vk;
use bytemuck::Pod;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::Context;
use crate::error::{Error, Result, VkResultExt};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Memory {
    GpuOnly,
    Upload,
    Readback,
}

impl Memory {
    fn location(self) -> MemoryLocation {
        match self {
            Memory::GpuOnly => MemoryLocation::GpuOnly,
            Memory::Upload => MemoryLocation::CpuToGpu,
            Memory::Readback => MemoryLocation::GpuToCpu,
        }
    }
}

fn allocate(
    ctx: &Context,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Allocation> {
    let desc = AllocationCreateDesc {
        name,
        requirements,
        location,
        linear,
        allocation_scheme: AllocationScheme::GpuAllocatorManaged,
    };
    let (size, info) = (requirements.size, ctx.info());
    if size > info.max_allocation_size {
        return Err(Error::TooLarge(format!(
            "`{name}` needs {size} bytes in one allocation; this device allows at most {} \
             (maxMemoryAllocationSize): render a smaller image or fewer triangles",
            info.max_allocation_size
        )));
    }
    ctx.reserve_bytes(name, size)?;
    ctx.count_allocation();
    ctx.allocator().allocate(&desc).map_err(|source| {
        ctx.release_bytes(size);
        Error::Allocation { what: name.to_string(), size, heap: info.largest_heap, source }
    })
}

pub struct Buffer {
    ctx: Arc<Context>,
    pub(super) raw: vk::Buffer,
    pub size: u64,
    allocation: Option<Allocation>,
    name: String,
}

impl Buffer {
    /// A buffer of `size` bytes (at least 4, so empty inputs still bind).
    pub fn new(ctx: &Arc<Context>, name: &str, size: u64, usage: vk::BufferUsageFlags, memory: Memory) -> Result<Self> {
        let size = size.max(4);
        let limit = ctx.info().max_storage_buffer_range as u64;
        if usage.contains(vk::BufferUsageFlags::STORAGE_BUFFER) && size > limit {
            return Err(Error::TooLarge(format!(
                "`{name}` needs {size} bytes, more than this device binds as one storage buffer ({limit} bytes); \
                 render fewer triangles or a smaller image"
            )));
        }
        let device = &ctx.device;
        let info = vk::BufferCreateInfo::default().size(size).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        let raw = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        let allocation = match allocate(ctx, name, requirements, memory.location(), true) {
            Ok(a) => a,
            Err(e) => {
                unsafe { device.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        let bound = unsafe { device.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        let buffer = Buffer { ctx: ctx.clone(), raw, size, allocation: Some(allocation), name: name.to_string() };
        bound.vk("vkBindBufferMemory")?;
        ctx.track(raw, name);
        Ok(buffer)
    }

    /// A host-visible buffer holding `data`.
    pub fn with_data<T: Pod>(ctx: &Arc<Context>, name: &str, data: &[T], usage: vk::BufferUsageFlags) -> Result<Self> {
        let mut buffer = Buffer::new(ctx, name, std::mem::size_of_val(data) as u64, usage, Memory::Upload)?;
        buffer.write(data)?;
        Ok(buffer)
    }

    fn mapped_error(&self) -> Error {
        Error::NotMapped(self.name.clone())
    }

    pub fn write<T: Pod>(&mut self, data: &[T]) -> Result<()> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let err = self.mapped_error();
        let slice = self.allocation.as_mut().and_then(|a| a.mapped_slice_mut()).ok_or(err)?;
        slice[..bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    /// The first `count` elements. The memory is host-coherent (gpu-allocator only hands
    /// out coherent host-visible memory), so no invalidate is needed after the fence.
    pub fn read<T: Pod>(&self, count: usize) -> Result<Vec<T>> {
        let slice = self.allocation.as_ref().and_then(|a| a.mapped_slice()).ok_or_else(|| self.mapped_error())?;
        let bytes = &slice[..count * std::mem::size_of::<T>()];
        Ok(bytemuck::pod_collect_to_vec(bytes))
    }

    /// The mapped memory of a host-visible buffer, as bytes (host-coherent: see `read`).
    pub fn mapped_bytes(&self) -> Result<&[u8]> {
        self.allocation.as_ref().and_then(|a| a.mapped_slice()).ok_or_else(|| self.mapped_error())
    }

    pub(super) fn descriptor(&self) -> vk::DescriptorBufferInfo {
        vk::DescriptorBufferInfo::default().buffer(self.raw).offset(0).range(vk::WHOLE_SIZE)
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        if let Some(allocation) = self.allocation.take() {
            self.ctx.release_bytes(allocation.size());
            let _ = self.ctx.allocator().free(allocation);
        }
        unsafe { self.ctx.device.destroy_buffer(self.raw, None) };
    }
}

/// A texel-buffer view of a [`Buffer`]: the whole buffer seen as texels of one format.
/// It must not outlive the buffer; its owner keeps the two together.
pub struct BufferView {
    ctx: Arc<Context>,
    pub(super) raw: vk::BufferView,
}

impl Buffer {
    /// A view of the whole buffer as `texels` texels of `format` (`bytes_per_texel` each),
    /// for a `UNIFORM_TEXEL_BUFFER` descriptor. The buffer needs that usage.
    pub fn texel_view(&self, format: vk::Format, bytes_per_texel: u64, name: &str) -> Result<BufferView> {
        self.texel_view_of(format, bytes_per_texel, name, false)
    }

    /// Like [`Buffer::texel_view`], but a buffer beyond the device's texel limit gets a
    /// view of its first texels only: for a binding a pipeline declares and never reads.
    pub fn texel_view_prefix(&self, format: vk::Format, bytes_per_texel: u64, name: &str) -> Result<BufferView> {
        self.texel_view_of(format, bytes_per_texel, name, true)
    }

    fn texel_view_of(&self, format: vk::Format, bytes_per_texel: u64, name: &str, prefix: bool) -> Result<BufferView> {
        let limit = self.ctx.info().max_texel_buffer_elements as u64;
        let texels = if prefix { (self.size / bytes_per_texel).min(limit) } else { self.size / bytes_per_texel };
        if texels == 0 {
            return Err(Error::Internal(format!("`{}` is smaller than one texel", self.name)));
        }
        if texels > limit {
            return Err(Error::TooLarge(format!(
                "`{}` needs {texels} texels, more than this device addresses through one texel buffer ({limit}); \
                 render fewer triangles",
                self.name
            )));
        }
        let info = vk::BufferViewCreateInfo::default()
            .buffer(self.raw)
            .format(format)
            .offset(0)
            .range(texels * bytes_per_texel);
        let raw = unsafe { self.ctx.device.create_buffer_view(&info, None) }.vk("vkCreateBufferView")?;
        self.ctx.track(raw, name);
        Ok(BufferView { ctx: self.ctx.clone(), raw })
    }
}

impl Drop for BufferView {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe { self.ctx.device.destroy_buffer_view(self.raw, None) };
    }
}

/// A 2D image with its view. Layouts are the caller's: see [`Recorder::transition`](super::Recorder::transition).
pub struct Image {
    ctx: Arc<Context>,
    pub(super) raw: vk::Image,
    pub(super) view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    allocation: Option<Allocation>,
}

impl Image {
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        ctx.check_image(name, extent, format, usage)?;
        let device = &ctx.device;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let raw = unsafe { device.create_image(&info, None) }.vk("vkCreateImage")?;
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        let allocation = match allocate(ctx, name, requirements, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                unsafe { device.destroy_image(raw, None) };
                return Err(e);
            }
        };
        let mut image =
            Image { ctx: ctx.clone(), raw, view: vk::ImageView::null(), format, extent, allocation: Some(allocation) };
        let a = image.allocation.as_ref().expect("just set");
        unsafe { device.bind_image_memory(raw, a.memory(), a.offset()) }.vk("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(image.range());
        image.view = unsafe { device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        ctx.track(raw, name);
        ctx.track(image.view, &format!("{name} view"));
        Ok(image)
    }

    fn aspect(&self) -> vk::ImageAspectFlags {
        match self.format {
            vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::X8_D24_UNORM_PACK32 => {
                vk::ImageAspectFlags::DEPTH
            }
            _ => vk::ImageAspectFlags::COLOR,
        }
    }

    pub(super) fn range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect())
            .base_mip_level(0)
            .level_count(1)
            .base_array_layer(0)
            .layer_count(1)
    }

    pub(super) fn descriptor(&self) -> vk::DescriptorImageInfo {
        vk::DescriptorImageInfo::default().image_view(self.view).image_layout(vk::ImageLayout::GENERAL)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        unsafe {
            if self.view != vk::ImageView::null() {
                self.ctx.device.destroy_image_view(self.view, None);
            }
        }
        if let Some(allocation) = self.allocation.take() {
            self.ctx.release_bytes(allocation.size());
            let _ = self.ctx.allocator().free(allocation);
        }
        unsafe { self.ctx.device.destroy_image(self.raw, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asking for more device memory than the device's heap holds ends in an error that
    /// says so, with the size asked for and the heap's; and a single allocation beyond
    /// `maxMemoryAllocationSize` is refused before it is tried.
    #[test]
    fn out_of_memory_is_a_clear_error() {
        let ctx = Arc::new(Context::new(&crate::vulkan::ContextDesc { validation: true, device: None }).unwrap());
        let info = ctx.info().clone();
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        let e = Buffer::new(&ctx, "too big", info.max_allocation_size + 1, usage, Memory::GpuOnly).err().unwrap();
        let text = e.to_string();
        assert!(text.contains("too big") && text.contains(&info.max_allocation_size.to_string()), "{text}");
        // Allocations of up to half the largest heap each, until the heap is exhausted.
        let piece = (info.largest_heap / 2).min(info.max_allocation_size);
        let mut held = Vec::new();
        let error =
            (0..8).find_map(|k| match Buffer::new(&ctx, &format!("piece {k}"), piece, usage, Memory::GpuOnly) {
                Ok(b) => {
                    held.push(b);
                    None
                }
                Err(e) => Some(e),
            });
        let text = error.expect("the heap runs out").to_string();
        assert!(text.contains(&piece.to_string()) && text.contains(&info.largest_heap.to_string()), "{text}");
        assert!(held.len() <= 2, "no more than the heap was handed out: {} pieces of {piece}", held.len());
        drop(held);
        assert_eq!(ctx.bytes_in_use(), 0, "freed memory is returned");
        assert!(ctx.take_messages().is_empty(), "{:?}", ctx.take_messages());
    }
}
