//! Triangle setup, in two passes, and the small path.
//!
//! Setup reads `clip_positions` (as texels), `indices`, `vertices` (for the object),
//! `objects`, `scene` and `view` constants; one invocation per triangle. A triangle that
//! needs no clipping and whose snapped vertices span at most `SMALL_PX` pixels is
//! rasterized right there into `visibility` and `coverage`; any other (to clip, or large)
//! is listed in `large_triangles`, counted in the queue.
//!
//! The large setup's queue (one invocation) turns that count into the large setup's
//! indirect dispatch; the large setup (one invocation per listed triangle) clips, snaps
//! and culls again, rasterizes what is small after clipping, and makes any other a `Prim`
//! (snapped polygon, depth plane, tile rectangle) with its jobs, counted in the queue.
//! Two passes because llvmpipe runs every branch's body for all eight lanes of a group,
//! taken or not: in one pass, clipping and queueing cost every eight triangles of a dense
//! mesh what they cost the rare one that needs them.

use std::sync::Arc;

use super::{Raster, RasterShader};
use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG};
use crate::gpu::shaders as spirv;
use crate::vulkan::commands::{COMPUTE_AND_INDIRECT, COMPUTE_WRITE};
use crate::vulkan::{Buffer, ComputePipeline, Context, PipelineLayout, Recorder};

/// Setup's pipelines by coverage counting and cutout.
pub fn pipelines(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<Raster> {
    Raster::new(ctx, layout, RasterShader { name: "setup", spirv: spirv::SETUP_COMP, size: [LINEAR_WG, 1, 1] })
}

/// The large setup's pipelines by coverage counting and cutout.
pub fn large_pipelines(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<Raster> {
    let shader = RasterShader { name: "large setup", spirv: spirv::SETUP_LARGE_COMP, size: [LINEAR_WG, 1, 1] };
    Raster::new(ctx, layout, shader)
}

pub fn large_queue_pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "large setup queue", spirv::LARGE_QUEUE_COMP, layout, [1, 1, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, triangle_count: u32) {
    rec.dispatch_linear(pipeline, triangle_count, DISPATCH_ROW);
}

/// The large setup's queue, then the large setup; `args` holds the queue at `offset`
/// bytes (the large setup's dispatch, three words). Setup's writes must be ordered before.
pub fn record_large(rec: &Recorder, queue: &ComputePipeline, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
    rec.dispatch_threads(queue, [1, 1, 1]);
    rec.barrier(COMPUTE_WRITE, COMPUTE_AND_INDIRECT);
    rec.dispatch_indirect(pipeline, args, offset);
}
