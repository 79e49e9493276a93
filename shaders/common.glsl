// Data layouts shared by every shader. The host mirrors each struct and block the two
// sides share in src/gpu/structs.rs (#[repr(C)], bytemuck::Pod, the same member names),
// and a test there compares every member's offset and size with the compiled SPIR-V.
// Constants such as TILE_SIZE and the binding numbers are injected by build.rs from
// src/gpu/constants.rs.
#ifndef COMMON_GLSL
#define COMMON_GLSL

// Constants of the scene, written once per upload.
struct SceneConstants {
    vec4 background;     // rgb: color where no triangle is hit
    uint vertex_count;
    uint triangle_count;
    uint light_count;
    uint flags;          // SCENE_* bits
    // The lights are grouped by kind: ambient ones from 0, then directional, point and
    // spot lights, each group from its first index to the next group's.
    uint directional_first;
    uint point_first;
    uint spot_first;
    uint spot_end;       // the end of the spot lights (and of every light)
    vec4 ambient;        // rgb: the ambient lights' summed intensity
};

// Constants of one view (camera and image size), written every frame.
struct ViewConstants {
    mat4 view_proj;
    mat4 inv_view_proj;
    vec4 eye;            // xyz: camera position in world space
    uvec2 extent;        // image width, height in pixels
    uvec2 tiles;         // tiles in x and y
    uint tile_total;     // tiles.x * tiles.y
    uint flags;          // VIEW_* bits
    uint ssaa;           // samples a pixel along each axis: extent is ssaa times the image's
    uint shadow_layer;   // a shadow map's view: the layer the shadow-store pass writes
    vec4 guard;          // xy: guard-band limits in clip space, |x| <= guard.x * w
    vec4 ray_forward;    // the unit view direction
    vec4 ray_centre;     // a pixel's camera ray: ray_centre + x ray_right + y ray_up at NDC (x, y)
    vec4 ray_right;
    vec4 ray_up;
};

// An input vertex's position, in object space (its normal is in vertex_normals[]).
struct VertexPosition {
    vec3 position;
    uint object;         // index into objects[]
};

// A scene object: its model matrix and the matrix that carries its normals to world space.
struct Object {
    mat4 model;
    mat4 normal_matrix;  // inverse transpose of the model matrix's upper 3x3
    uint flags;          // OBJECT_* bits
    uint pad0;
    uint pad1;
    uint pad2;
};

// Phong material: k_a, k_d, k_s and shininess alpha.
struct Material {
    vec4 ambient;        // rgb: k_a
    vec4 diffuse;        // rgb: k_d
    vec3 specular;       // k_s
    float shininess;     // alpha
    vec4 emission;       // rgb: k_e
    vec4 maps;           // k_d, k_a, k_s, k_e maps: texture-table map + 1, 0 for none
    vec4 cutout;         // alpha cutout: x cutoff (0: none), y alpha factor, z alpha map + 1
};

// A light source; see docs/lighting-model.md. Read from a std430 buffer and a std140
// uniform block, with the same layout in both; SUBGROUP_LIGHTS reads it as LIGHT_WORDS
// vec4 words (lighting.glsl, shuffled_light).
struct Light {
    uint kind;           // LIGHT_AMBIENT, LIGHT_POINT, LIGHT_SPOT, LIGHT_DIRECTIONAL
    float cos_cutoff;    // spot: cos(theta_max)
    float exponent;      // spot: e
    float range;         // point, spot: no light beyond this distance; 0: no limit
    vec4 position;       // point, spot: xyz
    vec4 direction;      // spot, directional: xyz, the direction the light travels
    vec3 ambient;        // I_a
    uint shadow_first;   // its first shadow map in shadow_layers (0 without shadows)
    vec3 diffuse;        // I_d
    uint shadow_count;   // its shadow maps: 0 (no shadows), 1, or 6 (the faces of a cube)
    vec4 specular;       // rgb: I_s
};

