//! Command recording, submission, barriers and GPU timestamps.
//!
//! A [`Commands`] (pool, one primary command buffer, fence) is made once per renderer and
//! reused for every frame. [`Commands::begin`] hands out a [`Recorder`], whose small typed
//! methods are the only way renderer code records work: it never sees the raw device.

use std::sync::Arc;

use ash::vk;

use super::{Buffer, ComputePipeline, Context, Image, PipelineLayout};
use crate::error::{Error, Result, VkResultExt};

/// A command pool with one primary command buffer and a fence, reused per submission.
pub struct Commands {
    ctx: Arc<Context>,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    /// Submitted and not yet seen complete: a submission not waited for yet
    /// ([`Commands::submit`]), or one whose wait failed.
    in_flight: bool,
}

impl Commands {
    pub fn new(ctx: &Arc<Context>, name: &str) -> Result<Self> {
        let device = &ctx.device;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        let pool = unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        ctx.track(pool, &format!("{name} pool"));
        let mut commands = Commands {
            ctx: ctx.clone(),
            pool,
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            in_flight: false,
        };
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        commands.cmd = unsafe { device.allocate_command_buffers(&alloc) }.vk("vkAllocateCommandBuffers")?[0];
        ctx.track(commands.cmd, name);
        commands.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }.vk("vkCreateFence")?;
        ctx.track(commands.fence, &format!("{name} fence"));
        Ok(commands)
    }

    /// Resets the pool and starts recording.
    pub fn begin(&mut self) -> Result<Recorder<'_>> {
        self.settle_pending()?;
        let device = &self.ctx.device;
        unsafe {
            device.reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty()).vk("vkResetCommandPool")?;
            let info = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device.begin_command_buffer(self.cmd, &info).vk("vkBeginCommandBuffer")?;
        }
        Ok(Recorder { ctx: &self.ctx, cmd: self.cmd })
    }

    /// A submission not yet waited for (one whose wait timed out, or one submitted
    /// without waiting) is waited for (up to the frame timeout) before the pool is reset.
    fn settle_pending(&mut self) -> Result<()> {
        self.ctx.settle()?;
        if self.in_flight {
            self.wait()?;
        }
        Ok(())
    }

    /// Ends, submits and waits for the command buffer to finish.
    /// After a timeout the command buffer may still be pending: it must be neither reset
    /// nor submitted again before it finishes.
    pub fn submit_and_wait(&mut self) -> Result<()> {
        self.submit()?;
        self.wait()
    }

    /// Ends and submits the command buffer without waiting: [`Commands::wait`] waits. Until
    /// then nothing its work uses may be reused, freed or read back.
    pub fn submit(&mut self) -> Result<()> {
        let device = &self.ctx.device;
        unsafe { device.end_command_buffer(self.cmd) }.vk("vkEndCommandBuffer")?;
        self.ctx.submit(self.cmd, self.fence)?;
        self.in_flight = true;
        Ok(())
    }

    /// Waits (up to the frame timeout) for the submission [`Commands::submit`] made.
    pub fn wait(&mut self) -> Result<()> {
        if !self.in_flight {
            return Err(Error::Internal("waited for commands that were not submitted".into()));
        }
        let device = &self.ctx.device;
        let timeout = self.ctx.frame_timeout();
        let mut wait =
            unsafe { device.wait_for_fences(&[self.fence], true, timeout.as_nanos().min(u64::MAX as u128) as u64) };
        if wait.is_ok() && self.ctx.take_injected_loss() {
            wait = Err(vk::Result::ERROR_DEVICE_LOST);
        }
        match wait {
            Ok(()) => {}
            Err(vk::Result::TIMEOUT) => {
                // The work may still run, or never end: nothing it uses may be reused or
                // freed before its fence signals (Context::settle).
                self.ctx.set_pending(self.fence);
                return Err(Error::Timeout { work: "its work", limit: timeout });
            }
            Err(vk::Result::ERROR_DEVICE_LOST) => {
                self.ctx.mark_lost();
                return Err(Error::DeviceLost("vkWaitForFences".into()));
            }
            Err(result) => {
                // The work may still run: let it finish before anything it uses is freed.
                self.ctx.wait_idle();
                return Err(Error::Vulkan { call: "vkWaitForFences", result });
            }
        }
        self.in_flight = false;
        unsafe { device.reset_fences(&[self.fence]) }.vk("vkResetFences")?;
        Ok(())
    }
}

