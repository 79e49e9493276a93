//! The suite's shapes, on top of [`Mesh`]'s own: copies of a UV sphere
//! ([`Mesh::uv_sphere`]), boxes and cube spheres with subdivided faces (over
//! [`Mesh::cube_faces`]), height fields and quads ([`Mesh::push_quad`]).

use glam::Vec3;

use crate::scene::Mesh;

/// Triangles of [`Mesh::uv_sphere`] with these counts (`around` ≥ 3, `rings` ≥ 2): two
/// caps of `around` triangles and `rings − 2` bands of `2 · around`.
pub fn sphere_triangles(around: u32, rings: u32) -> u64 {
    2 * around as u64 * (rings as u64 - 1)
}

/// `(around, rings)` of a UV sphere with as close to `target` triangles as the
/// tessellation allows, with `around ≈ 2 · rings` so its quads are about square.
pub fn sphere_tessellation(target: u64) -> (u32, u32) {
    let t = target.max(12) as f64;
    let r0 = ((t / 4.0).sqrt() + 1.0).round() as i64;
    let mut best = (3u32, 2u32);
    let mut best_key = (u64::MAX, u64::MAX);
    for rings in (r0 - 3).max(2)..=(r0 + 3) {
        let rings = rings as u32;
        let around = ((t / (2.0 * (rings - 1) as f64)).round() as u32).max(3);
        let error = sphere_triangles(around, rings).abs_diff(target);
        let key = (error, (around as i64 - 2 * rings as i64).unsigned_abs());
        if key < best_key {
            best_key = key;
            best = (around, rings);
        }
    }
    best
}

/// Appends a copy of `shape` moved by `offset`, with the same normals, every triangle in
/// `material`.
pub fn append_translated(mesh: &mut Mesh, shape: &Mesh, offset: Vec3, material: u32) {
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(shape.positions.iter().map(|&p| offset + p));
    mesh.normals.extend_from_slice(&shape.normals);
    mesh.indices.extend(shape.indices.iter().map(|t| t.map(|i| base + i)));
    mesh.tri_material.resize(mesh.indices.len(), material);
}

/// Triangles of [`append_box`] with `divisions` quads along each edge.
pub fn box_triangles(divisions: u32) -> u64 {
    12 * divisions as u64 * divisions as u64
}

/// Appends an axis-aligned box with half-extents `half` at `center`, each face a
/// `divisions × divisions` grid of quads with the face's flat normal.
pub fn append_box(mesh: &mut Mesh, center: Vec3, half: Vec3, divisions: u32, material: u32) {
    append_cube_grid(mesh, divisions, material, |p, face| (center + p * half, face));
}

/// Appends a sphere of `radius` at `center` made from a cube whose faces are
/// `divisions × divisions` grids pushed out onto the sphere (12 · divisions² triangles),
/// equal-angle spaced so that its triangles are within ~1.5× of each other in area
/// (a UV sphere's shrink toward the poles). Points on the cube's edges are computed
/// bit-identically on both faces that share them, so the surface has no cracks.
/// Normals are analytic.
pub fn append_cube_sphere(mesh: &mut Mesh, center: Vec3, radius: f32, divisions: u32, material: u32) {
    append_cube_grid(mesh, divisions, material, |p, _| {
        // Equal-angle warp of each face coordinate; tan is odd, so ±t warp alike.
        let w = p.map(|c| if c.abs() == 1.0 { c } else { (c * std::f32::consts::FRAC_PI_4).tan() });
        let n = w.normalize();
        (center + n * radius, n)
    });
}

/// A cube's six faces ([`Mesh::cube_faces`], in its order), each a
/// `divisions × divisions` grid, with `place(p, face)` giving the position and normal of
/// the grid point `p` on the cube [-1, 1]³ of the face whose outward normal is `face`.
/// Face coordinates are `(2i − n) / n`, exact negatives of each other for `i` and `n − i`.
fn append_cube_grid(mesh: &mut Mesh, divisions: u32, material: u32, place: impl Fn(Vec3, Vec3) -> (Vec3, Vec3)) {
    let n = divisions.max(1);
    mesh.reserve_exact(6 * (n as usize + 1) * (n as usize + 1), box_triangles(n) as usize);
    let coordinate = |i: u32| (2 * i as i32 - n as i32) as f32 / n as f32;
    for (normal, u, v) in Mesh::cube_faces() {
        // Each component is exactly ±1, ±a, ±b or 0 (no rounding).
        let vertex = |i: u32, j: u32| place(normal + u * coordinate(i) + v * coordinate(j), normal);
        append_grid(mesh, (n, n), true, vertex, |_, _| material);
    }
}

