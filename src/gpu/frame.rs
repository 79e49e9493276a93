//! What rendering one view produces, whichever backend made it.

use crate::gpu::constants::NO_TRIANGLE;
use crate::gpu::planes::{PlaneId, PlaneSet, PLANES};
use crate::scene::Camera;

/// One rendered frame: the image and the visibility data behind it, per pixel in
/// row-major order with row 0 at the top.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// RGB8, three bytes per pixel.
    pub rgb: Vec<u8>,
    /// Whether [`Frame::rgb`] holds sRGB-encoded values ([`FrameOutputs::srgb`]), else the
    /// spec's linear ones.
    pub srgb: bool,
    /// The visible triangle per pixel (its index in scene order), or [`NO_TRIANGLE`].
    pub triangle: Vec<u32>,
    /// NDC depth (0 at the near plane, 1 at the far plane) of the visible triangle; 1 for background.
    pub depth: Vec<f32>,
    /// How many primitives cover each pixel centre, before the depth test: from the cpu
    /// backend always, from the compute backend when asked for
    /// ([`Renderer::set_count_coverage`](crate::Renderer::set_count_coverage)), else 0 (the
    /// pipeline backend's fixed-function raster cannot report it).
    pub coverage: Vec<u32>,
    /// Eye depth per pixel, when asked for ([`FrameOutputs::surface`]; else empty): the
    /// distance from the eye to the visible point along the camera's viewing direction,
    /// in world units; 0 for the background.
    pub eye_depth: Vec<f32>,
    /// The world-space shading normal per pixel, when asked for ([`FrameOutputs::surface`];
    /// else empty): three floats, the normal the lighting used (unit length, on the side
    /// of the surface the eye sees), through its 32-bit octahedral encoding (`pack_normal`
    /// in `shaders/lighting.glsl`: within 1e-4 a component); 0, 0, 0 for the background.
    pub normals: Vec<f32>,
    /// The output planes, one per row of [`PLANES`], in order: `channels` floats a pixel
    /// when asked for ([`FrameOutputs::planes`]), else empty. [`Frame::plane`] reads one.
    pub planes: Vec<Vec<f32>>,
    /// Time per pass in milliseconds: GPU timestamps for the Vulkan backends (where the
    /// device has them), wall-clock time for the CPU backend.
    pub timings: Vec<(&'static str, f64)>,
    /// How the frame was made.
    pub stats: FrameStats,
    /// The samples a pixel along each axis it was rendered with (SSAA; 0 or 1: one).
    pub ssaa: u32,
}

/// What the depth output measures ([`Frame::eye_depth`] or [`Frame::ray_distance`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthMeasure {
    /// Depth along the optical axis: the eye depth (pyrender's and Open3D's depth).
    #[default]
    Axis,
    /// Distance along the pixel's ray, from the eye (orthographic: from the image plane).
    Ray,
}

impl DepthMeasure {
    pub const NAMES: [(&'static str, DepthMeasure); 2] = [("axis", DepthMeasure::Axis), ("ray", DepthMeasure::Ray)];
}

/// What a renderer's frames produce besides the 8-bit color and the visibility data
/// ([`Renderer::set_outputs`](crate::Renderer::set_outputs)). Each is off by default: it
/// costs a write per pixel and memory for the image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameOutputs {
    /// Fill [`Frame::eye_depth`] and [`Frame::normals`].
    pub surface: bool,
    /// Fill these output planes ([`Frame::plane`]; `gpu::planes` lists them, and says
    /// which backends make each).
    pub planes: PlaneSet,
    /// Store [`Frame::rgb`] with the sRGB transfer curve instead of the spec's linear
    /// values (the curve is applied to the clamped linear value before rounding).
    pub srgb: bool,
}

impl FrameOutputs {
    /// These outputs and the plane `id` too.
    pub fn with(self, id: PlaneId) -> FrameOutputs {
        FrameOutputs { planes: self.planes.with(id), ..self }
    }

