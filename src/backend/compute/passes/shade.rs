//! Shading. Reads `visibility` (the triangle id of each pixel), the indices, world
//! positions and normals as texels, `tri_material`, `materials`, the lights (the light
//! block, or the storage buffer and each tile's light list), `scene` and `view` constants,
//! and for a scene with shadows `shadow_layers` and the maps as texels; writes the color
//! image, and when the view asks `surface` and the output planes. One invocation per pixel
//! of the segments listed as showing a triangle; dispatched indirectly from the queue.

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::constants::{
    KIND_DIRECTIONAL, KIND_POINT, KIND_SPOT, REFLECTION_BLINN_PHONG, REFLECTION_PHONG, SCENE_BLINN_PHONG, SCENE_CULLED,
    SCENE_SHADOWS, SEGMENT_PIXELS, SHADE_WG, SHADOWS_DETAIL, SHADOWS_OWN, SOURCE_BLOCK, SOURCE_STORAGE,
    SPEC_LIGHT_KINDS, SPEC_LIGHT_SOURCE, SPEC_REFLECTION, SPEC_SHADOWS, SPEC_SURFACES, SURFACE_BITS,
};
use crate::gpu::shaders as spirv;
use crate::gpu::structs::SceneConstants;
use crate::vulkan::{Buffer, ComputePipeline, Context, PipelineLayout, Recorder};

/// What a scene's shading pipeline is specialized for: the kinds of light it has, where
/// they are read from, the specular term's form and whether it has shadows, and with the
/// view's detail maps (`SPEC_*` in `src/gpu/constants.rs`); and whether it is the subgroup
/// variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    kinds: u32,
    source: u32,
    reflection: u32,
    shadows: u32,
    /// The scene's `SURFACE_BITS`.
    surfaces: u32,
    subgroups: bool,
}

impl Variant {
    /// The variant for a scene with these constants: the subgroup variant where `allowed`
    /// and the device's subgroups serve it ([`subgroups_serve`]); for a scene with shadows,
    /// with the detail maps' lookup where the view gives some light detail maps
    /// (`detail_maps`).
    pub fn of(ctx: &Context, constants: &SceneConstants, allowed: bool, detail_maps: bool) -> Variant {
        let SceneConstants {
            directional_first: directional, point_first: point, spot_first: spot, spot_end: end, ..
        } = *constants;
        let kind = |bit: u32, begin: u32, end: u32| if end > begin { bit } else { 0 };
        Variant {
            kinds: kind(KIND_DIRECTIONAL, directional, point)
                | kind(KIND_POINT, point, spot)
                | kind(KIND_SPOT, spot, end),
            source: if constants.flags & SCENE_CULLED != 0 { SOURCE_STORAGE } else { SOURCE_BLOCK },
            reflection: if constants.flags & SCENE_BLINN_PHONG != 0 {
                REFLECTION_BLINN_PHONG
            } else {
                REFLECTION_PHONG
            },
            shadows: match (constants.flags & SCENE_SHADOWS != 0, detail_maps) {
                (false, _) => 0,
                (true, false) => SHADOWS_OWN,
                (true, true) => SHADOWS_DETAIL,
            },
            surfaces: constants.flags & SURFACE_BITS,
            subgroups: false,
        }
        .with_subgroups(ctx, allowed)
    }

    fn with_subgroups(self, ctx: &Context, allowed: bool) -> Variant {
        Variant { subgroups: allowed && subgroups_serve(ctx, self.source), ..self }
    }

    /// Whether it is the subgroup variant (`shade_subgroup.comp`).
    pub fn subgroups(self) -> bool {
        self.subgroups
    }
}

/// Whether the device's subgroups serve the subgroup variant for lights read from
/// `source`: they can shuffle and hold the six words of a light and the seven texels of a
/// shadow map's view, and the pipeline can
/// require them full (every invocation of a subgroup takes part in the shuffles), which a
/// workgroup whose size is a multiple of the subgroup size then gets. A subgroup shares its
/// light reads, so its invocations must loop over the same lights: every light from the
/// block, or one tile's list, which a subgroup within one segment (`SEGMENT_PIXELS`
/// pixels of one tile) reads alike.
pub fn subgroups_serve(ctx: &Context, source: u32) -> bool {
    let info = ctx.info();
    let size = info.subgroup_size;
    let one_list = source == SOURCE_BLOCK || SEGMENT_PIXELS.is_multiple_of(size);
    info.subgroup_shuffle && info.full_subgroups && size >= 7 && SHADE_WG.is_multiple_of(size) && one_list
}

/// The pipeline of `variant`: the subgroup variant, requiring full subgroups, or the plain
/// one.
pub fn pipeline(ctx: &Arc<Context>, layout: &PipelineLayout, variant: Variant) -> Result<ComputePipeline> {
    let spirv = if variant.subgroups { spirv::SHADE_SUBGROUP_COMP } else { spirv::SHADE_COMP };
    let constants = [
        (SPEC_LIGHT_KINDS, variant.kinds),
        (SPEC_LIGHT_SOURCE, variant.source),
        (SPEC_REFLECTION, variant.reflection),
        (SPEC_SHADOWS, variant.shadows),
        (SPEC_SURFACES, variant.surfaces),
    ];
    ComputePipeline::specialized(ctx, "shade", spirv, layout, [SHADE_WG, 1, 1], &constants, variant.subgroups)
}

/// `args` holds the dispatch (three words) at `offset` bytes.
pub fn record(rec: &Recorder, pipeline: &ComputePipeline, args: &Buffer, offset: u64) {
    rec.dispatch_indirect(pipeline, args, offset);
}
