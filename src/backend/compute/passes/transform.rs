//! Vertex transform. Reads `vertices`, `vertex_normals`, `objects`, `scene` and `view`
//! constants; writes `clip_positions`, `world_positions` and `world_normals`, one
//! invocation per vertex.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG};
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "transform", spirv::TRANSFORM_COMP, layout, [LINEAR_WG, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, vertex_count: u32) {
    rec.dispatch_linear(pipeline, vertex_count, DISPATCH_ROW);
}
