//! The segments pass and its queue. The pass reads `segment_hits` (which the raster
//! marked); lists every shading segment (`SEGMENT_PIXELS` pixels of a row) in
//! `segments`, at the front when the raster kept a hit in one of its pixels, else at the
//! back, counting both in the queue. One invocation per `SEGMENT_GROUP` segments. The segment queue (one invocation) turns the two counts into the indirect
//! dispatches of the shading and background passes.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG, SEGMENT_GROUP, SEGMENT_PIXELS};
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "segments", spirv::SEGMENTS_COMP, layout, [LINEAR_WG, 1, 1])
}

pub fn queue_pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "segment queue", spirv::SEGMENT_QUEUE_COMP, layout, [1, 1, 1])
}

/// `extent`: the samples the frame renders along x and y.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, queue: &ComputePipeline, extent: [u32; 2]) {
    rec.dispatch_linear(pipeline, total(extent).div_ceil(SEGMENT_GROUP as u64) as u32, DISPATCH_ROW);
    rec.barrier(crate::vulkan::commands::COMPUTE_WRITE, crate::vulkan::commands::COMPUTE_AND_INDIRECT);
    rec.dispatch_threads(queue, [1, 1, 1]);
}

/// Segments a frame of `extent` samples lists: the words of its segment buffer.
pub fn total(extent: [u32; 2]) -> u64 {
    extent[0].div_ceil(SEGMENT_PIXELS) as u64 * extent[1] as u64
}
