//! Host mirrors of the structs and blocks in `shaders/common.glsl`.
//!
//! Each is `#[repr(C)]` and `bytemuck::Pod`, padded by hand to the layout its block gives
//! it (std430 for storage buffers, std140 for the uniform blocks), with the GLSL member
//! names for its field names and one field for each member: no word carries two meanings,
//! and a vector holds one quantity (a color, a position, x and y), never values known by
//! their place in it.
//!
//! The layout test (`structs/layout.rs`, run by `cargo test --lib layout`) guards against a change made
//! on one side only. It reads every block of every compiled shader (the embedded SPIR-V,
//! through `rspirv`), finds each struct there by name, and compares each member's offset,
//! size and kind of number with the Rust field of the same name (`offset_of!`,
//! `size_of`), and the struct's size (its array stride) with `size_of`; a block or member
//! with no entry in its table, and a Rust field with no member, fail it too. A `uint
//! extra;` added after `direction` in GLSL's `Light` alone, for one, fails it with
//! (abridged; each line ends with the shaders that declare the block):
//!
//! ```text
//! the Rust mirrors of src/gpu/structs.rs disagree with the compiled shaders (shaders/common.glsl):
//!   GLSL Light in LightBlock.lights[] vs Rust Light: 112 bytes an element in the shader (its array stride), 96 in Rust (size_of) [cull.comp, pipeline.frag, shade.comp]
//!   GLSL Light in LightBlock.lights[] vs Rust Light: member `ambient`: offset 64 in the shader, 48 in Rust [cull.comp, pipeline.frag, shade.comp]
//!   ... (`shadow_first`, `diffuse`, `shadow_count`, `specular` moved by 16 bytes too)
//!   GLSL Light in LightBlock.lights[] vs Rust Light: member `extra` (offset 48, 4 bytes) in the shader has no Rust field [cull.comp, pipeline.frag, shade.comp]
//!   GLSL Light in LightUniformBlock.ubo_lights[128] vs Rust Light: 112 bytes an element in the shader (its array stride), 96 in Rust (size_of) [pipeline.frag, shade.comp]
//!   ... (the same lines for the std140 copy)
//! ```
//!
//! What the test cannot see is a shader that reads a struct's bytes by position: the
//! subgroup shading variant reads a [`Light`] as [`LIGHT_WORDS`](crate::gpu::constants::LIGHT_WORDS)
//! vec4 words (`shaders/lighting.glsl`, `shuffled_light`), whose meaning follows Light's
//! offsets; the rendering tests cover it.

use bytemuck::{Pod, Zeroable};

/// Constants of a scene, uploaded with it (`SceneConstants` in GLSL, std140 in `SceneBlock`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct SceneConstants {
    /// rgb: the color where no triangle is hit (w: 1).
    pub background: [f32; 4],
    pub vertex_count: u32,
    pub triangle_count: u32,
    pub light_count: u32,
    /// `SCENE_*` bits.
    pub flags: u32,
    /// The lights are grouped by kind (`pack::light_order`): ambient lights from 0, then
    /// directional lights from here ...
    pub directional_first: u32,
    /// ... point lights from here ...
    pub point_first: u32,
    /// ... and spot lights from here up to `spot_end`.
    pub spot_first: u32,
    /// The end of the spot lights, and of every light (`light_count`).
    pub spot_end: u32,
    /// rgb: the sum of the ambient lights' intensities; their whole contribution is `k_a`
    /// times it (w: 0).
    pub ambient: [f32; 4],
}

/// Constants of one view: the camera and the image size (`ViewConstants` in GLSL, std140
/// in `ViewBlock`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ViewConstants {
    /// World to clip space (column-major).
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    /// xyz: the camera's position in world space (w: 1).
    pub eye: [f32; 4],
    /// Width and height in samples (the image's size times `ssaa`).
    pub extent: [u32; 2],
    /// Tiles in x and y.
    pub tiles: [u32; 2],
    /// `tiles[0] * tiles[1]`.
    pub tile_total: u32,
    /// `VIEW_*` bits.
    pub flags: u32,
    /// Samples a pixel along each axis (SSAA): `extent` is then N times the image's size,
    /// and the resolve pass filters each N×N block into one pixel. 1 without SSAA.
    pub ssaa: u32,
    /// A shadow map's view: the layer the shadow-store pass writes (else unused).
    pub shadow_layer: u32,
    /// The guard band in clip space, for x and y: clipping keeps |x| ≤ `guard[0]` · w and
    /// |y| ≤ `guard[1]` · w (z, w: 0).
    pub guard: [f32; 4],
    /// The camera's unit view direction (xyz; w: 0), which eye depth is measured along.
    /// Zero for a shadow map's view, as are the three below.
    pub ray_forward: [f32; 4],
    /// A pixel's camera ray is `ray_centre + x · ray_right + y · ray_up` at NDC (x, y)
    /// from the eye (xyz; w: 0), from the camera in f64 (`scene::Rays`): with a field of
    /// view, the unit forward and the right and up axes scaled by the tangents of the half
    /// angles; with an intrinsic matrix, off-centre and skewed as K says. Through the
    /// inverse view-projection, the ray would be a near-plane point less the eye, which
    /// loses the digits a sliver's width needs. Orthographic (`VIEW_ORTHOGRAPHIC`): the
    /// ray runs along `ray_forward` from `eye + ray_centre + x · ray_right + y · ray_up`.
    pub ray_centre: [f32; 4],
    pub ray_right: [f32; 4],
    pub ray_up: [f32; 4],
}

