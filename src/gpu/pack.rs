//! The scene packed into the arrays the GPU passes read: vertices, indices, materials,
//! objects and lights as [`structs`](super::structs) lays them out, lights grouped by kind,
//! and each shadow-casting light given its maps' numbers.

use glam::Mat4;

use crate::gpu::constants as sc;
use crate::gpu::structs::{self, SceneConstants, ShadowLayer, ViewConstants};
use crate::scene::{normal_matrix, Light, LightKind, Material, Scene, View};

/// The scene packed into the arrays the GPU passes read.
#[derive(Clone, Debug, Default)]
pub struct FlatScene {
    pub vertices: Vec<structs::Vertex>,
    /// Three vertex indices per triangle.
    pub indices: Vec<u32>,
    /// A material index per triangle.
    pub tri_material: Vec<u32>,
    pub materials: Vec<structs::Material>,
    pub objects: Vec<structs::Object>,
    /// Grouped by kind: ambient, directional, point, then spot lights.
    pub lights: Vec<structs::Light>,
}

impl FlatScene {
    pub fn triangle_count(&self) -> usize {
        self.tri_material.len()
    }
}

/// Packs `scene` for the GPU.
pub fn flatten(scene: &Scene) -> FlatScene {
    let mut flat = FlatScene {
        materials: scene.materials.iter().map(material_to_gpu).collect(),
        lights: Vec::with_capacity(scene.lights.len()),
        ..FlatScene::default()
    };
    // Each light that casts shadows knows its maps: they are numbered in scene order.
    let mut layer = 0;
    for light in &scene.lights {
        let mut gpu = light_to_gpu(light);
        let count = crate::gpu::shadow::layer_count(light);
        if count > 0 {
            (gpu.shadow_first, gpu.shadow_count) = (layer, count);
        }
        layer += count;
        flat.lights.push(gpu);
    }
    // Grouped by kind (see `light_order`), each group in scene order, so that shaders
    // loop over one kind at a time.
    flat.lights.sort_by_key(|l| light_order(l.kind));
    for (object_index, object) in scene.objects.iter().enumerate() {
        let base = flat.vertices.len() as u32;
        let mesh = &object.mesh;
        flat.vertices.extend(mesh.positions.iter().zip(&mesh.normals).map(|(p, n)| structs::Vertex {
            position: p.to_array(),
            object: object_index as u32,
            normal: n.to_array(),
            pad: 0.0,
        }));
        flat.indices.extend(mesh.indices.iter().flat_map(|t| t.map(|i| base + i)));
        flat.tri_material.extend_from_slice(&mesh.tri_material);
        flat.objects.push(structs::Object {
            model: object.model.to_cols_array_2d(),
            normal_matrix: Mat4::from_mat3(normal_matrix(object.model)).to_cols_array_2d(),
            flags: if object.cull_back_faces { sc::OBJECT_CULL_BACK_FACES } else { 0 },
            pad0: 0,
            pad1: 0,
            pad2: 0,
        });
    }
    flat
}

fn material_to_gpu(m: &Material) -> structs::Material {
    structs::Material {
        ambient: m.ambient.extend(0.0).to_array(),
        diffuse: m.diffuse.extend(0.0).to_array(),
        specular: m.specular.to_array(),
        shininess: m.shininess,
    }
}

/// Where lights of a kind come in a flattened scene: ambient, directional, point, spot.
pub fn light_order(kind: u32) -> u32 {
    match kind {
        sc::LIGHT_AMBIENT => 0,
        sc::LIGHT_DIRECTIONAL => 1,
        sc::LIGHT_POINT => 2,
        _ => 3,
    }
}

fn light_to_gpu(l: &Light) -> structs::Light {
    let mut gpu = structs::Light {
        kind: sc::LIGHT_AMBIENT,
        cos_cutoff: -1.0,
        exponent: 0.0,
        range: l.range.unwrap_or(0.0),
        position: [0.0; 4],
        direction: [0.0; 4],
        ambient: l.ambient.to_array(),
        shadow_first: 0,
        diffuse: l.diffuse.to_array(),
        shadow_count: 0,
        specular: l.specular.extend(0.0).to_array(),
    };
    match l.kind {
        LightKind::Ambient => {}
        LightKind::Point { position } => {
            gpu.kind = sc::LIGHT_POINT;
            gpu.position = position.extend(1.0).to_array();
        }
        LightKind::Spot { position, direction, cutoff_deg, exponent, inner_cutoff_deg: _ } => {
            gpu.kind = sc::LIGHT_SPOT;
            gpu.position = position.extend(1.0).to_array();
            gpu.direction = direction.extend(0.0).to_array();
            // cutoff = 180° must admit every direction, even a dot product that rounds below -1.
            gpu.cos_cutoff = if cutoff_deg >= 180.0 { -2.0 } else { cutoff_deg.to_radians().cos() };
            gpu.exponent = exponent;
        }
        LightKind::Directional { direction } => {
            gpu.kind = sc::LIGHT_DIRECTIONAL;
            gpu.direction = direction.extend(0.0).to_array();
        }
    }
    gpu
}

