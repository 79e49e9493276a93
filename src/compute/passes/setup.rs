//! Triangle setup and tile counting. Reads `xformed`, `indices`, `scene` and `view` constants; writes one
//! `Prim` per triangle (the clipped, snapped polygon, its depth plane and tile rectangle,
//! or `count = 0` when culled), adds to `list_len` for every tile of its rectangle, and
//! sums the entries into the binning status. One invocation per triangle.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::LINEAR_WG;
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "setup", spirv::SETUP_COMP, layout, [LINEAR_WG, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, triangle_count: u32) {
    rec.dispatch_linear(pipeline, triangle_count);
}
