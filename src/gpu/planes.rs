//! The per-pixel output planes: float images that the shading pass writes beside the
//! color, one row of [`PLANES`] each. Everything else about a plane follows from its row:
//! - its two storage buffers in the target set, the samples' and the SSAA-resolved
//!   image's, at bindings [`PlaneId::binding`] and [`PlaneId::resolved_binding`]
//!   (`gpu/bindings.rs` appends them to `TARGETS`);
//! - its two `ViewConstants::flags` bits, [`PlaneId::store_flag`] (the shading pass
//!   stores it) and [`PlaneId::resolve_flag`] (the resolve pass filters it);
//! - its GLSL: `build.rs` writes `planes.glsl` from this table, with both buffers, both
//!   flags, `store_<name>(index, value)` for the shading pass and `resolve_planes` for the
//!   resolve pass, where each plane is filtered by its [`Resolve`] rule;
//! - the compute backend's targets, copies and readback (`backend/compute/targets.rs`,
//!   `backend/upload.rs`), the cpu backend's arrays and resolve (`backend/cpu`), and
//!   [`Frame::plane`](crate::Frame::plane);
//! - which backends make it: [`Renderer::set_outputs`](crate::Renderer::set_outputs)
//!   refuses it on the pipeline backend unless [`Plane::pipeline`];
//! - its file ([`Encoding`], in `tools/batch.rs`) and its command-line flag, `--<name>`
//!   with [`Plane::help`] (`main.rs`).
//!
//! Adding a plane is a row here and a constant for its id, and its value where each
//! backend shades a pixel: `store_<name>` in `shaders/shade_main.glsl`, and
//! `plane_value` in `backend/cpu/shade.rs`.
//!
//! The outputs that come from the visibility (depth, normals, ids, the mask) are not
//! planes: every backend makes them from the visible triangle, and the pipeline backend
//! carries them in its visibility attachment.
//!
//! `build.rs` compiles this file too, so it imports nothing but `super::constants`.

use super::constants::{B_PLANES, VIEW_PLANES};

/// How the SSAA resolve makes an image pixel of a plane from the pixel's N×N samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolve {
    /// The mean of the samples (a box filter), per channel.
    Mean,
    /// The sample nearest the pixel centre, (N/2, N/2) of its block, as for the
    /// visibility: for values that must not be blended.
    Centre,
}

/// How a plane is written to a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// 32-bit float OpenEXR, losslessly compressed, in one layer, a channel per
    /// component with these names.
    Exr { layer: &'static str, channels: &'static [&'static str] },
    /// An 8-bit PNG (grey for one channel, RGB for three), each component stored as the
    /// color image stores its channels: clamped to [0, 1], through the sRGB curve when the
    /// frame's color is, `round(255 · c)`.
    Png8,
}

/// One per-pixel float output.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    /// Its name in the shaders (`store_<name>`), in its flag (`--<name>`) and in
    /// messages: a lower-case letter, then lower-case letters and digits.
    pub name: &'static str,
    /// What it holds, for messages and descriptor names.
    pub what: &'static str,
    /// Its id as a Rust program names it, in backticks (messages name it so).
    pub api: &'static str,
    /// Floats a pixel, 1 to 4 (a `float`, `vec2`, `vec3` or `vec4` in the shaders).
    pub channels: u32,
    pub resolve: Resolve,
    /// Whether the pipeline backend makes it (the compute and cpu backends make them all).
    pub pipeline: bool,
    pub encoding: Encoding,
    /// The help of its command-line flag, which names the file: one sentence.
    pub help: &'static str,
}

/// A row of [`PLANES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlaneId(u8);

/// The unclamped linear color, before clamping and quantizing. (Every plane stores NaN as 0.)
pub const HDR: PlaneId = PlaneId(0);
/// The diffuse reflectance `k_d` of the visible surface, linear; 0 for the background.
pub const ALBEDO: PlaneId = PlaneId(1);
/// The visible surface's texture coordinates (the mesh's, before a map's transform); 0
/// for the background and for meshes without.
pub const UV: PlaneId = PlaneId(2);

/// Every plane's store bit ([`PlaneId::store_flag`]) together.
pub const STORE_FLAGS: u32 = {
    let mut bits = 0;
    let mut p = 0;
    while p < COUNT {
        bits |= PlaneId(p as u8).store_flag();
        p += 1;
    }
    bits
};

/// Every plane, in [`PlaneId`] order.
pub static PLANES: [Plane; COUNT] = TABLE;

/// How many planes there are.
pub const COUNT: usize = 3;

