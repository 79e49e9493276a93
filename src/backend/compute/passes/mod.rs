//! The compute passes, one module each. Every module says what its pass reads and
//! writes, builds its pipeline (checking the shader's workgroup size against the host's),
//! and records its dispatch, counted in threads (or read from the queue, for the tile path).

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

use crate::error::Result;
use crate::gpu::constants::SPEC_COUNT_COVERAGE;
use crate::vulkan::ComputePipeline;

/// A raster pass's two pipelines: without and with counting the primitives that cover
/// each pixel centre (`SPEC_COUNT_COVERAGE`), so that a frame that counts nothing runs
/// no code for it.
pub struct Counting {
    without: ComputePipeline,
    with: ComputePipeline,
}

impl Counting {
    /// Both pipelines, from `make` given the specialization constants of each.
    pub fn new(make: impl Fn(&[(u32, u32)]) -> Result<ComputePipeline>) -> Result<Self> {
        Ok(Counting { without: make(&[(SPEC_COUNT_COVERAGE, 0)])?, with: make(&[(SPEC_COUNT_COVERAGE, 1)])? })
    }

    /// The pipeline that counts coverage where `count`, else the one that does not.
    pub fn get(&self, count: bool) -> &ComputePipeline {
        if count {
            &self.with
        } else {
            &self.without
        }
    }
}
