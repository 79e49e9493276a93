//! Shadow maps, on the host: for every light that casts shadows, the views its maps are
//! rendered from and looked up with (docs/lighting-model.md, "Shadows").
//!
//! A map is a depth image rendered by the compute rasterizer from the light's view. Each
//! light has maps of its own, which depend on the scene only and are rendered once, when
//! it is uploaded:
//! - a directional light: one orthographic view along its direction, fitted to the box
//!   around the scene's world-space vertices;
//! - a spot light with a cutoff of at most [`SINGLE_MAP_CUTOFF_DEG`]: one perspective view
//!   along its axis, a little wider than its cone;
//! - a point light (and a wider spot): six perspective views, the faces of a cube.
//!
//! and detail maps, fitted to each view where the view needs finer texels than its own
//! maps give near the camera ([`ShadowPlan`]). The layers are numbered in the scene's
//! light order, the detail slots after every light's own maps; [`crate::gpu::pack::flatten`]
//! gives each light its first layer and layer count (`Light::shadow_first`,
//! `shadow_count`), and for each view the light's first map names its first detail slot
//! and the depths where the slices change (`ShadowLayer::detail`, `cascade_splits`).

use glam::{Mat4, Vec3};

use crate::gpu::structs::ShadowLayer;
use crate::scene::{Light, LightKind, Scene, View};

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
/// `shaders/lighting.glsl` (`cube_face_of`) chooses the same way.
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

/// A map texel may be at most this share of an object's size before the object's shadow
/// is reported as blocky or lost ([`ShadowPlan::view_warnings`]).
pub const MAX_TEXEL_SHARE: f32 = 0.25;

/// A light's own maps serve a view where their texels are at most this many pixels of
/// the view across; nearer the camera, the light's detail maps cover what the view sees.
pub const DETAIL_PIXELS: f32 = 2.0;

/// Detail maps (cascades) per light that casts shadows.
pub const DETAIL_MAPS: usize = crate::gpu::constants::SHADOW_DETAIL_MAPS as usize;

/// Lights get detail maps, in light order, while the whole atlas stays within this many
/// texels: 128 MiB of floats, the storage-buffer range every Vulkan device binds
/// (lavapipe's too), so the same lights get them on every device and backend. A light
/// beyond it keeps its own maps only, with a warning ([`ShadowPlan::warnings`]).
pub const DETAIL_BUDGET_TEXELS: u64 = 1 << 25;

/// The widest half angle of a point or spot light's detail map: beyond it, a perspective
/// map's texels grow too unevenly across it, and the light keeps its own maps.
const MAX_DETAIL_HALF_ANGLE_DEG: f32 = 60.0;

/// The shadow maps of a scene: each shadow-casting light's own maps, which depend on the
/// scene only and are rendered at upload, then [`DETAIL_MAPS`] detail slots per such
/// light, which [`ShadowPlan::fit`] fits to each view (docs/lighting-model.md, "Shadows").
///
/// A light's own maps cover the whole scene, so on a large scene (a ground plane of
/// scale 1 000, say) their texels are far larger than what the camera sees near it. Where
/// a view needs finer texels than those maps give ([`DETAIL_PIXELS`]), the light's detail
/// maps cover what the view sees, inside the scene's box, from the nearest point it sees
/// to the distance where the light's own maps become fine enough, in slices of the view's
/// depth whose far and near ends keep one ratio (cascades): an orthographic map for a
/// directional light, a perspective one from a point or spot light outside the slice. A
/// point is looked up in the detail map of the slice its view depth falls in, where that
/// map holds it, else in the light's own maps, by the same rule on every backend ([`ShadowPlan::layer_at`], `shadow_visibility`
/// in `shaders/lighting.glsl`).
#[derive(Clone, Debug, Default)]
pub struct ShadowPlan {
    /// The lights' own maps in light order, then the detail slots (`size` 0 while a view
    /// leaves a slot unused).
    layers: Vec<ShadowLayer>,
    /// How many of `layers` are the lights' own maps.
    own: usize,
    /// Per scene light: its maps, `None` without shadows.
    lights: Vec<Option<Shadowed>>,
    /// The world-space box around the scene's vertices.
    bounds: (Vec3, Vec3),
    /// Texels of the atlas: every map, the detail slots included.
    texels: u64,
    /// Each object's index and world-space box (objects without vertices left out), for
    /// the warnings.
    objects: Vec<(usize, (Vec3, Vec3))>,
    /// Per scene light: the first object whose triangles come nearer the point or spot
    /// light than its maps' near plane, with that plane's distance.
    too_near: Vec<Option<(usize, f32)>>,
}

#[derive(Clone, Copy, Debug)]
struct Shadowed {
    first: usize,
    count: u32,
    /// Its first detail slot (the rest follow), `None` where the budget left it none.
    detail: Option<usize>,
    kind: LightKind,
}

