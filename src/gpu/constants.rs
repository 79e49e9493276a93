//! Constants that the host and the shaders both need, defined once.
//!
//! `build.rs` includes this file and injects every entry of [`ALL`] into each shader as a
//! `#define`, so GLSL never spells a tile size or a binding number by hand. The host uses
//! the same constants for dispatch sizes and descriptor writes, and checks the workgroup
//! sizes read back from the compiled SPIR-V against them when it builds a pipeline.

/// Side of a square screen tile in pixels: a tile-path workgroup covers one tile at a time
/// (one invocation a pixel, or a column of the tile on CPU devices), and the culling pass
/// lists lights per tile.
pub const TILE_SIZE: u32 = 16;
/// Fractional bits of the fixed-point screen coordinates used by the edge functions.
pub const SUBPIXEL_BITS: u32 = 8;
/// Largest convex polygon that near-plane and guard-band clipping can make of a triangle.
pub const MAX_POLY_VERTS: u32 = 8;
// tiles_main.glsl's `polygon_inside` tests the eight edges one by one.
const _: () = assert!(MAX_POLY_VERTS == 8, "shaders/tiles_main.glsl's polygon_inside tests eight edges");
/// Largest extent, in pixels, of a triangle that setup rasterizes itself (the small
/// path): its snapped vertices span at most this many pixels in x and in y, so its edge
/// functions stay below 2^29 and are exact in 32 bits (64 is the most that allows).
/// Larger triangles, and every polygon that clipping made, take the tile path.
pub const SMALL_PX: u32 = 64;
/// Tiles one workgroup of the tile path rasterizes, one after another, for one primitive.
pub const JOB_TILES: u32 = 256;
/// Workgroups per row of an indirect dispatch: the smallest `maxComputeWorkGroupCount[0]`
/// Vulkan allows, so the job index is the same on every device.
pub const DISPATCH_ROW: u32 = 65535;
/// Threads per workgroup of the one-dimensional passes (transform, setup, cull, shadow store).
pub const LINEAR_WG: u32 = 64;
/// Pixels of a shading segment: a run of pixels of a row, from a multiple of its length
/// (a row's last one cut off at the image's edge), so that it lies within one screen
/// tile. The raster marks each segment one of whose pixels it hits, and shading runs over
/// the marked segments only. Eight: one SIMD chunk of llvmpipe.
pub const SEGMENT_PIXELS: u32 = 8;
/// Invocations of a workgroup of the shading and background passes: whole segments, one
/// invocation a pixel.
pub const SHADE_WG: u32 = 64;
/// Segments a workgroup of the shading and background passes takes from its list.
pub const SHADE_SEGMENTS: u32 = SHADE_WG / SEGMENT_PIXELS;
/// Segments one invocation of the segments pass lists (with one atomic per list).
pub const SEGMENT_GROUP: u32 = 8;
/// Triangle id stored where no triangle covers a pixel.
pub const NO_TRIANGLE: u32 = 0xFFFF_FFFF;
/// Half-size, in pixels, of the guard band around the viewport. Geometry beyond it is clipped,
/// so fixed-point coordinates stay below 2^29 and every edge function fits in 64 bits.
pub const GUARD_BAND_PX: u32 = 1 << 20;

/// Lights the uniform light block holds: 128 × 96 bytes = 12 KiB, within the 16 KiB every
/// Vulkan device binds as one uniform buffer. A light read from a uniform buffer in a loop
/// costs llvmpipe a gather; from a storage buffer, a masked scalar load per lane and field.
pub const UBO_LIGHTS: u32 = 128;
/// 16-byte words of one `Light` (`gpu::structs::Light`, 96 bytes): the subgroup shading
/// variant reads a light word by word (`shaders/lighting.glsl`, `shuffled_light`).
pub const LIGHT_WORDS: u32 = 6;

/// Light kinds, as stored in `Light::kind`.
pub const LIGHT_AMBIENT: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;
pub const LIGHT_DIRECTIONAL: u32 = 3;