    /// Its `VIEW_*` bits for the shaders (each plane's store bit).
    pub fn view_flags(self) -> u32 {
        use crate::gpu::constants::{VIEW_SRGB, VIEW_SURFACE};
        let planes = self.planes.iter().fold(0, |bits, id| bits | id.store_flag());
        (if self.surface { VIEW_SURFACE } else { 0 }) | (if self.srgb { VIEW_SRGB } else { 0 }) | planes
    }
}

/// The sRGB transfer curve (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(c: f64) -> f64 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear channel value as the 8-bit image stores it (docs/lighting-model.md): clamped
/// to [0, 1], through the sRGB curve when asked for, then `round(255 · c)`, ties to even;
/// NaN as 0.
pub fn quantize_channel(c: f64, srgb: bool) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let c = if srgb { srgb_encode(c) } else { c };
    (c * 255.0).round_ties_even() as u8
}

/// A unit normal as the GPU backends store it (`pack_normal` in `shaders/lighting.glsl`):
/// the point where it meets the octahedron |x| + |y| + |z| = 1, unfolded onto the square
/// [−1, 1]² (the lower half folded over the corners), as two snorm16 in a word, x in the
/// low half. Each component is `round(32767 · clamp(c, −1, 1))`, as `packSnorm2x16`.
pub fn pack_normal(n: [f64; 3]) -> u32 {
    let l1 = n[0].abs() + n[1].abs() + n[2].abs();
    let (mut x, mut y) = (n[0] / l1, n[1] / l1);
    if n[2] < 0.0 {
        let sign = |c: f64| if c >= 0.0 { 1.0 } else { -1.0 };
        (x, y) = ((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y));
    }
    let snorm = |c: f64| ((c.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32;
    snorm(x) | (snorm(y) << 16)
}

/// The unit normal of a word [`pack_normal`] made, as [`Frame::normals`] holds it.
pub fn unpack_normal(word: u32) -> [f32; 3] {
    let snorm = |bits: u32| ((bits as u16 as i16) as f32 / 32767.0).max(-1.0);
    let (mut x, mut y) = (snorm(word & 0xffff), snorm(word >> 16));
    let z = 1.0 - x.abs() - y.abs();
    if z < 0.0 {
        (x, y) = ((1.0 - y.abs()).copysign(x), (1.0 - x.abs()).copysign(y));
    }
    let scale = (x * x + y * y + z * z).sqrt().recip();
    [x * scale, y * scale, z * scale]
}

/// A unit normal as the normals PNG stores it: `round(255 · (0.5 · c + 0.5))` a channel
/// (half away from zero, as `f64::round`: for these values in [0, 255], `x + 0.5`
/// truncated, which needs no call to `round`).
pub fn normal_rgb8(n: [f32; 3]) -> [u8; 3] {
    n.map(|c| ((0.5 * c as f64 + 0.5).clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
}

/// Book-keeping of one frame, for benchmarks and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Times the frame was submitted: 2 when the tile path's buffers were too small for
    /// it, were grown, and the frame rendered again (compute backend only).
    pub submissions: u32,
    /// Triangles the compute backend's setup left to its large setup: those to clip, and
    /// the large ones (setup rasterized the small rest itself).
    pub large_setup: u64,
    /// Primitives the compute backend's tile path rasterized (large triangles and
    /// clipped polygons; the small ones setup rasterizes itself).
    pub tile_prims: u64,
    /// Jobs (up to `JOB_TILES` tiles of one primitive) of the tile path.
    pub tile_jobs: u64,
    /// Segments (`SEGMENT_PIXELS` pixels of a row, samples with SSAA) the
    /// compute backend's shading pass shaded: those the raster marked as hit. The rest
    /// only got the background.
    pub shaded_segments: u64,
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

    /// The distance from the eye to the visible point along each pixel's ray, in world
    /// units (0 for the background; empty when [`Frame::eye_depth`] is), for the frame
    /// rendered with `camera`: the eye depth times the length of the ray's direction
    /// scaled to unit depth, `|c + x r + y u|` ([`Camera::rays`]), at the sample the depth
    /// came from (the pixel centre, or sample (N/2, N/2) of N×N with SSAA), in f64. An
    /// orthographic ray runs along the view, so there it is the eye depth: the distance
    /// from the image plane.
    pub fn ray_distance(&self, camera: &Camera) -> Vec<f32> {
        if camera.is_orthographic() {
            return self.eye_depth.clone();
        }
        let n = self.ssaa.max(1);
        let (w, h) = (self.width * n, self.height * n);
        let rays = camera.rays(w, h);
        let mut out = Vec::with_capacity(self.eye_depth.len());
        for (i, &d) in self.eye_depth.iter().enumerate() {
            let (x, y) = (i as u32 % self.width, i as u32 / self.width);
            let (sx, sy) = ((x * n + n / 2) as f64 + 0.5, (y * n + n / 2) as f64 + 0.5);
            let dir = rays.centre + rays.right * (2.0 * sx / w as f64 - 1.0) + rays.up * (1.0 - 2.0 * sy / h as f64);
            out.push((d as f64 * dir.length()) as f32);
        }
        out
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * self.index(x, y);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// The plane `id`, `channels` floats a pixel; empty unless the frame was asked for it.
    pub fn plane(&self, id: PlaneId) -> &[f32] {
        self.planes.get(id.index()).map_or(&[], |p| p.as_slice())
    }

    /// Makes room for every plane ([`Frame::planes`]): `pixels` pixels of each asked for,
    /// none of the others.
    pub fn size_planes(&mut self, outputs: FrameOutputs, pixels: usize) {
        self.planes.resize_with(PLANES.len(), Vec::new);
        for (id, plane) in PlaneId::all().zip(&mut self.planes) {
            let len = if outputs.planes.contains(id) { pixels * id.plane().channels as usize } else { 0 };
            plane.resize(len, 0.0);
        }
    }

    /// The normal of pixel `index` as the normals PNG stores it (`round(255 · (0.5 · c + 0.5))`); 0, 0, 0
    /// for the background.
    pub fn normal_rgb8(&self, index: usize) -> [u8; 3] {
        match self.triangle[index] {
            NO_TRIANGLE => [0; 3],
            _ => normal_rgb8([0, 1, 2].map(|k| self.normals[3 * index + k])),
        }
    }

    pub fn triangle_at(&self, x: u32, y: u32) -> Option<u32> {
        Some(self.triangle[self.index(x, y)]).filter(|&t| t != NO_TRIANGLE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit vectors spread over the sphere (a Fibonacci lattice), the axes, and the
    /// octahedron's edges and fold lines, where the encoding changes branch.
    fn directions() -> Vec<[f64; 3]> {
        let n = 200_000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut out: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = golden * i as f64;
                [r * a.cos(), r * a.sin(), z]
            })
            .collect();
        let s = 0.5f64.sqrt();
        for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [s, s, 0.0], [s, 0.0, -s], [0.0, -s, -s]] {
            out.push(v);
            out.push(v.map(|c: f64| -c));
        }
        out
    }

    #[test]
    fn a_packed_normal_unpacks_within_1e_4_a_component_and_unit_length() {
        let mut worst = 0.0f64;
        for n in directions() {
            let got = unpack_normal(pack_normal(n));
            let error = (0..3).map(|k| (got[k] as f64 - n[k]).abs()).fold(0.0, f64::max);
            worst = worst.max(error);
            let length = got.iter().map(|&c| (c as f64).powi(2)).sum::<f64>().sqrt();
            assert!((length - 1.0).abs() < 1e-6, "{n:?}: length {length}");
            assert!(error < 1e-4, "{n:?} came back as {got:?}");
        }
        // Far finer than the 8 bits a channel of the normals PNG: 1/255 of the range is 0.0078.
        assert!(worst > 1e-6, "the encoding rounds: {worst}");
    }

    #[test]
    fn the_normals_png_stores_half_n_plus_half() {
        assert_eq!(normal_rgb8([0.0, 0.0, 1.0]), [128, 128, 255]);
        assert_eq!(normal_rgb8([-1.0, 0.5, -0.5]), [0, 191, 64]);
    }
}