impl Drop for Commands {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        // Normally the fence was waited on (`wait`). If it was not, or that wait failed,
        // the work may still run: wait for the whole device before freeing its commands.
        if self.in_flight {
            self.ctx.wait_idle();
        }
        unsafe {
            self.ctx.device.destroy_fence(self.fence, None);
            self.ctx.device.destroy_command_pool(self.pool, None);
        }
    }
}

/// A (stage, access) pair: one side of a barrier.
pub type Access = (vk::PipelineStageFlags, vk::AccessFlags);

pub const COMPUTE_WRITE: Access = (vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_WRITE);
/// What a compute shader reads and writes, and the indirect dispatch arguments it reads.
pub const COMPUTE_AND_INDIRECT: Access = (
    vk::PipelineStageFlags::from_raw(
        vk::PipelineStageFlags::COMPUTE_SHADER.as_raw() | vk::PipelineStageFlags::DRAW_INDIRECT.as_raw(),
    ),
    vk::AccessFlags::from_raw(
        vk::AccessFlags::SHADER_READ.as_raw()
            | vk::AccessFlags::SHADER_WRITE.as_raw()
            | vk::AccessFlags::INDIRECT_COMMAND_READ.as_raw(),
    ),
);
/// A clear (a transfer write), then compute shaders reading and writing: what a color
/// image that is cleared before its passes needs after a transition.
pub const CLEAR_AND_COMPUTE: Access = (
    vk::PipelineStageFlags::from_raw(
        vk::PipelineStageFlags::TRANSFER.as_raw() | vk::PipelineStageFlags::COMPUTE_SHADER.as_raw(),
    ),
    vk::AccessFlags::from_raw(
        vk::AccessFlags::TRANSFER_WRITE.as_raw()
            | vk::AccessFlags::SHADER_READ.as_raw()
            | vk::AccessFlags::SHADER_WRITE.as_raw(),
    ),
);
pub const TRANSFER_WRITE: Access = (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
pub const TRANSFER_READ: Access = (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_READ);
pub const HOST_READ: Access = (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ);
pub const NOTHING: Access = (vk::PipelineStageFlags::TOP_OF_PIPE, vk::AccessFlags::empty());

/// A command buffer being recorded. Its methods are the commands tilelight uses.
pub struct Recorder<'a> {
    ctx: &'a Context,
    cmd: vk::CommandBuffer,
}

