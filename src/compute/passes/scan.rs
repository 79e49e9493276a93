//! Prefix sum of the tile counts. Reads `list_len`; writes `list_start` (exclusive
//! prefix sum: where each tile's list starts) and `list_cursor` (a copy, for the scatter's
//! atomics). A single workgroup, looping over chunks, so any tile count fits.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::SCAN_WG;
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "scan", spirv::SCAN_COMP, layout, [SCAN_WG, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline) {
    rec.dispatch_threads(pipeline, [SCAN_WG, 1, 1]);
}
