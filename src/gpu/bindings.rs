//! tilelight's descriptor sets: the one table from which set layouts, pool sizes and
//! descriptor writes are derived (`vulkan/descriptors.rs`). Binding numbers come from
//! `gpu/constants.rs`, which `build.rs` also injects into every shader as a `#define`
//! (`shaders/common.glsl` declares the bindings), so each is written once.
//!
//! The sets follow lifetimes:
//! - [`SCENE`] (set 0): what `Renderer::upload` puts on the device; written once per upload.
//! - [`VIEW`] (set 1): the view constants, one small host-written buffer per renderer,
//!   rewritten every frame (its descriptor is written once).
//! - [`TARGETS`] (set 2, compute only): images and intermediate buffers, rewritten only
//!   when they are reallocated (a new extent, a larger scene, a larger tile-path load).

use ash::vk::DescriptorType as Ty;

use crate::gpu::constants as sc;
use crate::gpu::planes;
use crate::vulkan::{BindingDesc, SetDesc};

const fn b(binding: u32, ty: Ty, what: &'static str) -> BindingDesc {
    BindingDesc { binding, ty, what }
}

pub static SCENE: SetDesc = SetDesc {
    set: sc::SET_SCENE,
    name: "scene",
    bindings: &[
        b(sc::B_SCENE_CONSTANTS, Ty::UNIFORM_BUFFER, "scene constants"),
        b(sc::B_VERTICES, Ty::STORAGE_BUFFER, "vertex positions"),
        b(sc::B_NORMALS, Ty::STORAGE_BUFFER, "vertex normals"),
        b(sc::B_INDICES, Ty::STORAGE_BUFFER, "indices"),
        b(sc::B_TRI_MATERIAL, Ty::STORAGE_BUFFER, "triangle materials"),
        b(sc::B_MATERIALS, Ty::STORAGE_BUFFER, "materials"),
        b(sc::B_OBJECTS, Ty::STORAGE_BUFFER, "objects"),
        b(sc::B_LIGHTS, Ty::STORAGE_BUFFER, "lights"),
        b(sc::B_LIGHT_BLOCK, Ty::UNIFORM_BUFFER, "light block"),
        b(sc::B_INDEX_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "indices as texels"),
        b(sc::B_SHADOW_LAYERS, Ty::STORAGE_BUFFER, "shadow map views"),
        b(sc::B_SHADOW_MAPS, Ty::STORAGE_BUFFER, "shadow maps"),
        b(sc::B_SHADOW_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "shadow maps as texels"),
        b(sc::B_SHADOW_LAYER_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "shadow map views as texels"),
        b(sc::B_TRI_MATERIAL_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "triangle materials as texels"),
        b(sc::B_MATERIAL_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "materials as texels"),
        b(sc::B_VERTEX_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "vertex positions as texels"),
        b(sc::B_VERTEX_NORMAL_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "vertex normals as texels"),
        b(sc::B_OBJECT_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "objects as texels"),
        b(sc::B_TEXTURE_TABLE, Ty::UNIFORM_TEXEL_BUFFER, "texture table"),
        b(sc::B_TEXTURE_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "texture texels"),
        b(sc::B_VERTEX_UV_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "vertex texture coordinates"),
        b(sc::B_VERTEX_COLOR_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "vertex colours"),
    ],
};

pub static VIEW: SetDesc = SetDesc {
    set: sc::SET_VIEW,
    name: "view",
    bindings: &[b(sc::B_VIEW_CONSTANTS, Ty::UNIFORM_BUFFER, "view constants")],
};

pub static TARGETS: SetDesc = SetDesc { set: sc::SET_TARGETS, name: "targets", bindings: &TARGET_BINDINGS };

