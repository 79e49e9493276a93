//! `KHR_lights_punctual` lights and cameras (perspective and orthographic), both placed by their nodes: a
//! node's light shines, and its camera looks, along the node's −Z, in world space.

use std::collections::HashSet;

use ::gltf::json::camera::Type;
use ::gltf::json::validation::Checked;
use ::gltf::khr_lights_punctual::Kind;
use glam::Vec3;

use super::geometry::Placed;
use super::Ctx;
use crate::error::SceneError;
use crate::scene::limits::{self, MAX_DEPTH_RATIO};
use crate::scene::model::Part;
use crate::scene::{Camera, Light, LightKind, NamedCamera, Projection};

/// How far beyond the model's farthest corner an infinite camera's far plane lies.
const FAR_MARGIN: f32 = 1.05;

/// Every placed node's light, in scene order: colour × intensity is the diffuse and
/// specular intensity (no ambient); a spot's cone is its outer angle, and its inner
/// angle the smooth cone's; `range` is kept for point and spot lights.
pub fn lights(ctx: &Ctx, placed: &[Placed]) -> Result<Vec<Light>, SceneError> {
    let mut lights = Vec::new();
    for p in placed {
        let Some(light) = p.node.light() else { continue };
        let at = format!("KHR_lights_punctual.lights[{}] (on nodes[{}])", light.index(), p.node.index());
        let bad = |what: String| ctx.err(format!("{at}: {what}"));
        let (color, intensity) = (light.color(), light.intensity());
        if !(color.iter().all(|c| *c >= 0.0 && c.is_finite()) && intensity >= 0.0 && intensity.is_finite()) {
            return Err(bad(format!("color {color:?} and intensity {intensity}; allowed: finite numbers >= 0")));
        }
        let range = light.range();
        if range.is_some_and(|r| !(r > 0.0 && r.is_finite())) {
            return Err(bad(format!("range {}; allowed: a finite number > 0", range.unwrap_or_default())));
        }
        let position = p.world.transform_point3(Vec3::ZERO);
        limits::check_point("its position", position).map_err(bad)?;
        let direction = p.world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let aimed = || {
            if direction == Vec3::ZERO || !direction.is_finite() {
                Err(bad("its node's transform collapses the light's direction (−Z) to zero".into()))
            } else {
                Ok(direction)
            }
        };
        let (kind, range) = match light.kind() {
            Kind::Point => (LightKind::Point { position }, range),
            Kind::Directional => (LightKind::Directional { direction: aimed()? }, None),
            Kind::Spot { inner_cone_angle: inner, outer_cone_angle: outer } => {
                let quarter = std::f32::consts::FRAC_PI_2;
                if !(outer > 0.0 && outer <= quarter && inner >= 0.0 && inner <= outer) {
                    return Err(bad(format!(
                        "spot.innerConeAngle {inner} and spot.outerConeAngle {outer}; allowed: 0 <= inner <= outer, \
                         0 < outer <= π/2 (radians)"
                    )));
                }
                let kind = LightKind::Spot {
                    position,
                    direction: aimed()?,
                    cutoff_deg: outer.to_degrees(),
                    exponent: 0.0,
                    inner_cutoff_deg: Some(inner.to_degrees()),
                };
                (kind, range)
            }
        };
        let intensity = Vec3::from_array(color) * intensity;
        lights.push(Light { kind, ambient: Vec3::ZERO, diffuse: intensity, specular: intensity, range, shadows: None });
    }
    Ok(lights)
}

