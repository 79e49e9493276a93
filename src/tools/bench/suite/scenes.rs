//! The suite's scenes: `lecture` from its embedded file, and the generators of the
//! others, each taking its sizes as parameters. Random choices come from a fixed-seed
//! [`Lcg`], so every build of a scene is bit-identical.

use std::f32::consts::{PI, TAU};
use std::path::Path;

use glam::{Mat4, Quat, Vec3};

use super::shapes::{
    append_box, append_cube_sphere, append_height_field, append_quad, append_translated, box_triangles,
    sphere_tessellation, sphere_triangles,
};
use super::{note_generated, MEDIUM_LIGHTS, MEDIUM_TRIANGLES, SCALING_PIXELS_TRIANGLES};
use crate::scene::{Camera, Light, LightKind, Material, Mesh, Object, Scene};

const LECTURE_TOML: &str = include_str!("../../../../examples/lecture.toml");
/// Triangles of `examples/lecture.toml`: a plane (2), the chair's ten cubes (12 each:
/// seat, back, four legs, two arm posts, two armrests) and a 64-segment sphere (64 · 62).
pub(super) const LECTURE_TRIANGLES: u64 = 2 + 10 * 12 + 64 * 62;
/// Lights of `examples/lecture.toml`: ambient, point, spot and directional.
pub(super) const LECTURE_LIGHTS: u32 = 4;
/// Lights of the `micro` scene ([`micro_grid`]): ambient, directional and point.
pub(super) const MICRO_LIGHTS: u32 = 3;
/// Lights of the `large` scene ([`large_with`]): ambient, point and spot.
pub(super) const LARGE_LIGHTS: u32 = 3;
/// Lights of the `scaling-triangles` scenes: ambient and two points.
pub(super) const SCALING_TRIANGLES_LIGHTS: u32 = 3;

/// `examples/lecture.toml`, embedded in the binary (it uses only built-in shapes), 800×600.
/// Its lights' shadows are off, so that every backend draws the same image (the pipeline
/// backend draws no shadows); `medium-shadows` measures what shadows cost.
pub fn lecture() -> crate::Result<Scene> {
    note_generated();
    let mut scene = crate::scene::parse(LECTURE_TOML, Path::new("examples/lecture.toml"))?;
    scene.remove_shadows();
    Ok(scene)
}

// ------------------------------------------------------------------ randomness ---

/// A 64-bit linear congruential generator (Knuth's MMIX constants) with a fixed seed:
/// deterministic, and enough for placing objects and lights.
#[derive(Clone, Debug)]
pub struct Lcg(u64);

impl Lcg {
    pub fn new(seed: u64) -> Lcg {
        let mut lcg = Lcg(seed ^ 0x9E37_79B9_7F4A_7C15);
        lcg.next_u32();
        lcg
    }

    pub fn next_u32(&mut self) -> u32 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 32) as u32
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: u32) -> u32 {
        ((self.next_u32() as u64 * n as u64) >> 32) as u32
    }
}

// ------------------------------------------------------------------- materials ---

/// Adds the suite's materials and returns their indices: red plastic, green matte,
/// blue gloss, gold, white, and a grey floor.
fn palette(scene: &mut Scene) -> [u32; 6] {
    let m = |ambient: [f32; 3], diffuse: [f32; 3], specular: f32, shininess: f32| {
        Material::phong(Vec3::from(ambient), Vec3::from(diffuse), Vec3::splat(specular), shininess)
    };
    [
        scene.add_material(m([0.25, 0.04, 0.04], [0.75, 0.14, 0.12], 0.6, 32.0)),
        scene.add_material(m([0.05, 0.2, 0.07], [0.2, 0.62, 0.25], 0.05, 4.0)),
        scene.add_material(m([0.04, 0.07, 0.25], [0.15, 0.3, 0.8], 0.9, 96.0)),
        scene.add_material(Material {
            ambient: Vec3::new(0.25, 0.2, 0.06),
            diffuse: Vec3::new(0.78, 0.6, 0.22),
            specular: Vec3::new(0.8, 0.7, 0.45),
            shininess: 48.0,
            ..crate::scene::DEFAULT_MATERIAL
        }),
        scene.add_material(m([0.25, 0.25, 0.25], [0.85, 0.85, 0.82], 0.3, 16.0)),
        scene.add_material(m([0.2, 0.2, 0.2], [0.5, 0.5, 0.52], 0.0, 0.0)),
    ]
}

// ------------------------------------------------------------- scene helpers ---

fn object(mesh: Mesh, model: Mat4, cull_back_faces: bool) -> Object {
    Object { mesh, model, cull_back_faces }
}

fn point_light(position: Vec3, intensity: Vec3) -> Light {
    Light {
        kind: LightKind::Point { position },
        ambient: Vec3::ZERO,
        diffuse: intensity,
        specular: intensity,
        range: None,
        shadows: None,
    }
}

fn ambient_light(level: f32) -> Light {
    Light::ambient(level)
}

// ------------------------------------------------------- the field (medium) ---

/// The `medium`, `many-lights` and `scaling-pixels` scenes: a field of columns of
/// stacked spheres and boxes on a tessellated floor, seen from above at an angle.
///
/// The layout (which column holds what) depends only on `cols`, `rows`, `spacing`,
/// `max_stack` and the fixed seed; `triangles` sets how finely the spheres, boxes and
/// floor are tessellated.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldParams {
    /// Columns across (x) and rows into the distance (−z).
    pub cols: u32,
    pub rows: u32,
    /// Distance between neighbouring columns.
    pub spacing: f32,
    /// Each column is a stack of 1 to `max_stack` objects.
    pub max_stack: u32,
    /// About how many triangles in all (floor included).
    pub triangles: u64,
    /// About the share of `triangles` that goes to the floor (it also takes up what the
    /// rounding of the shapes' tessellation leaves over).
    pub floor_share: f64,
    pub width: u32,
    pub height: u32,
    /// Point and spot lights (alternating), placed by the LCG above the field.
    pub lights: u32,
    pub camera: Camera,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum ItemKind {
    Sphere,
    Box,
}