impl Recorder<'_> {
    /// A memory barrier from the accesses of `src` to those of `dst`.
    pub fn barrier(&self, src: Access, dst: Access) {
        let memory = [vk::MemoryBarrier::default().src_access_mask(src.1).dst_access_mask(dst.1)];
        self.pipeline_barrier(src, dst, &memory, &[]);
    }

    fn pipeline_barrier(
        &self,
        src: Access,
        dst: Access,
        memory: &[vk::MemoryBarrier],
        images: &[vk::ImageMemoryBarrier],
    ) {
        unsafe {
            self.ctx.device.cmd_pipeline_barrier(
                self.cmd,
                src.0,
                dst.0,
                vk::DependencyFlags::empty(),
                memory,
                &[],
                images,
            )
        };
    }

    /// A layout transition of `image` that also orders `src` before `dst`.
    pub fn transition(&self, image: &Image, layouts: (vk::ImageLayout, vk::ImageLayout), src: Access, dst: Access) {
        let barrier = vk::ImageMemoryBarrier::default()
            .old_layout(layouts.0)
            .new_layout(layouts.1)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image.raw)
            .subresource_range(image.range())
            .src_access_mask(src.1)
            .dst_access_mask(dst.1);
        self.pipeline_barrier(src, dst, &[], &[barrier]);
    }

    /// Sets every 32-bit word of `buffer` to `value`.
    pub fn fill(&self, buffer: &Buffer, value: u32) {
        unsafe { self.ctx.device.cmd_fill_buffer(self.cmd, buffer.raw, 0, vk::WHOLE_SIZE, value) };
    }

    /// Clears the whole color image (in `layout`: `GENERAL` or `TRANSFER_DST_OPTIMAL`) to
    /// `value`, an unsigned-integer color.
    pub fn clear_image(&self, image: &Image, layout: vk::ImageLayout, value: [u32; 4]) {
        let range =
            vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
        let color = vk::ClearColorValue { uint32: value };
        unsafe { self.ctx.device.cmd_clear_color_image(self.cmd, image.raw, layout, &color, &[range]) };
    }

    /// Copies the first `size` bytes of `src` to the start of `dst`.
    pub fn copy_buffer(&self, src: &Buffer, dst: &Buffer, size: u64) {
        self.copy_buffer_to(src, dst, 0, size);
    }

    /// Copies the first `size` bytes of `src` into `dst` from byte `dst_offset` on.
    pub fn copy_buffer_to(&self, src: &Buffer, dst: &Buffer, dst_offset: u64, size: u64) {
        let region = [vk::BufferCopy { src_offset: 0, dst_offset, size }];
        unsafe { self.ctx.device.cmd_copy_buffer(self.cmd, src.raw, dst.raw, &region) };
    }

    /// Copies the whole image (in `layout`) into a tightly packed buffer.
    pub fn copy_image_to_buffer(&self, image: &Image, layout: vk::ImageLayout, buffer: &Buffer) {
        let region = vk::BufferImageCopy::default()
            .buffer_offset(0)
            .buffer_row_length(0)
            .buffer_image_height(0)
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .mip_level(0)
                    .base_array_layer(0)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D { width: image.extent.width, height: image.extent.height, depth: 1 });
        unsafe { self.ctx.device.cmd_copy_image_to_buffer(self.cmd, image.raw, layout, buffer.raw, &[region]) };
    }

    /// Binds descriptor sets starting at set `first`.
    pub fn bind_sets(
        &self,
        point: vk::PipelineBindPoint,
        layout: &PipelineLayout,
        first: u32,
        sets: &[vk::DescriptorSet],
    ) {
        unsafe { self.ctx.device.cmd_bind_descriptor_sets(self.cmd, point, layout.raw, first, sets, &[]) };
    }

    /// Binds `pipeline` and dispatches `count` invocations of a one-dimensional pass: rows
    /// of `row` workgroups (at most 65535, the smallest `maxComputeWorkGroupCount[0]`
    /// Vulkan allows), as many rows as needed. The shader rebuilds the index from the
    /// same `row`.
    pub fn dispatch_linear(&self, pipeline: &ComputePipeline, count: u32, row: u32) {
        let groups = count.div_ceil(pipeline.local_size[0]).max(1);
        let (x, y) = if groups <= row { (groups, 1) } else { (row, groups.div_ceil(row)) };
        self.dispatch_groups(pipeline, [x, y, 1]);
    }

    /// Binds `pipeline` and dispatches enough workgroups to cover `threads`.
    pub fn dispatch_threads(&self, pipeline: &ComputePipeline, threads: [u32; 3]) {
        let groups = std::array::from_fn(|i| threads[i].div_ceil(pipeline.local_size[i]));
        self.dispatch_groups(pipeline, groups);
    }

    /// Binds `pipeline` and dispatches the workgroup counts that `args` holds at `offset`
    /// (written by an earlier pass, ordered before this by an indirect-read barrier).
    pub fn dispatch_indirect(&self, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
        unsafe {
            self.ctx.device.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            self.ctx.device.cmd_dispatch_indirect(self.cmd, args.raw, offset);
        }
    }

    fn dispatch_groups(&self, pipeline: &ComputePipeline, groups: [u32; 3]) {
        unsafe {
            self.ctx.device.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            self.ctx.device.cmd_dispatch(self.cmd, groups[0], groups[1], groups[2]);
        }
    }

    /// Runs `draw` inside a render pass instance covering `extent`, with the given clears,
    /// a full viewport and scissor, and `pipeline` bound.
    pub fn render_pass(
        &self,
        pass: &super::graphics::RenderPass,
        framebuffer: &super::graphics::Framebuffer,
        pipeline: &super::graphics::GraphicsPipeline,
        extent: vk::Extent2D,
        clears: &[vk::ClearValue],
        draw: impl FnOnce(&Self),
    ) {
        let area = vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(pass.raw)
            .framebuffer(framebuffer.raw)
            .render_area(area)
            .clear_values(clears);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let device = &self.ctx.device;
        unsafe {
            device.cmd_begin_render_pass(self.cmd, &begin, vk::SubpassContents::INLINE);
            device.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
            device.cmd_set_viewport(self.cmd, 0, &[viewport]);
            device.cmd_set_scissor(self.cmd, 0, &[area]);
        }
        draw(self);
        unsafe { device.cmd_end_render_pass(self.cmd) };
    }

    /// A non-indexed draw of `vertices` vertices (inside [`Recorder::render_pass`]).
    pub fn draw(&self, vertices: u32) {
        unsafe { self.ctx.device.cmd_draw(self.cmd, vertices, 1, 0, 0) };
    }
}