impl ShadowPlan {
    /// The maps of `scene`'s lights: their own, fitted to the scene's box, and an unused
    /// detail slot each. Empty for a scene without shadows.
    pub fn new(scene: &Scene) -> ShadowPlan {
        if !scene.has_shadows() {
            return ShadowPlan { lights: vec![None; scene.lights.len()], ..ShadowPlan::default() };
        }
        let bounds = world_bounds(scene).unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let corners = box_corners(bounds);
        let mut layers = Vec::new();
        let mut offset = 0u64;
        let mut lights = Vec::with_capacity(scene.lights.len());
        for light in &scene.lights {
            let Some(shadows) = light.shadows.filter(|_| light.casts_shadows()) else {
                lights.push(None);
                continue;
            };
            let size = shadows.map_size;
            let first = layers.len();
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
                    detail: 0,
                    cascade_splits: [0.0; 2],
                    pad0: 0,
                    pad1: 0,
                });
                offset += size as u64 * size as u64;
            };
            match light.kind {
                LightKind::Ambient => {}
                LightKind::Directional { direction } => {
                    let (view_proj, near, far, side) = orthographic_fit(direction.normalize(), &corners, &corners, 1.0);
                    push(view_proj, near, far, side / size as f32, true);
                }
                LightKind::Spot { position, direction, cutoff_deg, .. } if layer_count(light) == 1 => {
                    let half = widened_half_angle(cutoff_deg.to_radians().tan(), size);
                    let view = look_along(position, direction.normalize());
                    let (near, far) = perspective_range(&view, &corners, &corners);
                    let proj = Mat4::perspective_rh(2.0 * half, 1.0, near, far);
                    push(proj * view, near, far, 2.0 * half.tan() / size as f32, false);
                }
                LightKind::Spot { position, .. } | LightKind::Point { position } => {
                    let half = widened_half_angle(1.0, size);
                    for (forward, up) in CUBE_FACES {
                        let view = Mat4::look_at_rh(position, position + forward, up);
                        let (near, far) = perspective_range(&view, &corners, &corners);
                        let proj = Mat4::perspective_rh(2.0 * half, 1.0, near, far);
                        push(proj * view, near, far, 2.0 * half.tan() / size as f32, false);
                    }
                }
            }
            lights.push(Some(Shadowed { first, count: layer_count(light), detail: None, kind: light.kind }));
        }
        // The detail slots of each light, after every light's own maps, as large as its
        // maps (a view names them on the light's first map: `fit`).
        let own = layers.len();
        for shadowed in lights.iter_mut().flatten() {
            let mine = layers[shadowed.first];
            if offset + DETAIL_MAPS as u64 * mine.size as u64 * mine.size as u64 > DETAIL_BUDGET_TEXELS {
                continue;
            }
            shadowed.detail = Some(layers.len());
            for _ in 0..DETAIL_MAPS {
                layers.push(ShadowLayer { size: 0, first_texel: offset as u32, ..mine });
                offset += mine.size as u64 * mine.size as u64;
            }
        }
        let objects: Vec<_> = object_boxes(scene).collect();
        let too_near = lights.iter().map(|l| l.and_then(|l| too_near(scene, &objects, &layers, &l))).collect();
        ShadowPlan { layers, own, lights, bounds, texels: offset, objects, too_near }
    }

    /// Every map, the detail slots unused: what an upload starts with.
    pub fn layers(&self) -> &[ShadowLayer] {
        &self.layers
    }

    /// The lights' own maps, which an upload renders.
    pub fn own_layers(&self) -> &[ShadowLayer] {
        &self.layers[..self.own]
    }

    /// Texels of the atlas that holds every map, the detail slots included.
    pub fn atlas_texels(&self) -> u64 {
        self.texels
    }

    /// Every map for `view`: the lights' own, then each light's detail maps fitted to the
    /// view, or their slots unused (`size` 0) where the light's own maps are fine enough
    /// for all the view sees, or no detail map would be finer. A light with a detail map
    /// in use names its first slot on its first map (`detail`), with the view depths where
    /// the second and third slices begin (`cascade_splits`).
    pub fn fit(&self, view: &View) -> Vec<ShadowLayer> {
        let mut layers = self.layers.clone();
        if self.own == 0 {
            return layers;
        }
        let camera = Frustum::of(view);
        let seen = camera.slice(camera.near, camera.far).clip(self.bounds);
        if seen.is_empty() {
            return layers;
        }
        let corners = box_corners(self.bounds);
        for shadowed in self.lights.iter().flatten() {
            let Some(first_slot) = shadowed.detail else { continue };
            let position = light_position(&shadowed.kind);
            // The light's own texel at a point, and the coarsest over some points.
            let own_texel =
                |p: Vec3| texel_size(&self.layers[layer_of(shadowed.first, shadowed.count, position, p)], p);
            let coarsest = |points: &[Vec3]| points.iter().map(|&p| own_texel(p)).fold(0.0f32, f32::max);
            // How far the view needs finer texels: the deepest seen point where the light's
            // own texel is more than DETAIL_PIXELS pixels. The excess (texel less pixels)
            // is linear in the point on each map, so over the seen solid it is largest at a
            // corner, and the deepest point where it is positive lies at a corner or where
            // a line between two corners crosses zero.
            let depth = |p: Vec3| (p - camera.eye).dot(camera.forward);
            let excess = |p: Vec3| own_texel(p) - DETAIL_PIXELS * camera.pixel_at(depth(p).max(0.0));
            let mut reach = 0.0f32;
            for (k, &v) in seen.iter().enumerate() {
                let ev = excess(v);
                if ev > 0.0 {
                    reach = reach.max(depth(v));
                }
                for &w in &seen[k + 1..] {
                    let ew = excess(w);
                    if (ev > 0.0) != (ew > 0.0) {
                        reach = reach.max(depth(v + (w - v) * (ev / (ev - ew))));
                    }
                }
            }
            let reach = reach.min(camera.far);
            // From the nearest point the view sees to the reach, in DETAIL_MAPS slices.
            let from = seen.iter().map(|&p| (p - camera.eye).dot(camera.forward)).fold(camera.far, f32::min);
            let from = from.max(camera.near);
            if reach <= from {
                continue;
            }
            let ratio = (reach / from).powf(1.0 / DETAIL_MAPS as f32);
            let size = self.layers[shadowed.first].size;
            let mut used = false;
            for k in 0..DETAIL_MAPS {
                let (a, b) = (from * ratio.powi(k as i32), from * ratio.powi(k as i32 + 1));
                let part = camera.slice(a, if k + 1 == DETAIL_MAPS { reach } else { b }).clip(self.bounds);
                if part.is_empty() {
                    continue;
                }
                let slot = first_slot + k;
                let fit_with = |size: u32| {
                    let (view_proj, near, far, texel, ortho) = match shadowed.kind {
                        LightKind::Directional { direction } => {
                            let (view_proj, near, far, side) =
                                orthographic_fit(direction.normalize(), &part, &corners, detail_widening(size));
                            (view_proj, near, far, side / size as f32, true)
                        }
                        LightKind::Point { position } | LightKind::Spot { position, .. } => {
                            let (view_proj, near, far, texel) = perspective_fit(position, &part, self.bounds, size)?;
                            (view_proj, near, far, texel, false)
                        }
                        LightKind::Ambient => return None,
                    };
                    Some(ShadowLayer {
                        view_proj: view_proj.to_cols_array_2d(),
                        near,
                        far,
                        texel_size: texel,
                        size,
                        orthographic: ortho as u32,
                        ..self.layers[slot]
                    })
                };
                let Some(mut detail) = fit_with(size) else { continue };
                // No more texels than a pixel of the view each where the slice begins: the
                // map's cost follows the image's size (within the slot, as large as the
                // light's own maps; a multiple of the tile size).
                let per_pixel = part
                    .iter()
                    .map(|&p| texel_size(&detail, p) / camera.pixel_at(depth(p).max(camera.near)))
                    .fold(0.0f32, f32::max);
                let needed =
                    ((size as f32 * per_pixel).ceil() as u32).next_multiple_of(crate::gpu::constants::TILE_SIZE);
                if needed < size {
                    let Some(smaller) = fit_with(needed.max(crate::scene::MIN_SHADOW_MAP)) else { continue };
                    detail = smaller;
                }
                // Only where it is at least twice as fine as the light's own maps.
                let finer = part.iter().map(|&p| texel_size(&detail, p)).fold(0.0f32, f32::max);
                if 2.0 * finer <= coarsest(&part) {
                    layers[slot] = detail;
                    used = true;
                }
            }
            if used {
                let head = &mut layers[shadowed.first];
                head.detail = first_slot as u32 + 1;
                head.cascade_splits = [from * ratio, from * ratio * ratio];
            }
        }
        layers
    }

    /// The map of `layers` (as [`ShadowPlan::fit`] gave them for a view whose depth is
    /// `depth`) that light `light`'s lookup for point `p` uses: the detail map of the slice
    /// `p`'s depth falls in, where that map holds `p`, else its own map (the cube face `p`
    /// falls on). `None` for a light without shadows. `shadow_visibility` in
    /// `shaders/lighting.glsl` chooses the same way.
    pub fn layer_at<'a>(
        &self,
        layers: &'a [ShadowLayer],
        light: usize,
        p: Vec3,
        depth: &ViewDepth,
    ) -> Option<&'a ShadowLayer> {
        let shadowed = self.lights.get(light).copied().flatten()?;
        let head = &layers[shadowed.first];
        if head.detail != 0 {
            let d = depth.at(p);
            let k = (d >= head.cascade_splits[0]) as usize + (d >= head.cascade_splits[1]) as usize;
            let detail = &layers[head.detail as usize - 1 + k];
            if holds(detail, p) {
                return Some(detail);
            }
        }
        Some(&layers[layer_of(shadowed.first, shadowed.count, light_position(&shadowed.kind), p)])
    }

    /// What the maps cannot resolve whatever the view, one line per light, naming the light
    /// (and the object): an object nearer a point or spot light than its maps' near plane
    /// (it casts no shadow there), a light that the budget left without detail maps.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, shadowed) in self.lights.iter().enumerate() {
            let Some(shadowed) = shadowed else { continue };
            if shadowed.detail.is_none() {
                out.push(format!(
                    "light[{i}]: gets no detail shadow maps (the lights before it fill the {} MiB they share), \
                     so its shadows are only as fine as its own maps, which cover the whole scene; give the \
                     lights a smaller `shadow_map` or fewer lights `shadows = true`",
                    (DETAIL_BUDGET_TEXELS * 4) >> 20
                ));
            }
            if let Some((j, near)) = self.too_near[i] {
                out.push(format!(
                    "light[{i}]: object[{j}] comes nearer the light than its shadow maps' near plane ({near:.3e}, \
                     1/{} of their depth range): it casts no shadow there; move the light away from it",
                    (1.0 / MIN_NEAR_FRACTION).round()
                ));
            }
        }
        out
    }

    /// What the maps `layers` (fitted to `view`) cannot resolve in that view, one per light
    /// at most: the object in view whose size is the fewest texels of the map it is looked
    /// up in, where a texel is more than [`MAX_TEXEL_SHARE`] of the object's size and more
    /// than a pixel of the view (so the blur shows): its shadow will be blocky or lost.
    pub fn view_warnings(&self, layers: &[ShadowLayer], view: &View) -> Vec<ShadowWarning> {
        let camera = Frustum::of(view);
        let view_depth = ViewDepth::of(view);
        let mut out = Vec::new();
        for (i, shadowed) in self.lights.iter().enumerate() {
            let Some(shadowed) = shadowed else { continue };
            let mut coarse: Option<(f32, usize, f32, f32)> = None;
            for &(j, (lo, hi)) in &self.objects {
                let (centre, size) = ((lo + hi) / 2.0, (hi - lo).max_element());
                let Some(depth) = camera.depth_if_inside(centre) else { continue };
                let Some(layer) = self.layer_at(layers, i, centre, &view_depth) else { continue };
                let texel = texel_size(layer, centre);
                let pixel = camera.pixel_at(depth.max(camera.near));
                if size > 0.0
                    && texel > MAX_TEXEL_SHARE * size
                    && texel > pixel
                    && coarse.is_none_or(|(r, ..)| texel / size > r)
                {
                    coarse = Some((texel / size, j, texel, size));
                }
            }
            let map = layers[shadowed.first].size;
            if let Some((_, j, texel, size)) = coarse {
                out.push(ShadowWarning {
                    light: i,
                    object: j,
                    text: format!(
                        "light[{i}]: its shadow map's texels are {texel:.3} across at object[{j}], more than a \
                         quarter of the object's size ({size:.3}) and more than a pixel there: its shadow will be \
                         blocky or lost; raise `shadow_map` (now {map}, at most {})",
                        crate::scene::MAX_SHADOW_MAP
                    ),
                });
            }
        }
        out
    }
}

