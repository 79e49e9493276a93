//! Per-pixel Phong shading in f64, straight from the lighting spec.

use glam::{DMat4, DVec3, DVec4, Mat4};
use rayon::prelude::*;

use super::raster::Visible;
use super::surface;
use super::Transformed;
use crate::layout::ViewConstants;
use crate::scene::{FlatScene, LightKind, Scene};
use crate::shader_constants::NO_TRIANGLE;

pub fn shade(
    scene: &Scene,
    view: &ViewConstants,
    flat: &FlatScene,
    vertices: &[Transformed],
    vis: &[Visible],
) -> Vec<u8> {
    let [width, height] = view.extent;
    let inv_view_proj = Mat4::from_cols_array_2d(&view.view_proj).as_dmat4().inverse();
    let eye = glam::Vec3::from_slice(&view.eye[..3]).as_dvec3();
    let background = scene.background.as_dvec3();
    vis.par_iter()
        .enumerate()
        .flat_map_iter(|(i, v)| {
            let (x, y) = (i as u32 % width, i as u32 / width);
            let color = if v.triangle == NO_TRIANGLE {
                background
            } else {
                shade_pixel(scene, flat, vertices, &inv_view_proj, eye, v.triangle as usize, x, y, width, height)
            };
            quantize(color)
        })
        .collect()
}

pub fn quantize(c: DVec3) -> [u8; 3] {
    c.to_array().map(|v| (v.clamp(0.0, 1.0) * 255.0).round_ties_even() as u8)
}

#[allow(clippy::too_many_arguments)]
fn shade_pixel(
    scene: &Scene,
    flat: &FlatScene,
    vertices: &[Transformed],
    inv_view_proj: &DMat4,
    eye: DVec3,
    t: usize,
    x: u32,
    y: u32,
    width: u32,
    height: u32,
) -> DVec3 {
    let [a, b, c] = [0, 1, 2].map(|k| vertices[flat.indices[3 * t + k] as usize]);
    // The pixel's camera ray meets the triangle (surface.rs: its plane, or for a
    // degenerate triangle its longest edge), and the corners' weights there.
    let ndc_x = (x as f64 + 0.5) / width as f64 * 2.0 - 1.0;
    let ndc_y = 1.0 - (y as f64 + 0.5) / height as f64 * 2.0;
    let near = *inv_view_proj * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
    let dir = near.truncate() / near.w - eye;
    let [pa, pb, pc] = [a.world, b.world, c.world].map(|v| v.as_dvec3());
    let tri_n = (pb - pa).cross(pc - pa);
    let degen = surface::degenerate(pa, pb, pc, tri_n);
    let (p, bary) = surface::surface_point(pa, pb, pc, tri_n, eye, dir, degen);
    let v = (eye - p).normalize_or_zero();
    let interpolated = bary.x * a.normal.as_dvec3() + bary.y * b.normal.as_dvec3() + bary.z * c.normal.as_dvec3();
    let normal = surface::shading_normal(interpolated, tri_n, degen, v);
    let m = scene.materials[flat.tri_material[t] as usize];
    let (ka, kd, ks, alpha) = (m.ambient.as_dvec3(), m.diffuse.as_dvec3(), m.specular.as_dvec3(), m.shininess as f64);

    let mut total = DVec3::ZERO;
    for light in &scene.lights {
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
            LightKind::Spot { position, direction, cutoff_deg, exponent } => {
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
                (to.normalize(), factor / to.length_squared())
            }
        };
        let i_dot_n = i.dot(normal);
        total += ka * ia * scale + kd * id * (scale * i_dot_n.max(0.0));
        if i_dot_n > 0.0 {
            let r = 2.0 * i_dot_n * normal - i;
            let f = if alpha == 0.0 { 1.0 } else { r.dot(v).max(0.0).powf(alpha) };
            total += ks * is * (scale * f);
        }
    }
    total
}

/// Whether a point `to` away from a light lies beyond the light's range: then the light
/// gives nothing there (docs/lighting-model.md).
fn beyond(range: Option<f32>, to: DVec3) -> bool {
    range.is_some_and(|r| to.length_squared() > r as f64 * r as f64)
}