#[derive(Clone, Copy, Debug)]
struct Item {
    kind: ItemKind,
    center: Vec3,
    /// Sphere radius, or box half-extent.
    size: f32,
    yaw: f32,
    material: usize,
}

/// How finely the field's shapes are tessellated: each item a cube-sphere or box of
/// `12 · divisions²` triangles, and the floor an `nx × nz`-quad grid.
#[derive(Clone, Debug)]
struct FieldTessellation {
    divisions: Vec<u32>,
    floor: (u32, u32),
}

impl FieldTessellation {
    fn triangles(&self) -> u64 {
        self.divisions.iter().map(|&d| box_triangles(d)).sum::<u64>() + 2 * self.floor.0 as u64 * self.floor.1 as u64
    }
}

impl FieldParams {
    /// The `medium` scene: FIELD_COLS × FIELD_ROWS columns, ~500 k triangles, 1920×1080.
    pub fn medium(lights: u32) -> FieldParams {
        let (cols, rows, spacing) = (FIELD_COLS, FIELD_ROWS, FIELD_SPACING);
        FieldParams {
            cols,
            rows,
            spacing,
            max_stack: FIELD_MAX_STACK,
            triangles: MEDIUM_TRIANGLES,
            floor_share: 0.1,
            width: 1920,
            height: 1080,
            lights,
            camera: FieldParams::camera_for(cols, rows, spacing, FIELD_PITCH_DEG, FIELD_DISTANCE),
        }
    }

    /// The `scaling-pixels` scenes: the medium layout and camera at ~100 k triangles.
    pub fn scaling_pixels(width: u32, height: u32) -> FieldParams {
        FieldParams { triangles: SCALING_PIXELS_TRIANGLES, width, height, ..FieldParams::medium(MEDIUM_LIGHTS) }
    }

    /// A camera looking at the middle of a `cols × rows` field, `pitch_deg` down from the
    /// horizontal, from `distance` times the field's depth away; 45° vertical field of
    /// view.
    pub fn camera_for(cols: u32, rows: u32, spacing: f32, pitch_deg: f32, distance: f32) -> Camera {
        let depth = rows as f32 * spacing;
        let width = cols as f32 * spacing;
        let target = Vec3::new(0.0, 0.0, -0.5 * depth);
        let (sin, cos) = pitch_deg.to_radians().sin_cos();
        let eye = target + Vec3::new(0.0, sin, cos) * distance * depth;
        Camera {
            eye,
            target,
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.5,
            far: (eye - target).length() + width + depth,
            ..Camera::default()
        }
    }

    /// Floor rectangle `(x0, x1, z0, z1)`: under the field, with a margin of one column.
    fn floor_extent(&self) -> (f32, f32, f32, f32) {
        let half_x = 0.5 * (self.cols + 1) as f32 * self.spacing;
        (-half_x, half_x, -(self.rows as f32 + 0.5) * self.spacing, 0.5 * self.spacing)
    }

    fn items(&self) -> Vec<Item> {
        let mut lcg = Lcg::new(0x5EED_F1E1D);
        let mut items = Vec::new();
        let g = self.spacing;
        for row in 0..self.rows {
            for col in 0..self.cols {
                let x = (col as f32 - 0.5 * (self.cols - 1) as f32 + lcg.range(-0.1, 0.1)) * g;
                let z = -(row as f32 + 0.5 + lcg.range(-0.1, 0.1)) * g;
                let stack = 1 + lcg.below(self.max_stack.max(1));
                let mut y = 0.0;
                for _ in 0..stack {
                    let kind = if lcg.below(2) == 0 { ItemKind::Sphere } else { ItemKind::Box };
                    // Boxes are a little smaller: their corners reach √3 of the half-extent.
                    let size = g * if kind == ItemKind::Sphere { lcg.range(0.28, 0.4) } else { lcg.range(0.22, 0.3) };
                    let material = lcg.below(5) as usize;
                    let yaw = lcg.range(0.0, TAU);
                    items.push(Item { kind, center: Vec3::new(x, y + size, z), size, yaw, material });
                    y += 2.0 * size;
                }
            }
        }
        items
    }

    /// Divisions per item are chosen by distance, as a renderer's level of detail would:
    /// an item's triangles cover about the same number of pixels wherever it stands
    /// (`divisions ∝ size / distance`, boxes × 1.38 since a box has 24 s² of surface to a
    /// sphere's 4π s²), and items wholly outside the view get the coarsest shape. The
    /// scale is set so that the shapes take `1 − floor_share` of the triangles; the floor
    /// takes what is left. Visibility is judged in a 16:9 view whatever the image size,
    /// so the `scaling-pixels` scenes all hold the same geometry.
    fn tessellation(&self, items: &[Item]) -> FieldTessellation {
        let view_proj = self.camera.view_proj(16, 9);
        let focal = 1.0 / (0.5 * self.camera.fov_y_deg).to_radians().tan();
        let weights: Vec<f64> = items
            .iter()
            .map(|item| {
                let clip = view_proj * item.center.extend(1.0);
                // The NDC radius of the item's bounding sphere (√3 · size at most; x is
                // scaled less than y, so this errs toward visible).
                let reach = 1.75 * item.size * focal / clip.w.max(1e-3);
                let inside = |ndc: f32| ndc.abs() < 1.0 + reach;
                if clip.w <= 0.0 || !inside(clip.x / clip.w) || !inside(clip.y / clip.w) {
                    return 0.0;
                }
                let kind = if item.kind == ItemKind::Box { 1.38 } else { 1.0 };
                (kind * item.size / (item.center - self.camera.eye).length()) as f64
            })
            .collect();
        let budget = self.triangles as f64;
        let shapes = budget * (1.0 - self.floor_share);
        // Σ 12 (k w)² = shapes.
        let sum_w2: f64 = weights.iter().map(|w| w * w).sum();
        let k = (shapes / (12.0 * sum_w2.max(1e-12))).sqrt();
        let divisions: Vec<u32> = weights.iter().map(|w| ((k * w).round() as u32).max(1)).collect();
        let used: u64 = divisions.iter().map(|&d| box_triangles(d)).sum();
        let floor_quads = (budget - used as f64).max(0.01 * budget) / 2.0;
        // Square-ish cells over the floor's rectangle, `floor_quads` in all.
        let (x0, x1, z0, z1) = self.floor_extent();
        let aspect = ((x1 - x0) / (z1 - z0)) as f64;
        let nx = ((floor_quads * aspect).sqrt().round() as u32).max(1);
        let nz = ((floor_quads / nx as f64).round() as u32).max(1);
        FieldTessellation { divisions, floor: (nx, nz) }
    }