/// Specialization constants of the shading pass (`shaders/lighting.glsl`): which kinds of
/// light the scene has, and where the lights are read from. A compute scene gets the
/// variant that fits it, so that no loop runs for a kind it lacks (llvmpipe runs a loop's
/// body once, masked, even when no lane enters it) and each loop holds only its kind's code.
pub const SPEC_LIGHT_KINDS: u32 = 0;
pub const SPEC_LIGHT_SOURCE: u32 = 1;
/// Which reflection model the specular term uses (`REFLECTION_*`).
pub const SPEC_REFLECTION: u32 = 2;
/// Values of `SPEC_REFLECTION`: read from the scene constants (the graphics pipeline's
/// default), Phong (`r · v`), Blinn–Phong (`n · h`).
pub const REFLECTION_RUNTIME: u32 = 0;
pub const REFLECTION_PHONG: u32 = 1;
pub const REFLECTION_BLINN_PHONG: u32 = 2;
/// `SceneConstants::flags` bit: the scene asks for Blinn–Phong reflection.
pub const SCENE_BLINN_PHONG: u32 = 1;
/// `SceneConstants::flags` bit: a light of the scene casts shadows.
pub const SCENE_SHADOWS: u32 = 2;
/// `SceneConstants::flags` bit: the compute backend culls the scene's point and spot
/// lights per screen tile (`cull.comp`) and shades each pixel with its tile's list, read
/// from the storage buffer. Set for scenes with more lights than the light block holds,
/// and for scenes with at least `CULL_MIN_SMALL` lights whose range is under a quarter of
/// the scene's size (lamps that light their neighbourhood: most tiles list few of them),
/// whose shading would otherwise take every light at every pixel.
pub const SCENE_CULLED: u32 = 4;
/// `SceneConstants::flags` bit: some mesh of the scene has vertex colours.
pub const SCENE_VERTEX_COLORS: u32 = 8;
/// `SceneConstants::flags` bit: some material of the scene has a texture map.
pub const SCENE_TEXTURES: u32 = 16;
/// `SceneConstants::flags` bit: some mesh of the scene has texture coordinates.
pub const SCENE_UVS: u32 = 32;
/// `SceneConstants::flags` bit: some material of the scene has an alpha cutout.
pub const SCENE_CUTOUT: u32 = 64;
/// `SceneConstants::flags` bits: some material of the scene has a diffuse, ambient,
/// specular or emission map (`Material::maps`, in that order), each one bit.
pub const SCENE_DIFFUSE_MAPS: u32 = 128;
pub const SCENE_AMBIENT_MAPS: u32 = 256;
pub const SCENE_SPECULAR_MAPS: u32 = 512;
pub const SCENE_EMISSION_MAPS: u32 = 1024;
/// The scene bits the shading pass is specialized on (`SPEC_SURFACES`).
pub const SURFACE_BITS: u32 = SCENE_TEXTURES
    | SCENE_UVS
    | SCENE_VERTEX_COLORS
    | SCENE_DIFFUSE_MAPS
    | SCENE_AMBIENT_MAPS
    | SCENE_SPECULAR_MAPS
    | SCENE_EMISSION_MAPS;
/// A texture map's `TEX_*` flags: the wrap mode of u (bits 0–1) and of v (bits 2–3),
/// `TEX_WRAP_*` each, and the filters.
pub const TEX_WRAP_REPEAT: u32 = 0;
pub const TEX_WRAP_CLAMP: u32 = 1;
pub const TEX_WRAP_MIRROR: u32 = 2;
pub const TEX_WRAP_V_SHIFT: u32 = 2;
/// Bilinear where the footprint is at most a texel (else nearest).
pub const TEX_MAG_LINEAR: u32 = 16;
/// Bilinear within a level where the footprint is larger (else nearest).
pub const TEX_MIN_LINEAR: u32 = 32;
/// Mipmaps: the nearest level, or the two nearest blended (neither: level 0 only).
pub const TEX_MIP_NEAREST: u32 = 64;
pub const TEX_MIP_LINEAR: u32 = 128;
/// Lights of small range a scene needs before its lights are culled although they fit the
/// light block (`SCENE_CULLED`).
pub const CULL_MIN_SMALL: u32 = 16;
/// Whether the shading pass looks up shadow maps: not at all (0: a scene without shadows
/// compiles no shadow code), the lights' own maps only (`SHADOWS_OWN`: a view that gives no
/// light detail maps), or the view's detail maps too (`SHADOWS_DETAIL`). On llvmpipe an
/// `if` runs its body for every pixel, so a lookup that a view cannot need is compiled out
/// (the detail maps' choice was a fifth of `medium-shadows`' shading, which has none).
pub const SPEC_SHADOWS: u32 = 3;
pub const SHADOWS_OWN: u32 = 1;
pub const SHADOWS_DETAIL: u32 = 2;

