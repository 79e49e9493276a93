//! The compute passes, one module each. Every module says what its pass reads and
//! writes, builds its pipeline (checking the shader's workgroup size against the host's),
//! and records its dispatch, counted in threads (or read from the queue, for the passes
//! that run over what an earlier pass listed: the large setup, the tile path, shading and
//! the background).

pub mod background;
pub mod cull;
pub mod queue;
pub mod resolve;
pub mod segments;
pub mod setup;
pub mod shade;
pub mod shadow_store;
pub mod tiles;
pub mod transform;

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::gpu::constants::{SPEC_COUNT_COVERAGE, SPEC_CUTOUT};
use crate::vulkan::{ComputePipeline, Context, PipelineLayout};

/// A raster pass's shader: its name, SPIR-V and workgroup size.
#[derive(Clone, Copy)]
pub struct RasterShader {
    pub name: &'static str,
    pub spirv: &'static [u8],
    pub size: [u32; 3],
}

/// A raster pass's pipelines, specialized for counting the primitives that cover each
/// pixel centre (`SPEC_COUNT_COVERAGE`) and for testing the alpha cutout
/// (`SPEC_CUTOUT`), so that a frame that counts nothing, or a scene without cutout, runs
/// no code for it. The two without cutout are made with the renderer, the two with it at
/// the first upload of a scene that needs them ([`Raster::prepare_cutout`]).
pub struct Raster {
    shader: RasterShader,
    /// By `count as usize + 2 * cutout as usize`.
    pipelines: [Option<ComputePipeline>; 4],
}

impl Raster {
    pub fn new(ctx: &Arc<Context>, layout: &PipelineLayout, shader: RasterShader) -> Result<Self> {
        let mut raster = Raster { shader, pipelines: [None, None, None, None] };
        for count in [false, true] {
            raster.pipelines[count as usize] = Some(raster.make(ctx, layout, count, false)?);
        }
        Ok(raster)
    }

    fn make(&self, ctx: &Arc<Context>, layout: &PipelineLayout, count: bool, cutout: bool) -> Result<ComputePipeline> {
        let RasterShader { name, spirv, size } = self.shader;
        let constants = [(SPEC_COUNT_COVERAGE, count as u32), (SPEC_CUTOUT, cutout as u32)];
        ComputePipeline::specialized(ctx, name, spirv, layout, size, &constants, false)
    }

    /// Makes the pipelines with the cutout test, unless they are made already.
    pub fn prepare_cutout(&mut self, ctx: &Arc<Context>, layout: &PipelineLayout) -> Result<()> {
        for count in [false, true] {
            if self.pipelines[count as usize + 2].is_none() {
                self.pipelines[count as usize + 2] = Some(self.make(ctx, layout, count, true)?);
            }
        }
        Ok(())
    }

    /// The pipeline that counts coverage where `count` and tests the cutout where
    /// `cutout` (made by [`Raster::prepare_cutout`]).
    pub fn get(&self, count: bool, cutout: bool) -> Result<&ComputePipeline> {
        self.pipelines[count as usize + 2 * cutout as usize].as_ref().ok_or_else(|| {
            Error::Internal(format!("the {} pipeline with the cutout test was not made", self.shader.name))
        })
    }
}