    /// The exact triangle count of [`field`] with these parameters, without building it.
    pub fn triangle_count(&self) -> u64 {
        self.tessellation(&self.items()).triangles()
    }
}

/// The field of the `medium` scene: columns across and rows deep, their spacing and
/// the tallest stack; the camera's pitch and its distance in field depths.
pub const FIELD_COLS: u32 = 24;
pub const FIELD_ROWS: u32 = 16;
pub const FIELD_SPACING: f32 = 2.0;
pub const FIELD_MAX_STACK: u32 = 6;
pub const FIELD_PITCH_DEG: f32 = 30.0;
pub const FIELD_DISTANCE: f32 = 0.75;

/// The `medium` scene with `lights` point and spot lights (`many-lights-N` has N),
/// 1920×1080, ~500 k triangles.
///
/// Triangle size on screen: the camera has a 45° vertical field of view, so at 1080
/// rows one unit at distance d spans f / d pixels, f = 540 / tan 22.5° ≈ 1304. The level
/// of detail gives an item of size r at distance d `n = k · r / d` divisions, so the
/// half of a sphere facing the camera, 6 n² triangles over π r² (f / d)² pixels, has
/// triangles of π f² / (6 k²) pixels wherever it stands; 450 k shape triangles over this
/// layout give k ≈ 207, so ≈ 21 px (boxes alike, ≈ 0.56 f² / k² ≈ 22 px; the floor's
/// cells are larger). Foreshortening near silhouettes spreads them: a sample projected
/// with `camera.view_proj` has median 27 px, 10th–90th percentile 8–52 px (the unit test
/// `medium_triangles_are_10_to_100_px` checks the median). 499 944 triangles, 1360
/// objects.
pub fn medium(lights: u32) -> Scene {
    field(&FieldParams::medium(lights))
}

/// The `medium` scene with shadows from every light (its point lights six maps each, its
/// spots one or six by their cutoff), at the default map size and bias.
pub fn medium_shadows() -> Scene {
    let mut scene = medium(MEDIUM_LIGHTS);
    scene.lights.iter_mut().for_each(|l| l.shadows = Some(crate::scene::Shadows::default()));
    scene
}

/// The sides of the `textured` scene's textures and how many of each: 256 textures,
/// 72.7 M texels with their mipmaps.
pub const TEXTURED_SIDES: [(u32, u32); 4] = [(256, 192), (512, 48), (1024, 12), (2048, 4)];

/// The `medium` scene with every object textured: each object's material gets a diffuse
/// map, one of `TEXTURED_SIDES`' textures in turn, generated here (a checkerboard of
/// eight squares a side, each square a colour of its own, with fine stripes), at texture
/// coordinates projected from the object's positions (`(x + z, y) / 2`, so a map repeats
/// every two units), sampled trilinearly with repeat.
pub fn textured() -> Scene {
    let mut scene = medium(MEDIUM_LIGHTS);
    let mut lcg = Lcg::new(0x7E57_0FED);
    let sides: Vec<u32> = TEXTURED_SIDES.iter().flat_map(|&(side, n)| std::iter::repeat_n(side, n as usize)).collect();
    let colours: Vec<[[u8; 3]; 2]> =
        sides.iter().map(|_| [0, 1].map(|_| [0, 1, 2].map(|_| 40 + lcg.below(200) as u8))).collect();
    let textures: Vec<crate::scene::Texture> = {
        use rayon::prelude::*;
        (sides.par_iter().zip(&colours).enumerate())
            .map(|(i, (&side, pair))| {
                let square = (side / 8).max(1);
                let texels = (0..side * side)
                    .map(|k| {
                        let (x, y) = (k % side, k / side);
                        let c = pair[((x / square + y / square) % 2) as usize];
                        let stripe = if (x + y) % 16 < 2 { 0.75 } else { 1.0 };
                        let [r, g, b] = c.map(|v| (v as f32 * stripe) as u8);
                        [r, g, b, 255]
                    })
                    .collect();
                crate::scene::Texture::from_texels(&format!("textured scene texture {i}"), side, side, texels)
                    .expect("sides within the limit")
            })
            .collect()
    };
    let first_material = scene.materials.len();
    let base = scene.materials.clone();
    for (i, texture) in textures.into_iter().enumerate() {
        let t = scene.add_texture(texture);
        let factors = base[i % base.len()];
        scene.add_material(Material { diffuse_map: Some(crate::scene::TextureMap::new(t)), ..factors });
    }
    for (i, object) in scene.objects.iter_mut().enumerate() {
        let material = (first_material + i % sides.len()) as u32;
        let mesh = &mut object.mesh;
        mesh.tri_material.iter_mut().for_each(|m| *m = material);
        mesh.uvs = mesh.positions.iter().map(|p| glam::Vec2::new(p.x + p.z, p.y) * 0.5).collect();
    }
    scene
}