// One shadow map (src/gpu/shadow.rs): the light's view it was rendered from.
struct ShadowLayer {
    mat4 view_proj;      // world to the map's clip space
    float near;          // near and far distance along the view
    float far;
    float texel_size;    // world size of a texel (orthographic) or of a texel at distance 1 (perspective)
    float depth_bias;    // the light's depth bias, in texels
    uint size;           // texels a side
    uint first_texel;    // its first texel in shadow_maps
    uint orthographic;   // 1 for an orthographic map, 0 for a perspective one
    uint detail;         // a light's first own map, this view: 1 + its first detail map's index (0: none)
    vec2 cascade_splits; // ... and the view depths where its second and third detail maps begin
    uint pad0;
    uint pad1;
};

// A triangle after setup: the convex polygon left by clipping, snapped to fixed point
// and wound so that the interior has positive edge functions. Setup writes only
// the primitives it queues for the tile path; culled triangles get none.
struct Prim {
    ivec2 v[MAX_POLY_VERTS]; // fixed-point screen positions, SUBPIXEL_BITS fraction bits
    // NDC depth = depth_origin + depth_slope.x * (px - v[0].x) + depth_slope.y * (py - v[0].y),
    // fixed-point px, py
    vec2 depth_slope;
    float depth_origin;      // NDC depth at v[0]
    uint pad0;
    ivec2 tile_first;        // first tile x, y of the tile rectangle
    ivec2 tile_last;         // last tile x, y (inclusive)
    uint count;              // vertices in v, 3 to MAX_POLY_VERTS
    uint triangle;           // index of the source triangle
    uint pad1;
    uint pad2;
};

// A job of the tile path: up to JOB_TILES tiles of one primitive's tile rectangle.
struct Job {
    uint prim;               // index into prims
    uint first_tile;         // the job's first tile in the primitive's tile rectangle (row-major)
};

// The scene set: what `Renderer::upload` puts on the device.
layout(set = SET_SCENE, binding = B_SCENE_CONSTANTS) uniform SceneBlock { SceneConstants scene; };
layout(set = SET_SCENE, binding = B_VERTICES, std430) readonly buffer VertexBlock { VertexPosition vertices[]; };
layout(set = SET_SCENE, binding = B_NORMALS, std430) readonly buffer NormalBlock { vec4 vertex_normals[]; };
layout(set = SET_SCENE, binding = B_INDICES, std430) readonly buffer IndexBlock { uint indices[]; };
layout(set = SET_SCENE, binding = B_TRI_MATERIAL, std430) readonly buffer TriMaterialBlock { uint tri_material[]; };
layout(set = SET_SCENE, binding = B_MATERIALS, std430) readonly buffer MaterialBlock { Material materials[]; };
layout(set = SET_SCENE, binding = B_OBJECTS, std430) readonly buffer ObjectBlock { Object objects[]; };
#ifdef SUBGROUP_LIGHTS
// The same bytes as a Light array, LIGHT_WORDS vec4 to a light, for reading a light word by word.
layout(set = SET_SCENE, binding = B_LIGHTS, std430) readonly buffer LightBlock { vec4 light_words[]; };
#else
layout(set = SET_SCENE, binding = B_LIGHTS, std430) readonly buffer LightBlock { Light lights[]; };
#endif
#ifdef SUBGROUP_LIGHTS
// The same bytes as below, LIGHT_WORDS vec4 to a light, for reading a light word by word.
layout(set = SET_SCENE, binding = B_LIGHT_BLOCK, std140) uniform LightUniformBlock { vec4 ubo_light_words[LIGHT_WORDS * UBO_LIGHTS]; };
#else
layout(set = SET_SCENE, binding = B_LIGHT_BLOCK, std140) uniform LightUniformBlock { Light ubo_lights[UBO_LIGHTS]; };
#endif
layout(set = SET_SCENE, binding = B_INDEX_TEXELS) uniform usamplerBuffer index_texels;
// The triangles' materials and the materials again, as texels for the shading pass
// (material_at): MATERIAL_TEXELS rgba32f texels a Material.
layout(set = SET_SCENE, binding = B_TRI_MATERIAL_TEXELS) uniform usamplerBuffer tri_material_texels;
layout(set = SET_SCENE, binding = B_MATERIAL_TEXELS) uniform samplerBuffer material_texels;
// The vertices (the position's bits, and the object's index in w: integer texels, since
// a float texel read may flush the small index's bits, a denormal, to zero), their
// normals and the objects (nine texels each: model columns, normal-matrix columns, flags)
// as texels: how the transform pass reads them (surface.glsl, vertex_world).
layout(set = SET_SCENE, binding = B_VERTEX_TEXELS) uniform usamplerBuffer vertex_texels;
layout(set = SET_SCENE, binding = B_VERTEX_NORMAL_TEXELS) uniform samplerBuffer vertex_normal_texels;
layout(set = SET_SCENE, binding = B_OBJECT_TEXELS) uniform samplerBuffer object_texels;
layout(set = SET_SCENE, binding = B_SHADOW_LAYERS, std430) readonly buffer ShadowLayerBlock { ShadowLayer shadow_layers[]; };
// Per texel of every map, one after the other: the distance along the map's view to the
// nearest surface, +inf where there is none. Written once per upload (shadow_store.comp).
#ifdef STAGE_COMPUTE
layout(set = SET_SCENE, binding = B_SHADOW_MAPS, std430) buffer ShadowMapBlock { float shadow_maps[]; };
#else
layout(set = SET_SCENE, binding = B_SHADOW_MAPS, std430) readonly buffer ShadowMapBlock { float shadow_maps[]; };
#endif
// The same maps as texels, for the shading pass's lookups.
layout(set = SET_SCENE, binding = B_SHADOW_TEXELS) uniform samplerBuffer shadow_texels;
// The same views as seven rgba32ui texels each, for the shading pass (shadow_layer()):
// integers, so that no device flushes a small integer read as a float's bits to zero.
layout(set = SET_SCENE, binding = B_SHADOW_LAYER_TEXELS) uniform usamplerBuffer shadow_layer_texels;

