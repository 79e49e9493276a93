#version 460
// The SSAA resolve, after shading, only when the view renders N×N samples a pixel
// (view.ssaa = N > 1; every earlier pass then worked on the samples as if they were
// pixels): one invocation per image pixel box-filters its N×N linear samples (the shading
// pass's linear color, the hdr plane) and quantizes the mean; the visibility, coverage
// count and surface of the sample nearest the pixel centre, (N/2, N/2) of its block, are
// copied, never averaged. The output planes the view asks for follow their own rule
// (resolve_planes, generated from src/gpu/planes.rs).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "common.glsl"
#include "lighting.glsl"

layout(local_size_x = RESOLVE_WG, local_size_y = RESOLVE_WG) in;

void main() {
    uint n = view.ssaa;
    uvec2 image = view.extent / n;
    uvec2 pixel = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(pixel, image))) {
        return;
    }
    vec3 sum = vec3(0.0);
    for (uint j = 0u; j < n; j++) {
        for (uint i = 0u; i < n; i++) {
            uint s = (pixel.y * n + j) * view.extent.x + pixel.x * n + i;
            sum += vec3(hdr_plane[3u * s], hdr_plane[3u * s + 1u], hdr_plane[3u * s + 2u]);
        }
    }
    vec3 color = sum / float(n * n);
    uint o = pixel.y * image.x + pixel.x;
    uvec3 q = quantize(color);
    resolved_color[o] = q.r | (q.g << 8) | (q.b << 16) | (255u << 24);
    uint centre = (pixel.y * n + n / 2u) * view.extent.x + pixel.x * n + n / 2u;
    resolved_visibility[o] = visibility[centre];
    resolved_coverage[o] = coverage[centre];
    if ((view.flags & VIEW_SURFACE) != 0u) {
        resolved_surface[o] = surface[centre];
    }
    resolve_planes(o, (pixel.y * n) * view.extent.x + pixel.x * n, n, view.extent.x, centre);
}
