//! Host mirrors of the structs in `shaders/common.glsl`.
//!
//! Each is `#[repr(C)]` and `bytemuck::Pod`, padded by hand to the std430 (or std140,
//! for the two constant blocks) layout, with a compile-time size check so a field added on one side
//! only fails the build instead of corrupting a buffer.

use bytemuck::{Pod, Zeroable};

/// Constants of a scene, uploaded with it (`SceneConstants` in GLSL, std140).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct SceneConstants {
    pub background: [f32; 4],
    pub vertex_count: u32,
    pub triangle_count: u32,
    pub light_count: u32,
    /// `SCENE_*` bits.
    pub flags: u32,
    /// Where each kind's lights begin in the (kind-grouped) light array: directional,
    /// point, spot, and the end of the spot lights. Ambient lights come first.
    pub light_first: [u32; 4],
    /// The sum of the ambient lights' intensities (rgb): their whole contribution is
    /// `k_a` times it.
    pub ambient: [f32; 4],
}

/// Constants of one view: the camera and the image size (`ViewConstants` in GLSL, std140).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ViewConstants {
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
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
    pub guard: [f32; 4],
}

/// A vertex's position and object, as the GPU reads it (`VertexPosition` in GLSL); its
/// normal goes in a separate array of `[f32; 4]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct VertexPosition {
    pub position: [f32; 3],
    pub object: u32,
}

/// A vertex as the host keeps it (position, object, normal). Uploaded as a
/// [`VertexPosition`] and a normal.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub object: u32,
    pub normal: [f32; 3],
    pub pad: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Object {
    pub model: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
    /// x: `OBJECT_*` bits.
    pub flags: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Material {
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    /// rgb: k_s, w: shininess.
    pub specular: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Light {
    pub kind: u32,
    pub cos_cutoff: f32,
    pub exponent: f32,
    /// Point and spot: no light beyond this distance; 0 for no limit.
    pub range: f32,
    pub position: [f32; 4],
    pub direction: [f32; 4],
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Prim {
    pub v: [[i32; 2]; crate::gpu::constants::MAX_POLY_VERTS as usize],
    pub depth_plane: [f32; 4],
    pub tile_rect: [i32; 4],
    pub count: u32,
    pub triangle: u32,
    pub pad: [u32; 2],
}

/// One shadow map: the light's view it is rendered from and looked up with
/// (`ShadowLayer` in GLSL, std430; see `src/shadow.rs`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ShadowLayer {
    /// World to the map's clip space (depth in [0, 1], +Y up, as a camera's).
    pub view_proj: [[f32; 4]; 4],
    /// Near and far distance along the view; the world size of a texel (orthographic) or
    /// of a texel at distance 1 (perspective); the light's depth bias in texels.
    pub depth: [f32; 4],
    /// Texels a side; the map's first texel in the atlas; 1 for an orthographic map.
    pub map: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<SceneConstants>() == 64);
const _: () = assert!(std::mem::size_of::<ShadowLayer>() == 96);
const _: () = assert!(std::mem::size_of::<ViewConstants>() == 192);
const _: () = assert!(std::mem::size_of::<Vertex>() == 32);
const _: () = assert!(std::mem::size_of::<Object>() == 144);
const _: () = assert!(std::mem::size_of::<VertexPosition>() == 16);
const _: () = assert!(std::mem::size_of::<Material>() == 48);
const _: () = assert!(std::mem::size_of::<Light>() == 96);
const _: () = assert!(std::mem::size_of::<Prim>() == 112);
