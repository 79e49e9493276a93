//! Constants that the host and the shaders both need, defined once.
//!
//! `build.rs` includes this file and injects every entry of [`ALL`] into each shader as a
//! `#define`, so GLSL never spells a tile size or a binding number by hand. The host uses
//! the same constants for dispatch sizes and descriptor writes, and checks the workgroup
//! sizes read back from the compiled SPIR-V against them when it builds a pipeline.

/// Side of a square screen tile in pixels; the raster pass runs one workgroup per tile.
pub const TILE_SIZE: u32 = 16;
/// Fractional bits of the fixed-point screen coordinates used by the edge functions.
pub const SUBPIXEL_BITS: u32 = 8;
/// Largest convex polygon that near-plane and guard-band clipping can make of a triangle.
pub const MAX_POLY_VERTS: u32 = 8;
/// Primitives the raster workgroup stages in shared memory at a time.
pub const RASTER_BATCH: u32 = 128;
/// Threads per workgroup of the one-dimensional passes (transform, setup, scatter).
pub const LINEAR_WG: u32 = 64;
/// Threads of the single workgroup that scans the tile counts.
pub const SCAN_WG: u32 = 256;
/// Workgroup shape of the shading pass.
pub const SHADE_WG_X: u32 = 8;
pub const SHADE_WG_Y: u32 = 8;
/// Triangle id stored where no triangle covers a pixel.
pub const NO_TRIANGLE: u32 = 0xFFFF_FFFF;
/// Half-size, in pixels, of the guard band around the viewport. Geometry beyond it is clipped,
/// so fixed-point coordinates stay below 2^29 and every edge function fits in 64 bits.
pub const GUARD_BAND_PX: u32 = 1 << 20;

/// Light kinds, as stored in `Light::kind`.
pub const LIGHT_AMBIENT: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;
pub const LIGHT_DIRECTIONAL: u32 = 3;

/// `Object::flags.x` bit: cull triangles that show the camera their back.
pub const OBJECT_CULL_BACK_FACES: u32 = 1;

/// Descriptor sets, by lifetime (see `bindings.rs` for what each binding holds).
/// Set 0: the scene, written once per upload.
pub const SET_SCENE: u32 = 0;
/// Set 1: the view constants, one small buffer rewritten every frame.
pub const SET_VIEW: u32 = 1;
/// Set 2: the compute path's targets (images and intermediate buffers), rewritten only
/// when they are reallocated.
pub const SET_TARGETS: u32 = 2;

/// Bindings of the scene set.
pub const B_SCENE_CONSTANTS: u32 = 0;
pub const B_VERTICES: u32 = 1;
pub const B_INDICES: u32 = 2;
pub const B_TRI_MATERIAL: u32 = 3;
pub const B_MATERIALS: u32 = 4;
pub const B_OBJECTS: u32 = 5;
pub const B_LIGHTS: u32 = 6;

/// Binding of the view set.
pub const B_VIEW_CONSTANTS: u32 = 0;

/// Bindings of the targets set.
pub const B_XFORMED: u32 = 0;
pub const B_PRIMS: u32 = 1;
/// Entries in each tile's list.
pub const B_LIST_LEN: u32 = 2;
/// Where each tile's list starts in `list_entries`.
pub const B_LIST_START: u32 = 3;
/// Each tile's next free slot, while the scatter fills the lists.
pub const B_LIST_CURSOR: u32 = 4;
/// All tiles' lists, one after another: triangle indices.
pub const B_LIST_ENTRIES: u32 = 5;
/// The binning status: entries counted, and whether that count wrapped.
pub const B_BINNING: u32 = 6;
pub const B_VISIBILITY: u32 = 7;
pub const B_COLOR: u32 = 8;

/// Every constant above, by the name the shaders see.
pub const ALL: &[(&str, u32)] = &[
    ("TILE_SIZE", TILE_SIZE),
    ("SUBPIXEL_BITS", SUBPIXEL_BITS),
    ("MAX_POLY_VERTS", MAX_POLY_VERTS),
    ("RASTER_BATCH", RASTER_BATCH),
    ("LINEAR_WG", LINEAR_WG),
    ("SCAN_WG", SCAN_WG),
    ("SHADE_WG_X", SHADE_WG_X),
    ("SHADE_WG_Y", SHADE_WG_Y),
    ("NO_TRIANGLE", NO_TRIANGLE),
    ("GUARD_BAND_PX", GUARD_BAND_PX),
    ("OBJECT_CULL_BACK_FACES", OBJECT_CULL_BACK_FACES),
    ("LIGHT_AMBIENT", LIGHT_AMBIENT),
    ("LIGHT_POINT", LIGHT_POINT),
    ("LIGHT_SPOT", LIGHT_SPOT),
    ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
    ("SET_SCENE", SET_SCENE),
    ("SET_VIEW", SET_VIEW),
    ("SET_TARGETS", SET_TARGETS),
    ("B_SCENE_CONSTANTS", B_SCENE_CONSTANTS),
    ("B_VERTICES", B_VERTICES),
    ("B_INDICES", B_INDICES),
    ("B_TRI_MATERIAL", B_TRI_MATERIAL),
    ("B_MATERIALS", B_MATERIALS),
    ("B_OBJECTS", B_OBJECTS),
    ("B_LIGHTS", B_LIGHTS),
    ("B_VIEW_CONSTANTS", B_VIEW_CONSTANTS),
    ("B_XFORMED", B_XFORMED),
    ("B_PRIMS", B_PRIMS),
    ("B_LIST_LEN", B_LIST_LEN),
    ("B_LIST_START", B_LIST_START),
    ("B_LIST_CURSOR", B_LIST_CURSOR),
    ("B_LIST_ENTRIES", B_LIST_ENTRIES),
    ("B_BINNING", B_BINNING),
    ("B_VISIBILITY", B_VISIBILITY),
    ("B_COLOR", B_COLOR),
];
