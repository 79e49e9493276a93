//! What rendering one view produces, whichever backend made it.

use crate::shader_constants::NO_TRIANGLE;

/// One rendered frame: the image and the visibility data behind it, per pixel in
/// row-major order with row 0 at the top.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// RGB8, three bytes per pixel.
    pub rgb: Vec<u8>,
    /// The visible triangle per pixel (its index in scene order), or [`NO_TRIANGLE`].
    pub triangle: Vec<u32>,
    /// NDC depth (0 at the near plane, 1 at the far plane) of the visible triangle; 1 for background.
    pub depth: Vec<f32>,
    /// How many primitives cover each pixel centre, before the depth test: from the cpu
    /// backend always, from the compute backend when asked for
    /// ([`Renderer::set_count_coverage`](crate::Renderer::set_count_coverage)), else 0 (the
    /// pipeline backend's fixed-function raster cannot report it).
    pub coverage: Vec<u32>,
    /// Time per pass in milliseconds: GPU timestamps for the Vulkan backends (where the
    /// device has them), wall-clock time for the CPU backend.
    pub timings: Vec<(&'static str, f64)>,
    /// How the frame was made.
    pub stats: FrameStats,
}

/// Book-keeping of one frame, for benchmarks and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Times the frame was submitted: 2 when the tile path's buffers were too small for
    /// it, were grown, and the frame rendered again (compute backend only).
    pub submissions: u32,
    /// Primitives the compute backend's tile path rasterized (large triangles and
    /// clipped polygons; the small ones setup rasterizes itself).
    pub tile_prims: u64,
    /// Jobs (up to `JOB_TILES` tiles of one primitive) of the tile path.
    pub tile_jobs: u64,
}

impl FrameStats {
    /// The same statistics with another submission count.
    pub fn with_submissions(self, submissions: u32) -> FrameStats {
        FrameStats { submissions, ..self }
    }
}

impl Frame {
    pub fn index(&self, x: u32, y: u32) -> usize {
        (y * self.width + x) as usize
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * self.index(x, y);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    pub fn triangle_at(&self, x: u32, y: u32) -> Option<u32> {
        Some(self.triangle[self.index(x, y)]).filter(|&t| t != NO_TRIANGLE)
    }
}
