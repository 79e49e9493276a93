//! Shading. Reads `visibility` (the triangle id of each pixel), the indices, world
//! positions and normals as texels, `tri_material`, `materials`, the lights (the light
//! block, or the storage buffer and each tile's light list), `scene` and `view` constants,
//! and for a scene with shadows `shadow_layers` and the maps as texels; writes the color
//! image, and when the view asks `surface` and the output planes. One invocation per pixel
//! of the segments listed as showing a triangle; dispatched indirectly from the queue.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::{
    KIND_DIRECTIONAL, KIND_POINT, KIND_SPOT, REFLECTION_BLINN_PHONG, REFLECTION_PHONG, SCENE_BLINN_PHONG,
    SCENE_SHADOWS, SEGMENT_PIXELS, SHADE_WG, SOURCE_BLOCK, SOURCE_STORAGE, SPEC_LIGHT_KINDS, SPEC_LIGHT_SOURCE,
    SPEC_REFLECTION, SPEC_SHADOWS, UBO_LIGHTS,
};
use crate::gpu::shaders as spirv;
use crate::gpu::structs::SceneConstants;
use crate::vulkan::{Buffer, ComputePipeline, Context, PipelineLayout, Recorder};

/// What a scene's shading pipeline is specialized for: the kinds of light it has, where
/// they are read from, the specular term's form and whether it has shadows (`SPEC_*` in
/// `src/gpu/constants.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    kinds: u32,
    source: u32,
    reflection: u32,
    shadows: u32,
}

impl Variant {
    pub fn of(constants: &SceneConstants) -> Variant {
        let SceneConstants {
            directional_first: directional, point_first: point, spot_first: spot, spot_end: end, ..
        } = *constants;
        let kind = |bit: u32, begin: u32, end: u32| if end > begin { bit } else { 0 };
        Variant {
            kinds: kind(KIND_DIRECTIONAL, directional, point)
                | kind(KIND_POINT, point, spot)
                | kind(KIND_SPOT, spot, end),
            source: if constants.light_count <= UBO_LIGHTS { SOURCE_BLOCK } else { SOURCE_STORAGE },
            reflection: if constants.flags & SCENE_BLINN_PHONG != 0 {
                REFLECTION_BLINN_PHONG
            } else {
                REFLECTION_PHONG
            },
            shadows: (constants.flags & SCENE_SHADOWS != 0) as u32,
        }
    }
}

/// The subgroup variant where the device's subgroups can shuffle and hold the six words
/// of a light (and a workgroup holds whole subgroups), else the plain one; specialized
/// for `variant`.
pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout, variant: Variant) -> Result<ComputePipeline> {
    let info = ctx.info();
    let size = info.subgroup_size;
    // Full subgroups are guaranteed only when the workgroup's size is a multiple of the
    // subgroup size (8 on lavapipe); elsewhere the plain variant is the safe one. A
    // subgroup shares its light reads, so its invocations must loop over the same lights:
    // every light from the block, or one tile's list, which a subgroup within one
    // segment (SEGMENT_PIXELS pixels of one tile) reads alike.
    let one_list = variant.source == SOURCE_BLOCK || SEGMENT_PIXELS % size == 0;
    let subgroups = info.subgroup_shuffle && size >= 6 && SHADE_WG % size == 0 && one_list;
    let spirv = if subgroups { spirv::SHADE_SUBGROUP_COMP } else { spirv::SHADE_COMP };
    let constants = [
        (SPEC_LIGHT_KINDS, variant.kinds),
        (SPEC_LIGHT_SOURCE, variant.source),
        (SPEC_REFLECTION, variant.reflection),
        (SPEC_SHADOWS, variant.shadows),
    ];
    ComputePipeline::specialized(ctx, "shade", spirv, layout, [SHADE_WG, 1, 1], &constants)
}

/// `args` holds the dispatch (three words) at `offset` bytes.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
    rec.dispatch_indirect(pipeline, args, offset);
}