/// Appends a grid of `nx × nz` quads over `[x0, x1] × [z0, z1]` at height `y(x, z)`,
/// facing +Y, with `normal(x, z)` (unit) at each vertex and `material(i, j)` per quad.
pub(super) fn append_height_field(
    mesh: &mut Mesh,
    (x0, x1, z0, z1): (f32, f32, f32, f32),
    (nx, nz): (u32, u32),
    surface: impl Fn(f32, f32) -> (f32, Vec3),
    material: impl Fn(u32, u32) -> u32,
) {
    mesh.reserve_exact((nx as usize + 1) * (nz as usize + 1), 2 * nx as usize * nz as usize);
    let vertex = |i: u32, j: u32| {
        let z = z0 + (z1 - z0) * j as f32 / nz as f32;
        let x = x0 + (x1 - x0) * i as f32 / nx as f32;
        let (y, normal) = surface(x, z);
        (Vec3::new(x, y, z), normal)
    };
    // Columns run along +x and rows along +z, and x × z is −Y: seen from +Y, a quad is
    // counter-clockwise as (x-, z+) → (x+, z+) → (x+, z-) → (x-, z-).
    append_grid(mesh, (nx, nz), false, vertex, material);
}

/// Appends a grid of `nu × nv` quads: its vertices row by row, `vertex(i, j)` giving the
/// position and normal of column `i` (along an axis u, `0..=nu`) in row `j` (along an axis
/// v, `0..=nv`); each quad two triangles in `material(i, j)`, `[a, b, c]` and `[a, c, d]`.
/// The corners a, b, c, d run counter-clockwise seen from the front: (i, j), (i + 1, j),
/// (i + 1, j + 1), (i, j + 1) when `front_is_u_cross_v`, else (i, j + 1), (i + 1, j + 1),
/// (i + 1, j), (i, j). The caller reserves the room.
fn append_grid(
    mesh: &mut Mesh,
    (nu, nv): (u32, u32),
    front_is_u_cross_v: bool,
    vertex: impl Fn(u32, u32) -> (Vec3, Vec3),
    material: impl Fn(u32, u32) -> u32,
) {
    let base = mesh.positions.len() as u32;
    for j in 0..=nv {
        for i in 0..=nu {
            let (position, normal) = vertex(i, j);
            mesh.positions.push(position);
            mesh.normals.push(normal);
        }
    }
    let idx = |i: u32, j: u32| base + j * (nu + 1) + i;
    for j in 0..nv {
        let (first, second) = if front_is_u_cross_v { (j, j + 1) } else { (j + 1, j) };
        for i in 0..nu {
            let (a, b, c, d) = (idx(i, first), idx(i + 1, first), idx(i + 1, second), idx(i, second));
            let m = material(i, j);
            mesh.indices.push([a, b, c]);
            mesh.indices.push([a, c, d]);
            mesh.tri_material.push(m);
            mesh.tri_material.push(m);
        }
    }
}

/// A quad (two triangles, flat normal) centred at `center` with half-axes `u` and `v`,
/// facing `u × v`.
pub(super) fn append_quad(mesh: &mut Mesh, center: Vec3, u: Vec3, v: Vec3, material: u32) {
    let corners = [center - u - v, center + u - v, center + u + v, center - u + v];
    mesh.push_quad(corners, u.cross(v).normalize(), material);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::bench::suite::tests::within;

    #[test]
    fn generated_shapes_wind_with_their_normals() {
        let mut mesh = Mesh::default();
        append_translated(&mut mesh, &Mesh::uv_sphere(9, 5, 0), Vec3::new(1.0, 2.0, 3.0), 0);
        append_box(&mut mesh, Vec3::ZERO, Vec3::new(1.0, 0.5, 2.0), 3, 0);
        append_quad(&mut mesh, Vec3::ZERO, Vec3::X, Vec3::new(0.0, 1.0, 1.0), 0);
        append_height_field(&mut mesh, (-1.0, 1.0, -1.0, 1.0), (4, 3), |x, _| (0.1 * x, Vec3::Y), |_, _| 0);
        assert_eq!(mesh.indices.len() as u64, sphere_triangles(9, 5) + box_triangles(3) + 2 + 24);
        for t in &mesh.indices {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let face = (b - a).cross(c - a);
            let n: Vec3 = t.iter().map(|&i| mesh.normals[i as usize]).sum();
            assert!(face.dot(n) > 0.0, "triangle {t:?} is wound against its normals");
        }
        // The counts the suite plans with are the sphere's.
        for (around, rings) in [(3, 2), (9, 5), (16, 8), (70, 36)] {
            let sphere = Mesh::uv_sphere(around, rings, 0);
            assert_eq!(sphere.indices.len() as u64, sphere_triangles(around, rings));
        }
    }

    #[test]
    fn sphere_tessellation_hits_targets() {
        for target in [100u64, 1_000, 10_000, 69_444, 1_000_000] {
            let (around, rings) = sphere_tessellation(target);
            assert!(within(sphere_triangles(around, rings), target, 0.05), "{target}: {around}×{rings}");
        }
    }
}
