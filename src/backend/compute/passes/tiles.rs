//! The tile path. Reads `jobs`, `prims` and the queue; records hits into `visibility`
//! and `coverage`. One workgroup per job (up to `JOB_TILES` tiles of one primitive),
//! dispatched indirectly from the queue, in one of two variants that make the same
//! image: one invocation per pixel of a tile (`tiles.comp`, for GPUs), or per column of
//! it (`tiles_columns.comp`, for CPU devices, which run eight invocations at a time and
//! repeat a tile's loop step and test for each eight).

use std::sync::Arc;

use super::{Raster, RasterShader};
use crate::error::Result;
use crate::gpu::constants::TILE_SIZE;
use crate::gpu::shaders as spirv;
use crate::vulkan::{Buffer, ComputePipeline, Context, PipelineLayout, Recorder};

/// The variant with an invocation per column of a tile where `columns`, else per pixel,
/// by coverage counting and cutout.
pub fn pipelines(ctx: &Arc<Context>, layout: &PipelineLayout, columns: bool) -> Result<Raster> {
    let shader = match columns {
        true => RasterShader { name: "tiles (columns)", spirv: spirv::TILES_COLUMNS_COMP, size: [TILE_SIZE, 1, 1] },
        false => RasterShader { name: "tiles", spirv: spirv::TILES_COMP, size: [TILE_SIZE, TILE_SIZE, 1] },
    };
    Raster::new(ctx, layout, shader)
}

/// Whether the tile path takes the column variant on this device by default: on a CPU.
pub fn columns_serve(ctx: &Context) -> bool {
    ctx.info().kind == ash::vk::PhysicalDeviceType::CPU
}

/// `args` holds the dispatch (three words) at `offset` bytes.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
    rec.dispatch_indirect(pipeline, args, offset);
}
