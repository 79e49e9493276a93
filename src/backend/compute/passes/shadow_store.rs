//! The shadow store, after the raster passes rendered one shadow map's view at upload.
//! Reads `visibility` and the map's `ShadowLayer` (the view's `shadow_layer`); writes that
//! map's texels of `shadow_maps`: the distance along the view, +∞ where nothing was hit.
//! One invocation per texel.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::{DISPATCH_ROW, LINEAR_WG};
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "shadow store", spirv::SHADOW_STORE_COMP, layout, [LINEAR_WG, 1, 1])
}

/// `texels`: the map's size squared.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, texels: u32) {
    rec.dispatch_linear(pipeline, texels, DISPATCH_ROW);
}
