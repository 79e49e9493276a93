//! Vertex transform. Reads `vertices`, `objects`, `scene` and `view` constants; writes `xformed`
//! (clip position, world position, world normal), one invocation per vertex.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::LINEAR_WG;
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "transform", spirv::TRANSFORM_COMP, layout, [LINEAR_WG, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, vertex_count: u32) {
    rec.dispatch_linear(pipeline, vertex_count);
}
