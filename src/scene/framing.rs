//! A scene made from a model file alone (`tilelight render model.glb`): the model at the
//! origin as one object per part, its own lights and cameras when it has them, else a
//! camera that frames it from a named direction and a default rig of lights.
//!
//! The rules, which the README repeats:
//! - The image is [`DEFAULT_SIZE`] pixels square unless the command line says otherwise.
//! - Without cameras in the file, the camera looks at the centre of the model's box from
//!   the direction asked for (`front` by default: from +Z, the model's +Y up, as glTF and
//!   most OBJ exporters orient a model), with a vertical field of view of
//!   [`FRAMING_FOV_DEG`], at the distance where the model's farthest vertex from the view
//!   axis fills [`FRAMING_FILL`] of the image's half width or half height, whichever binds.
//! - Without lights in the file, the default rig lights it relative to that camera: a key
//!   light from the upper left behind the camera, a fill light from the right, and ambient
//!   light ([`default_rig`]). With lights in the file, those lights and ambient
//!   [`FILE_LIGHTS_AMBIENT`], so that what they do not reach is not black.

use std::path::Path;

use glam::Vec3;

use super::model::{self, Options};
use super::{Camera, Light, LightKind, NamedCamera, Object, Scene};
use crate::error::SceneError;

/// The side of the image of a scene made from a model file.
pub const DEFAULT_SIZE: u32 = 1024;
/// The framing camera's vertical field of view, in degrees.
pub const FRAMING_FOV_DEG: f32 = 40.0;
/// How much of the image's half width or half height the framed model fills.
pub const FRAMING_FILL: f32 = 0.85;
/// The ambient light added to a model file's own lights.
pub const FILE_LIGHTS_AMBIENT: f32 = 0.1;

/// Where the framing camera looks from, in the model's axes (+Y up, front toward +Z).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Direction {
    /// From +Z, looking along −Z.
    #[default]
    Front,
    /// From −Z.
    Back,
    /// From −X.
    Left,
    /// From +X.
    Right,
    /// From +Y, looking down, with −Z up in the image.
    Top,
    /// From −Y, looking up, with +Z up in the image.
    Bottom,
    /// From the front, right and above, along (1, 1, 1).
    Iso,
}

impl Direction {
    pub const NAMES: [(&'static str, Direction); 7] = [
        ("front", Direction::Front),
        ("back", Direction::Back),
        ("left", Direction::Left),
        ("right", Direction::Right),
        ("top", Direction::Top),
        ("bottom", Direction::Bottom),
        ("iso", Direction::Iso),
    ];

    /// The unit direction from the model toward the eye, and the image's up.
    fn axes(self) -> (Vec3, Vec3) {
        match self {
            Direction::Front => (Vec3::Z, Vec3::Y),
            Direction::Back => (Vec3::NEG_Z, Vec3::Y),
            Direction::Left => (Vec3::NEG_X, Vec3::Y),
            Direction::Right => (Vec3::X, Vec3::Y),
            Direction::Top => (Vec3::Y, Vec3::NEG_Z),
            Direction::Bottom => (Vec3::NEG_Y, Vec3::Z),
            Direction::Iso => (Vec3::ONE.normalize(), Vec3::Y),
        }
    }
}

/// How a model file becomes a scene: the framing camera's direction, and the image size
/// (`DEFAULT_SIZE` on a side where `None`), which the framing fits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Framing {
    pub direction: Direction,
    pub width: Option<u32>,
    pub height: Option<u32>,
}

/// The scene of one model file, framed as `framing` says unless the file has cameras.
pub fn model_scene(path: &Path, framing: &Framing) -> Result<Scene, SceneError> {
    let (width, height) = (framing.width.unwrap_or(DEFAULT_SIZE), framing.height.unwrap_or(DEFAULT_SIZE));
    let mut scene = Scene { width, height, ..Scene::default() };
    let direction = framing.direction;
    let model = model::load(path, &mut scene, Options::default())?;
    for part in model.parts {
        let object = Object { mesh: part.mesh, model: glam::Mat4::IDENTITY, cull_back_faces: part.cull_back_faces };
        super::limits::check_object(&object.mesh, &object.model).map_err(|message| SceneError {
            file: path.to_path_buf(),
            line: None,
            message,
        })?;
        scene.objects.push(object);
    }
    let positions: Vec<Vec3> = scene.objects.iter().flat_map(|o| o.mesh.positions.iter().copied()).collect();
    let framed = frame(&positions, direction, scene.width as f32 / scene.height as f32);
    scene.views = match model.cameras.is_empty() {
        true => vec![NamedCamera { name: "camera".into(), camera: framed }],
        false => model.cameras,
    };
    scene.camera = scene.views[0].camera;
    scene.lights = match model.lights.is_empty() {
        true => default_rig(&framed),
        false => {
            let mut lights = vec![Light::ambient(FILE_LIGHTS_AMBIENT)];
            lights.extend(model.lights);
            lights
        }
    };
    scene.sources.retain(|s| s.path != path);
    scene.sources.insert(0, super::Source { path: path.to_path_buf(), role: "the model file".into() });
    Ok(scene)
}

