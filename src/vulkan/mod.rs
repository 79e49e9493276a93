//! Headless Vulkan through `ash`, one file per concern:
//! - `debug.rs`: the debug messenger, its message canary, and object names;
//! - `context.rs`: loader, instance, device choice, logical device, queue, allocator,
//!   and the teardown order;
//! - `resources.rs`: buffers and images with their gpu-allocator memory (RAII);
//! - `descriptors.rs`: set layouts, pools and writes, all derived from binding tables;
//! - `shader.rs` and `pipeline.rs`: SPIR-V, pipeline layouts and compute pipelines;
//! - `commands.rs`: the reusable command buffer, its typed recorder, barriers, timestamps;
//! - `graphics.rs`: render pass, framebuffer and graphics pipeline (the pipeline backend).

pub(crate) mod commands;
pub mod context;
pub(crate) mod debug;
pub use debug::MessageLog;
pub(crate) mod descriptors;
pub(crate) mod graphics;
pub(crate) mod pipeline;
pub(crate) mod resources;
pub(crate) mod shader;

pub(crate) use commands::{Commands, Recorder, Timestamps};
pub use context::{
    enumerate_devices, Context, ContextDesc, DeviceInfo, DeviceSelector, DEFAULT_FRAME_TIMEOUT, LLVMPIPE_LOOP_LIMIT,
};
pub(crate) use descriptors::{write_set, BindingDesc, DescriptorPool, Resource, SetDesc, SetLayout};
pub(crate) use pipeline::{ComputePipeline, PipelineLayout};
pub(crate) use resources::{Buffer, BufferView, Image, Memory};