/// Bits of `SPEC_LIGHT_KINDS`. Ambient lights need none: the scene constants carry their sum.
pub const KIND_DIRECTIONAL: u32 = 1;
pub const KIND_POINT: u32 = 2;
pub const KIND_SPOT: u32 = 4;
pub const KINDS_ALL: u32 = KIND_DIRECTIONAL | KIND_POINT | KIND_SPOT;
/// Values of `SPEC_LIGHT_SOURCE`: chosen per draw from the light count (the graphics
/// pipeline's default); the uniform light block (every light fits in it); the storage
/// buffer, through each tile's light list where the culling pass made one.
pub const SOURCE_RUNTIME: u32 = 0;
pub const SOURCE_BLOCK: u32 = 1;
pub const SOURCE_STORAGE: u32 = 2;

/// Specialization constant of the raster passes (setup's small path and the tile path,
/// `record_hit` in `shaders/raster.glsl`): 1 to count the primitives covering each pixel
/// centre (one more atomic per covered pixel; off unless asked for), 0 not to. A constant,
/// not a view flag, because llvmpipe runs an `if`'s body for every recorded pixel even
/// where no lane takes it: the flag's untaken atomic was 1–7 % of setup (the small path)
/// and 7 % of Sponza's tile path.
pub const SPEC_COUNT_COVERAGE: u32 = 4;
/// Which of the `SURFACE_BITS` (textures, texture coordinates, vertex colours, and each
/// of the four map slots) the shading pass may need: the scene's own bits
/// (`passes/shade.rs`), so that a scene without textures or vertex colours compiles no
/// texture code, and one with diffuse maps only samples no other slot (on llvmpipe an
/// `if` runs its body for every pixel); all by default, read from the scene's flags (the
/// graphics pipeline).
pub const SPEC_SURFACES: u32 = 5;
/// Specialization constant of the raster passes (`record_hit` in `shaders/raster.glsl`):
/// 1 to test each covered sample against its material's alpha cutout, 0 not to (a scene
/// without cutout, whose raster then runs no code for it; on llvmpipe an `if` runs its
/// body for every recorded pixel). The cutout pipelines are made at the first upload of a
/// scene that needs them (`SCENE_CUTOUT`).
pub const SPEC_CUTOUT: u32 = 6;
/// `ViewConstants::flags` bit: the camera is orthographic (its pixel rays are parallel,
/// from the view window: `pixel_ray` in `shaders/common.glsl`).
pub const VIEW_ORTHOGRAPHIC: u32 = 1;
/// `ViewConstants::flags` bit: the shading pass writes each pixel's eye depth and normal
/// (`B_SURFACE`).
pub const VIEW_SURFACE: u32 = 2;
/// `ViewConstants::flags` bit: the stored 8-bit color is sRGB-encoded (else linear).
pub const VIEW_SRGB: u32 = 4;
/// View bit: the view is a shadow map's, the light's. Setup culls no back faces there: an
/// occluder blocks light whichever way it faces (as the cpu backend's rays see it).
pub const VIEW_SHADOW_MAP: u32 = 8;
/// The first of the output planes' `ViewConstants::flags` bits, two a plane
/// (`gpu/planes.rs`: `PlaneId::store_flag`, `PlaneId::resolve_flag`).
pub const VIEW_PLANES: u32 = 16;
/// Most samples a pixel along each axis (`--ssaa`).
pub const MAX_SSAA: u32 = 4;
/// Workgroup size of the resolve pass.
pub const RESOLVE_WG: u32 = 8;

