//! The visible point of a triangle and its shading normal, in f64: the rule of
//! docs/lighting-model.md ("Degenerate triangles and normals"), as `shaders/surface.glsl`
//! implements it for the GPU backends.

use glam::DVec3;

/// A triangle whose corners are within 1e-3 of a line (the sine of the angle between its
/// two shortest edges, the largest sine of its angles, is at most 1e-3, coincident
/// corners included), or whose normal `n` is not finite. A thinner triangle's plane is
/// too ill-conditioned in f32 for the GPU backends to find the same point on it
/// (docs/lighting-model.md, "Degenerate triangles and normals").
pub fn degenerate(a: DVec3, b: DVec3, c: DVec3, n: DVec3) -> bool {
    let len2 = [(b - a).length_squared(), (c - b).length_squared(), (a - c).length_squared()];
    let shortest = len2[0].min(len2[1]).min(len2[2]);
    let middle = len2[0] + len2[1] + len2[2] - shortest - len2[0].max(len2[1]).max(len2[2]);
    let n2 = n.length_squared();
    !n2.is_finite() || n2 <= 1e-6 * shortest * middle
}

/// Where the ray `eye + s·dir` meets the triangle, and its corners' weights there: the
/// plane and sub-triangle areas for a regular triangle; for a degenerate one the point of
/// its longest edge nearest the ray, weighted between that edge's ends (three coincident
/// corners: that point, a third each).
/// `n` is the triangle's normal, `(b − a) × (c − a)`.
pub fn surface_point(a: DVec3, b: DVec3, c: DVec3, n: DVec3, eye: DVec3, dir: DVec3, degen: bool) -> (DVec3, DVec3) {
    if !degen {
        let denom = n.dot(dir);
        let p = if denom != 0.0 { eye + dir * (n.dot(a - eye) / denom) } else { (a + b + c) / 3.0 };
        let bary = DVec3::new(n.dot((b - p).cross(c - p)), n.dot((c - p).cross(a - p)), n.dot((a - p).cross(b - p)));
        let sum = bary.x + bary.y + bary.z;
        return (p, if sum != 0.0 { bary / sum } else { DVec3::splat(1.0 / 3.0) });
    }
    let len2 = [(b - a).length_squared(), (c - b).length_squared(), (a - c).length_squared()];
    let (p0, q, ends) = if len2[1] > len2[0] && len2[1] >= len2[2] {
        (b, c, [1, 2])
    } else if len2[2] > len2[0] && len2[2] > len2[1] {
        (c, a, [2, 0])
    } else {
        (a, b, [0, 1])
    };
    let u = q - p0;
    let uu = u.length_squared();
    if uu.is_nan() || uu <= 0.0 {
        return (a, DVec3::splat(1.0 / 3.0));
    }
    let w = p0 - eye;
    let (ud, dd) = (u.dot(dir), dir.length_squared());
    let denom = uu * dd - ud * ud;
    let t = if denom > 0.0 { (ud * dir.dot(w) - dd * u.dot(w)) / denom } else { 0.0 };
    let t = t.clamp(0.0, 1.0);
    let mut bary = [0.0; 3];
    bary[ends[0]] = 1.0 - t;
    bary[ends[1]] = t;
    (p0 + t * u, DVec3::from_array(bary))
}

/// The unit shading normal from the interpolated normal `n`: `n` where it has a direction
/// (length over 1e-6), else the triangle's normal `tri_n`, else (degenerate) `v`; flipped
/// onto the side of the triangle the eye sees (`tri_n` turned toward `v`, or `v` itself for a
/// degenerate triangle), which is the side two-sided lighting lights.
pub fn shading_normal(n: DVec3, tri_n: DVec3, degen: bool, v: DVec3) -> DVec3 {
    let n2 = n.length_squared();
    let unit = if n2 > 1e-12 && n2.is_finite() {
        n / n2.sqrt()
    } else if degen {
        v
    } else {
        tri_n.normalize_or_zero()
    };
    let side = if degen {
        v
    } else if tri_n.dot(v) < 0.0 {
        -tri_n
    } else {
        tri_n
    };
    if unit.dot(side) < 0.0 {
        -unit
    } else {
        unit
    }
}
