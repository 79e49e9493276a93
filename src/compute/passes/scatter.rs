//! Scatter into tile lists. Reads `prims` (tile rectangles) and `list_cursor`; writes each
//! triangle's index into `list_entries` for every tile of its rectangle. One
//! invocation per triangle.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::LINEAR_WG;
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "scatter", spirv::SCATTER_COMP, layout, [LINEAR_WG, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, triangle_count: u32) {
    rec.dispatch_linear(pipeline, triangle_count);
}
