//! The raster queue. Reads the queue's counts; writes its indirect dispatch for the tile
//! path (none when the queued jobs do not fit). One invocation.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "queue", spirv::QUEUE_COMP, layout, [1, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline) {
    rec.dispatch_threads(pipeline, [1, 1, 1]);
}
