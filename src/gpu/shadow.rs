//! Shadow maps, on the host: for every light that casts shadows, the views its maps are
//! rendered from and looked up with (docs/lighting-model.md, "Shadows").
//!
//! A map is a depth image rendered by the compute rasterizer from the light's view:
//! - a directional light: one orthographic view along its direction, fitted to the box
//!   around the scene's world-space vertices;
//! - a spot light with a cutoff of at most [`SINGLE_MAP_CUTOFF_DEG`]: one perspective view
//!   along its axis, a little wider than its cone;
//! - a point light (and a wider spot): six perspective views, the faces of a cube.
//!
//! Every view depends on the scene only (never on the camera), so a scene's maps are
//! rendered once, when it is uploaded, and serve every frame of it. The layers are
//! numbered in the scene's light order; [`crate::gpu::pack::flatten`] gives each light
//! its first layer and layer count (`Light::shadow_first`, `shadow_count`).

use glam::{Mat4, Vec3};

use crate::gpu::structs::ShadowLayer;
use crate::scene::{Light, LightKind, Scene};

/// A spot light whose cutoff is at most this many degrees gets one map; a wider one the
/// six of a point light.
pub const SINGLE_MAP_CUTOFF_DEG: f32 = 45.0;

/// Near planes of perspective maps: at least this fraction of the far plane's distance
/// (the depth precision of a perspective map falls with the ratio far / near).
const MIN_NEAR_FRACTION: f32 = 1.0 / 1024.0;

/// Each cube face looks along one axis: +x, −x, +y, −y, +z, −z (the face a direction d
/// from the light falls on is its largest |component|: `cube_face`).
const CUBE_FACES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Y),
    (Vec3::NEG_X, Vec3::NEG_Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::NEG_Z),
    (Vec3::Z, Vec3::NEG_Y),
    (Vec3::NEG_Z, Vec3::NEG_Y),
];

/// The cube face that direction `d` (from the light) falls on; ties go to x, then y.
/// `shaders/lighting.glsl` (`shadow_layer_of`) chooses the same way.
pub fn cube_face(d: Vec3) -> u32 {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            0
        } else {
            1
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            2
        } else {
            3
        }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    }
}

/// How many maps a light has: 0 without shadows.
pub fn layer_count(light: &Light) -> u32 {
    if !light.casts_shadows() {
        return 0;
    }
    match light.kind {
        LightKind::Ambient => 0, // never casts shadows
        LightKind::Directional { .. } => 1,
        LightKind::Spot { cutoff_deg, .. } if cutoff_deg <= SINGLE_MAP_CUTOFF_DEG => 1,
        LightKind::Spot { .. } | LightKind::Point { .. } => 6,
    }
}

/// The world-space box around every vertex of the scene, or `None` for a scene with none.
pub fn world_bounds(scene: &Scene) -> Option<(Vec3, Vec3)> {
    let mut bounds: Option<(Vec3, Vec3)> = None;
    for object in &scene.objects {
        for p in &object.mesh.positions {
            let w = object.model.transform_point3(*p);
            bounds = Some(match bounds {
                None => (w, w),
                Some((lo, hi)) => (lo.min(w), hi.max(w)),
            });
        }
    }
    bounds
}

/// Every shadow map's view, in the scene's light order (a light's maps are consecutive).
pub fn layers(scene: &Scene) -> Vec<ShadowLayer> {
    if !scene.has_shadows() {
        return Vec::new(); // and no pass over the vertices for the bounds
    }
    let (lo, hi) = world_bounds(scene).unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let corners: Vec<Vec3> =
        (0..8).map(|i| Vec3::new(pick(i & 1, lo.x, hi.x), pick(i & 2, lo.y, hi.y), pick(i & 4, lo.z, hi.z))).collect();
    let mut layers = Vec::new();
    let mut offset = 0u64;
    for light in &scene.lights {
        let Some(shadows) = light.shadows else { continue };
        let size = shadows.map_size;
        let mut push = |view_proj: Mat4, near: f32, far: f32, texel: f32, ortho: bool| {
            layers.push(ShadowLayer {
                view_proj: view_proj.to_cols_array_2d(),
                near,
                far,
                texel_size: texel,
                depth_bias: shadows.bias,
                size,
                first_texel: offset as u32,
                orthographic: ortho as u32,
                pad0: 0,
            });
            offset += size as u64 * size as u64;
        };
        match light.kind {
            LightKind::Ambient => {}
            LightKind::Directional { direction } => {
                let (view_proj, near, far, side) = orthographic_fit(direction.normalize(), &corners);
                push(view_proj, near, far, side / size as f32, true);
            }
            LightKind::Spot { position, direction, cutoff_deg, .. } if layer_count(light) == 1 => {
                let half = widened_half_angle(cutoff_deg.to_radians().tan(), size);
                let direction = direction.normalize();
                let up = if direction.y.abs() < 0.99 { Vec3::Y } else { Vec3::X };
                let view = Mat4::look_at_rh(position, position + direction, up);
                let (near, far) = perspective_range(&view, &corners);
                push(
                    Mat4::perspective_rh(2.0 * half, 1.0, near, far) * view,
                    near,
                    far,
                    2.0 * half.tan() / size as f32,
                    false,
                );
            }
            LightKind::Spot { position, .. } | LightKind::Point { position } => {
                let half = widened_half_angle(1.0, size);
                for (forward, up) in CUBE_FACES {
                    let view = Mat4::look_at_rh(position, position + forward, up);
                    let (near, far) = perspective_range(&view, &corners);
                    let proj = Mat4::perspective_rh(2.0 * half, 1.0, near, far);
                    push(proj * view, near, far, 2.0 * half.tan() / size as f32, false);
                }
            }
        }
    }
    layers
}

