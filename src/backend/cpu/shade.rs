//! Per-pixel Phong shading in f64, straight from the lighting spec.

use glam::{DMat4, DVec3, DVec4, Mat4};
use rayon::prelude::*;

use super::raster::Visible;
use super::shadow::Shadows;
use super::surface;
use super::texture::Surfaces;
use super::Transformed;
use crate::gpu::constants::{NO_TRIANGLE, VIEW_ORTHOGRAPHIC};
use crate::gpu::frame::{pack_normal, quantize_channel, unpack_normal, FrameOutputs};
use crate::gpu::pack::FlatScene;
use crate::gpu::planes::{self, PlaneId, PLANES};
use crate::gpu::structs::ViewConstants;
use crate::scene::{LightKind, Reflection, Scene};

/// What the shading pass makes: the 8-bit color, and the outputs asked for (else empty):
/// the surface, and the planes (one per row of `PLANES`).
#[derive(Default)]
pub struct Shaded {
    pub rgb: Vec<u8>,
    pub eye_depth: Vec<f32>,
    pub normals: Vec<f32>,
    pub planes: Vec<Vec<f32>>,
}

/// What a pixel sees: the visible point, the normal it was lit with, its albedo (`k_d`
/// with its map and the vertex colour).
struct Seen {
    point: DVec3,
    normal: DVec3,
    albedo: DVec3,
    uv: glam::DVec2,
}

/// The value of the plane `id` at a pixel whose linear color is `color` and which sees
/// `seen` (none: the background); its first `channels` components count. Each plane of
/// `gpu/planes.rs` has its arm, as in the shading pass (`store_<name>`).
fn plane_value(id: PlaneId, color: DVec3, seen: Option<&Seen>) -> [f64; 4] {
    let rgb = |c: DVec3| [c.x, c.y, c.z, 0.0];
    match id {
        planes::HDR => rgb(color),
        planes::ALBEDO => rgb(seen.map_or(DVec3::ZERO, |s| s.albedo)),
        planes::UV => seen.map_or([0.0; 4], |s| [s.uv.x, s.uv.y, 0.0, 0.0]),
        other => unreachable!("plane `{}` has no value in the cpu backend", other.plane().name),
    }
}

#[allow(clippy::too_many_arguments)]
pub fn shade(
    scene: &Scene,
    view: &ViewConstants,
    flat: &FlatScene,
    surfaces: &Surfaces,
    vertices: &[Transformed],
    vis: &[Visible],
    outputs: FrameOutputs,
    shadows: Option<&Shadows>,
) -> Shaded {
    let [width, height] = view.extent;
    let view_proj = Mat4::from_cols_array_2d(&view.view_proj).as_dmat4();
    let inv_view_proj = view_proj.inverse();
    let eye = Viewer::of(view);
    let background = scene.background.as_dvec3();
    let rows: Vec<Shaded> = vis
        .par_chunks(width as usize)
        .enumerate()
        .map(|(y, row)| {
            let mut out = Shaded { rgb: Vec::with_capacity(3 * row.len()), ..Shaded::default() };
            out.planes.resize_with(PLANES.len(), Vec::new);
            for (x, v) in row.iter().enumerate() {
                let (color, seen) = if v.triangle == NO_TRIANGLE {
                    (background, None)
                } else {
                    let (x, y, t) = (x as u32, y as u32, v.triangle as usize);
                    let at = Pixel { x, y, width, height };
                    let lit = shade_pixel(scene, flat, surfaces, vertices, shadows, &inv_view_proj, eye, t, at);
                    (lit.color, Some(Seen { point: lit.point, normal: lit.normal, albedo: lit.albedo, uv: lit.uv }))
                };
                out.rgb.extend(color.to_array().map(|c| quantize_channel(c, outputs.srgb)));
                if outputs.surface {
                    let (depth, normal) = match &seen {
                        // Eye depth: the distance along the viewing direction (clip w
                        // in perspective; from the eye's plane orthographically).
                        // Through the GPU backends' encoding, to the same precision.
                        Some(s) => {
                            (eye.depth(&view_proj, s.point) as f32, unpack_normal(pack_normal(s.normal.to_array())))
                        }
                        None => (0.0, [0.0; 3]),
                    };
                    out.eye_depth.push(depth);
                    out.normals.extend(normal);
                }
                for id in outputs.planes.iter() {
                    let value = plane_value(id, color, seen.as_ref());
                    // NaN is stored as 0, in every plane, as the shading pass does.
                    let stored =
                        value[..id.plane().channels as usize].iter().map(|&c| if c.is_nan() { 0.0 } else { c as f32 });
                    out.planes[id.index()].extend(stored);
                }
            }
            out
        })
        .collect();
    let mut all = Shaded { rgb: Vec::with_capacity(vis.len() * 3), ..Shaded::default() };
    all.planes.resize_with(PLANES.len(), Vec::new);
    for row in rows {
        all.rgb.extend_from_slice(&row.rgb);
        all.eye_depth.extend_from_slice(&row.eye_depth);
        all.normals.extend_from_slice(&row.normals);
        for (plane, part) in all.planes.iter_mut().zip(&row.planes) {
            plane.extend_from_slice(part);
        }
    }
    all
}