/// GPU timestamps around each pass, when the queue supports them. The query pool is made
/// once; every frame resets it in its own command buffer.
pub struct Timestamps {
    ctx: Arc<Context>,
    pool: Option<vk::QueryPool>,
    labels: Vec<&'static str>,
    capacity: u32,
}

impl Timestamps {
    /// Room for `capacity` marks (at most 32), each with its spare query.
    pub fn new(ctx: &Arc<Context>, capacity: u32) -> Result<Self> {
        let capacity = capacity.min(32);
        let pool = if ctx.info().timestamps {
            let info =
                vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2 * capacity);
            let pool = unsafe { ctx.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
            ctx.track(pool, "pass timestamps");
            Some(pool)
        } else {
            None
        };
        Ok(Timestamps { ctx: ctx.clone(), pool, labels: Vec::with_capacity(capacity as usize), capacity })
    }

    /// Records the reset of every query; must precede the first `mark`.
    pub fn reset(&mut self, rec: &Recorder) {
        self.labels.clear();
        if let Some(pool) = self.pool {
            unsafe { self.ctx.device.cmd_reset_query_pool(rec.cmd, pool, 0, 2 * self.capacity) };
        }
    }

    /// Records a timestamp after all previous work; `label` names the pass that ends here.
    ///
    /// Each mark is followed by a second write into a spare query. On lavapipe, once the
    /// context has done graphics work, a timestamp is binned into llvmpipe's next scene
    /// and only takes its value at the next flush, which every later timestamp write
    /// triggers: without the spare write each pass would be timed as the one after it.
    /// (Measured with an earlier list of passes: lecture after a pipeline-backend frame read "scatter 89 ms, shade
    /// 0.1 ms" instead of "scatter 0.3 ms, raster 90 ms, shade 37 ms".) Elsewhere the
    /// spare write costs nothing that shows.
    pub fn mark(&mut self, rec: &Recorder, label: &'static str) {
        let Some(pool) = self.pool else { return };
        debug_assert!((self.labels.len() as u32) < self.capacity, "more timestamp marks than queries: {label}");
        if self.labels.len() as u32 >= self.capacity {
            return;
        }
        let index = self.labels.len() as u32;
        for query in [index, self.capacity + index] {
            unsafe {
                self.ctx.device.cmd_write_timestamp(rec.cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, pool, query)
            };
        }
        self.labels.push(label);
    }

    /// Milliseconds between consecutive marks, labelled by the later mark. Empty when
    /// the device has no timestamps.
    pub fn read(&self) -> Result<Vec<(&'static str, f64)>> {
        let Some(pool) = self.pool else {
            return Ok(Vec::new());
        };
        if self.labels.len() < 2 {
            return Ok(Vec::new());
        }
        let mut ticks = [0u64; 32];
        let ticks = &mut ticks[..self.labels.len().min(32)];
        unsafe {
            self.ctx
                .device
                .get_query_pool_results(pool, 0, ticks, vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT)
                .vk("vkGetQueryPoolResults")?
        };
        let period = self.ctx.info().timestamp_period_ns as f64;
        let bits = self.ctx.info().timestamp_bits;
        let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
        Ok(ticks
            .windows(2)
            .zip(&self.labels[1..])
            .map(|(w, &label)| (label, (w[1].wrapping_sub(w[0]) & mask) as f64 * period * 1e-6))
            .collect())
    }
}

impl Drop for Timestamps {
    fn drop(&mut self) {
        if !self.ctx.ready_to_destroy() {
            return; // the device is hung or lost and may still use it: leaked
        }
        if let Some(pool) = self.pool {
            unsafe { self.ctx.device.destroy_query_pool(pool, None) };
        }
    }
}