/// The target set's bindings: the fixed ones, then two a plane (`gpu/planes.rs`).
static TARGET_BINDINGS: [BindingDesc; FIXED_TARGETS.len() + 2 * planes::COUNT] = {
    let mut all = [b(0, Ty::STORAGE_BUFFER, ""); FIXED_TARGETS.len() + 2 * planes::COUNT];
    let mut i = 0;
    while i < FIXED_TARGETS.len() {
        all[i] = FIXED_TARGETS[i];
        i += 1;
    }
    let mut p = 0;
    while p < planes::COUNT {
        let what = planes::TABLE[p].what;
        all[i + 2 * p] = b(sc::B_PLANES + 2 * p as u32, Ty::STORAGE_BUFFER, what);
        all[i + 2 * p + 1] = b(sc::B_PLANES + 2 * p as u32 + 1, Ty::STORAGE_BUFFER, what);
        p += 1;
    }
    all
};

const FIXED_TARGETS: [BindingDesc; 22] = [
    b(sc::B_CLIP, Ty::STORAGE_BUFFER, "clip positions"),
    b(sc::B_PRIMS, Ty::STORAGE_BUFFER, "tile-path primitives"),
    b(sc::B_JOBS, Ty::STORAGE_BUFFER, "tile-path jobs"),
    b(sc::B_QUEUE, Ty::STORAGE_BUFFER, "raster queue"),
    b(sc::B_VISIBILITY, Ty::STORAGE_BUFFER, "visibility"),
    b(sc::B_COVERAGE, Ty::STORAGE_BUFFER, "coverage counts"),
    b(sc::B_COLOR, Ty::STORAGE_IMAGE, "color image"),
    b(sc::B_WORLD, Ty::STORAGE_BUFFER, "world positions"),
    b(sc::B_NORMAL, Ty::STORAGE_BUFFER, "world normals"),
    b(sc::B_WORLD_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "world positions as texels"),
    b(sc::B_NORMAL_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "world normals as texels"),
    b(sc::B_TILE_LIGHT_COUNT, Ty::STORAGE_BUFFER, "tile light counts"),
    b(sc::B_TILE_LIGHTS, Ty::STORAGE_BUFFER, "tile light lists"),
    b(sc::B_SURFACE, Ty::STORAGE_BUFFER, "eye depth and normals"),
    b(sc::B_RESOLVED_COLOR, Ty::STORAGE_BUFFER, "resolved color"),
    b(sc::B_RESOLVED_VISIBILITY, Ty::STORAGE_BUFFER, "resolved visibility"),
    b(sc::B_RESOLVED_COVERAGE, Ty::STORAGE_BUFFER, "resolved coverage counts"),
    b(sc::B_RESOLVED_SURFACE, Ty::STORAGE_BUFFER, "resolved eye depth and normals"),
    b(sc::B_SEGMENT_HITS, Ty::STORAGE_BUFFER, "segments hit"),
    b(sc::B_SEGMENTS, Ty::STORAGE_BUFFER, "shading segments"),
    b(sc::B_CLIP_TEXELS, Ty::UNIFORM_TEXEL_BUFFER, "clip positions as texels"),
    b(sc::B_LARGE_TRIANGLES, Ty::STORAGE_TEXEL_BUFFER, "triangles for the large setup"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_set_numbers_its_bindings_once() {
        for set in [&SCENE, &VIEW, &TARGETS] {
            let mut numbers: Vec<u32> = set.bindings.iter().map(|b| b.binding).collect();
            numbers.sort();
            numbers.dedup();
            assert_eq!(numbers.len(), set.bindings.len(), "set {} repeats a binding", set.name);
        }
        assert_eq!([SCENE.set, VIEW.set, TARGETS.set], [0, 1, 2]);
        // The planes' bindings are where the planes say they are.
        for id in planes::PlaneId::all() {
            let at = |n: u32| TARGETS.bindings.iter().filter(|b| b.binding == n).count();
            assert_eq!((at(id.binding()), at(id.resolved_binding())), (1, 1), "{}", id.plane().name);
        }
    }
}