/// A map texel may be at most this share of an object's size before the object's shadow
/// is reported as blocky or lost ([`warnings`]).
pub const MAX_TEXEL_SHARE: f32 = 0.25;

/// What the shadow maps of `scene`'s lights cannot resolve, one line per light, naming
/// the light and the object: a map whose texels, where an object stands, are more than
/// [`MAX_TEXEL_SHARE`] of the object's size (each map covers the whole scene, so a huge
/// ground plane makes every texel large), and an object nearer a point or spot light than
/// its maps' near plane (it casts no shadow). Both backends with shadows place their
/// shadow rays or lookups by these maps.
pub fn warnings(scene: &Scene) -> Vec<String> {
    let layers = layers(scene);
    if layers.is_empty() {
        return Vec::new();
    }
    let objects: Vec<(usize, [Vec3; 8])> = scene
        .objects
        .iter()
        .enumerate()
        .filter_map(|(j, o)| Some((j, crate::scene::limits::world_corners(&o.mesh, &o.model)?)))
        .collect();
    let mut out = Vec::new();
    let mut first = 0usize;
    for (i, light) in scene.lights.iter().enumerate() {
        let count = layer_count(light);
        if count == 0 {
            continue;
        }
        let position = light.position().unwrap_or(Vec3::ZERO);
        // The object whose size is the smallest multiple of its texels, and the first too near.
        let mut coarse: Option<(f32, usize, f32, f32)> = None;
        let mut too_near: Option<(usize, f32)> = None;
        for (j, corners) in &objects {
            let (lo, hi) = corners.iter().fold((corners[0], corners[0]), |(lo, hi), c| (lo.min(*c), hi.max(*c)));
            let (centre, size) = ((lo + hi) / 2.0, (hi - lo).max_element());
            let layer = &layers[layer_of(first, count, position, centre)];
            let texel = texel_size(layer, centre);
            if size > 0.0 && texel > MAX_TEXEL_SHARE * size && coarse.is_none_or(|(r, ..)| texel / size > r) {
                coarse = Some((texel / size, *j, texel, size));
            }
            if layer.orthographic == 0 && too_near.is_none() {
                let nearest = position.clamp(lo, hi).distance(position);
                if nearest < layer.near {
                    too_near = Some((*j, layer.near));
                }
            }
        }
        let map = light.shadows.map_or(0, |s| s.map_size);
        if let Some((_, j, texel, size)) = coarse {
            out.push(format!(
                "light[{i}]: its shadow map's texels are {texel:.3} across at object[{j}], more than a quarter of the \
                 object's size ({size:.3}): its shadow will be blocky or lost (a map covers the whole scene); raise \
                 `shadow_map` (now {map}, at most {}) or make the scene smaller",
                crate::scene::MAX_SHADOW_MAP
            ));
        }
        if let Some((j, near)) = too_near {
            out.push(format!(
                "light[{i}]: object[{j}] comes nearer the light than its shadow maps' near plane ({near:.3e}, \
                 1/{} of their depth range): it casts no shadow there; move the light away from it",
                (1.0 / MIN_NEAR_FRACTION).round()
            ));
        }
        first += count as usize;
    }
    out
}

/// Texels the maps of `layers` hold together (the shadow atlas, one float each).
pub fn atlas_texels(layers: &[ShadowLayer]) -> u64 {
    layers.iter().map(|l| l.size as u64 * l.size as u64).sum()
}

fn pick(bit: usize, a: f32, b: f32) -> f32 {
    if bit == 0 {
        a
    } else {
        b
    }
}