/// A camera that frames `positions` from `direction` for an image of `aspect` (width ÷
/// height): it looks at the centre of their box, and stands where the vertex that needs
/// the widest view fills `FRAMING_FILL` of the half image. Near and far hug the model.
pub fn frame(positions: &[Vec3], direction: Direction, aspect: f32) -> Camera {
    let (lo, hi) = positions.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let (lo, hi) = if lo.cmple(hi).all() { (lo, hi) } else { (Vec3::splat(-1.0), Vec3::ONE) };
    let centre = (lo + hi) / 2.0;
    let radius = ((hi - lo).length() / 2.0).max(1e-6);
    let (back, up) = direction.axes();
    let right = up.cross(back).normalize();
    let up = back.cross(right);
    let tan_y = (FRAMING_FOV_DEG.to_radians() / 2.0).tan() * FRAMING_FILL;
    let tan_x = tan_y * aspect;
    // Each vertex at distance d: it fits where |x| ≤ tan_x · (d − z) and |y| ≤ tan_y · (d − z),
    // with z its height toward the eye; the camera stands at the largest d any vertex needs.
    let distance = positions
        .iter()
        .map(|&p| {
            let q = p - centre;
            let z = q.dot(back);
            z + (q.dot(right).abs() / tan_x).max(q.dot(up).abs() / tan_y)
        })
        .fold(radius * 1e-3, f32::max);
    let eye = centre + back * distance;
    // The model lies within `radius` of its centre: near and far leave it inside, with the
    // far plane at most 1e4 times the near one (limits.rs).
    let far = (distance + radius) * 1.01;
    let near = ((distance - radius) * 0.99).max(far * 1e-4);
    Camera { eye, target: centre, up, fov_y_deg: FRAMING_FOV_DEG, near, far, ..Camera::default() }
}

/// The default rig, relative to `camera`: ambient 0.15; a key light of diffuse 0.8 and
/// specular 0.5 travelling from the upper left behind the camera, along
/// `(1, −1, −1)/√3` in the camera's axes (x right, y up, z toward the eye); a fill light
/// of diffuse 0.3 from the right, along `(−1, −0.2, −0.5)` normalized. All directional,
/// without shadows.
pub fn default_rig(camera: &Camera) -> Vec<Light> {
    let back = (camera.eye - camera.target).normalize();
    let right = camera.up.cross(back).normalize();
    let up = back.cross(right);
    let world = |c: Vec3| (c.x * right + c.y * up + c.z * back).normalize();
    let directional = |direction: Vec3, diffuse: f32, specular: f32| Light {
        kind: LightKind::Directional { direction: world(direction) },
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(diffuse),
        specular: Vec3::splat(specular),
        range: None,
        shadows: None,
    };
    vec![
        Light::ambient(0.15),
        directional(Vec3::new(1.0, -1.0, -1.0), 0.8, 0.5),
        directional(Vec3::new(-1.0, -0.2, -0.5), 0.3, 0.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The projected half-extent of `positions` as fractions of the half image (x, y).
    fn coverage(positions: &[Vec3], camera: &Camera, aspect: f32) -> (f32, f32) {
        let back = (camera.eye - camera.target).normalize();
        let right = camera.up.cross(back).normalize();
        let up = back.cross(right);
        let tan = (camera.fov_y_deg.to_radians() / 2.0).tan();
        positions.iter().fold((0.0f32, 0.0f32), |(x, y), &p| {
            let d = p - camera.eye;
            let z = -d.dot(back);
            (x.max(d.dot(right).abs() / z / (tan * aspect)), y.max(d.dot(up).abs() / z / tan))
        })
    }

    #[test]
    fn a_framed_model_fills_the_chosen_share_of_the_image() {
        // A long box: its width binds from the front, its depth from the side.
        let positions: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { -3.0 } else { 3.0 },
                    if i & 2 == 0 { -0.5 } else { 0.5 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                )
            })
            .map(|p| p + Vec3::new(10.0, -4.0, 2.0))
            .collect();
        for (name, direction) in Direction::NAMES {
            for aspect in [1.0, 16.0 / 9.0, 0.5] {
                let camera = frame(&positions, direction, aspect);
                let (x, y) = coverage(&positions, &camera, aspect);
                let fill = x.max(y);
                assert!((fill - FRAMING_FILL).abs() < 1e-3, "{name} at aspect {aspect}: fills {x} × {y}");
                let near_ok = positions.iter().all(|&p| {
                    let z = (p - camera.eye).dot((camera.target - camera.eye).normalize());
                    z > camera.near && z < camera.far
                });
                assert!(near_ok, "{name}: the model lies between near and far");
            }
        }
    }

    #[test]
    fn the_rig_lights_what_the_camera_sees() {
        let camera = frame(&[Vec3::splat(-1.0), Vec3::ONE], Direction::Front, 1.0);
        let rig = default_rig(&camera);
        let toward_eye = (camera.eye - camera.target).normalize();
        for light in &rig {
            if let LightKind::Directional { direction } = light.kind {
                assert!(direction.dot(toward_eye) < 0.0, "a light travels away from the camera's side");
                assert!((direction.length() - 1.0).abs() < 1e-6);
            }
        }
    }
}
