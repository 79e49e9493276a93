//! Triangle setup: clip, snap, wind, cull, depth plane, tile rectangle.

use glam::{IVec2, Vec4};

use crate::gpu::constants::{MAX_POLY_VERTS, SUBPIXEL_BITS, TILE_SIZE};
use crate::gpu::structs::ViewConstants;

const MAX: usize = MAX_POLY_VERTS as usize;

/// A triangle ready to rasterize: a convex polygon in fixed point with positive edge
/// functions inside, its depth plane, and the tiles it may cover.
#[derive(Clone, Debug)]
pub struct Prim {
    pub triangle: u32,
    pub verts: Vec<IVec2>,
    /// Depth = z0 + a · (px − v0.x) + b · (py − v0.y), in fixed-point offsets.
    pub depth: [f32; 3],
    pub tile_min: IVec2,
    pub tile_max: IVec2,
}

/// Signed distance to clip plane k: 0 is near (z >= 0), 1..=4 the guard band.
fn plane_distance(view: &ViewConstants, k: usize, c: Vec4) -> f32 {
    let [gx, gy, _, _] = view.guard;
    match k {
        0 => c.z,
        1 => c.x + gx * c.w,
        2 => gx * c.w - c.x,
        3 => c.y + gy * c.w,
        _ => gy * c.w - c.y,
    }
}

fn less_than(a: Vec4, b: Vec4) -> bool {
    (a.x, a.y, a.z, a.w).partial_cmp(&(b.x, b.y, b.z, b.w)) == Some(std::cmp::Ordering::Less)
}

/// Where edge a–b crosses plane k, always computed from the lesser end so shared edges
/// clip identically in both triangles.
fn intersect(view: &ViewConstants, a: Vec4, b: Vec4, k: usize) -> Vec4 {
    let (a, b) = if less_than(b, a) { (b, a) } else { (a, b) };
    let da = plane_distance(view, k, a);
    let db = plane_distance(view, k, b);
    let t = da / (da - db);
    Vec4::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z), a.w + t * (b.w - a.w))
}

fn clip(view: &ViewConstants, poly: &[Vec4], k: usize) -> Vec<Vec4> {
    let mut out = Vec::with_capacity(MAX);
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let a_in = plane_distance(view, k, a) >= 0.0;
        let b_in = plane_distance(view, k, b) >= 0.0;
        if a_in && out.len() < MAX {
            out.push(a);
        }
        if a_in != b_in && out.len() < MAX {
            out.push(intersect(view, a, b, k));
        }
    }
    out
}

fn cross(a: IVec2, b: IVec2) -> i64 {
    a.x as i64 * b.y as i64 - a.y as i64 * b.x as i64
}

impl Prim {
    /// NDC depth of the polygon's plane at fixed-point point (px, py), evaluated exactly as
    /// the compute raster does (not clamped).
    pub fn depth_at(&self, px: i64, py: i64) -> f32 {
        let [a, b, z0] = self.depth;
        let rel_x = (px - self.verts[0].x as i64) as f32;
        let rel_y = (py - self.verts[0].y as i64) as f32;
        (z0 + a * rel_x) + b * rel_y
    }
}

/// Triangle `triangle` with clip positions `c` through setup, as the compute setup pass
/// does it: `None` where it is culled.
/// `cull_back_faces`: drop the triangle if it is wound clockwise on screen.
pub fn setup(view: &ViewConstants, c: [Vec4; 3], triangle: u32, cull_back_faces: bool) -> Option<Prim> {
    if !c.iter().all(|v| v.is_finite()) {
        return None; // non-finite positions (from overflowing transforms)
    }
    // Trivial reject: all three outside one frustum plane.
    let all = |f: &dyn Fn(Vec4) -> bool| c.iter().all(|&v| f(v));
    if all(&|v| v.z < 0.0)
        || all(&|v| v.z > v.w)
        || all(&|v| v.x < -v.w)
        || all(&|v| v.x > v.w)
        || all(&|v| v.y < -v.w)
        || all(&|v| v.y > v.w)
    {
        return None;
    }

    let mut poly = c.to_vec();
    for k in 0..5 {
        if poly.iter().any(|&v| plane_distance(view, k, v) < 0.0) {
            poly = clip(view, &poly, k);
        }
    }
    if poly.len() < 3 {
        return None;
    }

    let one = (1u32 << SUBPIXEL_BITS) as f32;
    let [width, height] = view.extent.map(|e| e as f32);
    let mut verts: Vec<IVec2> = Vec::with_capacity(poly.len());
    let mut z: Vec<f32> = Vec::with_capacity(poly.len());
    for v in &poly {
        let (nx, ny) = (v.x / v.w, v.y / v.w);
        let sx = (nx * 0.5 + 0.5) * width;
        let sy = (0.5 - ny * 0.5) * height;
        let q = IVec2::new((sx * one + 0.5).floor() as i32, (sy * one + 0.5).floor() as i32);
        // Repeated points (a vertex on a clip plane, or clipped points closer than the
        // grid) would make a zero-length edge that rejects every pixel: drop them.
        if verts.last() != Some(&q) {
            verts.push(q);
            z.push(v.z / v.w);
        }
    }
    if verts.len() > 1 && verts.last() == verts.first() {
        verts.pop();
        z.pop();
    }
    if verts.len() < 3 {
        return None;
    }
    let area: i64 = (0..verts.len()).map(|k| cross(verts[k], verts[(k + 1) % verts.len()])).sum();
    if area == 0 {
        return None;
    }
    // Rows grow downward: a front face (counter-clockwise on screen) has negative area.
    if area > 0 && cull_back_faces {
        return None;
    }
    if area < 0 {
        verts.reverse();
        z.reverse();
    }

    // Depth gradient from the largest fan triangle (v0, vk, vk+1), relative to v0.
    let (mut best, mut best_area) = (1, 0i64);
    for k in 1..verts.len() - 1 {
        let a = cross(verts[k] - verts[0], verts[k + 1] - verts[0]);
        if a > best_area {
            (best, best_area) = (k, a);
        }
    }
    let d1 = (verts[best] - verts[0]).as_vec2();
    let d2 = (verts[best + 1] - verts[0]).as_vec2();
    let (dz1, dz2) = (z[best] - z[0], z[best + 1] - z[0]);
    let det = best_area as f32;
    let depth = [(dz1 * d2.y - dz2 * d1.y) / det, (d1.x * dz2 - d2.x * dz1) / det, z[0]];

    // Pixels whose centre (x · one + one / 2) can be inside.
    let lo = verts.iter().fold(verts[0], |m, &v| m.min(v));
    let hi = verts.iter().fold(verts[0], |m, &v| m.max(v));
    let half = 1i32 << (SUBPIXEL_BITS - 1);
    let pixel_min = ((lo - half + (one as i32 - 1)) >> SUBPIXEL_BITS as i32).max(IVec2::ZERO);
    let pixel_max =
        ((hi - half) >> SUBPIXEL_BITS as i32).min(IVec2::new(view.extent[0] as i32 - 1, view.extent[1] as i32 - 1));
    if pixel_min.x > pixel_max.x || pixel_min.y > pixel_max.y {
        return None;
    }
    Some(Prim {
        triangle,
        verts,
        depth,
        tile_min: pixel_min / TILE_SIZE as i32,
        tile_max: pixel_max / TILE_SIZE as i32,
    })
}
