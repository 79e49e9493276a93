//! The SSAA resolve. Reads the samples' linear color (`hdr_color`), `visibility`, `coverage` and
//! `surface`; writes the image's `resolved_*` buffers. One invocation per image pixel;
//! recorded only when the view has more than one sample a pixel.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::RESOLVE_WG;
use crate::gpu::shaders as spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "resolve", spirv::RESOLVE_COMP, layout, [RESOLVE_WG, RESOLVE_WG, 1])
}

/// `image`: the image's size (the view's extent divided by its samples a pixel).
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, image: [u32; 2]) {
    rec.dispatch_threads(pipeline, [image[0], image[1], 1]);
}