/// `Object::flags` bit: cull triangles that show the camera their back.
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
/// The first `UBO_LIGHTS` lights again, as a uniform buffer: what the shading loops read
/// when the scene has no more lights than that.
pub const B_LIGHT_BLOCK: u32 = 7;
/// The index buffer again, as a texel buffer (`r32ui`): how the shading pass reads it. A
/// texel fetch is a branch-free gather on llvmpipe; a storage-buffer read at a per-pixel
/// address is a masked scalar load per lane and word.
pub const B_INDEX_TEXELS: u32 = 8;
/// Vertex normals (`vec4`, w unused), beside the positions in `B_VERTICES`.
pub const B_NORMALS: u32 = 9;
/// The shadow maps' views (`ShadowLayer`, one per map), and the maps themselves: one float
/// a texel, the distance along the map's view to the nearest surface (+∞ where none), every
/// map after the other. Written at upload by the shadow-store pass; one word without shadows.
pub const B_SHADOW_LAYERS: u32 = 10;
pub const B_SHADOW_MAPS: u32 = 11;
/// The shadow maps again, as an `r32f` texel buffer: how the shading pass reads them (a
/// texel fetch is a gather on llvmpipe, a storage read at a per-pixel address a masked
/// load per lane).
pub const B_SHADOW_TEXELS: u32 = 12;
/// The shadow maps' views again, as an `rgba32ui` texel buffer of seven texels a view: how
/// the shading pass reads them (a struct read from a storage buffer at a per-pixel index
/// is a masked load per lane and word on llvmpipe, a texel fetch a gather).
pub const B_SHADOW_LAYER_TEXELS: u32 = 13;
/// The triangles' materials (`r32ui`) and the materials (`rgba32f`, `MATERIAL_TEXELS` a
/// material: k_a, k_d, then k_s and shininess, k_e, the maps) again, as texel buffers: how the shading
/// pass reads them (a storage read at a per-pixel index is a masked load per lane and word
/// on llvmpipe, a texel fetch a gather).
pub const B_TRI_MATERIAL_TEXELS: u32 = 14;
pub const B_MATERIAL_TEXELS: u32 = 15;
/// Texels of 16 bytes a material takes (`structs::Material`).
pub const MATERIAL_TEXELS: u32 = 6;
/// The vertex positions (their object's index in `w`), the vertex normals and the objects
/// (nine texels an object: the model matrix's columns, the normal matrix's, then the
/// flags) again, as texel buffers (`rgba32ui` for the positions, whose `w` is an integer;
/// `rgba32f`): how the transform pass reads them (a storage
/// read at a per-vertex index is a masked load per lane and word on llvmpipe, a texel
/// fetch a gather).
pub const B_VERTEX_TEXELS: u32 = 16;
pub const B_VERTEX_NORMAL_TEXELS: u32 = 17;
pub const B_OBJECT_TEXELS: u32 = 18;
/// The textures' table (`rgba32ui`): per texture map three texels (its first level's
/// texel in this table, its level count, its `TEX_*` flags; then the two rows of its
/// coordinate transform, as float bits), then per mip level one texel (its first texel
/// in `B_TEXTURE_TEXELS`, its width, its height). One texel when the scene has no textures.
pub const B_TEXTURE_TABLE: u32 = 19;
/// Every mip level of every texture, one after the other, one `rg32ui` texel each: the
/// stored texel decoded to linear RGBA at upload, four unorm16 channels (`unpackUnorm2x16`).
pub const B_TEXTURE_TEXELS: u32 = 20;
/// Per vertex: its texture coordinates (`rg32f`; zero for a mesh without) and its linear
/// colour (`rg32ui`, four unorm16 channels; white for a mesh without). One texel each when
/// no mesh of the scene has them (`SCENE_UVS`, `SCENE_VERTEX_COLORS`).
pub const B_VERTEX_UV_TEXELS: u32 = 21;
pub const B_VERTEX_COLOR_TEXELS: u32 = 22;

/// Binding of the view set.
pub const B_VIEW_CONSTANTS: u32 = 0;

