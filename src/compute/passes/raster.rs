//! Tiled raster. Reads `list_start`, `list_len`, `list_entries`, `prims`; writes the
//! `visibility` image (depth bits, triangle id, coverage count per pixel). One workgroup
//! per tile, one invocation per pixel of it.

use std::sync::Arc;

use crate::error::Result;
use crate::shader_constants::TILE_SIZE;
use crate::vulkan::shader::spirv;
use crate::vulkan::{ComputePipeline, Context, PipelineLayout, Recorder};

pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<ComputePipeline> {
    ComputePipeline::new(ctx, "raster", spirv::RASTER_COMP, layout, [TILE_SIZE, TILE_SIZE, 1])
}

/// Dispatches whole tiles: the workgroup count is the tile grid, not the pixel count.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, tiles: [u32; 2]) {
    rec.dispatch_threads(pipeline, [tiles[0] * TILE_SIZE, tiles[1] * TILE_SIZE, 1]);
}
