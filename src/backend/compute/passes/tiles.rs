//! The tile path. Reads `jobs`, `prims` and the queue; records hits into `visibility`
//! and `coverage`. One workgroup per job (up to `JOB_TILES` tiles of one primitive), one
//! invocation per pixel of a tile; dispatched indirectly from the queue.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::TILE_SIZE;
use crate::gpu::shaders as spirv;
use crate::vulkan::{Buffer, ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "tiles", spirv::TILES_COMP, layout, [TILE_SIZE, TILE_SIZE, 1])
}

/// `args` holds the dispatch (three words) at `offset` bytes.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
    rec.dispatch_indirect(pipeline, args, offset);
}