/// A `scaling-pixels` scene: the medium layout at ~100 k triangles and 8 lights, at
/// `width × height` (same camera; the aspect follows the size).
pub fn scaling_pixels(width: u32, height: u32) -> Scene {
    field(&FieldParams::scaling_pixels(width, height))
}

/// Builds the field scene of `params`.
pub fn field(params: &FieldParams) -> Scene {
    note_generated();
    let mut scene = Scene {
        width: params.width,
        height: params.height,
        background: Vec3::new(0.04, 0.04, 0.06),
        camera: params.camera,
        ..Scene::default()
    };
    let materials = palette(&mut scene);
    let items = params.items();
    let t = params.tessellation(&items);

    // One object per item, each a unit shape (in the item's material, at its level of
    // detail) under its model transform, so the per-object path of every backend is
    // exercised. Objects with the same shape share one generated mesh (cloned).
    let mut shapes: std::collections::HashMap<(ItemKind, usize, u32), Mesh> = std::collections::HashMap::new();
    scene.objects.reserve(items.len() + 1);
    let mut floor = Mesh::default();
    append_height_field(&mut floor, params.floor_extent(), t.floor, |_, _| (0.0, Vec3::Y), |_, _| materials[5]);
    scene.objects.push(object(floor, Mat4::IDENTITY, true));
    for (item, &divisions) in items.iter().zip(&t.divisions) {
        let mesh = shapes.entry((item.kind, item.material, divisions)).or_insert_with(|| {
            let mut mesh = Mesh::default();
            let m = materials[item.material];
            match item.kind {
                ItemKind::Sphere => append_cube_sphere(&mut mesh, Vec3::ZERO, 1.0, divisions, m),
                ItemKind::Box => append_box(&mut mesh, Vec3::ZERO, Vec3::ONE, divisions, m),
            }
            mesh
        });
        let model =
            Mat4::from_scale_rotation_translation(Vec3::splat(item.size), Quat::from_rotation_y(item.yaw), item.center);
        scene.objects.push(object(mesh.clone(), model, true));
    }
    scene.lights = field_lights(params);
    scene
}

/// The point and spot lights' intensities of a field scene add up to this much per
/// unit of floor area, however many there are (a light carries the total divided by
/// their count), so the image's overall brightness stays about the same from 1 to 1024
/// lights. (Spread evenly, point lights of total intensity I over an area A light an
/// unoccluded floor with about 2π I / A, the integral of cos θ / d² over the plane;
/// half of the lights are spots with 30–50° cones, which add much less.) 0.6 was tuned
/// on preview renders: the field is well lit, and under 10 % of the pixels saturate
/// even with 1024 lights.
pub const FIELD_INTENSITY_PER_AREA: f32 = 0.6;

impl FieldParams {
    /// Sum of the intensities of the field's point and spot lights.
    pub fn total_light_intensity(&self) -> f32 {
        let (x0, x1, z0, z1) = self.floor_extent();
        FIELD_INTENSITY_PER_AREA * (x1 - x0) * (z1 - z0)
    }

    /// The highest any stacked item can reach.
    fn stack_top(&self) -> f32 {
        self.max_stack as f32 * 2.0 * 0.4 * self.spacing
    }
}

/// `params.lights` lights above the field, alternating point and spot (spots aim
/// down, give or take 20°). They share [`FieldParams::total_light_intensity`] equally
/// and hang above the tallest possible stack, the higher the fewer there are, so that
/// the brightest spot under one stays near 1 (intensity falls off as 1/d²).
fn field_lights(params: &FieldParams) -> Vec<Light> {
    let n = params.lights;
    let mut lcg = Lcg::new(0x11_6475 ^ n as u64);
    let (x0, x1, z0, z1) = params.floor_extent();
    let per_light = params.total_light_intensity() / n.max(1) as f32;
    let clearance = (per_light / 1.2).sqrt();
    let top = params.stack_top();
    (0..n)
        .map(|i| {
            let y = top + 0.5 + clearance * lcg.range(0.85, 1.15);
            let position = Vec3::new(lcg.range(x0, x1), y, lcg.range(z0, z1));
            let tint = Vec3::new(lcg.range(0.8, 1.0), lcg.range(0.8, 1.0), lcg.range(0.8, 1.0));
            let intensity = tint * per_light;
            // Where the light has fallen below 1/512 of full scale (docs/lighting-model.md).
            let range = Some((512.0 * (2.0 * intensity).max_element()).sqrt());
            if i % 2 == 0 {
                Light { range, ..point_light(position, intensity) }
            } else {
                let aim = Vec3::new(lcg.range(-0.35, 0.35), -1.0, lcg.range(-0.35, 0.35)).normalize();
                Light {
                    kind: LightKind::Spot {
                        position,
                        direction: aim,
                        cutoff_deg: lcg.range(30.0, 50.0),
                        exponent: lcg.range(2.0, 10.0),
                        inner_cutoff_deg: None,
                    },
                    ambient: Vec3::ZERO,
                    diffuse: intensity,
                    specular: intensity,
                    range,
                    shadows: None,
                }
            }
        })
        .collect()
}

// -------------------------------------------------------------------- coverage ---

/// Side of the `coverage` scenes' square image, the size dataset renders often use.
pub const COVERAGE_SIZE: u32 = 1024;
/// `(around, rings)` of the coverage scenes' UV sphere: 2 · 256 · 126 = 64 512 triangles.
pub const COVERAGE_SPHERE: (u32, u32) = (256, 127);
/// Vertical field of view of the coverage scenes' camera, in degrees.
pub const COVERAGE_FOV_DEG: f32 = 40.0;