/// Every placed node's camera, perspective or orthographic, in scene order, named
/// uniquely (the camera's name, else the node's, else `camera{i}` with the camera's index).
/// An infinite perspective camera (no `zfar`) reaches just past the model's farthest
/// corner; its `znear` is raised where `far / near` would pass [`MAX_DEPTH_RATIO`]
/// (warned). An orthographic camera's window is `2 · ymag` tall (its width follows the
/// image's aspect, as a perspective camera's does; `xmag` is checked, not used); a `znear` of 0 becomes `zfar · 2^-20`, since tilelight's near plane lies ahead of the
/// eye.
pub fn cameras(
    ctx: &mut Ctx,
    document: &::gltf::Document,
    placed: &[Placed],
    parts: &[Part],
) -> Result<Vec<NamedCamera>, SceneError> {
    let corners = bounding_corners(parts);
    let mut names = HashSet::new();
    let mut cameras = Vec::new();
    for p in placed {
        let Some(camera) = p.node.camera() else { continue };
        let at = format!("cameras[{}] (on nodes[{}])", camera.index(), p.node.index());
        let bad = |what: String| ctx.err(format!("{at}: {what}"));
        let eye = p.world.transform_point3(Vec3::ZERO);
        limits::check_point("its eye", eye).map_err(bad)?;
        let forward = p.world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let up = p.world.transform_vector3(Vec3::Y).normalize_or_zero();
        if forward == Vec3::ZERO || up == Vec3::ZERO || forward.cross(up).length_squared() < 1e-12 {
            return Err(bad(
                "its node's transform collapses the view direction (−Z) or up (+Y), or makes them parallel".into(),
            ));
        }
        // From the JSON: the crate's `projection()` unwraps the object `type` names, which
        // validation does not check is there.
        let json = &document.as_json().cameras[camera.index()];
        let view = match (json.type_, &json.perspective, &json.orthographic) {
            (Checked::Valid(Type::Perspective), Some(perspective), _) => {
                let (yfov, near, zfar) = (perspective.yfov, perspective.znear, perspective.zfar);
                if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                    return Err(bad(format!("perspective.yfov is {yfov}; allowed: 0 < yfov < π (radians)")));
                }
                if !(near > 0.0 && near.is_finite()) {
                    return Err(bad(format!("perspective.znear is {near}; allowed: a finite number > 0")));
                }
                if zfar.is_some_and(|f| !(f > near && f.is_finite())) {
                    return Err(bad(format!(
                        "perspective.zfar is {}; allowed: zfar > znear, finite",
                        zfar.unwrap_or_default()
                    )));
                }
                let far = zfar.unwrap_or_else(|| {
                    let reach = corners.iter().map(|c| c.distance(eye)).fold(0.0f32, f32::max);
                    (reach * FAR_MARGIN).max(near * 2.0)
                });
                let mut camera_near = near;
                if far / near > MAX_DEPTH_RATIO {
                    camera_near = far / MAX_DEPTH_RATIO;
                    ctx.warn(format!(
                        "{at}: far / near would be {:.3e} (near {near}, far {far}), beyond the 2^20 that f32 depth \
                         resolves; near raised to {camera_near}",
                        far / near
                    ));
                }
                Camera { fov_y_deg: yfov.to_degrees(), near: camera_near, far, ..Camera::default() }
            }
            (Checked::Valid(Type::Orthographic), _, Some(o)) => {
                let (xmag, ymag, near, far) = (o.xmag, o.ymag, o.znear, o.zfar);
                if !(ymag > 0.0 && ymag.is_finite() && xmag > 0.0 && xmag.is_finite()) {
                    return Err(bad(format!(
                        "orthographic.xmag {xmag} and ymag {ymag}; allowed: finite numbers > 0 (tilelight does not \
                         mirror the image)"
                    )));
                }
                if !(near >= 0.0 && far > near && far.is_finite()) {
                    return Err(bad(format!(
                        "orthographic.znear {near} and zfar {far}; allowed: 0 <= znear < zfar, finite"
                    )));
                }
                let near = if near > 0.0 { near } else { far / MAX_DEPTH_RATIO };
                let projection = Projection::Orthographic { height: 2.0 * ymag };
                Camera { near, far, projection, ..Camera::default() }
            }
            (Checked::Valid(Type::Perspective), None, _) => {
                return Err(bad("its type is \"perspective\" but it has no `perspective` object".into()))
            }
            _ => return Err(bad("its type is \"orthographic\" but it has no `orthographic` object".into())),
        };
        let view = Camera { eye, target: eye + forward, up, ..view };
        let preferred = camera.name().or(p.node.name()).map(file_name_safe).filter(|n| !n.is_empty());
        let name = unique(&mut names, preferred.unwrap_or_else(|| format!("camera{}", camera.index())));
        cameras.push(NamedCamera { name, camera: view });
    }
    Ok(cameras)
}

/// The 8 corners of the box around every part's positions (none without positions).
fn bounding_corners(parts: &[Part]) -> Vec<Vec3> {
    let mut points = parts.iter().flat_map(|p| p.mesh.positions.iter().copied());
    let Some(first) = points.next() else { return Vec::new() };
    let (lo, hi) = points.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
    (0..8)
        .map(|k| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect()
}

/// A name that can be one component of an output path (`{name}`): `/`, `\` and control
/// characters become `_`; `.` and `..` are refused (empty).
fn file_name_safe(name: &str) -> String {
    let safe: String = name.chars().map(|c| if c == '/' || c == '\\' || c.is_control() { '_' } else { c }).collect();
    if safe == "." || safe == ".." {
        String::new()
    } else {
        safe
    }
}

/// `name`, or `name-2`, `name-3`, … where it is taken.
fn unique(taken: &mut HashSet<String>, name: String) -> String {
    let mut candidate = name.clone();
    let mut k = 2;
    while taken.contains(&candidate) {
        candidate = format!("{name}-{k}");
        k += 1;
    }
    taken.insert(candidate.clone());
    candidate
}