// Triangle t's material, read as texels.
Material material_at(uint t) {
    int m = int(MATERIAL_TEXELS) * int(texelFetch(tri_material_texels, int(t)).x);
    vec4 specular = texelFetch(material_texels, m + 2);
    return Material(texelFetch(material_texels, m), texelFetch(material_texels, m + 1), specular.xyz, specular.w,
                    texelFetch(material_texels, m + 3), texelFetch(material_texels, m + 4),
                    texelFetch(material_texels, m + 5));
}

// The view set: camera and image size of the frame being rendered.
layout(set = SET_VIEW, binding = B_VIEW_CONSTANTS) uniform ViewBlock { ViewConstants view; };

#ifdef STAGE_COMPUTE
// The targets set: what the compute passes hand each other, sized for one extent.
// The transform pass's output, one entry per vertex: clip position, world position (w = 1)
// and unit world normal (w = 0).
layout(set = SET_TARGETS, binding = B_CLIP, std430) buffer ClipBlock { vec4 clip_positions[]; };
layout(set = SET_TARGETS, binding = B_WORLD, std430) buffer WorldBlock { vec4 world_positions[]; };
layout(set = SET_TARGETS, binding = B_NORMAL, std430) buffer NormalOutBlock { vec4 world_normals[]; };
layout(set = SET_TARGETS, binding = B_PRIMS, std430) buffer PrimBlock { Prim prims[]; };
layout(set = SET_TARGETS, binding = B_JOBS, std430) buffer JobBlock { Job jobs[]; };
// What the large setup queued for the tile path and the indirect dispatch that runs it; the
// segment lists' lengths and dispatches; the large setup's list length and dispatch.
layout(set = SET_TARGETS, binding = B_QUEUE, std430) buffer QueueBlock {
    uint prim_count;      // primitives the large setup queued (may exceed prims.length(): then nothing fits)
    uint job_count;       // jobs the large setup queued
    uint wrapped;         // non-zero if job_count overflowed 32 bits
    uint pad0;
    uvec3 dispatch;       // workgroups of the tile path in x, y, z, written by the queue pass
    uint pad1;
    uint hit_segments;    // segments showing a triangle (segments.comp), from the front of segments[]
    uint miss_segments;   // segments showing none, from its back
    uint pad2;
    uint pad3;
    uvec3 shade_dispatch;      // workgroups of the shading pass (over the hit segments)
    uint pad4;
    uvec3 background_dispatch; // workgroups of the background pass (over the missed ones)
    uint pad5;
    uvec3 large_dispatch; // workgroups of the large setup (over the triangles setup listed)
    uint large_count;     // triangles setup listed for the large setup
};
// The shading segments, SEGMENT_PIXELS pixels of a row each, from a multiple of
// SEGMENT_PIXELS (the last of a row cut off at the image's edge), numbered row by row:
// per segment, non-zero once the raster hit one of its pixels (mark_segments; cleared
// every frame); and the segments pass's list of them, those hit from the front and the
// others from the back, each as its first pixel, (y << 16) | x, so that shading runs
// only where something is seen.
layout(set = SET_TARGETS, binding = B_SEGMENT_HITS, std430) buffer SegmentHitBlock { uint segment_hits[]; };
layout(set = SET_TARGETS, binding = B_SEGMENTS, std430) buffer SegmentBlock { uint segments[]; };
// Per pixel: (NDC depth bits << 32) | triangle id of the nearest hit, by atomic minimum;
// all ones (depth bits of NaN, NO_TRIANGLE) where nothing was hit.
layout(set = SET_TARGETS, binding = B_VISIBILITY, std430) buffer VisibilityBlock { uint64_t visibility[]; };
// Per pixel: primitives covering its centre, before the depth test.
layout(set = SET_TARGETS, binding = B_COVERAGE, std430) buffer CoverageBlock { uint coverage[]; };
layout(set = SET_TARGETS, binding = B_COLOR, rgba8ui) uniform uimage2D color_out;
// The same world positions and normals, read as texels by the shading pass.
layout(set = SET_TARGETS, binding = B_WORLD_TEXELS) uniform samplerBuffer world_texels;
layout(set = SET_TARGETS, binding = B_NORMAL_TEXELS) uniform samplerBuffer normal_texels;
// The clip positions as texels, for setup's reads of a triangle's corners.
layout(set = SET_TARGETS, binding = B_CLIP_TEXELS) uniform samplerBuffer clip_texels;
// Written by the light-culling pass: per tile the number of lights that can reach what it
// shows (ALL_LIGHTS: use them all), and their indices, tile_list_slots() a tile.
layout(set = SET_TARGETS, binding = B_TILE_LIGHT_COUNT, std430) buffer TileLightCountBlock { uint tile_light_count[]; };
layout(set = SET_TARGETS, binding = B_TILE_LIGHTS, std430) buffer TileLightBlock { uint tile_lights[]; };
// Slots of a tile's list: the list buffer's share of each tile (TILE_LIGHTS, or fewer
// where the device's storage-buffer range holds fewer for every tile of the image).
uint tile_list_slots() {
    return uint(tile_lights.length()) / view.tile_total;
}
// Written by the shading pass when the view asks (VIEW_SURFACE): per pixel the eye
// depth's bits and the packed normal.
layout(set = SET_TARGETS, binding = B_SURFACE, std430) buffer SurfaceBlock { uvec2 surface[]; };
// Written by the SSAA resolve pass, per image pixel (the extent divided by view.ssaa): the
// quantized color (rgba8 in a word), and the visibility, coverage and surface of the sample
// nearest the pixel centre.
layout(set = SET_TARGETS, binding = B_RESOLVED_COLOR, std430) buffer ResolvedColorBlock { uint resolved_color[]; };
layout(set = SET_TARGETS, binding = B_RESOLVED_VISIBILITY, std430) buffer ResolvedVisibilityBlock { uint64_t resolved_visibility[]; };
layout(set = SET_TARGETS, binding = B_RESOLVED_COVERAGE, std430) buffer ResolvedCoverageBlock { uint resolved_coverage[]; };
layout(set = SET_TARGETS, binding = B_RESOLVED_SURFACE, std430) buffer ResolvedSurfaceBlock { uvec2 resolved_surface[]; };
// The output planes (the unclamped linear color, the albedo, ...): generated by build.rs
// from src/gpu/planes.rs, each with its store_<name> and the resolve of them all.
#include "planes.glsl"

