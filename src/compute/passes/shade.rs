//! Shading. Reads `visibility` (the triangle id of each pixel), `xformed`, `indices`, `tri_material`, `materials`,
//! `lights`, `scene` and `view` constants; writes the `color` image. One invocation per pixel.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::{SHADE_WG_X, SHADE_WG_Y};
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

/// The subgroup variant where the device's subgroups can shuffle and hold the six words
/// of a light (and a workgroup holds whole subgroups), else the plain one.
pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    let info = ctx.info();
    let size = info.subgroup_size;
    // Full subgroups are guaranteed only when the workgroup's x size is a multiple of the
    // subgroup size (8 on lavapipe); elsewhere the plain variant is the safe one.
    let subgroups = info.subgroup_shuffle && size >= 6 && SHADE_WG_X % size == 0;
    let spirv = if subgroups { spirv::SHADE_SUBGROUP_COMP } else { spirv::SHADE_COMP };
    ComputePipeline::new(ctx, "shade", spirv, layout, [SHADE_WG_X, SHADE_WG_Y, 1])
}

pub fn record(rec: &Recorder, pipeline: &ComputePipeline, extent: [u32; 2]) {
    rec.dispatch_threads(pipeline, [extent[0], extent[1], 1]);
}