/// A `coverage` scene: one UV sphere of radius 1 (64 512 triangles) in the middle of a
/// 1024² image, as far from the camera as makes its outline cover `share` of the image
/// (0.05 for 5 %), under an ambient and a point light: the frame of a dataset render,
/// most of it background. `share = 0` is the `empty` scene: the same sphere and
/// lights, the camera turned away, nothing in view.
///
/// A sphere of radius r seen from distance d at the image centre has a circular outline
/// of angular radius asin(r / d), whose radius on the image is tan(asin(r / d)) in units
/// of the focal length; with the half-height tan(fov / 2) in the same units, the outline
/// covers π tan²(asin(r / d)) / (4 tan²(fov / 2)) of a square image.
pub fn coverage(share: f32) -> Scene {
    note_generated();
    let half = (0.5 * COVERAGE_FOV_DEG).to_radians().tan();
    let tan_outline = 2.0 * half * (share.max(0.0) / PI).sqrt();
    let distance = if share > 0.0 { 1.0 / tan_outline.atan().sin() } else { 5.0 };
    let eye = Vec3::new(0.0, 0.0, distance);
    let target = if share > 0.0 { Vec3::ZERO } else { Vec3::new(0.0, 0.0, 2.0 * distance) };
    let mut scene = Scene {
        width: COVERAGE_SIZE,
        height: COVERAGE_SIZE,
        background: Vec3::new(0.1, 0.1, 0.12),
        camera: Camera {
            eye,
            target,
            up: Vec3::Y,
            fov_y_deg: COVERAGE_FOV_DEG,
            near: 0.1,
            far: 4.0 * distance,
            ..Camera::default()
        },
        ..Scene::default()
    };
    let material = scene.add_material(Material {
        ambient: Vec3::new(0.8, 0.75, 0.65),
        diffuse: Vec3::new(0.8, 0.75, 0.65),
        specular: Vec3::splat(0.3),
        shininess: 20.0,
        ..crate::scene::DEFAULT_MATERIAL
    });
    let (around, rings) = COVERAGE_SPHERE;
    scene.objects.push(object(Mesh::uv_sphere(around, rings, material), Mat4::IDENTITY, true));
    scene.lights = vec![ambient_light(0.1), point_light(Vec3::new(3.0, 4.0, 3.0 + distance), Vec3::splat(30.0))];
    scene
}

// ------------------------------------------------------------------ many lamps ---

/// Columns and rows of the `many-lamps` field: 144 spheres and boxes, one to a cell.
pub const LAMP_FIELD: u32 = 12;
/// Triangles of the `many-lamps` scenes.
pub const LAMP_TRIANGLES: u64 = 200_000;
/// Each lamp's intensity (diffuse and specular, before its tint): the same however many
/// lamps there are, as real lamps are.
pub const LAMP_INTENSITY: f32 = 0.5;
/// Each lamp's `range`: about three times an object's radius (0.56 to 0.8).
pub const LAMP_RANGE: f32 = 2.0;
/// Heights of the lamps above the floor: among the objects (their tops reach 1.6).
pub const LAMP_HEIGHTS: (f32, f32) = (0.3, 2.0);

/// The `many-lamps` layout: the field of `medium` on a 12 × 12 grid, one object a cell, at
/// 1920×1080.
pub fn lamp_field_params() -> FieldParams {
    let (cols, rows, spacing) = (LAMP_FIELD, LAMP_FIELD, FIELD_SPACING);
    FieldParams {
        cols,
        rows,
        spacing,
        max_stack: 1,
        triangles: LAMP_TRIANGLES,
        floor_share: 0.1,
        width: 1920,
        height: 1080,
        lights: 0,
        camera: FieldParams::camera_for(cols, rows, spacing, FIELD_PITCH_DEG, 1.0),
    }
}

/// A `many-lamps` scene: the field under `lamps` point lights of fixed intensity
/// ([`LAMP_INTENSITY`]), each with a [`LAMP_RANGE`] of a few object sizes, scattered
/// among the objects, plus a dim ambient and a dim directional light so that the unlit
/// field stays visible: the scenes of tiled and clustered shading, where each lamp lights
/// its neighbourhood and more lamps light more of the field. (The `many-lights` scenes
/// split one intensity between their lights instead, so that every light reaches nearly
/// every pixel: their worst case.)
pub fn many_lamps(lamps: u32) -> Scene {
    let params = lamp_field_params();
    let mut scene = field(&params);
    let mut lcg = Lcg::new(0x1A3F_5EED ^ lamps as u64);
    let (x0, x1, z0, z1) = params.floor_extent();
    let moon = Light {
        kind: LightKind::Directional { direction: Vec3::new(0.3, -1.0, -0.4).normalize() },
        ambient: Vec3::ZERO,
        diffuse: Vec3::splat(0.15),
        specular: Vec3::ZERO,
        range: None,
        shadows: None,
    };
    scene.lights = vec![ambient_light(0.05), moon];
    scene.lights.extend((0..lamps).map(|_| {
        let position = Vec3::new(lcg.range(x0, x1), lcg.range(LAMP_HEIGHTS.0, LAMP_HEIGHTS.1), lcg.range(z0, z1));
        let tint = Vec3::new(lcg.range(0.6, 1.0), lcg.range(0.6, 1.0), lcg.range(0.6, 1.0));
        Light { range: Some(LAMP_RANGE), ..point_light(position, tint * LAMP_INTENSITY) }
    }));
    scene
}

// ----------------------------------------------------------------------- micro ---

/// Quads of the `micro` height field, across (x) and down (z): 16:9 like the image.
pub const MICRO_GRID: (u32, u32) = (1408, 792);

/// The `micro` scene: a 1408 × 792-quad wavy height field (2.23 M triangles) seen
/// straight from above, filling the 1920×1080 screen edge to edge. The grid spans 2 %
/// more than the view at y = 0, so each quad covers (1920 · 1.02 / 1408)² ≈ 1.93 px and
/// a triangle ≈ 0.97 px.
pub fn micro() -> Scene {
    micro_grid(MICRO_GRID.0, MICRO_GRID.1)
}