// True when the tile path's buffers hold everything setup queued. When they do not, the
// host grows them and renders the frame again; until then, the tile path does nothing.
bool queue_fits() {
    return wrapped == 0u && prim_count <= uint(prims.length()) && job_count <= uint(jobs.length());
}

#endif


// Clip-space position to NDC and back through the viewport: +Y is up in the image,
// row 0 is its top, pixel (x, y) has its centre at (x + 0.5, y + 0.5).
vec2 ndc_to_screen(vec2 ndc) {
    precise vec2 s = vec2((ndc.x * 0.5 + 0.5) * float(view.extent.x), (0.5 - ndc.y * 0.5) * float(view.extent.y));
    return s;
}

// m · (p, 1), summed column by column in this order and without fused multiply-adds,
// so that the CPU reference computes the very same bits.
vec4 transform_point(mat4 m, vec3 p) {
    precise vec4 r = ((m[0] * p.x + m[1] * p.y) + m[2] * p.z) + m[3];
    return r;
}
vec2 pixel_centre_ndc(uvec2 pixel) {
    vec2 s = vec2(pixel) + 0.5;
    return vec2(s.x / float(view.extent.x) * 2.0 - 1.0, 1.0 - s.y / float(view.extent.y) * 2.0);
}

// Index of this invocation in a one-dimensional pass. Large passes are dispatched as a
// 2D grid of workgroups (maxComputeWorkGroupCount[0] may be as low as 65535), rows first.
#ifdef STAGE_COMPUTE
// The indirect dispatch of `groups` workgroups, in rows of DISPATCH_ROW (the passes that
// read it number their workgroups as linear_index() does); none for no groups.
uvec3 dispatch_in_rows(uint groups) {
    uint rows = (groups + DISPATCH_ROW - 1u) / DISPATCH_ROW;
    return uvec3(rows > 1u ? DISPATCH_ROW : groups, max(rows, 1u), 1u);
}