/// Bindings of the targets set. The transformed vertices are three arrays of 16 bytes a
/// vertex (clip position, world position, world normal), so that ten million triangles
/// keep each under the 128 MiB a device may be limited to binding as one buffer.
pub const B_CLIP: u32 = 0;
/// The primitives of the tile path (large triangles and clipped polygons).
pub const B_PRIMS: u32 = 1;
/// The tile path's jobs: (primitive, first tile) pairs.
pub const B_JOBS: u32 = 2;
/// The raster queue: counts of primitives and jobs, the wrap flag, the indirect dispatch.
pub const B_QUEUE: u32 = 3;
/// Per pixel, the nearest (depth bits << 32 | triangle id), by 64-bit atomic minimum.
pub const B_VISIBILITY: u32 = 4;
/// Per pixel, how many primitives cover its centre.
pub const B_COVERAGE: u32 = 5;
pub const B_COLOR: u32 = 6;
pub const B_WORLD: u32 = 7;
pub const B_NORMAL: u32 = 8;
/// World positions and normals again, as texel buffers (`rgba32f`), for the shading pass.
pub const B_WORLD_TEXELS: u32 = 9;
pub const B_NORMAL_TEXELS: u32 = 10;
/// Per screen tile, how many lights reach what it shows (or `ALL_LIGHTS`), and which:
/// the count word holds the point lights in its low 16 bits and the spot lights in its
/// high 16; the list holds the point lights first.
pub const B_TILE_LIGHT_COUNT: u32 = 11;
pub const B_TILE_LIGHTS: u32 = 12;
/// Per pixel, when the view asks for it (`VIEW_SURFACE`): the eye depth's float bits and
/// the world normal's octahedral map in two snorm16 (`pack_normal` in `lighting.glsl`; 0
/// for the background).
pub const B_SURFACE: u32 = 13;
/// The SSAA resolve pass's outputs, per image pixel: the quantized color (rgba8 in a
/// word), and the visibility, coverage counts and surface of the image.
pub const B_RESOLVED_COLOR: u32 = 14;
pub const B_RESOLVED_VISIBILITY: u32 = 15;
pub const B_RESOLVED_COVERAGE: u32 = 16;
pub const B_RESOLVED_SURFACE: u32 = 17;
/// The shading segments (`SEGMENT_PIXELS` pixels each): per segment, the word the raster
/// sets when it hits one of its pixels; then the segments pass's list, of those marked
/// from the front and of the others from the back, each as its first pixel
/// (`y << 16 | x`). One word a segment each.
pub const B_SEGMENT_HITS: u32 = 18;
pub const B_SEGMENTS: u32 = 19;
/// The clip positions again, as a texel buffer (`rgba32f`): how setup reads a triangle's
/// corners (a texel fetch is a gather on llvmpipe, a storage read at a per-triangle index a
/// masked load per lane and word).
pub const B_CLIP_TEXELS: u32 = 20;
/// The triangles setup leaves to the large setup (those to clip, and the large ones), as
/// a storage texel buffer (`r32ui`) with an entry for every triangle of the scene: a
/// texel buffer, since the set's storage buffers are at the 32 that lavapipe allows a stage.
pub const B_LARGE_TRIANGLES: u32 = 21;
/// The first of the output planes' bindings, two a plane, up to the end of the set
/// (`gpu/planes.rs`: `PlaneId::binding`, `PlaneId::resolved_binding`).
pub const B_PLANES: u32 = 22;

/// Most lights a tile's list holds (fewer where the device's storage-buffer range cannot
/// hold that many for every tile of the image: the list's length is the buffer's share of
/// each tile); a tile reached by more shades with every light.
pub const TILE_LIGHTS: u32 = 1024;
/// Most lights the culling pass looks at (its loop stays far below llvmpipe's 65 535
/// iterations); with more, every tile considers every light.
pub const CULL_MAX_LIGHTS: u32 = 16384;
/// Most lights a scene may have on a device that stops loops after a count (llvmpipe:
/// 65 535 loop iterations per invocation, all loops together): shading with every light
/// runs one iteration per light, plus at most one masked pass of each of its three
/// light loops; the rest is margin. See `tests` below for every pass's worst case.
pub const LOOP_LIMITED_MAX_LIGHTS: u32 = 65_000;
/// A tile light count meaning "no list: every light".
pub const ALL_LIGHTS: u32 = 0xFFFF_FFFF;

/// A shadow lookup uses a light's detail map only this many texels inside the map's edge,
/// so that the point moved off its surface and the 3 × 3 filter around it stay inside
/// (`gpu::shadow::holds`, `shadow_holds` in `shaders/lighting.glsl`).
pub const SHADOW_DETAIL_MARGIN: u32 = 4;
/// Detail shadow maps (cascades) a light that casts shadows has, fitted to each view
/// (`gpu::shadow::ShadowPlan`).
pub const SHADOW_DETAIL_MAPS: u32 = 3;

