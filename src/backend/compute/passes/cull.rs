//! Light culling, for scenes with more lights than the uniform block holds. Reads
//! `visibility`, `lights` and the view; writes each tile's light count and list. One
//! invocation per screen tile.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG};
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "cull", spirv::CULL_COMP, layout, [LINEAR_WG, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, tiles: u32) {
    rec.dispatch_linear(pipeline, tiles, DISPATCH_ROW);
}