// The host dispatches a one-dimensional pass in rows of DISPATCH_ROW workgroups of
// LINEAR_WG invocations (Recorder::dispatch_linear). Only constants and the workgroup and
// local ids go in: lavapipe computed the row stride from gl_NumWorkGroups and
// gl_WorkGroupSize as 65 535 instead of 65 535 · 64, and passes past 4 194 240
// invocations (ten million triangles) lost everything after the first row.
uint linear_index() {
    return (gl_WorkGroupID.y * DISPATCH_ROW + gl_WorkGroupID.x) * LINEAR_WG + gl_LocalInvocationID.x;
}
#endif

// The camera ray through a pixel centre: its origin and its direction (not normalized).
// Perspective: from the eye, through the pixel. Orthographic (VIEW_ORTHOGRAPHIC): along
// the view direction, from the pixel's point of the view window (in the eye's plane).
void pixel_ray(uvec2 pixel, out vec3 origin, out vec3 dir) {
    // From the camera's axes (src/gpu/structs.rs, ViewConstants::ray_forward): a near-plane
    // point less the eye would lose the digits a sliver's width needs.
    vec2 ndc = pixel_centre_ndc(pixel);
    vec3 offset = ndc.x * view.ray_right.xyz + ndc.y * view.ray_up.xyz;
    bool orthographic = (view.flags & VIEW_ORTHOGRAPHIC) != 0u;
    origin = orthographic ? view.eye.xyz + view.ray_centre.xyz + offset : view.eye.xyz;
    dir = orthographic ? view.ray_forward.xyz : view.ray_centre.xyz + offset;
}

// The unit direction from p toward the viewer (or zero at the eye): toward the eye, or
// against the view direction for an orthographic camera, whose rays are parallel.
vec3 toward_viewer(vec3 p) {
    vec3 v = view.eye.xyz - p;
    float r = inversesqrt(dot(v, v));
    v = !isinf(r) && !isnan(r) && r > 0.0 ? v * r : vec3(0.0);
    return (view.flags & VIEW_ORTHOGRAPHIC) != 0u ? -view.ray_forward.xyz : v;
}

#endif