/// The `micro` scene with an `nx × nz`-quad grid (2 · nx · nz triangles) over the same
/// area.
pub fn micro_grid(nx: u32, nz: u32) -> Scene {
    note_generated();
    let (width, height) = (1920u32, 1080u32);
    let camera_height = 10.0f32;
    let fov_y_deg = 45.0f32;
    let half_z = camera_height * (0.5 * fov_y_deg).to_radians().tan() * 1.02;
    let half_x = half_z * width as f32 / height as f32;
    let mut scene = Scene {
        width,
        height,
        background: Vec3::new(0.5, 0.0, 0.5), // never visible
        camera: Camera {
            eye: Vec3::new(0.0, camera_height, 0.0),
            target: Vec3::ZERO,
            up: Vec3::NEG_Z,
            fov_y_deg,
            near: 1.0,
            far: 2.0 * camera_height,
            ..Camera::default()
        },
        ..Scene::default()
    };
    let materials = palette(&mut scene);
    // Two wave trains, 0.12 units high at most (≈ 1 % of the camera's height, so the
    // troughs, 1 % farther away, still fill the view), with analytic normals.
    let (a1, w1, w2) = (0.07f32, 2.3f32, 1.7f32);
    let (a2, w3, w4) = (0.05f32, 3.1f32, -2.2f32);
    let surface = |x: f32, z: f32| {
        let (s1, c1) = (w1 * x).sin_cos();
        let (s2, c2) = (w2 * z).sin_cos();
        let (s3, c3) = (w3 * x + w4 * z).sin_cos();
        let y = a1 * s1 * c2 + a2 * s3;
        let dx = a1 * w1 * c1 * c2 + a2 * w3 * c3;
        let dz = -a1 * w2 * s1 * s2 + a2 * w4 * c3;
        (y, Vec3::new(-dx, 1.0, -dz).normalize())
    };
    let bands = [materials[0], materials[2], materials[3], materials[4]];
    let material = |i: u32, j: u32| bands[((i * 8 / nx.max(1)) + (j * 4 / nz.max(1))) as usize % bands.len()];
    let mut mesh = Mesh::default();
    append_height_field(&mut mesh, (-half_x, half_x, -half_z, half_z), (nx, nz), surface, material);
    scene.objects.push(object(mesh, Mat4::IDENTITY, true));
    scene.lights = vec![
        ambient_light(0.1),
        Light {
            kind: LightKind::Directional { direction: Vec3::new(-0.5, -1.0, -0.3).normalize() },
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(0.5),
            specular: Vec3::splat(0.5),
            range: None,
            shadows: None,
        },
        point_light(Vec3::new(4.0, 4.0, 2.0), Vec3::splat(6.0)),
    ];
    scene
}

// ----------------------------------------------------------------------- large ---

/// Quads (two triangles each) and single triangles of the `large` scene: 40 triangles.
pub const LARGE_QUADS: u32 = 16;
pub const LARGE_SINGLES: u32 = 8;

/// The `large` scene: 16 quads and 8 single triangles, 40 triangles in all, 1920×1080,
/// at depths from 5 to 18 units, each with half-axes of 70–130 % of the view's
/// half-height at its depth, tilted up to 50° and turned in the image plane at random,
/// all facing the camera, overlapping: a median triangle covers ~20 % of the screen.
pub fn large() -> Scene {
    large_with(LARGE_QUADS, LARGE_SINGLES)
}

/// The `large` scene with `quads` quads and `singles` single triangles
/// (`2 · quads + singles` triangles).
pub fn large_with(quads: u32, singles: u32) -> Scene {
    note_generated();
    let (width, height) = (1920u32, 1080u32);
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 10.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.5,
        far: 60.0,
        ..Camera::default()
    };
    let mut scene = Scene { width, height, background: Vec3::new(0.05, 0.05, 0.08), camera, ..Scene::default() };
    let materials = palette(&mut scene);
    let tan_half = (0.5 * camera.fov_y_deg).to_radians().tan();
    let aspect = width as f32 / height as f32;
    let mut lcg = Lcg::new(0x1A_46E);
    let mut mesh = Mesh::default();
    let count = quads + singles;
    for k in 0..count {
        // Far to near, so the nearer shapes are drawn last (it doesn't matter to a
        // depth-tested renderer, but keeps the order easy to picture).
        let d = 18.0 - 13.0 * k as f32 / count.max(2).saturating_sub(1) as f32;
        let (half_h, half_w) = (d * tan_half, d * tan_half * aspect);
        let center = camera.eye + Vec3::new(lcg.range(-0.35, 0.35) * half_w, lcg.range(-0.35, 0.35) * half_h, -d);
        let rotation = Quat::from_rotation_y(lcg.range(-50.0, 50.0).to_radians())
            * Quat::from_rotation_x(lcg.range(-50.0, 50.0).to_radians())
            * Quat::from_rotation_z(lcg.range(-PI, PI));
        let u = rotation * (Vec3::X * half_h * lcg.range(0.7, 1.3));
        let v = rotation * (Vec3::Y * half_h * lcg.range(0.7, 1.3));
        let material = materials[k as usize % 5];
        if (k + 1) * singles / count > k * singles / count {
            // A single triangle: -u-v, +u-v, +v (counter-clockwise, facing u × v).
            let corners = [center - u - v, center + u - v, center + v];
            mesh.push_flat_triangle(corners, u.cross(v).normalize(), material);
        } else {
            append_quad(&mut mesh, center, u, v, material);
        }
    }
    scene.objects.push(object(mesh, Mat4::IDENTITY, false));
    scene.lights = vec![
        ambient_light(0.12),
        point_light(Vec3::new(4.0, 5.0, 6.0), Vec3::splat(20.0)),
        Light {
            kind: LightKind::Spot {
                position: Vec3::new(-5.0, 4.0, 8.0),
                direction: (Vec3::new(0.0, 0.0, -2.0) - Vec3::new(-5.0, 4.0, 8.0)).normalize(),
                cutoff_deg: 30.0,
                exponent: 4.0,
                inner_cutoff_deg: None,
            },
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(60.0),
            specular: Vec3::splat(60.0),
            range: None,
            shadows: None,
        },
    ];
    scene
}