/// Every constant above, by the name the shaders see.
pub const ALL: &[(&str, u32)] = &[
    ("TILE_SIZE", TILE_SIZE),
    ("SUBPIXEL_BITS", SUBPIXEL_BITS),
    ("MAX_POLY_VERTS", MAX_POLY_VERTS),
    ("SMALL_PX", SMALL_PX),
    ("JOB_TILES", JOB_TILES),
    ("DISPATCH_ROW", DISPATCH_ROW),
    ("LINEAR_WG", LINEAR_WG),
    ("SEGMENT_PIXELS", SEGMENT_PIXELS),
    ("SHADE_WG", SHADE_WG),
    ("SHADE_SEGMENTS", SHADE_SEGMENTS),
    ("SEGMENT_GROUP", SEGMENT_GROUP),
    ("NO_TRIANGLE", NO_TRIANGLE),
    ("GUARD_BAND_PX", GUARD_BAND_PX),
    ("SHADOW_DETAIL_MARGIN", SHADOW_DETAIL_MARGIN),
    ("SHADOW_DETAIL_MAPS", SHADOW_DETAIL_MAPS),
    ("OBJECT_CULL_BACK_FACES", OBJECT_CULL_BACK_FACES),
    ("VIEW_ORTHOGRAPHIC", VIEW_ORTHOGRAPHIC),
    ("VIEW_SURFACE", VIEW_SURFACE),
    ("VIEW_SRGB", VIEW_SRGB),
    ("VIEW_SHADOW_MAP", VIEW_SHADOW_MAP),
    ("VIEW_PLANES", VIEW_PLANES),
    ("RESOLVE_WG", RESOLVE_WG),
    ("LIGHT_AMBIENT", LIGHT_AMBIENT),
    ("LIGHT_POINT", LIGHT_POINT),
    ("LIGHT_SPOT", LIGHT_SPOT),
    ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
    ("SPEC_LIGHT_KINDS", SPEC_LIGHT_KINDS),
    ("SPEC_LIGHT_SOURCE", SPEC_LIGHT_SOURCE),
    ("SPEC_REFLECTION", SPEC_REFLECTION),
    ("REFLECTION_RUNTIME", REFLECTION_RUNTIME),
    ("REFLECTION_PHONG", REFLECTION_PHONG),
    ("REFLECTION_BLINN_PHONG", REFLECTION_BLINN_PHONG),
    ("SCENE_BLINN_PHONG", SCENE_BLINN_PHONG),
    ("SCENE_SHADOWS", SCENE_SHADOWS),
    ("SCENE_CULLED", SCENE_CULLED),
    ("SCENE_VERTEX_COLORS", SCENE_VERTEX_COLORS),
    ("SCENE_TEXTURES", SCENE_TEXTURES),
    ("SCENE_UVS", SCENE_UVS),
    ("SCENE_CUTOUT", SCENE_CUTOUT),
    ("SCENE_DIFFUSE_MAPS", SCENE_DIFFUSE_MAPS),
    ("SCENE_AMBIENT_MAPS", SCENE_AMBIENT_MAPS),
    ("SCENE_SPECULAR_MAPS", SCENE_SPECULAR_MAPS),
    ("SCENE_EMISSION_MAPS", SCENE_EMISSION_MAPS),
    ("SURFACE_BITS", SURFACE_BITS),
    ("TEX_WRAP_REPEAT", TEX_WRAP_REPEAT),
    ("TEX_WRAP_CLAMP", TEX_WRAP_CLAMP),
    ("TEX_WRAP_MIRROR", TEX_WRAP_MIRROR),
    ("TEX_WRAP_V_SHIFT", TEX_WRAP_V_SHIFT),
    ("TEX_MAG_LINEAR", TEX_MAG_LINEAR),
    ("TEX_MIN_LINEAR", TEX_MIN_LINEAR),
    ("TEX_MIP_NEAREST", TEX_MIP_NEAREST),
    ("TEX_MIP_LINEAR", TEX_MIP_LINEAR),
    ("SPEC_SHADOWS", SPEC_SHADOWS),
    ("SPEC_COUNT_COVERAGE", SPEC_COUNT_COVERAGE),
    ("SPEC_SURFACES", SPEC_SURFACES),
    ("SPEC_CUTOUT", SPEC_CUTOUT),
    ("KIND_DIRECTIONAL", KIND_DIRECTIONAL),
    ("KIND_POINT", KIND_POINT),
    ("KIND_SPOT", KIND_SPOT),
    ("KINDS_ALL", KINDS_ALL),
    ("SOURCE_RUNTIME", SOURCE_RUNTIME),
    ("SHADOWS_OWN", SHADOWS_OWN),
    ("SHADOWS_DETAIL", SHADOWS_DETAIL),
    ("SOURCE_BLOCK", SOURCE_BLOCK),
    ("SOURCE_STORAGE", SOURCE_STORAGE),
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
    ("B_LIGHT_BLOCK", B_LIGHT_BLOCK),
    ("B_INDEX_TEXELS", B_INDEX_TEXELS),
    ("B_SHADOW_LAYERS", B_SHADOW_LAYERS),
    ("B_SHADOW_MAPS", B_SHADOW_MAPS),
    ("B_SHADOW_TEXELS", B_SHADOW_TEXELS),
    ("B_SHADOW_LAYER_TEXELS", B_SHADOW_LAYER_TEXELS),
    ("B_TRI_MATERIAL_TEXELS", B_TRI_MATERIAL_TEXELS),
    ("B_MATERIAL_TEXELS", B_MATERIAL_TEXELS),
    ("MATERIAL_TEXELS", MATERIAL_TEXELS),
    ("B_VERTEX_TEXELS", B_VERTEX_TEXELS),
    ("B_VERTEX_NORMAL_TEXELS", B_VERTEX_NORMAL_TEXELS),
    ("B_OBJECT_TEXELS", B_OBJECT_TEXELS),
    ("B_TEXTURE_TABLE", B_TEXTURE_TABLE),
    ("B_TEXTURE_TEXELS", B_TEXTURE_TEXELS),
    ("B_VERTEX_UV_TEXELS", B_VERTEX_UV_TEXELS),
    ("B_VERTEX_COLOR_TEXELS", B_VERTEX_COLOR_TEXELS),
    ("B_WORLD", B_WORLD),
    ("B_NORMAL", B_NORMAL),
    ("B_WORLD_TEXELS", B_WORLD_TEXELS),
    ("B_NORMAL_TEXELS", B_NORMAL_TEXELS),
    ("B_NORMALS", B_NORMALS),
    ("B_TILE_LIGHT_COUNT", B_TILE_LIGHT_COUNT),
    ("B_TILE_LIGHTS", B_TILE_LIGHTS),
    ("B_SURFACE", B_SURFACE),
    ("B_RESOLVED_COLOR", B_RESOLVED_COLOR),
    ("B_RESOLVED_VISIBILITY", B_RESOLVED_VISIBILITY),
    ("B_RESOLVED_COVERAGE", B_RESOLVED_COVERAGE),
    ("B_RESOLVED_SURFACE", B_RESOLVED_SURFACE),
    ("B_SEGMENT_HITS", B_SEGMENT_HITS),
    ("B_SEGMENTS", B_SEGMENTS),
    ("B_CLIP_TEXELS", B_CLIP_TEXELS),
    ("B_LARGE_TRIANGLES", B_LARGE_TRIANGLES),
    ("B_PLANES", B_PLANES),
    ("TILE_LIGHTS", TILE_LIGHTS),
    ("ALL_LIGHTS", ALL_LIGHTS),
    ("CULL_MAX_LIGHTS", CULL_MAX_LIGHTS),
    ("UBO_LIGHTS", UBO_LIGHTS),
    ("LIGHT_WORDS", LIGHT_WORDS),
    ("B_VIEW_CONSTANTS", B_VIEW_CONSTANTS),
    ("B_CLIP", B_CLIP),
    ("B_PRIMS", B_PRIMS),
    ("B_JOBS", B_JOBS),
    ("B_QUEUE", B_QUEUE),
    ("B_VISIBILITY", B_VISIBILITY),
    ("B_COVERAGE", B_COVERAGE),
    ("B_COLOR", B_COLOR),
];