impl SceneConstants {
    pub fn new(scene: &Scene, flat: &FlatScene) -> SceneConstants {
        SceneConstants {
            background: scene.background.extend(1.0).to_array(),
            vertex_count: flat.vertices.len() as u32,
            triangle_count: flat.triangle_count() as u32,
            light_count: flat.lights.len() as u32,
            flags: match scene.reflection {
                crate::scene::Reflection::Phong => 0,
                crate::scene::Reflection::BlinnPhong => crate::gpu::constants::SCENE_BLINN_PHONG,
            } | if scene.has_shadows() { crate::gpu::constants::SCENE_SHADOWS } else { 0 }
                | if culls_lights(scene) { sc::SCENE_CULLED } else { 0 },
            directional_first: first_of(&flat.lights, 1),
            point_first: first_of(&flat.lights, 2),
            spot_first: first_of(&flat.lights, 3),
            spot_end: flat.lights.len() as u32,
            ambient: ambient_sum(&flat.lights),
        }
    }
}

/// Whether the compute backend culls `scene`'s lights per tile (`SCENE_CULLED`): more
/// lights than the light block holds, or at least `CULL_MIN_SMALL` point and spot lights
/// whose range is under a quarter of the diagonal of the box around the scene's vertices.
pub fn culls_lights(scene: &Scene) -> bool {
    if scene.lights.len() > sc::UBO_LIGHTS as usize {
        return true;
    }
    let ranges: Vec<f32> = scene
        .lights
        .iter()
        .filter(|l| matches!(l.kind, LightKind::Point { .. } | LightKind::Spot { .. }))
        .filter_map(|l| l.range)
        .collect();
    // The box walks every vertex: only for a scene with enough ranged lights to count.
    if ranges.len() < sc::CULL_MIN_SMALL as usize {
        return false;
    }
    let Some((lo, hi)) = crate::gpu::shadow::world_bounds(scene) else {
        return false;
    };
    let size = (hi - lo).length();
    ranges.iter().filter(|&&r| r < 0.25 * size).count() >= sc::CULL_MIN_SMALL as usize
}

/// Where the lights of `light_order` `order` begin in kind-grouped lights.
fn first_of(lights: &[structs::Light], order: u32) -> u32 {
    lights.iter().take_while(|l| light_order(l.kind) < order).count() as u32
}

fn ambient_sum(lights: &[structs::Light]) -> [f32; 4] {
    let mut sum = [0.0f32; 4];
    for l in lights.iter().filter(|l| l.kind == sc::LIGHT_AMBIENT) {
        sum.iter_mut().zip(l.ambient).for_each(|(s, a)| *s += a);
    }
    sum
}

impl ViewConstants {
    pub fn new(view: &View) -> ViewConstants {
        let c = &view.camera;
        let view_proj = c.view_proj(view.width, view.height);
        // The camera's axes as look_at_rh makes them, in f64.
        let forward = (c.target.as_dvec3() - c.eye.as_dvec3()).normalize();
        let right = forward.cross(c.up.as_dvec3()).normalize();
        let up = right.cross(forward);
        let tan_y = ((c.fov_y_deg as f64).to_radians() / 2.0).tan();
        let tan_x = tan_y * view.width as f64 / view.height as f64;
        let axis = |v: glam::DVec3| v.as_vec3().extend(0.0).to_array();
        ViewConstants {
            ray_forward: axis(forward),
            ray_right: axis(right * tan_x),
            ray_up: axis(up * tan_y),
            ..ViewConstants::from_matrix(view_proj, c.eye, view.width, view.height)
        }
    }

    /// The view that shadow map `index` (its `layer`) is rendered from: the light's.
    pub fn shadow_map(layer: &ShadowLayer, index: u32) -> ViewConstants {
        let view_proj = glam::Mat4::from_cols_array_2d(&layer.view_proj);
        let size = layer.size;
        ViewConstants {
            shadow_layer: index,
            flags: sc::VIEW_SHADOW_MAP,
            ..ViewConstants::from_matrix(view_proj, glam::Vec3::ZERO, size, size)
        }
    }

    fn from_matrix(view_proj: glam::Mat4, eye: glam::Vec3, width: u32, height: u32) -> ViewConstants {
        let tiles = [width.div_ceil(sc::TILE_SIZE), height.div_ceil(sc::TILE_SIZE)];
        // |x| <= g w keeps screen x within ±GUARD_BAND_PX: (g / 2 + 1 / 2) · width <= GUARD_BAND_PX.
        let guard = |extent: u32| 2.0 * sc::GUARD_BAND_PX as f32 / extent as f32 - 1.0;
        ViewConstants {
            view_proj: view_proj.to_cols_array_2d(),
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            eye: eye.extend(1.0).to_array(),
            extent: [width, height],
            tiles,
            tile_total: tiles[0] * tiles[1],
            flags: 0,
            ssaa: 1,
            shadow_layer: 0,
            guard: [guard(width), guard(height), 0.0, 0.0],
            ray_forward: [0.0; 4],
            ray_right: [0.0; 4],
            ray_up: [0.0; 4],
        }
    }
}