// ----------------------------------------------------------- scaling-triangles ---

/// Spheres of the `scaling-triangles` grid: 16 across, 9 high.
pub const SCALING_GRID: (u32, u32) = (16, 9);

/// `(around, rings)` of each sphere of `scaling_triangles(n)`.
fn scaling_tessellation(n: u64) -> (u32, u32) {
    sphere_tessellation(n / (SCALING_GRID.0 * SCALING_GRID.1) as u64)
}

/// The exact triangle count of [`scaling_triangles`]`(n)`.
pub fn scaling_triangles_count(n: u64) -> u64 {
    let (around, rings) = scaling_tessellation(n);
    (SCALING_GRID.0 * SCALING_GRID.1) as u64 * sphere_triangles(around, rings)
}

/// A `scaling-triangles` scene: a 16 × 9 grid of unit spheres, 2.2 apart, filling most
/// of the 1920×1080 view from the same camera at every `n`; only their tessellation
/// changes, so that the grid holds `n` triangles (within a few per cent: 10 k is 10 080).
/// Each sphere is a copy of one [`Mesh::uv_sphere`], and all are one object, copied
/// straight into its arrays (10 M triangles take about 300 MB).
pub fn scaling_triangles(n: u64) -> Scene {
    note_generated();
    let (cols, rows) = SCALING_GRID;
    let spacing = 2.2f32;
    let mut scene = Scene {
        width: 1920,
        height: 1080,
        background: Vec3::new(0.05, 0.05, 0.08),
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 26.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 1.0,
            far: 60.0,
            ..Camera::default()
        },
        ..Scene::default()
    };
    let materials = palette(&mut scene);
    let (around, rings) = scaling_tessellation(n);
    let sphere = Mesh::uv_sphere(around, rings, 0);
    let spheres = (cols * rows) as usize;
    let mut mesh = Mesh::default();
    mesh.reserve_exact(spheres * sphere.positions.len(), spheres * sphere.indices.len());
    for row in 0..rows {
        for col in 0..cols {
            let center = Vec3::new(
                (col as f32 - 0.5 * (cols - 1) as f32) * spacing,
                (row as f32 - 0.5 * (rows - 1) as f32) * spacing,
                0.0,
            );
            let material = materials[((row + 2 * col) % 5) as usize];
            append_translated(&mut mesh, &sphere, center, material);
        }
    }
    scene.objects.push(object(mesh, Mat4::IDENTITY, true));
    scene.lights = vec![
        ambient_light(0.1),
        point_light(Vec3::new(-12.0, 9.0, 20.0), Vec3::splat(300.0)),
        point_light(Vec3::new(14.0, -5.0, 18.0), Vec3::splat(200.0)),
    ];
    scene
}