/// Depth along a view's axis, as the shading pass measures it to choose a detail map:
/// from the eye along the camera's unit forward axis of the view constants, in f32.
#[derive(Clone, Copy, Debug)]
pub struct ViewDepth {
    eye: Vec3,
    forward: Vec3,
}

impl ViewDepth {
    pub fn of(view: &View) -> ViewDepth {
        let constants = crate::gpu::structs::ViewConstants::new(view);
        ViewDepth { eye: Vec3::from_slice(&constants.eye[..3]), forward: Vec3::from_slice(&constants.ray_forward[..3]) }
    }

    pub fn at(&self, p: Vec3) -> f32 {
        (p - self.eye).dot(self.forward)
    }
}

/// A shadow that a view's maps cannot resolve ([`ShadowPlan::view_warnings`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowWarning {
    pub light: usize,
    pub object: usize,
    pub text: String,
}

/// Whether a lookup of point `p` may use map `layer`: a map in use (`size` > 0) that holds
/// `p` in depth, and across at least `SHADOW_DETAIL_MARGIN` texels inside its edge.
/// `shaders/lighting.glsl` (`shadow_holds`) decides the same way.
pub fn holds(layer: &ShadowLayer, p: Vec3) -> bool {
    if layer.size == 0 {
        return false;
    }
    let clip = Mat4::from_cols_array_2d(&layer.view_proj) * p.extend(1.0);
    let margin = crate::gpu::constants::SHADOW_DETAIL_MARGIN as f32;
    let edge = (1.0 - 2.0 * margin / layer.size as f32) * clip.w;
    clip.w > 0.0 && clip.x.abs() <= edge && clip.y.abs() <= edge && clip.z >= 0.0 && clip.z <= clip.w
}

