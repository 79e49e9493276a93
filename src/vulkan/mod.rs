//! Headless Vulkan through `ash`, one file per concern:
//! - `debug.rs`: the debug messenger, its message log, and object names;
//! - `context.rs`: loader, instance, device choice, logical device, queue, allocator,
//!   and the teardown order;
//! - `resources.rs`: buffers and images with their gpu-allocator memory (RAII);
//! - `descriptors.rs`: set layouts, pools and writes, all derived from binding tables;
//! - `shader.rs` and `pipeline.rs`: SPIR-V, pipeline layouts and compute pipelines;
//! - `commands.rs`: the reusable command buffer, its typed recorder, barriers, timestamps;
//! - `graphics.rs`: render pass, framebuffer and graphics pipeline (the pipeline backend).
//!
//! It knows nothing of tilelight but its error type: no shader, constant, struct or
//! limit of the renderer appears here, and the layers above hand in what they need
//! (binding tables, SPIR-V, dispatch rows).
//!
//! # Safety
//!
//! Every `unsafe` block in this module is a Vulkan call, and each relies on the same
//! invariants, stated here once rather than at every call:
//!
//! 1. **Owners outlive nothing they made.** Each Vulkan object has one RAII owner
//!    (`Buffer`, `Image`, `BufferView`, `SetLayout`, `DescriptorPool`, `PipelineLayout`,
//!    `ComputePipeline`, `GraphicsPipeline`, `RenderPass`, `Framebuffer`, `Commands`,
//!    `Timestamps`), and each owner holds an `Arc<Context>`, so the device, the
//!    allocator and the instance are destroyed only after every object made from them.
//! 2. **No object is destroyed while the device may use it.** Owners destroy in `Drop`
//!    only after [`Context::ready_to_destroy`](context::Context) has seen every
//!    submission finish (waiting up to the frame timeout). A device that never finishes,
//!    or is lost, is marked lost, and from then on every owner and the context leak their
//!    objects instead of destroying them: a leak, never a use after free.
//! 3. **The queue is externally synchronized.** Every `vkQueueSubmit` and
//!    `vkDeviceWaitIdle` takes the context's queue lock; command buffers and fences
//!    belong to one `Commands` (or `Timestamps`) and are recorded through `&mut`, so no
//!    two threads record into or reset the same one.
//! 4. **The host touches device memory only when the device does not.** Mapped memory
//!    is host-coherent; the host writes it before the submission that reads it, and reads
//!    it after the fence wait that follows the last device write, with the transfer-to-host
//!    barrier recorded before that (`commands::HOST_READ`).
//! 5. **Create-info structs outlive the calls they are passed to.** ash 0.38's builders
//!    carry lifetimes, so a borrowed array cannot be freed before the call that reads it.
//! 6. **Teardown runs in a stated order** (`context.rs`): wait idle, drop the allocator,
//!    destroy the device, the debug messenger, then the instance.
//! 7. **Nothing unwinds into the driver.** The debug messenger's callback catches any
//!    panic of its own (a logger's, say) and returns `VK_FALSE` (`debug.rs`).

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