/// A vertex's position and object, as the GPU reads it (`VertexPosition` in GLSL, std430
/// in `VertexBlock`); its normal goes in a separate array of `[f32; 4]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct VertexPosition {
    /// In object space.
    pub position: [f32; 3],
    /// Index into the objects.
    pub object: u32,
}

/// A vertex as the host keeps it (position, object, normal); no shader reads it as is.
/// Uploaded as a [`VertexPosition`] and a normal.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub object: u32,
    pub normal: [f32; 3],
    pub pad: f32,
}

/// A scene object (`Object` in GLSL, std430 in `ObjectBlock`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Object {
    /// Object to world space (column-major).
    pub model: [[f32; 4]; 4],
    /// The inverse transpose of the model matrix's upper 3×3, which carries normals to
    /// world space.
    pub normal_matrix: [[f32; 4]; 4],
    /// `OBJECT_*` bits.
    pub flags: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// A Phong material (`Material` in GLSL, std430 in `MaterialBlock`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Material {
    /// rgb: k_a (w: 0).
    pub ambient: [f32; 4],
    /// rgb: k_d (w: 0).
    pub diffuse: [f32; 4],
    /// k_s.
    pub specular: [f32; 3],
    /// The shininess alpha.
    pub shininess: f32,
    /// rgb: k_e, the emission (w: 0).
    pub emission: [f32; 4],
    /// The texture maps of k_d, k_a, k_s and k_e: each its number in the texture table
    /// plus one, 0 for none (floats: exact, and no denormal for a texel read to flush).
    pub maps: [f32; 4],
    /// The alpha cutout: x, the cutoff (0 for none: every alpha passes); y, the alpha
    /// factor; z, the alpha map's number in the texture table plus one (0 for none).
    pub cutout: [f32; 4],
}

/// A light source (`Light` in GLSL; docs/lighting-model.md): std430 in `LightBlock`, and
/// the same layout in the std140 uniform block `LightUniformBlock`, which holds the first
/// `UBO_LIGHTS` of them. The subgroup shading variant reads it as
/// [`LIGHT_WORDS`](crate::gpu::constants::LIGHT_WORDS) words of 16 bytes, each holding the
/// members at its offsets.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Light {
    /// `LIGHT_*`.
    pub kind: u32,
    /// Spot: cos(theta_max) (−2 for a cutoff of 180°, which admits every direction).
    pub cos_cutoff: f32,
    /// Spot: the exponent e of its profile.
    pub exponent: f32,
    /// Point and spot: no light beyond this distance; 0 for no limit.
    pub range: f32,
    /// Point and spot: xyz, its position (w: 1).
    pub position: [f32; 4],
    /// Spot and directional: xyz, the direction the light travels. w, spot: the smooth
    /// cone's `1 / (cos θ_inner − cos θ_max)`, 0 for the lecture's hard cone.
    pub direction: [f32; 4],
    /// I_a.
    pub ambient: [f32; 3],
    /// Its first shadow map, an index into the scene's [`ShadowLayer`]s (0 without shadows).
    pub shadow_first: u32,
    /// I_d.
    pub diffuse: [f32; 3],
    /// How many shadow maps it has: 0 (no shadows), 1, or 6 (the faces of a cube).
    pub shadow_count: u32,
    /// rgb: I_s (w: 0).
    pub specular: [f32; 4],
}