fn light_position(kind: &LightKind) -> Vec3 {
    match *kind {
        LightKind::Point { position } | LightKind::Spot { position, .. } => position,
        _ => Vec3::ZERO,
    }
}

/// The first of `objects` (index and world-space box) whose triangles come nearer the point
/// or spot light `shadowed` than the near plane of the map their nearest point falls in,
/// with that plane's distance: those parts of it cast no shadow. Only objects whose box
/// comes that near are searched, triangle by triangle.
fn too_near(
    scene: &Scene,
    objects: &[(usize, (Vec3, Vec3))],
    layers: &[ShadowLayer],
    shadowed: &Shadowed,
) -> Option<(usize, f32)> {
    let position = match shadowed.kind {
        LightKind::Point { position } | LightKind::Spot { position, .. } => position,
        _ => return None,
    };
    let farthest_near = layers[shadowed.first..][..shadowed.count as usize].iter().map(|l| l.near).fold(0.0, f32::max);
    objects.iter().find_map(|&(j, (lo, hi))| {
        if position.clamp(lo, hi).distance(position) >= farthest_near {
            return None;
        }
        let object = &scene.objects[j];
        let world: Vec<Vec3> = object.mesh.positions.iter().map(|p| object.model.transform_point3(*p)).collect();
        object.mesh.indices.iter().find_map(|t| {
            let q = nearest_on_triangle(position, world[t[0] as usize], world[t[1] as usize], world[t[2] as usize]);
            let near = layers[layer_of(shadowed.first, shadowed.count, position, q)].near;
            (q.distance(position) < near).then_some((j, near))
        })
    })
}

/// The point of triangle `a b c` nearest `p` (by the triangle's Voronoi regions: a corner,
/// an edge, or the inside; `a` for a triangle without area that none of these holds).
fn nearest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let sum = va + vb + vc;
    if sum.abs() <= f32::MIN_POSITIVE {
        return a;
    }
    a + ab * (vb / sum) + ac * (vc / sum)
}

/// Each object's world-space box, with its index (objects without vertices left out).
fn object_boxes(scene: &Scene) -> impl Iterator<Item = (usize, (Vec3, Vec3))> + '_ {
    scene.objects.iter().enumerate().filter_map(|(j, o)| {
        let corners = crate::scene::limits::world_corners(&o.mesh, &o.model)?;
        Some((j, corners.iter().fold((corners[0], corners[0]), |(lo, hi), c| (lo.min(*c), hi.max(*c)))))
    })
}

