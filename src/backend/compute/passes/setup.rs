//! Triangle setup and the small path. Reads `clip_positions`, `indices`, `vertices` (for
//! the object), `objects`, `scene` and `view` constants. A triangle whose snapped vertices span at most `SMALL_PX` pixels is
//! rasterized right here into `visibility` and `coverage`; any other (and every polygon
//! left by clipping) becomes a `Prim` (snapped polygon, depth plane, tile rectangle) with
//! its jobs, counted in the queue. One invocation per triangle.

use std::sync::Arc;

use super::Counting;
use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG};
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

/// The pipelines without and with coverage counting.
pub fn pipelines(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<Counting> {
    Counting::new(|constants| {
        ComputePipeline::specialized(ctx, "setup", spirv::SETUP_COMP, layout, [LINEAR_WG, 1, 1], constants, false)
    })
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, triangle_count: u32) {
    rec.dispatch_linear(pipeline, triangle_count, DISPATCH_ROW);
}
