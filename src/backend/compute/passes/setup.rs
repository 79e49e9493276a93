//! Triangle setup and the small path. Reads `clip_positions`, `indices`, `vertices` (for
//! the object), `objects`, `scene` and `view` constants. A triangle whose snapped vertices span at most `SMALL_PX` pixels is
//! rasterized right here into `visibility` and `coverage`; any other (and every polygon
//! left by clipping) becomes a `Prim` (snapped polygon, depth plane, tile rectangle) with
//! its jobs, counted in the queue. One invocation per triangle.

use std::sync::Arc;

use super::{Raster, RasterShader};
use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG};
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

/// The pipelines by coverage counting and cutout.
pub fn pipelines(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<Raster> {
    Raster::new(ctx, layout, RasterShader { name: "setup", spirv: spirv::SETUP_COMP, size: [LINEAR_WG, 1, 1] })
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, triangle_count: u32) {
    rec.dispatch_linear(pipeline, triangle_count, DISPATCH_ROW);
}