fn box_corners((lo, hi): (Vec3, Vec3)) -> Vec<Vec3> {
    (0..8).map(|i| Vec3::new(pick(i & 1, lo.x, hi.x), pick(i & 2, lo.y, hi.y), pick(i & 4, lo.z, hi.z))).collect()
}

/// A view along `direction` from `position`, its up the world's +y unless that is nearly
/// the direction.
fn look_along(position: Vec3, direction: Vec3) -> Mat4 {
    let up = if direction.y.abs() < 0.99 { Vec3::Y } else { Vec3::X };
    Mat4::look_at_rh(position, position + direction, up)
}

/// The camera of a view, for fitting maps to it: its eye, its pixel rays (`scene::Rays`,
/// in f32), its near and far planes, and the image's height in pixels.
struct Frustum {
    eye: Vec3,
    forward: Vec3,
    centre: Vec3,
    right: Vec3,
    up: Vec3,
    orthographic: bool,
    near: f32,
    far: f32,
    pixels: f32,
}

impl Frustum {
    fn of(view: &View) -> Frustum {
        let c = &view.camera;
        let rays = c.rays(view.width, view.height);
        Frustum {
            eye: c.eye,
            forward: rays.forward.as_vec3(),
            centre: rays.centre.as_vec3(),
            right: rays.right.as_vec3(),
            up: rays.up.as_vec3(),
            orthographic: rays.orthographic,
            near: c.near,
            far: c.far,
            pixels: view.height as f32,
        }
    }

    /// The point at NDC (sx, sy) and depth `d` along the view.
    fn point(&self, d: f32, sx: f32, sy: f32) -> Vec3 {
        let across = self.centre + self.right * sx + self.up * sy;
        match self.orthographic {
            true => self.eye + across + self.forward * d,
            false => self.eye + across * d,
        }
    }

    /// The world size of a pixel at depth `d` along the view (its height).
    fn pixel_at(&self, d: f32) -> f32 {
        2.0 * self.up.length() / self.pixels * if self.orthographic { 1.0 } else { d }
    }

    /// Depth along the view of `p`, where `p` is inside the frustum.
    fn depth_if_inside(&self, p: Vec3) -> Option<f32> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if !(z >= self.near && z <= self.far) {
            return None;
        }
        // p's NDC: q = sx right + sy up, solved in their plane (they need not be
        // perpendicular: a skewed K).
        let q = if self.orthographic { d - self.forward * z } else { d / z } - self.centre;
        let (rr, ru, uu) = (self.right.dot(self.right), self.right.dot(self.up), self.up.dot(self.up));
        let (qr, qu) = (q.dot(self.right), q.dot(self.up));
        let det = rr * uu - ru * ru;
        let (sx, sy) = ((qr * uu - qu * ru) / det, (qu * rr - qr * ru) / det);
        (sx.abs() <= 1.0 && sy.abs() <= 1.0).then_some(z)
    }

    /// The part of the frustum between depths `from` and `to`, as a convex solid.
    fn slice(&self, from: f32, to: f32) -> Solid {
        let v: Vec<Vec3> = [from, to]
            .iter()
            .flat_map(|&d| [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(sx, sy)| self.point(d, sx, sy)))
            .collect();
        Solid::hexahedron(&v)
    }
}

/// A convex solid as its faces (each a convex polygon).
struct Solid {
    faces: Vec<Vec<Vec3>>,
}

impl Solid {
    /// The solid with corners `v`: 0–3 one quad, 4–7 the opposite one, in the same order.
    fn hexahedron(v: &[Vec3]) -> Solid {
        let quads = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
        Solid { faces: quads.iter().map(|q| q.iter().map(|&i| v[i]).collect()).collect() }
    }

    /// The planes bounding the solid, as (unit normal n, offset c) with the inside n·x ≤ c.
    fn planes(&self) -> Vec<(Vec3, f32)> {
        let points: Vec<Vec3> = self.faces.iter().flatten().copied().collect();
        let centre = points.iter().fold(Vec3::ZERO, |a, &p| a + p) / points.len().max(1) as f32;
        self.faces
            .iter()
            .filter_map(|f| {
                let n = (1..f.len() - 1)
                    .map(|k| (f[k] - f[0]).cross(f[k + 1] - f[0]))
                    .fold(Vec3::ZERO, |a, b| a + b)
                    .try_normalize()?;
                let n = if n.dot(centre - f[0]) > 0.0 { -n } else { n };
                Some((n, n.dot(f[0])))
            })
            .collect()
    }

    /// The corners of this solid's intersection with the box `bounds`: the box's faces
    /// clipped by this solid's planes, and this solid's faces clipped by the box's planes.
    /// Empty where they do not meet.
    fn clip(&self, bounds: (Vec3, Vec3)) -> Vec<Vec3> {
        let (lo, hi) = bounds;
        // The box, a little larger, so that a flat scene (a plane) still has a volume.
        let pad = ((hi - lo).max_element() * 1e-4).max(1e-4);
        let (lo, hi) = (lo - pad, hi + pad);
        let cube = Solid::hexahedron(&[
            Vec3::new(lo.x, lo.y, lo.z),
            Vec3::new(hi.x, lo.y, lo.z),
            Vec3::new(hi.x, hi.y, lo.z),
            Vec3::new(lo.x, hi.y, lo.z),
            Vec3::new(lo.x, lo.y, hi.z),
            Vec3::new(hi.x, lo.y, hi.z),
            Vec3::new(hi.x, hi.y, hi.z),
            Vec3::new(lo.x, hi.y, hi.z),
        ]);
        let mut out = Vec::new();
        for (faces, planes) in [(&cube.faces, self.planes()), (&self.faces, cube.planes())] {
            for face in faces {
                let clipped = planes.iter().fold(face.clone(), |poly, &(n, c)| clip_polygon(&poly, n, c));
                out.extend(clipped);
            }
        }
        out
    }
}

