//! The background pass, for views that store an output plane. Reads the segments listed
//! as showing no triangle (the back of `segments`) and the queue's count of them; writes
//! the surface and the output planes as shading does for a miss (the color image was
//! cleared to the background).
//! One invocation a pixel of those segments; dispatched indirectly from the queue.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::SHADE_WG;
use crate::gpu::shaders as spirv;
use crate::vulkan::{Buffer, ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "background", spirv::BACKGROUND_COMP, layout, [SHADE_WG, 1, 1])
}

/// `args` holds the dispatch (three words) at `offset` bytes.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
    rec.dispatch_indirect(pipeline, args, offset);
}
