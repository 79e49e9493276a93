//! Shading. Reads `visibility` (the triangle id of each pixel), `xformed`, `indices`, `tri_material`, `materials`,
//! `lights`, `scene` and `view` constants; writes the `color` image. One invocation per pixel.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::{SHADE_WG_X, SHADE_WG_Y};
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "shade", spirv::SHADE_COMP, layout, [SHADE_WG_X, SHADE_WG_Y, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, extent: [u32; 2]) {
    rec.dispatch_threads(pipeline, [extent[0], extent[1], 1]);
}