/// The most loop iterations one invocation of each pass can run, from the constants
/// above: each must stay below llvmpipe's limiter (`LLVMPIPE_LOOP_LIMIT`, all loops of an
/// invocation counted together), or a loop would end early without a word. Counted from
/// the shaders' loops; a loop no lane enters still costs one masked pass.
#[cfg(test)]
mod loop_budget {
    use super::*;
    use crate::vulkan::LLVMPIPE_LOOP_LIMIT;

    /// Largest image side a device may offer (lavapipe's `maxImageDimension2D`); the
    /// renderer checks every extent against the device's own.
    const MAX_SIDE: u32 = 16384;

    #[test]
    fn setup_stays_below_the_limiter() {
        let n = MAX_POLY_VERTS;
        // A small triangle marks the segments of its bounding box's rows (a row of
        // SMALL_PX + 1 centres touches at most SMALL_PX / SEGMENT_PIXELS + 2 segments),
        // then walks every pixel centre of it.
        let small = (SMALL_PX + 1) * (1 + SMALL_PX / SEGMENT_PIXELS + 2) + (SMALL_PX + 1).pow(2);
        // Setup: the corners' fetch and finiteness test (two 3-vertex loops), the 5 planes'
        // outcodes, then the small path (the snap, area and bounds are written out).
        let setup = 3 + 3 + 5 + small;
        assert!(setup < LLVMPIPE_LOOP_LIMIT / 8, "setup: {setup}");
        // The large setup: the polygon's copy, the same first loops, at most 5 planes of
        // clipping (the loop's pass, the corners' test, Sutherland–Hodgman), snap, area,
        // winding reversal, fan, bounding box, the Prim write.
        let clipping = n + 3 + 3 + 5 + 5 * (1 + n + n) + n + n + n / 2 + n + n + n;
        // A triangle covering every tile of the largest image queues that many jobs ...
        let tiles = (MAX_SIDE / TILE_SIZE).pow(2);
        let jobs = tiles.div_ceil(JOB_TILES);
        // ... and a clipped one may still be small.
        let large = clipping + jobs.max(small);
        assert!(large < LLVMPIPE_LOOP_LIMIT / 8, "large setup: {large}");
    }