// ----------------------------------------------------------------------- tests ---

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::bench::suite::tests::within;

    /// Unit normals, finite positions, valid indices and materials, unit light directions,
    /// and every vertex strictly between the camera's near and far planes.
    fn check_scene(scene: &Scene) {
        assert!(!scene.objects.is_empty());
        for m in &scene.materials {
            for c in [m.ambient, m.diffuse, m.specular] {
                assert!(c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all(), "{m:?}");
            }
            assert!((0.0..=128.0).contains(&m.shininess), "{m:?}");
        }
        let cam = scene.camera;
        let forward = (cam.target - cam.eye).normalize();
        for o in &scene.objects {
            let mesh = &o.mesh;
            assert_eq!(mesh.positions.len(), mesh.normals.len());
            assert_eq!(mesh.indices.len(), mesh.tri_material.len());
            assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));
            assert!(mesh.indices.iter().flatten().all(|&i| (i as usize) < mesh.positions.len()));
            assert!(mesh.tri_material.iter().all(|&m| (m as usize) < scene.materials.len()));
            for p in &mesh.positions {
                let world = o.model.transform_point3(*p);
                assert!(world.is_finite());
                let depth = (world - cam.eye).dot(forward);
                assert!(depth > cam.near && depth < cam.far, "{world} at depth {depth} outside the camera's range");
            }
        }
        for l in &scene.lights {
            match l.kind {
                LightKind::Spot { direction, .. } | LightKind::Directional { direction } => {
                    assert!((direction.length() - 1.0).abs() < 1e-5)
                }
                _ => {}
            }
        }
    }

    /// The projected areas in pixels of every `stride`-th triangle whose centroid lies
    /// on screen, and the share of sampled triangles that did.
    fn projected_areas(scene: &Scene, stride: usize) -> (Vec<f32>, f32) {
        let (w, h) = (scene.width as f32, scene.height as f32);
        let view_proj = scene.camera.view_proj(scene.width, scene.height);
        let (mut areas, mut sampled) = (Vec::new(), 0usize);
        let mut k = 0usize;
        for o in &scene.objects {
            let mvp = view_proj * o.model;
            for t in &o.mesh.indices {
                k += 1;
                if !k.is_multiple_of(stride) {
                    continue;
                }
                sampled += 1;
                let clip = t.map(|i| mvp * o.mesh.positions[i as usize].extend(1.0));
                if clip.iter().any(|c| c.w <= 0.0) {
                    continue;
                }
                let px = clip.map(|c| glam::Vec2::new((c.x / c.w * 0.5 + 0.5) * w, (0.5 - c.y / c.w * 0.5) * h));
                let centroid = (px[0] + px[1] + px[2]) / 3.0;
                if centroid.x < 0.0 || centroid.y < 0.0 || centroid.x > w || centroid.y > h {
                    continue;
                }
                areas.push(0.5 * (px[1] - px[0]).perp_dot(px[2] - px[0]).abs());
            }
        }
        let on_screen = areas.len() as f32 / sampled.max(1) as f32;
        (areas, on_screen)
    }

    fn median(mut v: Vec<f32>) -> f32 {
        v.sort_by(f32::total_cmp);
        v[v.len() / 2]
    }

    #[test]
    fn lecture_builds_from_the_embedded_file() {
        let scene = lecture().unwrap();
        assert_eq!((scene.width, scene.height), (800, 600));
        assert_eq!(scene.triangle_count() as u64, LECTURE_TRIANGLES);
        assert_eq!(scene.lights.len(), 4);
    }

    #[test]
    fn small_scenes_are_valid_and_match_their_hints() {
        let large = large();
        check_scene(&large);
        assert_eq!(large.triangle_count(), 40);
        assert!(large.lights.len() >= 2);

        for n in [10_000u64, 100_000] {
            let scene = scaling_triangles(n);
            check_scene(&scene);
            assert_eq!(scene.triangle_count() as u64, scaling_triangles_count(n));
            assert!(within(scene.triangle_count() as u64, n, 0.05));
        }

        let micro = micro_grid(64, 36);
        check_scene(&micro);
        assert_eq!(micro.triangle_count(), 2 * 64 * 36);

        for (w, h) in [(256, 256), (3840, 2160)] {
            let params = FieldParams::scaling_pixels(w, h);
            let scene = field(&params);
            check_scene(&scene);
            assert_eq!((scene.width, scene.height), (w, h));
            assert_eq!(scene.triangle_count() as u64, params.triangle_count());
            assert!(within(scene.triangle_count() as u64, SCALING_PIXELS_TRIANGLES, 0.05));
            assert_eq!(scene.lights.len() as u32, MEDIUM_LIGHTS);
        }
    }

    #[test]
    fn many_lights_have_the_named_count_and_constant_total() {
        for n in [1u32, 8, 64] {
            let lights = field_lights(&FieldParams::medium(n));
            assert_eq!(lights.len() as u32, n);
            assert!(lights.iter().all(|l| matches!(l.kind, LightKind::Point { .. } | LightKind::Spot { .. })));
            let params = FieldParams::medium(n);
            let expected = params.total_light_intensity();
            let total: f32 = lights.iter().map(|l| l.diffuse.max_element()).sum();
            assert!(total <= expected * 1.001 && total > 0.75 * expected, "{total} vs {expected}");
            // Above every stack.
            let top = params.stack_top();
            assert!(lights.iter().all(|l| match l.kind {
                LightKind::Point { position } | LightKind::Spot { position, .. } => position.y > top,
                _ => false,
            }));
        }
    }

    #[test]
    fn medium_triangles_are_10_to_100_px() {
        let scene = medium(MEDIUM_LIGHTS);
        check_scene(&scene);
        assert!(within(scene.triangle_count() as u64, MEDIUM_TRIANGLES, 0.05), "{}", scene.triangle_count());
        assert_eq!(scene.lights.len() as u32, MEDIUM_LIGHTS);
        let (areas, on_screen) = projected_areas(&scene, 50);
        let m = median(areas);
        assert!((10.0..=100.0).contains(&m), "median projected triangle area {m} px");
        assert!(on_screen > 0.7, "only {on_screen} of the triangles are on screen");
    }

    #[test]
    fn micro_triangles_are_a_pixel_or_less_and_fill_the_screen() {
        // A coarser grid over the same area: its triangles are (1408/176)² = 64 times
        // larger than micro's.
        let scene = micro_grid(176, 99);
        check_scene(&scene);
        let (areas, on_screen) = projected_areas(&scene, 1);
        let mean = areas.iter().sum::<f32>() / areas.len() as f32;
        let scale = (176.0 * 99.0) / (MICRO_GRID.0 as f32 * MICRO_GRID.1 as f32);
        assert!(mean * scale <= 1.0 && mean * scale > 0.8, "micro's mean triangle: {} px", mean * scale);
        assert!(on_screen > 0.9);
        // The view's corners and edge midpoints all see the surface.
        let inv = scene.camera.view_proj(scene.width, scene.height).inverse();
        let mesh = &scene.objects[0].mesh;
        let (min, max) = mesh.positions.iter().fold((Vec3::MAX, Vec3::MIN), |(a, b), p| (a.min(*p), b.max(*p)));
        for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (0.0, 1.0), (1.0, 0.0)] {
            let near = inv.project_point3(Vec3::new(x, y, 0.0));
            let far = inv.project_point3(Vec3::new(x, y, 1.0));
            // Where the ray reaches the lowest point of the surface.
            let s = (near.y - min.y) / (near.y - far.y);
            let hit = near + (far - near) * s;
            assert!(hit.x >= min.x && hit.x <= max.x && hit.z >= min.z && hit.z <= max.z, "{hit} misses");
        }
    }

    #[test]
    fn large_triangles_cover_much_of_the_screen() {
        let scene = large();
        let (areas, _) = projected_areas(&scene, 1);
        let screen = (scene.width * scene.height) as f32;
        assert!(areas.len() >= 20, "{} triangles on screen", areas.len());
        assert!(median(areas) > 0.1 * screen);
    }

    #[test]
    fn scaling_triangles_cover_the_same_area() {
        // The spheres' outlines are the same at every n, so the projected area of the
        // front faces barely changes.
        let front = |n: u64| {
            let scene = scaling_triangles(n);
            let (areas, _) = projected_areas(&scene, 1);
            areas.iter().sum::<f32>() / 2.0
        };
        let (a, b) = (front(10_000), front(100_000));
        assert!((a / b - 1.0).abs() < 0.1, "{a} vs {b}");
        assert!(b > 0.4 * 1920.0 * 1080.0);
    }
}
