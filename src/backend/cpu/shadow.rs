//! Shadows on the CPU: a ray from the shaded point toward the light, through a bounding
//! volume hierarchy of the scene's world-space triangles (`obvhs`). The point is moved off
//! its surface by the same normal offset the compute backend's lookup uses (a bias in
//! shadow-map texels at the point, from the same map views: `src/gpu/shadow.rs`), so both
//! backends decide for the same point; the CPU then asks the geometry itself, with no map
//! resolution and no filter: a light reaches the point fully or not at all.

use glam::{DVec3, Vec3};
use glam_obvhs::Vec3A;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::bvh2::Bvh2;
use obvhs::ray::Ray;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

use super::texture::Surfaces;
use super::transform_point;
use crate::gpu::pack::FlatScene;
use crate::gpu::shadow::{ShadowPlan, ViewDepth};
use crate::gpu::structs::ShadowLayer;
use crate::scene::{Light, LightKind, Scene};

/// The share of the distance to a point or spot light, at the light's end, in which a
/// shadow ray finds no occluder: 10⁻⁴, far above f32's error in the hit distance, so
/// that the surface a light sits on does not shadow it.
pub const LIGHT_CLEARANCE: f64 = 1e-4;

/// The occluders of a scene whose lights cast shadows.
pub struct Occluders {
    bvh: Bvh2,
    triangles: Vec<Triangle>,
}

/// What a frame's shadow rays need: the occluders, and the shadow maps fitted to the
/// frame's view, whose texels at a point set the offset its ray leaves from.
pub struct Shadows<'a> {
    pub occluders: &'a Occluders,
    /// The triangles' alpha cutouts (a cut-out point casts no shadow), and their corners.
    pub surfaces: &'a Surfaces,
    pub indices: &'a [u32],
    pub plan: &'a ShadowPlan,
    pub layers: &'a [ShadowLayer],
    /// The view's depth, which picks a light's detail map.
    pub depth: ViewDepth,
}

fn a(v: Vec3) -> Vec3A {
    Vec3A::from_array(v.to_array())
}

impl Occluders {
    /// `None` when no light of `scene` casts shadows.
    pub fn new(scene: &Scene, flat: &FlatScene) -> Option<Occluders> {
        if !scene.has_shadows() {
            return None;
        }
        let world: Vec<Vec3> = flat
            .vertices
            .iter()
            .map(|v| transform_point(&scene.objects[v.object as usize].model, Vec3::from(v.position)).truncate())
            .collect();
        let triangles: Vec<Triangle> = flat
            .indices
            .chunks_exact(3)
            .map(|t| Triangle { v0: a(world[t[0] as usize]), v1: a(world[t[1] as usize]), v2: a(world[t[2] as usize]) })
            .collect();
        let bvh = build_bvh2_from_tris(&triangles, BvhBuildParams::fast_build(), &mut Default::default());
        Some(Occluders { bvh, triangles })
    }
}

impl Shadows<'_> {
    /// Whether triangle `t`'s alpha cutout removes its point nearest `p` (a shadow ray's
    /// hit): corner weights from the areas of the sub-triangles around `p`.
    fn cut_out(&self, t: usize, p: DVec3) -> bool {
        let tri = &self.occluders.triangles[t];
        let [a, b, c] = [tri.v0, tri.v1, tri.v2].map(|v| DVec3::new(v.x as f64, v.y as f64, v.z as f64));
        let n = (b - a).cross(c - a);
        let w = DVec3::new(n.dot((b - p).cross(c - p)), n.dot((c - p).cross(a - p)), n.dot((a - p).cross(b - p)));
        let sum = w.x + w.y + w.z;
        let w = if sum != 0.0 { w / sum } else { DVec3::splat(1.0 / 3.0) };
        let corners = [0, 1, 2].map(|k| self.indices[3 * t + k] as usize);
        self.surfaces.cut_out(t, corners, w)
    }

    /// The share of light `index` (`light`) that reaches point `p` with unit normal `n`,
    /// for the unit direction `i` toward the light: 1 or 0 (1 for a light without shadows).
    ///
    /// The ray leaves the offset point `q` toward the light itself (for a point or spot
    /// light, the direction from `q`, not from `p`, or it would pass beside a light close
    /// to the surface), and ends just short of the light ([`LIGHT_CLEARANCE`] of the
    /// distance), so that a light on a surface (at a mesh's vertex, say) is not hidden by
    /// the triangles it sits on.
    pub fn visibility(&self, index: usize, light: &Light, p: DVec3, n: DVec3, i: DVec3) -> f64 {
        let Some(layer) = self.plan.layer_at(self.layers, index, p.as_vec3(), &self.depth) else { return 1.0 };
        let position = light.position().unwrap_or(Vec3::ZERO);
        let bias = (layer.depth_bias * crate::gpu::shadow::texel_size(layer, p.as_vec3())) as f64;
        let q = p + if n.dot(i) >= 0.0 { n } else { -n } * bias;
        let (direction, tmax) = match light.kind {
            LightKind::Directional { .. } => (i, f32::INFINITY),
            _ => {
                let to = position.as_dvec3() - q;
                let distance = to.length();
                if distance == 0.0 {
                    return 1.0;
                }
                (to / distance, (distance * (1.0 - LIGHT_CLEARANCE)) as f32)
            }
        };
        let ray = Ray::new(a(q.as_vec3()), a(direction.as_vec3()), 0.0, tmax);
        let Occluders { bvh, triangles } = self.occluders;
        let cutout = self.surfaces.has_cutout();
        let miss = bvh.ray_traverse_miss(ray, |ray, id| {
            let t = bvh.primitive_indices[id] as usize;
            let distance = triangles[t].intersect(ray);
            // A hit where the triangle is cut out is no hit: the ray goes on.
            match cutout && distance < f32::INFINITY && self.cut_out(t, q + direction * distance as f64) {
                true => f32::INFINITY,
                false => distance,
            }
        });
        if miss {
            1.0
        } else {
            0.0
        }
    }
}