    #[test]
    fn the_tile_path_stays_below_the_limiter() {
        // The edge set-up (and the pass that ends its loop), then a job's tiles: the
        // tile loop's pass and the skipping loop's, the tile tested against up to
        // MAX_POLY_VERTS edges as a whole (a loop, and its ending pass), then an
        // invocation's pixels, a whole column of TILE_SIZE in the column variant (a loop
        // and its ending pass, counted even where the compiler unrolls it), each tested
        // against every edge and its segment marked without a loop; the other case's
        // loops one masked pass each, and the polygon case's edge set-up again.
        let worst = MAX_POLY_VERTS + 1 + JOB_TILES * (2 + (MAX_POLY_VERTS + 1) + (TILE_SIZE + 1)) + 4 + MAX_POLY_VERTS;
        assert!(worst < LLVMPIPE_LOOP_LIMIT / 8, "tiles: {worst}");
    }

    #[test]
    fn the_resolve_stays_below_the_limiter() {
        // Two nested loops over the N×N samples of a pixel (the inner one entered N times),
        // for the color and again for each plane that is averaged (`resolve_planes`,
        // generated from gpu/planes.rs); no trip count grows with the scene.
        use crate::gpu::planes::{Resolve, PLANES};
        let averaged = PLANES.iter().filter(|p| p.resolve == Resolve::Mean).count() as u32;
        let worst = (1 + averaged) * MAX_SSAA * (1 + MAX_SSAA);
        assert!(worst < 64, "resolve: {worst}");
    }

    #[test]
    fn the_segments_pass_stays_below_the_limiter() {
        // Two loops over its group of segments.
        let worst = 2 * (SEGMENT_GROUP + 1);
        assert!(worst < 64, "segments: {worst}");
    }

    #[test]
    fn segments_name_their_first_pixel_in_one_word() {
        // (y << 16) | x for every pixel of the largest image.
        const { assert!(MAX_SIDE <= 1 << 16) };
        // A shading workgroup takes whole segments, and a segment lies within a tile.
        const { assert!(SHADE_WG.is_multiple_of(SEGMENT_PIXELS) && TILE_SIZE.is_multiple_of(SEGMENT_PIXELS)) };
    }

    #[test]
    fn culling_stays_below_the_limiter() {
        // The tile's depths, the 8 frustum corners, the lights it looks at (none above
        // CULL_MAX_LIGHTS: the tile then lists every light).
        let worst = TILE_SIZE * (TILE_SIZE + 1) + 8 + CULL_MAX_LIGHTS;
        assert!(worst < LLVMPIPE_LOOP_LIMIT / 2, "cull: {worst}");
    }

    #[test]
    fn shading_stays_below_the_limiter() {
        // Every light (no list), plus one masked pass of each of the three kind loops, plus
        // (the pipeline's fragment stage) the three corners of a degenerate triangle. A
        // tile's list is at most TILE_LIGHTS long. A shadowed light adds no loop: its nine
        // shadow-map taps are written out.
        let worst = LOOP_LIMITED_MAX_LIGHTS + 3 + 3;
        assert!(worst < LLVMPIPE_LOOP_LIMIT, "shade: {worst}");
        const { assert!(TILE_LIGHTS < CULL_MAX_LIGHTS) };
    }
}