/// The half angle of a perspective map whose cone has `tan_half` as the tangent of its
/// half angle, widened by two texels on each side so that filtering near its edge (and
/// across the seam of two cube faces) reads real texels.
fn widened_half_angle(tan_half: f32, size: u32) -> f32 {
    (tan_half * (1.0 + 4.0 / size as f32)).atan()
}

/// A perspective map's near and far planes for the view `view` (world to view space): the
/// nearest and farthest distance along its axis of a corner of the scene's box (distance
/// along the axis is linear, so no point of the box is nearer or farther than a corner),
/// with a margin; near at least [`MIN_NEAR_FRACTION`] of far. Only an occluder nearer the
/// light than that floor, for a light in or beside the box, is left out of the map.
fn perspective_range(view: &Mat4, corners: &[Vec3]) -> (f32, f32) {
    let depths = corners.iter().map(|&c| -view.transform_point3(c).z);
    let (nearest, farthest) = depths.fold((f32::MAX, f32::MIN), |(lo, hi), d| (lo.min(d), hi.max(d)));
    let far = farthest.max(0.0) * 1.01 + 1e-3;
    ((nearest * 0.99).max(far * MIN_NEAR_FRACTION), far)
}

/// An orthographic view along `direction` that holds every corner: the view-projection,
/// near and far distances along the direction, and the side of its square window.
fn orthographic_fit(direction: Vec3, corners: &[Vec3]) -> (Mat4, f32, f32, f32) {
    let centre = corners.iter().fold(Vec3::ZERO, |a, &c| a + c) / corners.len() as f32;
    let radius = corners.iter().map(|c| c.distance(centre)).fold(0.0f32, f32::max).max(1e-3);
    let eye = centre - direction * (2.0 * radius);
    let up = if direction.y.abs() < 0.99 { Vec3::Y } else { Vec3::X };
    let view = Mat4::look_at_rh(eye, centre, up);
    let in_view: Vec<Vec3> = corners.iter().map(|&c| view.transform_point3(c)).collect();
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in &in_view {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    // A margin of 1 % around the box, and a square window so texels are square.
    let margin = 0.01 * radius;
    let side = (hi.x - lo.x).max(hi.y - lo.y) + 2.0 * margin;
    let (cx, cy) = ((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
    // The view looks down −z: distances along the direction are −z.
    let (near, far) = ((-hi.z - margin).max(0.0), -lo.z + margin);
    let proj = Mat4::orthographic_rh(cx - side / 2.0, cx + side / 2.0, cy - side / 2.0, cy + side / 2.0, near, far);
    (proj * view, near, far, side)
}

/// The map of `layers` that a point `p` is looked up in, for a light whose maps begin at
/// `first` (`count` of them, 1 or 6) and that stands at `position` (point and spot).
pub fn layer_of(first: usize, count: u32, position: Vec3, p: Vec3) -> usize {
    if count == 6 {
        first + cube_face(p - position) as usize
    } else {
        first
    }
}

/// The world-space size of one texel of `layer` at point `p`: fixed for an orthographic
/// map, growing with the distance along the view for a perspective one.
pub fn texel_size(layer: &ShadowLayer, p: Vec3) -> f32 {
    if layer.orthographic != 0 {
        layer.texel_size
    } else {
        let clip = Mat4::from_cols_array_2d(&layer.view_proj) * p.extend(1.0);
        clip.w * layer.texel_size
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Light, LightKind, Mesh, Object, Scene, Shadows};

    fn scene_with(kind: LightKind) -> Scene {
        let mut scene = Scene::default();
        let material = scene.add_material(crate::scene::DEFAULT_MATERIAL);
        scene.objects.push(Object {
            mesh: Mesh::sphere(16, material),
            model: Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0)),
            cull_back_faces: false,
        });
        scene.lights.push(Light {
            kind,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            range: None,
            shadows: Some(Shadows::default()),
        });
        scene
    }

    /// Every vertex of the scene projects inside the map (x, y in [−1, 1], depth in [0, 1]).
    fn assert_inside(scene: &Scene, layer: &ShadowLayer) {
        let m = Mat4::from_cols_array_2d(&layer.view_proj);
        for p in &scene.objects[0].mesh.positions {
            let w = scene.objects[0].model.transform_point3(*p);
            let c = m * w.extend(1.0);
            let ndc = c.truncate() / c.w;
            assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z), "{w} -> {ndc}");
        }
    }

    #[test]
    fn a_directional_map_holds_the_whole_scene() {
        let scene = scene_with(LightKind::Directional { direction: Vec3::new(-1.0, -1.0, -0.4).normalize() });
        let layers = layers(&scene);
        assert_eq!(layers.len(), 1);
        assert_inside(&scene, &layers[0]);
        let l = &layers[0];
        assert_eq!([l.size, l.first_texel, l.orthographic, l.pad0], [1024, 0, 1, 0]);
    }

    #[test]
    fn a_point_light_has_six_faces_and_each_direction_falls_on_its_own() {
        let position = Vec3::new(0.0, 4.0, 0.0);
        let scene = scene_with(LightKind::Point { position });
        let layers = layers(&scene);
        assert_eq!(layers.len(), 6);
        assert_eq!(layers[1].first_texel, 1024 * 1024, "the second face follows the first in the atlas");
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.9, 0.2)] {
            let face = layer_of(0, 6, position, position + d);
            let clip = Mat4::from_cols_array_2d(&layers[face].view_proj) * (position + d).extend(1.0);
            let ndc = clip.truncate() / clip.w;
            assert!(clip.w > 0.0 && ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0, "{d} on face {face}: {ndc}");
        }
    }

    #[test]
    fn a_narrow_spot_has_one_map_and_a_wide_one_six() {
        let spot = |cutoff_deg| LightKind::Spot {
            position: Vec3::new(0.0, 4.0, 0.0),
            direction: Vec3::NEG_Y,
            cutoff_deg,
            exponent: 0.0,
        };
        assert_eq!(layers(&scene_with(spot(30.0))).len(), 1);
        assert_eq!(layers(&scene_with(spot(SINGLE_MAP_CUTOFF_DEG))).len(), 1);
        assert_eq!(layers(&scene_with(spot(60.0))).len(), 6);
        // The sphere (radius 1 at distance 3, so within 19.5° of the axis) is inside the 30° map.
        let scene = scene_with(spot(30.0));
        assert_inside(&scene, &layers(&scene)[0]);
    }

    /// A light beside the scene's box, off a corner: every vertex lies within the near and
    /// far planes of the face it falls on (the near plane is the box's nearest distance
    /// along that face's axis, not the light's distance to the box).
    #[test]
    fn a_light_off_a_corner_of_the_box_keeps_the_whole_box_in_its_maps() {
        let mut scene = scene_with(LightKind::Point { position: Vec3::new(-2.0, 12.0, -2.0) });
        scene.objects[0] = Object {
            mesh: Mesh::cube(0),
            model: Mat4::from_scale_rotation_translation(Vec3::splat(5.0), glam::Quat::IDENTITY, Vec3::splat(5.0)),
            cull_back_faces: false,
        };
        let layers = layers(&scene);
        let position = Vec3::new(-2.0, 12.0, -2.0);
        let mut checked = 0;
        for p in &scene.objects[0].mesh.positions {
            let w = scene.objects[0].model.transform_point3(*p);
            let layer = &layers[layer_of(0, 6, position, w)];
            let c = Mat4::from_cols_array_2d(&layer.view_proj) * w.extend(1.0);
            let z = c.z / c.w;
            assert!((0.0..=1.0).contains(&z), "{w}: depth {z} on its face");
            checked += 1;
        }
        assert_eq!(checked, 24);
        // And a spot tilted off the vertical keeps the top of the box (its nearest side).
        let tilted = LightKind::Spot {
            position: Vec3::new(5.0, 14.0, 5.0),
            direction: Vec3::new(0.35, -1.0, 0.0),
            cutoff_deg: 40.0,
            exponent: 0.0,
        };
        scene.lights[0].kind = tilted;
        let layer = &super::layers(&scene)[0];
        for p in &scene.objects[0].mesh.positions {
            let w = scene.objects[0].model.transform_point3(*p);
            let c = Mat4::from_cols_array_2d(&layer.view_proj) * w.extend(1.0);
            assert!(c.w > 0.0 && (0.0..=1.0).contains(&(c.z / c.w)), "{w}: depth {} in the spot's map", c.z / c.w);
        }
    }

    #[test]
    fn texels_grow_with_distance_in_a_perspective_map() {
        let scene = scene_with(LightKind::Point { position: Vec3::new(0.0, 4.0, 0.0) });
        let layer = &layers(&scene)[3]; // −y
        let near = texel_size(layer, Vec3::new(0.0, 3.0, 0.0));
        let far = texel_size(layer, Vec3::new(0.0, 1.0, 0.0));
        assert!((far / near - 3.0).abs() < 1e-4, "{near} {far}");
        // 90° (widened by two texels a side) over 1024 texels, at distance 1.
        assert!((near - 2.0 * (1.0 + 4.0 / 1024.0) / 1024.0).abs() < 1e-6, "{near}");
    }
}