/// The part of convex polygon `poly` where n·x ≤ c (Sutherland–Hodgman, one plane).
fn clip_polygon(poly: &[Vec3], n: Vec3, c: f32) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (k, &a) in poly.iter().enumerate() {
        let b = poly[(k + 1) % poly.len()];
        let (da, db) = (n.dot(a) - c, n.dot(b) - c);
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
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

/// How much a detail map of `size` texels a side is widened beyond what it must hold, so
/// that what it must hold lies `SHADOW_DETAIL_MARGIN` texels and one more inside its edge,
/// where [`holds`] accepts it.
fn detail_widening(size: u32) -> f32 {
    let margin = crate::gpu::constants::SHADOW_DETAIL_MARGIN as f32 + 1.0;
    1.0 / (1.0 - 2.0 * margin / size as f32)
}

/// A perspective map's near and far planes for the view `view` (world to view space): the
/// nearest distance along its axis of `near_points` and the farthest of `far_points`
/// (distance along the axis is linear, so no point of a box is nearer or farther than a
/// corner), with a margin; near at least [`MIN_NEAR_FRACTION`] of far. Only an occluder
/// nearer the light than that floor, for a light in or beside the box, is left out of the
/// map.
fn perspective_range(view: &Mat4, near_points: &[Vec3], far_points: &[Vec3]) -> (f32, f32) {
    let depth = |c: &Vec3| -view.transform_point3(*c).z;
    let farthest = far_points.iter().map(depth).fold(f32::MIN, f32::max);
    let nearest = near_points.iter().map(depth).fold(f32::MAX, f32::min);
    let far = farthest.max(0.0) * 1.01 + 1e-3;
    ((nearest * 0.99).max(far * MIN_NEAR_FRACTION), far)
}

/// An orthographic view along `direction` whose window holds every point of `window`
/// (its side then widened by `widen`) and whose depth range runs from the nearest point of
/// `window` and `casters` toward the light to the farthest of `window`: the
/// view-projection, near and far distances along the direction, and the side of its
/// square window.
fn orthographic_fit(direction: Vec3, window: &[Vec3], casters: &[Vec3], widen: f32) -> (Mat4, f32, f32, f32) {
    let centre = window.iter().fold(Vec3::ZERO, |a, &c| a + c) / window.len() as f32;
    let radius = window.iter().map(|c| c.distance(centre)).fold(0.0f32, f32::max).max(1e-3);
    let margin = 0.01 * radius;
    // The eye behind every point, so that every distance along the view is positive.
    let behind = window.iter().chain(casters).map(|&c| (centre - c).dot(direction)).fold(0.0f32, f32::max);
    let eye = centre - direction * (behind + radius + margin);
    let view = look_along(eye, direction);
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in window {
        let p = view.transform_point3(*p);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let nearest = casters.iter().map(|&c| -view.transform_point3(c).z).fold(-hi.z, f32::min);
    // A margin of 1 % around the window, and a square window so texels are square.
    let side = ((hi.x - lo.x).max(hi.y - lo.y) + 2.0 * margin) * widen;
    let (cx, cy) = ((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
    // The view looks down −z: distances along the direction are −z.
    let (near, far) = ((nearest - margin).max(0.0), -lo.z + margin);
    let proj = Mat4::orthographic_rh(cx - side / 2.0, cx + side / 2.0, cy - side / 2.0, cy + side / 2.0, near, far);
    (proj * view, near, far, side)
}

/// A perspective detail map from a light at `position` whose square cone holds every point
/// of `region`: its view-projection, near and far distances and texel size at distance 1
/// (`size` texels a side). Its near plane is the nearest point of the scene's box
/// `bounds` inside the cone. `None` where the light stands in the region or the region
/// spreads wider than [`MAX_DETAIL_HALF_ANGLE_DEG`] around it.
fn perspective_fit(position: Vec3, region: &[Vec3], bounds: (Vec3, Vec3), size: u32) -> Option<(Mat4, f32, f32, f32)> {
    let centre = region.iter().fold(Vec3::ZERO, |a, &c| a + c) / region.len() as f32;
    let axis = (centre - position).try_normalize()?;
    let mut tan_half = 0.0f32;
    for &v in region {
        let d = v - position;
        let along = d.dot(axis);
        if along <= 0.0 {
            return None;
        }
        tan_half = tan_half.max((d - axis * along).length() / along);
    }
    if tan_half.atan() > MAX_DETAIL_HALF_ANGLE_DEG.to_radians() {
        return None;
    }
    let half = (tan_half.max(1e-6) * detail_widening(size)).atan();
    let view = look_along(position, axis);
    let (_, far) = perspective_range(&view, region, region);
    // The occluders that matter lie inside the cone: its part of the scene's box.
    let inverse = view.inverse();
    let t = half.tan();
    let floor = far * MIN_NEAR_FRACTION;
    let cone: Vec<Vec3> = [floor, far]
        .iter()
        .flat_map(|&d| {
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(sx, sy)| inverse.transform_point3(Vec3::new(sx * d * t, sy * d * t, -d)))
        })
        .collect();
    let casters = Solid::hexahedron(&cone).clip(bounds);
    let (near, far) = perspective_range(&view, if casters.is_empty() { region } else { &casters }, region);
    let proj = Mat4::perspective_rh(2.0 * half, 1.0, near, far);
    Some((proj * view, near, far, 2.0 * half.tan() / size as f32))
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

    /// The lights' own maps, without the detail slots.
    fn layers(scene: &Scene) -> Vec<ShadowLayer> {
        ShadowPlan::new(scene).own_layers().to_vec()
    }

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
        assert_eq!([l.size, l.first_texel, l.orthographic, l.detail], [1024, 0, 1, 0], "no view, no detail map");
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

    /// The shading pass looks a point up in a cube face without reading the face's matrix
    /// (`own_clip` in `shaders/lighting.glsl`): a face's clip x, y and w are the direction
    /// from the light in the face's axes (`cube_face_axes`, written out here as there),
    /// x and y scaled by 2 / (texel size · size), and the faces share the first one's size,
    /// texel size and bias, their texels one face after the other.
    #[test]
    fn cube_faces_differ_only_in_their_axes() {
        let axes = |face: usize, d: Vec3| match face {
            0 => Vec3::new(-d.z, -d.y, d.x),
            1 => Vec3::new(d.z, -d.y, -d.x),
            2 => Vec3::new(d.x, d.z, d.y),
            3 => Vec3::new(d.x, -d.z, -d.y),
            4 => Vec3::new(d.x, -d.y, d.z),
            _ => Vec3::new(-d.x, -d.y, -d.z),
        };
        let position = Vec3::new(0.5, 4.0, -0.25);
        for size in [1024, 333] {
            let mut scene = scene_with(LightKind::Point { position });
            scene.lights[0].shadows = Some(Shadows { map_size: size, ..Shadows::default() });
            let layers = layers(&scene);
            let first = layers[0];
            let cot = 2.0 / (first.texel_size * size as f32);
            for (face, layer) in layers.iter().enumerate() {
                assert_eq!(
                    (layer.size, layer.texel_size, layer.depth_bias),
                    (first.size, first.texel_size, first.depth_bias)
                );
                assert_eq!(layer.first_texel as usize, face * (size * size) as usize);
                let m = Mat4::from_cols_array_2d(&layer.view_proj);
                for d in [Vec3::new(0.3, -0.9, 0.2), Vec3::new(-2.0, 0.5, 1.5), Vec3::new(0.1, 0.2, -3.0)] {
                    let clip = m * (position + d).extend(1.0);
                    let e = axes(face, d);
                    let want = Vec3::new(cot * e.x, cot * e.y, e.z);
                    let got = Vec3::new(clip.x, clip.y, clip.w);
                    assert!(
                        (got - want).abs().max_element() < 1e-4 * (1.0 + want.abs().max_element()),
                        "face {face}, {d}: {got} against {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_narrow_spot_has_one_map_and_a_wide_one_six() {
        let spot = |cutoff_deg| LightKind::Spot {
            position: Vec3::new(0.0, 4.0, 0.0),
            direction: Vec3::NEG_Y,
            cutoff_deg,
            exponent: 0.0,
            inner_cutoff_deg: None,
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
            inner_cutoff_deg: None,
        };
        scene.lights[0].kind = tilted;
        let layer = &self::layers(&scene)[0];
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

    /// The reliability report's view of a sphere over a ground plane of scale `scale`,
    /// under `light` with shadows.
    fn huge_plane(light: &str, scale: f32) -> (Scene, View) {
        let text = format!(
            "[output]\nwidth = 128\nheight = 96\n[camera]\neye = [2.4, 1.9, 4.2]\ntarget = [0.0, 0.5, 0.0]\n\
             [[light]]\n{light}\nshadows = true\n[[object]]\nshape = \"plane\"\nscale = {scale}\n[[object]]\n\
             shape = \"sphere\"\ntranslate = [0.0, 0.8, 0.0]\nscale = 0.5\n"
        );
        let scene = crate::scene::parse(&text, std::path::Path::new("huge.toml")).unwrap();
        let view = View::of(&scene);
        (scene, view)
    }

    /// Every point of the plane the view sees (a grid of its pixels' rays) is looked up in
    /// a map whose texels there are at most [`DETAIL_PIXELS`] pixels of the view, where
    /// the light's own map has texels of 0.6 units and more: the detail maps cover what the
    /// camera sees, each holding its points in depth and 4 texels inside its edge.
    #[test]
    fn detail_maps_cover_what_the_view_sees_at_a_pixel_or_finer() {
        for light in [
            "type = \"directional\"\ndirection = [-0.3, -1.0, -0.2]",
            "type = \"point\"\nposition = [100.0, 282.84, 0.0]",
        ] {
            let (scene, view) = huge_plane(light, 1000.0);
            let plan = ShadowPlan::new(&scene);
            let layers = plan.fit(&view);
            let view_depth = ViewDepth::of(&view);
            let own = texel_size(plan.layer_at(plan.layers(), 0, Vec3::ZERO, &view_depth).unwrap(), Vec3::ZERO);
            assert!(own > 0.5, "{light}: the light's own texels, {own}, are large");
            assert!(layers[plan.own..].iter().filter(|l| l.size > 0).count() >= 2, "{light}: {layers:?}");
            // The light's first map names its first detail slot, and the slices' depths.
            let head = &layers[0];
            assert_eq!(head.detail as usize, plan.own + 1, "{light}");
            assert!(head.cascade_splits[0] > view.camera.near && head.cascade_splits[1] > head.cascade_splits[0]);
            let c = &view.camera;
            let (forward, tan_y) = ((c.target - c.eye).normalize(), (c.fov_y_deg.to_radians() / 2.0).tan());
            let right = forward.cross(c.up).normalize();
            let up = right.cross(forward);
            let mut checked = 0;
            for y in (0..view.height).step_by(4) {
                for x in (0..view.width).step_by(4) {
                    let sx = (2.0 * (x as f32 + 0.5) / view.width as f32 - 1.0) * tan_y * 128.0 / 96.0;
                    let sy = (1.0 - 2.0 * (y as f32 + 0.5) / view.height as f32) * tan_y;
                    let ray = forward + right * sx + up * sy;
                    if ray.y >= 0.0 {
                        continue; // above the horizon
                    }
                    let t = -c.eye.y / ray.y;
                    let depth = t * ray.dot(forward);
                    if depth > c.far {
                        continue;
                    }
                    let p = c.eye + ray * t;
                    let layer = plan.layer_at(&layers, 0, p, &view_depth).unwrap();
                    let pixel = depth * 2.0 * tan_y / view.height as f32;
                    let texel = texel_size(layer, p);
                    assert!(
                        texel <= DETAIL_PIXELS * pixel,
                        "{light}: at {p} (depth {depth}), texels {texel} against pixels {pixel}"
                    );
                    checked += 1;
                }
            }
            assert!(checked > 400, "{checked}");
        }
    }

    /// Where the light's own maps are fine enough for every pixel the view sees, or the
    /// scene lies outside the view, no detail map is made (and so none rendered).
    #[test]
    fn a_view_that_needs_no_detail_maps_gets_none() {
        let (scene, mut view) = huge_plane("type = \"directional\"\ndirection = [-0.3, -1.0, -0.2]", 1.0);
        view.width = 32;
        view.height = 24;
        let plan = ShadowPlan::new(&scene);
        assert!(plan.fit(&view)[plan.own..].iter().all(|l| l.size == 0));
        let (scene, mut view) = huge_plane("type = \"directional\"\ndirection = [-0.3, -1.0, -0.2]", 1000.0);
        view.camera.target = view.camera.eye + Vec3::Y; // looking up, at the sky
        view.camera.up = Vec3::Z;
        assert!(ShadowPlan::new(&scene).fit(&view).iter().skip(1).all(|l| l.size == 0));
    }

    /// The budget: detail maps go to lights in order while all maps stay within 128 MiB.
    #[test]
    fn detail_maps_stay_within_the_budget() {
        let mut scene = scene_with(LightKind::Point { position: Vec3::new(0.0, 4.0, 0.0) });
        let light = scene.lights[0];
        scene.lights.extend(std::iter::repeat_n(light, 3));
        let plan = ShadowPlan::new(&scene);
        // Own maps 24 of 1024², then 3 each for two lights: 30 ≤ 32; a third would be 33.
        assert_eq!(plan.atlas_texels(), 30 << 20);
        let with: Vec<bool> = plan.lights.iter().map(|l| l.unwrap().detail.is_some()).collect();
        assert_eq!(with, [true, true, false, false]);
        assert_eq!(plan.warnings().len(), 2);
        assert!(plan.atlas_texels() <= DETAIL_BUDGET_TEXELS);
    }

    /// The nearest point of a triangle: against the nearest of a fine grid of the
    /// triangle's points (barycentric steps of 1/200), for points in each Voronoi region.
    #[test]
    fn nearest_point_on_a_triangle_matches_a_fine_search() {
        let (a, b, c) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.5, 1.5, 0.3));
        let n = 200;
        let grid: Vec<Vec3> = (0..=n)
            .flat_map(|i| (0..=n - i).map(move |j| (i, j)))
            .map(|(i, j)| a + (b - a) * (i as f32 / n as f32) + (c - a) * (j as f32 / n as f32))
            .collect();
        let points = [
            Vec3::new(-1.0, -1.0, 0.5), // corner a
            Vec3::new(3.0, -0.5, 0.0),  // corner b
            Vec3::new(0.5, 3.0, 1.0),   // corner c
            Vec3::new(1.0, -2.0, 0.2),  // edge ab
            Vec3::new(-1.0, 1.0, 0.0),  // edge ac
            Vec3::new(2.0, 1.5, 0.0),   // edge bc
            Vec3::new(0.8, 0.5, 2.0),   // above the inside
            Vec3::new(0.8, 0.5, -0.7),  // below the inside
        ];
        for p in points {
            let q = nearest_on_triangle(p, a, b, c);
            let best = grid.iter().map(|g| g.distance(p)).fold(f32::MAX, f32::min);
            assert!(
                (q.distance(p) - best).abs() < 0.01 && q.distance(p) <= best + 1e-5,
                "{p}: {q} at {} vs {best}",
                q.distance(p)
            );
        }
        // A triangle without area: its longest edge.
        let q = nearest_on_triangle(Vec3::new(1.0, 1.0, 0.0), a, b, Vec3::new(1.0, 0.0, 0.0));
        assert!(q.distance(Vec3::new(1.0, 0.0, 0.0)) < 1e-6, "{q}");
    }
}
