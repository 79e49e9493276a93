//! Triangle meshes: built-in shapes, normal generation and flat shading.

use glam::{Vec2, Vec3, Vec4};

/// An indexed triangle mesh in object space, with a material index per triangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    /// One unit normal per position.
    pub normals: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    pub tri_material: Vec<u32>,
    /// Texture coordinates, one per position, or none (empty): (0, 0) is the first
    /// texel's corner, u runs along the image's rows and v down its columns (glTF's
    /// convention; OBJ's `vt`, whose v runs up, is flipped on loading).
    pub uvs: Vec<Vec2>,
    /// Linear RGBA vertex colours, one per position, or none (empty). Colour multiplies
    /// `k_d` and `k_a` (docs/lighting-model.md, "Textures and vertex colours").
    pub colors: Vec<Vec4>,
}

impl Mesh {
    /// Radius 1 at the origin: `segments` around the equator, `segments / 2` from pole to
    /// pole ([`Mesh::uv_sphere`] with those counts).
    pub fn sphere(segments: u32, material: u32) -> Mesh {
        Mesh::uv_sphere(segments, segments / 2, material)
    }

    /// A UV sphere of radius 1 at the origin: `around` segments round the equator (at least
    /// 3), `rings` from pole to pole (at least 2), `2 + (rings − 1) · around` positions and
    /// `2 · around · (rings − 1)` triangles (two caps of `around`, `rings − 2` bands of
    /// `2 · around`). Closed and watertight: every position exists once (the seam and the
    /// poles are shared, not duplicated), so neighbouring triangles share bit-identical
    /// vertices. The normals are the positions.
    pub fn uv_sphere(around: u32, rings: u32, material: u32) -> Mesh {
        let (around, rings) = (around.max(3), rings.max(2));
        let mut mesh = Mesh::default();
        let mut push = |p: Vec3| {
            mesh.positions.push(p);
            mesh.normals.push(p);
        };
        push(Vec3::Y);
        for r in 1..rings {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..around {
                let phi = std::f32::consts::TAU * s as f32 / around as f32;
                push(Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin()));
            }
        }
        push(Vec3::NEG_Y);
        let bottom = mesh.positions.len() as u32 - 1;
        let ring = |r: u32, s: u32| 1 + (r - 1) * around + s % around;
        for s in 0..around {
            mesh.push_triangle([0, ring(1, s), ring(1, s + 1)], material);
            mesh.push_triangle([ring(rings - 1, s), bottom, ring(rings - 1, s + 1)], material);
        }
        for r in 1..rings - 1 {
            for s in 0..around {
                let (a, b, c, d) = (ring(r, s), ring(r + 1, s), ring(r, s + 1), ring(r + 1, s + 1));
                mesh.push_triangle([a, b, c], material);
                mesh.push_triangle([c, b, d], material);
            }
        }
        mesh
    }

    /// Side 2, centred at the origin, one flat-shaded quad per face, the faces in the
    /// order of [`Mesh::cube_faces`].
    pub fn cube(material: u32) -> Mesh {
        let mut mesh = Mesh::default();
        for (n, u, v) in Mesh::cube_faces() {
            mesh.push_quad([n - u - v, n + u - v, n + u + v, n - u + v], n, material);
        }
        mesh
    }

    /// The six faces of the cube [-1, 1]³: +X, −X, +Y, −Y, +Z, −Z, each as its outward
    /// normal `n` and two axes `u`, `v` in its plane with `u × v = n`, so that the corners
    /// `n − u − v`, `n + u − v`, `n + u + v`, `n − u + v` run counter-clockwise seen from
    /// outside.
    pub fn cube_faces() -> [(Vec3, Vec3, Vec3); 6] {
        [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z].map(|n| {
            let u = Vec3::from_array([n.y, n.z, n.x]); // a perpendicular axis
            (n, u, n.cross(u))
        })
    }

    /// A 2×2 square in the XZ plane at y = 0 with normal +Y.
    pub fn plane(material: u32) -> Mesh {
        let mut mesh = Mesh::default();
        let corners = [
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(-1.0, 0.0, -1.0),
        ];
        mesh.push_quad(corners, Vec3::Y, material);
        mesh
    }

    /// Makes room for exactly `vertices` more positions and normals and `triangles` more
    /// triangles (as `Vec::reserve_exact`: for a mesh built in steps, reserve the total
    /// once, up front).
    pub fn reserve_exact(&mut self, vertices: usize, triangles: usize) {
        self.positions.reserve_exact(vertices);
        self.normals.reserve_exact(vertices);
        self.indices.reserve_exact(triangles);
        self.tri_material.reserve_exact(triangles);
    }

    /// Checks that every per-vertex array has one entry per position (or none, for the
    /// optional ones) and that every index names a position; the message says which.
    pub fn check(&self) -> Result<(), String> {
        let n = self.positions.len();
        if self.normals.len() != n {
            return Err(format!("{} normals for {n} positions", self.normals.len()));
        }
        for (name, len) in [("texture coordinates", self.uvs.len()), ("vertex colours", self.colors.len())] {
            if len != 0 && len != n {
                return Err(format!("{len} {name} for {n} positions; give one per position, or none"));
            }
        }
        if self.tri_material.len() != self.indices.len() {
            return Err(format!("{} material indices for {} triangles", self.tri_material.len(), self.indices.len()));
        }
        if let Some((t, i)) = (self.indices.iter().enumerate())
            .find_map(|(t, tri)| tri.iter().find(|&&i| i as usize >= n).map(|&i| (t, i)))
        {
            return Err(format!("triangle {t} refers to vertex {i}, but there are only {n}"));
        }
        Ok(())
    }

    fn push_triangle(&mut self, t: [u32; 3], material: u32) {
        self.indices.push(t);
        self.tri_material.push(material);
    }

    /// Appends a triangle with vertices of its own, all with `normal`.
    pub fn push_flat_triangle(&mut self, corners: [Vec3; 3], normal: Vec3, material: u32) {
        let base = self.positions.len() as u32;
        self.positions.extend(corners);
        self.normals.extend([normal; 3]);
        self.push_triangle([base, base + 1, base + 2], material);
    }

    /// Appends a quad with vertices of its own, all with `normal`, as two triangles
    /// (corners 0, 1, 2 and 0, 2, 3). Corners in counter-clockwise order seen from the
    /// side `normal` points to.
    pub fn push_quad(&mut self, corners: [Vec3; 4], normal: Vec3, material: u32) {
        let base = self.positions.len() as u32;
        self.positions.extend(corners);
        self.normals.extend([normal; 4]);
        self.push_triangle([base, base + 1, base + 2], material);
        self.push_triangle([base, base + 2, base + 3], material);
    }

    /// Smooth vertex normals, each the area-weighted average of the faces around it
    /// (the unnormalized cross product of a face is twice its area times its normal).
    pub fn area_weighted_normals(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Vec3> {
        let mut normals = vec![Vec3::ZERO; positions.len()];
        for t in indices {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let weighted = (b - a).cross(c - a);
            for &i in t {
                normals[i as usize] += weighted;
            }
        }
        normals.iter().map(|n| n.normalize_or_zero()).collect()
    }

    /// The same surface with flat face normals: every triangle gets its own three vertices
    /// (with their texture coordinates and colours).
    pub fn flat_shaded(&self) -> Mesh {
        let mut flat = Mesh::default();
        for (t, &material) in self.indices.iter().zip(&self.tri_material) {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            flat.push_flat_triangle([a, b, c], (b - a).cross(c - a).normalize_or_zero(), material);
            if !self.uvs.is_empty() {
                flat.uvs.extend(t.map(|i| self.uvs[i as usize]));
            }
            if !self.colors.is_empty() {
                flat.colors.extend(t.map(|i| self.colors[i as usize]));
            }
        }
        flat
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_weighting_favours_the_larger_face() {
        // Two faces meet at vertex 0: a big one in XY (normal +Z), a small one in XZ wound to face -Y.
        let positions = vec![Vec3::ZERO, Vec3::new(4.0, 0.0, 0.0), Vec3::new(0.0, 4.0, 0.0), Vec3::new(0.0, 0.0, -1.0)];
        let indices = vec![[0, 1, 2], [0, 3, 1]];
        let n = Mesh::area_weighted_normals(&positions, &indices)[0];
        // Face areas 8 and 2: normal ∝ 8·(+Z) + 2·(-Y).
        let expected = Vec3::new(0.0, -2.0, 8.0).normalize();
        assert!((n - expected).length() < 1e-6, "{n} vs {expected}");
    }

    #[test]
    fn shapes_have_unit_normals_and_valid_indices() {
        for mesh in [Mesh::sphere(16, 0), Mesh::cube(0), Mesh::plane(0)] {
            assert_eq!(mesh.positions.len(), mesh.normals.len());
            assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
            assert!(mesh.indices.iter().flatten().all(|&i| (i as usize) < mesh.positions.len()));
            assert_eq!(mesh.indices.len(), mesh.tri_material.len());
        }
        assert_eq!(Mesh::cube(0).indices.len(), 12);
    }

    #[test]
    fn sphere_is_the_uv_sphere_with_half_as_many_rings() {
        for segments in [3, 4, 5, 16, 64] {
            assert_eq!(Mesh::sphere(segments, 1), Mesh::uv_sphere(segments, segments / 2, 1));
        }
        for (around, rings) in [(3, 2), (9, 5), (16, 8), (70, 36)] {
            let mesh = Mesh::uv_sphere(around, rings, 0);
            assert_eq!(mesh.positions.len() as u32, 2 + (rings - 1) * around);
            assert_eq!(mesh.indices.len() as u32, 2 * around * (rings - 1));
        }
    }

    #[test]
    fn shape_winding_agrees_with_normals() {
        for mesh in [Mesh::sphere(12, 0), Mesh::cube(0), Mesh::plane(0)] {
            for t in &mesh.indices {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                let face = (b - a).cross(c - a);
                let n = mesh.normals[t[0] as usize] + mesh.normals[t[1] as usize] + mesh.normals[t[2] as usize];
                assert!(face.dot(n) > 0.0, "triangle {t:?} is wound against its normals");
            }
        }
    }
}
