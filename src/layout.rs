//! Host mirrors of the structs in `shaders/common.glsl`.
//!
//! Each is `#[repr(C)]` and `bytemuck::Pod`, padded by hand to the std430 (or std140,
//! for the two constant blocks) layout, with a compile-time size check so a field added on one side
//! only fails the build instead of corrupting a buffer.

use bytemuck::{Pod, Zeroable};

use crate::scene::{FlatScene, Scene, View};
use crate::shader_constants as sc;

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

impl SceneConstants {
    pub fn new(scene: &Scene, flat: &FlatScene) -> SceneConstants {
        SceneConstants {
            background: scene.background.extend(1.0).to_array(),
            vertex_count: flat.vertices.len() as u32,
            triangle_count: flat.triangle_count() as u32,
            light_count: flat.lights.len() as u32,
            flags: match scene.reflection {
                crate::scene::Reflection::Phong => 0,
                crate::scene::Reflection::BlinnPhong => crate::shader_constants::SCENE_BLINN_PHONG,
            } | if scene.has_shadows() { crate::shader_constants::SCENE_SHADOWS } else { 0 },
            light_first: light_first(&flat.lights),
            ambient: ambient_sum(&flat.lights),
        }
    }
}

/// `SceneConstants::light_first` of kind-grouped lights.
fn light_first(lights: &[Light]) -> [u32; 4] {
    let first = |order: u32| lights.iter().take_while(|l| crate::scene::light_order(l.kind) < order).count() as u32;
    [first(1), first(2), first(3), lights.len() as u32]
}

fn ambient_sum(lights: &[Light]) -> [f32; 4] {
    let mut sum = [0.0f32; 4];
    for l in lights.iter().filter(|l| l.kind == sc::LIGHT_AMBIENT) {
        sum.iter_mut().zip(l.ambient).for_each(|(s, a)| *s += a);
    }
    sum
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

impl ViewConstants {
    pub fn new(view: &View) -> ViewConstants {
        let view_proj = view.camera.view_proj(view.width, view.height);
        ViewConstants::from_matrix(view_proj, view.camera.eye, view.width, view.height)
    }

    /// The view that shadow map `index` (its `layer`) is rendered from: the light's.
    pub fn shadow_map(layer: &ShadowLayer, index: u32) -> ViewConstants {
        let view_proj = glam::Mat4::from_cols_array_2d(&layer.view_proj);
        let size = layer.map[0];
        ViewConstants {
            shadow_layer: index,
            flags: sc::VIEW_SHADOW_MAP,
            ..ViewConstants::from_matrix(view_proj, glam::Vec3::ZERO, size, size)
        }
    }

    fn from_matrix(view_proj: glam::Mat4, eye: glam::Vec3, width: u32, height: u32) -> ViewConstants {
        let tiles = [width.div_ceil(sc::TILE_SIZE), height.div_ceil(sc::TILE_SIZE)];
        // |x| <= g w keeps screen x within ±GUARD_BAND_PX: (g / 2 + 1 / 2) · width <= GUARD_BAND_PX.
        let guard = |extent: u32| 2.0 * sc::GUARD_BAND_PX as f32 / extent as f32 - 1.0;
        ViewConstants {
            view_proj: view_proj.to_cols_array_2d(),
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            extent: [width, height],
            tiles,
            tile_total: tiles[0] * tiles[1],
            flags: 0,
            ssaa: 1,
            shadow_layer: 0,
            guard: [guard(width), guard(height), 0.0, 0.0],
        }
    }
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
    pub v: [[i32; 2]; crate::shader_constants::MAX_POLY_VERTS as usize],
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
