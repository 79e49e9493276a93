//! Headless Vulkan through `ash`, one file per concern:
//! - `debug.rs`: the debug messenger, its message canary, and object names;
//! - `context.rs`: loader, instance, device choice, logical device, queue, allocator,
//!   and the teardown order;
//! - `resources.rs`: buffers and images with their gpu-allocator memory (RAII);
//! - `descriptors.rs`: set layouts, pools and writes, all derived from binding tables;
//! - `shader.rs` and `pipeline.rs`: SPIR-V, pipeline layouts and compute pipelines;
//! - `commands.rs`: the reusable command buffer, its typed recorder, barriers, timestamps;
//! - `graphics.rs`: render pass, framebuffer and graphics pipeline (the pipeline backend).

pub mod commands;
pub mod context;
pub mod debug;
pub mod descriptors;
pub mod graphics;
pub mod pipeline;
pub mod resources;
pub mod shader;

pub use commands::{Commands, Recorder, Timestamps};
pub use context::{enumerate_devices, Context, ContextDesc, DeviceInfo, DeviceSelector};
pub use descriptors::{write_set, BindingDesc, DescriptorPool, Resource, SetDesc, SetLayout};
pub use pipeline::{ComputePipeline, PipelineLayout};
pub use resources::{Buffer, Image, Memory};