/// [`PLANES`] for constant evaluation (the binding table is built from it).
pub const TABLE: [Plane; COUNT] = [
    Plane {
        name: "hdr",
        what: "unclamped linear color",
        api: "`planes::HDR`",
        channels: 3,
        resolve: Resolve::Mean,
        pipeline: false,
        encoding: Encoding::Exr { layer: "color", channels: &["R", "G", "B"] },
        help: "Write the unclamped linear color as 32-bit float RGB OpenEXR (compute and cpu backends)",
    },
    Plane {
        name: "albedo",
        what: "diffuse reflectance (albedo)",
        api: "`planes::ALBEDO`",
        channels: 3,
        resolve: Resolve::Mean,
        pipeline: false,
        encoding: Encoding::Png8,
        help: "Write each pixel's diffuse reflectance k_d as an 8-bit RGB PNG, unlit (black: background; \
               compute and cpu backends)",
    },
    Plane {
        name: "uv",
        what: "texture coordinates",
        api: "`planes::UV`",
        channels: 2,
        resolve: Resolve::Centre,
        pipeline: false,
        encoding: Encoding::Exr { layer: "uv", channels: &["U", "V"] },
        help: "Write each pixel's texture coordinates (u along the image's rows, v down; 0 for the background and \
               meshes without) as 32-bit float OpenEXR (compute and cpu backends)",
    },
];

impl PlaneId {
    /// Every plane's id, in order.
    pub fn all() -> impl Iterator<Item = PlaneId> {
        (0..COUNT as u8).map(PlaneId)
    }

    pub fn plane(self) -> &'static Plane {
        &PLANES[self.0 as usize]
    }

    /// Its place in [`PLANES`].
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The target-set binding of its samples (`<name>_plane` in the shaders).
    pub const fn binding(self) -> u32 {
        B_PLANES + 2 * self.0 as u32
    }

    /// The target-set binding of its resolved image (`resolved_<name>`; SSAA only).
    pub const fn resolved_binding(self) -> u32 {
        B_PLANES + 2 * self.0 as u32 + 1
    }

    /// View bit: the shading pass stores it.
    pub const fn store_flag(self) -> u32 {
        VIEW_PLANES << (2 * self.0 as u32)
    }

    /// View bit: the SSAA resolve pass filters it into the resolved image.
    pub const fn resolve_flag(self) -> u32 {
        VIEW_PLANES << (2 * self.0 as u32 + 1)
    }
}

/// A set of planes ([`FrameOutputs::planes`](crate::FrameOutputs::planes)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PlaneSet(u32);

impl PlaneSet {
    pub const EMPTY: PlaneSet = PlaneSet(0);

    pub fn of(ids: &[PlaneId]) -> PlaneSet {
        ids.iter().fold(PlaneSet::EMPTY, |set, &id| set.with(id))
    }

    pub fn with(self, id: PlaneId) -> PlaneSet {
        PlaneSet(self.0 | 1 << id.0)
    }

    pub fn contains(self, id: PlaneId) -> bool {
        self.0 & (1 << id.0) != 0
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Its planes, in order.
    pub fn iter(self) -> impl Iterator<Item = PlaneId> {
        PlaneId::all().filter(move |&id| self.contains(id))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_plane_has_a_name_bits_and_bindings_of_its_own() {
        let mut names: Vec<&str> = PLANES.iter().map(|p| p.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), PLANES.len());
        for id in PlaneId::all() {
            let p = id.plane();
            let name = p.name.as_bytes();
            assert!(name[0].is_ascii_lowercase(), "{}", p.name);
            assert!(name.iter().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit()), "{}", p.name);
            assert!((1..=4).contains(&p.channels), "{}", p.name);
            assert_eq!(p.api, format!("`planes::{}`", p.name.to_uppercase()));
            if let Encoding::Exr { channels, .. } = p.encoding {
                assert_eq!(channels.len(), p.channels as usize, "{}", p.name);
            } else {
                assert!(p.channels == 1 || p.channels == 3, "{}: a PNG is grey or RGB", p.name);
            }
            // The flags fit the word, after the fixed ones.
            assert!(id.resolve_flag() != 0 && id.store_flag() >= VIEW_PLANES);
        }
        // Bits and bindings do not overlap between planes.
        let bits: u32 = PlaneId::all().map(|id| id.store_flag() | id.resolve_flag()).fold(0, |a, b| {
            assert_eq!(a & b, 0);
            a | b
        });
        assert_eq!(bits.count_ones() as usize, 2 * PLANES.len());
    }
}