/// A triangle after setup, queued for the tile path (`Prim` in GLSL, std430 in
/// `PrimBlock`): written and read by the shaders only; the host sizes its buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Prim {
    /// The clipped polygon's fixed-point screen positions (`SUBPIXEL_BITS` fraction bits),
    /// wound so that its interior has positive edge functions.
    pub v: [[i32; 2]; crate::gpu::constants::MAX_POLY_VERTS as usize],
    /// NDC depth per fixed-point unit of x and of y, relative to `v[0]`.
    pub depth_slope: [f32; 2],
    /// NDC depth at `v[0]`.
    pub depth_origin: f32,
    pub pad0: u32,
    /// The first tile (x, y) of the tile rectangle it covers.
    pub tile_first: [i32; 2],
    /// The last tile (x, y), inclusive.
    pub tile_last: [i32; 2],
    /// Vertices in `v`.
    pub count: u32,
    /// The index of the source triangle.
    pub triangle: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// One job of the tile path: up to `JOB_TILES` tiles of one primitive's tile rectangle
/// (`Job` in GLSL, std430 in `JobBlock`): written and read by the shaders only; the host
/// sizes its buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Job {
    /// The primitive, an index into the [`Prim`]s.
    pub prim: u32,
    /// The job's first tile in the primitive's tile rectangle, counted row by row.
    pub first_tile: u32,
}

/// What the large setup queued for the tile path, and the indirect dispatch that runs it;
/// what the segments pass listed for shading, and the two indirect dispatches that shade
/// and clear them; how many triangles setup listed for the large setup, and its dispatch
/// (the block `QueueBlock` in GLSL, std430). The host clears it before each submission
/// and reads the counters back after it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Queue {
    /// Primitives the large setup queued (more than the buffer holds: then nothing was written).
    pub prim_count: u32,
    /// Jobs the large setup queued.
    pub job_count: u32,
    /// Non-zero if `job_count` overflowed 32 bits.
    pub wrapped: u32,
    pub pad0: u32,
    /// Workgroups of the tile path in x, y and z (`VkDispatchIndirectCommand`), written
    /// by the queue pass.
    pub dispatch: [u32; 3],
    pub pad1: u32,
    /// Segments that show a triangle, listed from the front of the segment list.
    pub hit_segments: u32,
    /// Segments that show none, listed from its back.
    pub miss_segments: u32,
    pub pad2: u32,
    pub pad3: u32,
    /// Workgroups of the shading pass (over the hit segments), written by the segment queue.
    pub shade_dispatch: [u32; 3],
    pub pad4: u32,
    /// Workgroups of the background pass (over the missed segments).
    pub background_dispatch: [u32; 3],
    pub pad5: u32,
    /// Workgroups of the large setup (over the triangles setup listed for it), written by
    /// the large setup's queue.
    pub large_dispatch: [u32; 3],
    /// Triangles setup listed for the large setup.
    pub large_count: u32,
}

/// One shadow map: the light's view it is rendered from and looked up with
/// (`ShadowLayer` in GLSL, std430 in `ShadowLayerBlock`; see [`crate::gpu::shadow`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ShadowLayer {
    /// World to the map's clip space (depth in [0, 1], +Y up, as a camera's).
    pub view_proj: [[f32; 4]; 4],
    /// The near and far distance along the view.
    pub near: f32,
    pub far: f32,
    /// The world size of a texel (orthographic) or of a texel at distance 1 (perspective).
    pub texel_size: f32,
    /// The light's depth bias, in texels.
    pub depth_bias: f32,
    /// Texels a side.
    pub size: u32,
    /// The map's first texel in the shadow atlas.
    pub first_texel: u32,
    /// 1 for an orthographic map (a directional light's), 0 for a perspective one.
    pub orthographic: u32,
    /// On the first of a light's own maps, for the view being rendered: 1 + the index of
    /// the light's first detail map (0: none in this view), and the view depths where its
    /// second and third begin (`gpu::shadow::ShadowPlan::fit`). 0 elsewhere.
    pub detail: u32,
    pub cascade_splits: [f32; 2],
    pub pad0: u32,
    pub pad1: u32,
}

// The shading pass reads a shadow map's view as seven texels of 16 bytes.
const _: () = assert!(std::mem::size_of::<ShadowLayer>() == 7 * 16);

// The subgroup shading variant reads a light as LIGHT_WORDS words of 16 bytes.
const _: () = assert!(std::mem::size_of::<Light>() == 16 * crate::gpu::constants::LIGHT_WORDS as usize);

#[cfg(test)]
mod layout;

const _: () = assert!(std::mem::size_of::<Material>() == 16 * crate::gpu::constants::MATERIAL_TEXELS as usize);