/// A pixel of an image of `width` × `height`.
struct Pixel {
    x: u32,
    y: u32,
    width: u32,
    height: u32,
}

/// A lit pixel: its linear colour, the visible point, its shading normal, its albedo and
/// texture coordinates.
struct Lit {
    color: DVec3,
    point: DVec3,
    normal: DVec3,
    albedo: DVec3,
    uv: glam::DVec2,
}

/// Where the view looks from: the eye, the unit view direction, and whether its rays are
/// parallel (an orthographic camera's).
#[derive(Clone, Copy)]
struct Viewer {
    position: DVec3,
    forward: DVec3,
    orthographic: bool,
}

impl Viewer {
    fn of(view: &ViewConstants) -> Viewer {
        Viewer {
            position: glam::Vec3::from_slice(&view.eye[..3]).as_dvec3(),
            forward: glam::Vec3::from_slice(&view.ray_forward[..3]).as_dvec3(),
            orthographic: view.flags & VIEW_ORTHOGRAPHIC != 0,
        }
    }

    /// The unit direction from `p` toward the viewer (zero at the eye).
    fn toward(&self, p: DVec3) -> DVec3 {
        match self.orthographic {
            true => -self.forward,
            false => (self.position - p).normalize_or_zero(),
        }
    }

    /// The eye depth of `p`, as the compute backend stores it.
    fn depth(&self, view_proj: &DMat4, p: DVec3) -> f64 {
        match self.orthographic {
            true => (p - self.position).dot(self.forward),
            false => (*view_proj * p.extend(1.0)).w,
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn shade_pixel(
    scene: &Scene,
    flat: &FlatScene,
    surfaces: &Surfaces,
    vertices: &[Transformed],
    shadows: Option<&Shadows>,
    inv_view_proj: &DMat4,
    eye: Viewer,
    t: usize,
    Pixel { x, y, width, height }: Pixel,
) -> Lit {
    let corners = [0, 1, 2].map(|k| flat.indices[3 * t + k] as usize);
    let [a, b, c] = corners.map(|i| vertices[i]);
    // The camera ray through the centre of pixel (x, y), continued past the image's edge:
    // its origin and direction, from the eye through the pixel's near-plane point, or
    // orthographically from that point along the view.
    let ray = |x: u32, y: u32| {
        let ndc_x = (x as f64 + 0.5) / width as f64 * 2.0 - 1.0;
        let ndc_y = 1.0 - (y as f64 + 0.5) / height as f64 * 2.0;
        let near = *inv_view_proj * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
        let near = near.truncate() / near.w;
        match eye.orthographic {
            true => (near, eye.forward),
            false => (eye.position, near - eye.position),
        }
    };
    // The pixel's camera ray meets the triangle (surface.rs: its plane, or for a
    // degenerate triangle its longest edge), and the corners' weights there.
    let [pa, pb, pc] = [a.world, b.world, c.world].map(|v| v.as_dvec3());
    let tri_n = (pb - pa).cross(pc - pa);
    let degen = surface::degenerate(pa, pb, pc, tri_n);
    let (origin, dir) = ray(x, y);
    let (p, bary) = surface::surface_point(pa, pb, pc, tri_n, origin, dir, degen);
    let v = eye.toward(p);
    let interpolated = bary.x * a.normal.as_dvec3() + bary.y * b.normal.as_dvec3() + bary.z * c.normal.as_dvec3();
    let normal = surface::shading_normal(interpolated, tri_n, degen, v);
    let m = scene.materials[flat.tri_material[t] as usize];
    // The footprint: where the rays through the next pixel along x and y meet the plane.
    let next = |x: u32, y: u32| match degen {
        true => bary,
        false => {
            let (origin, dir) = ray(x, y);
            surface::surface_point(pa, pb, pc, tri_n, origin, dir, false).1
        }
    };
    let f = surfaces.factors(&m, corners, bary, next(x + 1, y), next(x, y + 1));
    let (ka, kd, ks, alpha) = (f.ambient, f.diffuse, f.specular, m.shininess as f64);

    let mut total = DVec3::ZERO;
    for (index, light) in scene.lights.iter().enumerate() {
        let (ia, id, is) = (light.ambient.as_dvec3(), light.diffuse.as_dvec3(), light.specular.as_dvec3());
        let (i, scale) = match light.kind {
            LightKind::Ambient => {
                total += ka * ia;
                continue;
            }
            LightKind::Directional { direction } => (-direction.as_dvec3(), 1.0),
            LightKind::Point { position } => {
                let to = position.as_dvec3() - p;
                if beyond(light.range, to) {
                    continue;
                }
                (to.normalize(), 1.0 / to.length_squared())
            }
            LightKind::Spot { position, direction, cutoff_deg, exponent, inner_cutoff_deg } => {
                let to = position.as_dvec3() - p;
                if beyond(light.range, to) {
                    continue;
                }
                let cos_theta = direction.as_dvec3().dot(-to.normalize());
                let cos_cutoff = if cutoff_deg >= 180.0 { -2.0 } else { (cutoff_deg as f64).to_radians().cos() };
                let factor = if cos_theta < cos_cutoff {
                    0.0
                } else if exponent == 0.0 {
                    1.0
                } else {
                    cos_theta.max(0.0).powf(exponent as f64)
                };
                // The smooth cone, between the inner angle and the cutoff.
                let cone = match inner_cutoff_deg.map(|d| (d as f64).to_radians().cos()) {
                    Some(cos_inner) if cos_inner > cos_cutoff => {
                        ((cos_theta - cos_cutoff) / (cos_inner - cos_cutoff)).clamp(0.0, 1.0).powi(2)
                    }
                    _ => 1.0,
                };
                let factor = factor * cone;
                (to.normalize(), factor / to.length_squared())
            }
        };
        let i_dot_n = i.dot(normal);
        total += ka * ia * scale;
        // A light that casts shadows gives its diffuse and specular parts only where it
        // reaches the point (docs/lighting-model.md, "Shadows").
        let scale = match shadows {
            Some(o) if i_dot_n > 0.0 && scale > 0.0 => scale * o.visibility(index, light, p, normal, i),
            _ => scale,
        };
        total += kd * id * (scale * i_dot_n.max(0.0));
        if i_dot_n > 0.0 {
            let cosine = match scene.reflection {
                Reflection::Phong => (2.0 * i_dot_n * normal - i).dot(v),
                Reflection::BlinnPhong => normal.dot((i + v).normalize_or_zero()),
            };
            let f = if alpha == 0.0 { 1.0 } else { cosine.max(0.0).powf(alpha) };
            total += ks * is * (scale * f);
        }
    }
    Lit { color: total + f.emission, point: p, normal, albedo: kd, uv: f.uv }
}

/// Whether a point `to` away from a light lies beyond the light's range: then the light
/// gives nothing there (docs/lighting-model.md).
fn beyond(range: Option<f32>, to: DVec3) -> bool {
    range.is_some_and(|r| to.length_squared() > r as f64 * r as f64)
}
