//! Limits that come from the arithmetic, checked before any rendering (README, "Limits
//! and errors"). A scene beyond one would render wrong in f32 on the GPU (and differ from
//! the f64 cpu backend), so it is refused, naming the limit.

use glam::{Mat4, Vec3};

use super::{Camera, Mesh, Scene};

/// Largest `far / near`. Depth is stored as f32 from 0 at `near` to 1 at `far`: a point
/// at distance z gets about `1 − near / z`, which f32 (24-bit mantissa) can tell from 1
/// only while `z < 2²⁴ · near`. 2²⁰ keeps 16 depth steps at the far plane.
pub const MAX_DEPTH_RATIO: f32 = (1u32 << 20) as f32;

/// Largest magnitude of any world-space coordinate (vertices after their model transform,
/// light positions, the camera's eye and target): 2³⁰. Shading rebuilds the visible
/// point from products of up to four coordinate differences (a cross product dotted with
/// another), each at most 2³¹, so at most 2¹²⁴ < f32's 2¹²⁸.
pub const MAX_COORDINATE: f32 = (1u32 << 30) as f32;

/// The smallest a pixel's pitch on the near plane may be, relative to the eye's
/// coordinates: 2⁻²⁰. Pixel rays are built in f32 from points on the near plane, whose
/// coordinates round to 2⁻²⁴ of the eye's; 2⁻²⁰ keeps that within 1/16 of a pixel.
pub const MIN_PIXEL_PITCH: f32 = 1.0 / (1u32 << 20) as f32;

/// Largest distance along the viewing direction, in front of the eye or behind it, at
/// which an object may reach, in units of `near`: 2²⁴. A triangle that crosses the near
/// plane is cut there in f32 from its corners' clip coordinates, whose rounding grows
/// with the farthest corner: up to 2²⁴ · near the cut lands where it should (a ground
/// plane of scale 1.2 · 10⁶ under `near = 0.1`, 2²³·⁹; the 20 000-unit plane of the
/// guard-band test under `near = 0.001`, 2²³·⁶), beyond it the triangle drifts or
/// vanishes (scale 3 · 10⁶ under `near = 0.1`, 2²⁵·², drew no plane). Checked,
/// conservatively, on the corners of each object's world-space bounding box.
pub const MAX_REACH: f32 = (1u32 << 24) as f32;

/// The corners of the world-space box that bounds `mesh` under `model` (none for a mesh
/// without vertices).
pub fn world_corners(mesh: &Mesh, model: &Mat4) -> Option<[Vec3; 8]> {
    let first = mesh.positions.first()?;
    let (lo, hi) = mesh.positions.iter().fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    Some(std::array::from_fn(|k| {
        let corner = Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        model.transform_point3(corner)
    }))
}

/// Every object, given by its [`world_corners`], within [`MAX_REACH`] · `near` of the
/// eye along `camera`'s viewing direction.
pub fn check_reach(objects: &[Option<[Vec3; 8]>], camera: &Camera) -> Result<(), String> {
    let forward = (camera.target - camera.eye).normalize_or_zero();
    let limit = MAX_REACH * camera.near;
    for (i, corners) in objects.iter().enumerate() {
        let Some(corners) = corners else { continue };
        let reach = corners.iter().map(|c| (*c - camera.eye).dot(forward).abs()).fold(0.0f32, f32::max);
        if reach > limit {
            return Err(format!(
                "object {i} reaches {reach:.3e} along the view from the eye, more than 2^24 · near ({limit:.3e}, \
                 near {}): f32 cannot cut its triangles at the near plane; raise near to at least {:.3e}, or make \
                 the object smaller",
                camera.near,
                reach / MAX_REACH
            ));
        }
    }
    Ok(())
}

/// The [`world_corners`] of every object of `scene`, for [`check_reach`].
pub fn object_corners(scene: &Scene) -> Vec<Option<[Vec3; 8]>> {
    scene.objects.iter().map(|o| world_corners(&o.mesh, &o.model)).collect()
}

/// `far / near` within [`MAX_DEPTH_RATIO`], for a perspective camera (an orthographic
/// one's depth is linear, as fine at far as at near).
pub fn check_depth_range(camera: &Camera) -> Result<(), String> {
    let ratio = camera.far / camera.near;
    if ratio > MAX_DEPTH_RATIO && !camera.is_orthographic() {
        return Err(format!(
            "far / near is {ratio:.3e} (near {}, far {}); f32 depth resolves at most {} (2^20): raise near or lower far",
            camera.near, camera.far, MAX_DEPTH_RATIO
        ));
    }
    Ok(())
}

/// The camera's pixel rays are resolvable in f32 at `height` pixels (see [`MIN_PIXEL_PITCH`]).
pub fn check_pixel_pitch(camera: &Camera, height: u32) -> Result<(), String> {
    let pitch = camera.window_height(camera.near) / height as f32;
    let scale = camera.eye.abs().max_element().max(camera.near);
    if pitch.is_nan() || pitch < MIN_PIXEL_PITCH * scale {
        use super::Projection;
        let (how, fix) = match camera.projection {
            Projection::Perspective => (
                format!("2 · near · tan(fov_y / 2) / height, with near {}, fov_y {}°", camera.near, camera.fov_y_deg),
                "widen fov_y, raise near",
            ),
            Projection::Orthographic { height: h } => {
                (format!("the orthographic height {h} / the image's height"), "widen the view")
            }
            Projection::Intrinsics(k) => (format!("near / fy, with near {} and fy {}", camera.near, k.fy), "lower fy"),
            Projection::OrthographicIntrinsics(k) => (format!("1 / fy, with fy {}", k.fy), "lower fy"),
        };
        return Err(format!(
            "a pixel spans {pitch:.3e} on the near plane ({how}, height {height}), under 2^-20 of the eye's \
             coordinates ({scale:.3e}): f32 cannot aim the pixel rays; {fix}, or move the scene nearer the origin"
        ));
    }
    Ok(())
}

/// A world-space point within [`MAX_COORDINATE`].
pub fn check_point(what: &str, p: Vec3) -> Result<(), String> {
    if !p.is_finite() || p.abs().max_element() > MAX_COORDINATE {
        return Err(format!(
            "{what} {p} is beyond the largest world coordinate, ±{MAX_COORDINATE} (2^30): shading's f32 products \
             would overflow; scale the scene down"
        ));
    }
    Ok(())
}

/// Every vertex of `mesh` under `model` within [`MAX_COORDINATE`] (checked on the corners
/// of its object-space bounding box, which bound the transformed vertices).
pub fn check_object(mesh: &Mesh, model: &Mat4) -> Result<(), String> {
    for corner in world_corners(mesh, model).into_iter().flatten() {
        check_point("its world-space extent, at", corner)?;
    }
    Ok(())
}

/// Every limit above that a scene's content can break: objects, lights, the camera.
pub fn check_scene(scene: &Scene) -> Result<(), String> {
    for (i, o) in scene.objects.iter().enumerate() {
        check_object(&o.mesh, &o.model).map_err(|e| format!("object {i}: {e}"))?;
    }
    for (i, l) in scene.lights.iter().enumerate() {
        if let Some(p) = l.position() {
            check_point(&format!("light {i}: its position"), p)?;
        }
    }
    Ok(())
}
