// The visible point of a triangle and its shading normal, as docs/lighting-model.md
// ("Degenerate triangles and normals") defines them, for every backend that shades a
// triangle it knows by its corners: the compute shading pass, and the graphics pipeline's
// fragment stage for the triangles its interpolation cannot serve.
#ifndef SURFACE_GLSL
#define SURFACE_GLSL

// n scaled to unit length, or 0 when it has no direction (zero, or not finite).
vec3 unit_or_zero(vec3 n) {
    float r = inversesqrt(dot(n, n));
    return !isinf(r) && !isnan(r) && r > 0.0 ? n * r : vec3(0.0);
}

// World position and unit (or zero) world normal of vertex `index`: one arithmetic for
// the compute transform pass and the graphics pipeline's stages. The compute pass reads
// the vertex and its object as texels (a gather each on llvmpipe, where a struct read
// from a storage buffer at a per-vertex index is a masked load per lane and word).
void vertex_world(uint index, out vec3 world, out vec3 normal) {
#ifdef STAGE_COMPUTE
    uvec4 v = texelFetch(vertex_texels, int(index));
    int o = 9 * int(v.w);
    mat4 model = mat4(texelFetch(object_texels, o), texelFetch(object_texels, o + 1),
                      texelFetch(object_texels, o + 2), texelFetch(object_texels, o + 3));
    mat3 normal_matrix = mat3(texelFetch(object_texels, o + 4).xyz, texelFetch(object_texels, o + 5).xyz,
                              texelFetch(object_texels, o + 6).xyz);
    vec3 position = uintBitsToFloat(v.xyz);
    vec3 n = texelFetch(vertex_normal_texels, int(index)).xyz;
#else
    Object obj = objects[vertices[index].object];
    mat4 model = obj.model;
    mat3 normal_matrix = mat3(obj.normal_matrix);
    vec3 position = vertices[index].position;
    vec3 n = vertex_normals[index].xyz;
#endif
    precise vec4 w = transform_point(model, position);
    world = w.xyz;
    normal = unit_or_zero(normal_matrix * n);
}

// A triangle is degenerate when its corners are within 1e-3 of a line: the sine of the
// angle between its two shortest edges (the largest sine of its three angles) is at most
// 1e-3, which also covers coincident corners; or its normal is not finite. (A thinner
// triangle's plane is too ill-conditioned in f32 to find the point the cpu backend finds.)
bool degenerate(vec3 A, vec3 B, vec3 C, vec3 N) {
    vec3 len2 = vec3(dot(B - A, B - A), dot(C - B, C - B), dot(A - C, A - C));
    float shortest = min(len2.x, min(len2.y, len2.z));
    float middle = len2.x + len2.y + len2.z - shortest - max(len2.x, max(len2.y, len2.z));
    float n2 = dot(N, N);
    return isinf(n2) || isnan(n2) || n2 <= 1e-6 * shortest * middle;
}

// Where the ray eye + s·dir meets the triangle, and the weights of its corners there.
// A regular triangle: the ray meets its plane, and the weights are the areas of the
// sub-triangles around that point. A degenerate one is treated as its longest edge: the
// point of that segment nearest the ray, weighted between the segment's two ends (the
// third corner gets 0); three coincident corners are that point, a third each.
// N is the triangle's normal, (B − A) × (C − A).
void surface_point(vec3 A, vec3 B, vec3 C, vec3 N, vec3 eye, vec3 dir, bool degen, out vec3 p, out vec3 bary) {
    if (!degen) {
        float denom = dot(N, dir);
        // An edge-on triangle that still covered a pixel: its plane holds the ray, so
        // any point of it will do; the centroid keeps the result finite.
        p = denom != 0.0 ? eye + dir * (dot(N, A - eye) / denom) : (A + B + C) / 3.0;
        bary = vec3(dot(N, cross(B - p, C - p)), dot(N, cross(C - p, A - p)), dot(N, cross(A - p, B - p)));
        float sum = bary.x + bary.y + bary.z;
        bary = sum != 0.0 ? bary / sum : vec3(1.0 / 3.0);
        return;
    }
    vec3 len2 = vec3(dot(B - A, B - A), dot(C - B, C - B), dot(A - C, A - C));
    // The longest edge P → Q, and which weights its ends take.
    vec3 P = A;
    vec3 Q = B;
    uvec2 ends = uvec2(0u, 1u);
    if (len2.y > len2.x && len2.y >= len2.z) {
        P = B;
        Q = C;
        ends = uvec2(1u, 2u);
    } else if (len2.z > len2.x && len2.z > len2.y) {
        P = C;
        Q = A;
        ends = uvec2(2u, 0u);
    }
    vec3 u = Q - P;
    float uu = dot(u, u);
    if (!(uu > 0.0)) {
        p = A;
        bary = vec3(1.0 / 3.0);
        return;
    }
    // Nearest points of the line P + t·u and the ray: t from the 2×2 normal equations.
    vec3 w = P - eye;
    float ud = dot(u, dir);
    float dd = dot(dir, dir);
    float denom = uu * dd - ud * ud;
    float t = denom > 0.0 ? (ud * dot(dir, w) - dd * dot(u, w)) / denom : 0.0;
    t = clamp(t, 0.0, 1.0);
    p = P + t * u;
    bary = vec3(0.0);
    bary[ends.x] = 1.0 - t;
    bary[ends.y] = t;
}

// The unit shading normal at a point with interpolated normal n (from unit vertex normals,
// zero where a vertex's was zero): n itself where it has a direction (length over 1e-6),
// else the triangle's own normal N, else, for a degenerate triangle, the direction v
// toward the eye. Lighting is two-sided: the side of the triangle the eye sees is lit,
// so the normal is flipped onto it, the side its own normal N points to when turned toward
// the eye (v for a degenerate triangle). The sign of n · v would decide the same for most
// pixels, but it is ill-conditioned along every silhouette, where n · v is near 0;
// N · v is near 0 only for a triangle seen edge-on, and n · N (nearly ±1) almost never.
vec3 shading_normal(vec3 n, vec3 N, bool degen, vec3 v) {
    float n2 = dot(n, n);
    vec3 unit = n2 > 1e-12 && !isinf(n2) ? normalize(n)   // false for NaN too
                                         : (degen ? v : unit_or_zero(N));
    vec3 side = degen ? v : (dot(N, v) < 0.0 ? -N : N);
    return dot(unit, side) < 0.0 ? -unit : unit;
}

#endif
