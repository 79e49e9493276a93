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
    /// Per vertex, when some mesh has texture coordinates (`SCENE_UVS`), else empty: its
    /// texture coordinates, zero for a mesh without.
    pub uvs: Vec<[f32; 2]>,
    /// Per vertex, when some mesh has vertex colours (`SCENE_VERTEX_COLORS`), else empty:
    /// its linear colour as four unorm16 channels, white for a mesh without.
    pub colors: Vec<[u32; 2]>,
    /// The texture table (`B_TEXTURE_TABLE`) and the levels it numbers; empty without
    /// texture maps.
    pub textures: PackedTextures,
}

/// Every texture map of a scene's materials, with the mip levels of their textures.
#[derive(Clone, Debug, Default)]
pub struct PackedTextures {
    /// Three texels a map (first level's texel, level count, `TEX_*` flags; the transform's
    /// two rows as float bits), then a texel a level (first texel, width, height).
    pub table: Vec<[u32; 4]>,
    /// Each map's (texture, transform) in table order.
    pub maps: Vec<crate::scene::TextureMap>,
    /// The textures the maps use (indices into `Scene::textures`, ascending), and each
    /// one's mip chain, in that order: the levels the table numbers, one after the other.
    pub used: Vec<u32>,
    pub chains: Vec<Vec<crate::scene::texture::Level>>,
}

impl PackedTextures {
    /// The number of `map` in the table (plus one, as `Material::maps` stores it).
    fn number(&self, map: Option<crate::scene::TextureMap>) -> f32 {
        map.and_then(|m| self.maps.iter().position(|&k| k == m)).map_or(0.0, |i| (i + 1) as f32)
    }

    /// Packs the maps of `scene`'s materials; each texture's levels once, however many
    /// maps use it. The mip chains are built in parallel.
    pub fn new(scene: &Scene) -> PackedTextures {
        use rayon::prelude::*;
        let mut maps: Vec<crate::scene::TextureMap> = Vec::new();
        for m in scene.materials.iter().flat_map(|m| m.all_maps()).flatten() {
            if !maps.contains(&m) {
                maps.push(m);
            }
        }
        if maps.is_empty() {
            return PackedTextures::default();
        }
        let mut used: Vec<u32> = maps.iter().map(|m| m.texture).collect();
        used.sort_unstable();
        used.dedup();
        let chains: Vec<Vec<crate::scene::texture::Level>> =
            used.par_iter().map(|&t| scene.textures[t as usize].mip_chain()).collect();
        let mut packed = PackedTextures { maps, ..PackedTextures::default() };
        let first_level = 3 * packed.maps.len() as u32;
        // Each used texture's first level in the table, in `used` order.
        let mut level_at = Vec::with_capacity(used.len());
        let mut levels: Vec<[u32; 4]> = Vec::new();
        let mut total = 0usize;
        for chain in &chains {
            level_at.push(first_level + levels.len() as u32);
            for level in chain {
                levels.push([total as u32, level.width, level.height, 0]);
                total += level.texels.len();
            }
        }
        for m in &packed.maps {
            let k = used.binary_search(&m.texture).expect("every map's texture is packed");
            let texture = &scene.textures[m.texture as usize];
            let bits = |r: [f32; 3]| [r[0].to_bits(), r[1].to_bits(), r[2].to_bits(), 0];
            packed.table.push([level_at[k], chains[k].len() as u32, sampler_flags(&texture.sampler), 0]);
            packed.table.push(bits(m.transform[0]));
            packed.table.push(bits(m.transform[1]));
        }
        packed.table.extend(levels);
        (packed.used, packed.chains) = (used, chains);
        packed
    }

    /// Texels of every level of every used texture.
    pub fn texel_count(&self) -> usize {
        self.chains.iter().flatten().map(|l| l.texels.len()).sum()
    }

    /// The texels of every level of every used texture, one after the other as the table
    /// numbers them (`B_TEXTURE_TEXELS`), decoded to linear as four unorm16 channels
    /// (r | g << 16, b | a << 16); decoded in parallel, level by level.
    pub fn linear_texels(&self) -> Vec<[u32; 2]> {
        use rayon::prelude::*;
        let all: Vec<&crate::scene::texture::Level> = self.chains.iter().flatten().collect();
        let decoded: Vec<Vec<[u32; 2]>> =
            all.par_iter().map(|level| level.texels.iter().map(|&t| linear_unorm16(t)).collect()).collect();
        let mut texels = Vec::with_capacity(self.texel_count());
        decoded.into_iter().for_each(|d| texels.extend(d));
        texels
    }
}

/// A stored texel (RGB sRGB-encoded, alpha linear) decoded to linear, as four unorm16
/// channels: within 1/131070 of the linear value, finer than the 8-bit sRGB step anywhere.
fn linear_unorm16(t: [u8; 4]) -> [u32; 2] {
    static TABLE: std::sync::OnceLock<[u32; 256]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        std::array::from_fn(|b| {
            let linear = crate::scene::texture::srgb_to_linear(b as f32 / 255.0);
            (linear.clamp(0.0, 1.0) * 65535.0).round() as u32
        })
    });
    let [r, g, b, a] = t;
    let alpha = a as u32 * 257; // a / 255 in unorm16, exactly
    [table[r as usize] | table[g as usize] << 16, table[b as usize] | alpha << 16]
}

/// A sampler's `TEX_*` flags.
pub fn sampler_flags(s: &crate::scene::texture::Sampler) -> u32 {
    use crate::scene::texture::{Filter, Wrap};
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => sc::TEX_WRAP_REPEAT,
        Wrap::ClampToEdge => sc::TEX_WRAP_CLAMP,
        Wrap::MirroredRepeat => sc::TEX_WRAP_MIRROR,
    };
    wrap(s.wrap_u)
        | wrap(s.wrap_v) << sc::TEX_WRAP_V_SHIFT
        | if s.mag == Filter::Linear { sc::TEX_MAG_LINEAR } else { 0 }
        | if s.min == Filter::Linear { sc::TEX_MIN_LINEAR } else { 0 }
        | match s.mip {
            None => 0,
            Some(Filter::Nearest) => sc::TEX_MIP_NEAREST,
            Some(Filter::Linear) => sc::TEX_MIP_LINEAR,
        }
}

impl FlatScene {
    pub fn triangle_count(&self) -> usize {
        self.tri_material.len()
    }
}

/// Packs `scene` for the GPU.
pub fn flatten(scene: &Scene) -> FlatScene {
    let textures = PackedTextures::new(scene);
    let mut flat = FlatScene {
        materials: scene.materials.iter().map(|m| material_to_gpu(m, &textures)).collect(),
        lights: Vec::with_capacity(scene.lights.len()),
        textures,
        ..FlatScene::default()
    };
    let has_uvs = scene.objects.iter().any(|o| !o.mesh.uvs.is_empty());
    let has_colors = scene.objects.iter().any(|o| !o.mesh.colors.is_empty());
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
        if has_uvs {
            match mesh.uvs.is_empty() {
                true => flat.uvs.extend(std::iter::repeat_n([0.0; 2], mesh.positions.len())),
                false => flat.uvs.extend(mesh.uvs.iter().map(|uv| uv.to_array())),
            }
        }
        if has_colors {
            let unorm = |c: glam::Vec4| {
                let q = |v: f32| (v.clamp(0.0, 1.0) * 65535.0).round() as u32;
                [q(c.x) | q(c.y) << 16, q(c.z) | q(c.w) << 16]
            };
            match mesh.colors.is_empty() {
                true => flat.colors.extend(std::iter::repeat_n([u32::MAX; 2], mesh.positions.len())),
                false => flat.colors.extend(mesh.colors.iter().map(|&c| unorm(c))),
            }
        }
        flat.indices.extend(mesh.indices.iter().flat_map(|t| t.map(|i| base + i)));
        flat.tri_material.extend_from_slice(&mesh.tri_material);
        flat.objects.push(object_to_gpu(object));
    }
    flat
}

/// An object's entry of the objects array: its transform, the normals' and its flags.
pub fn object_to_gpu(object: &crate::scene::Object) -> structs::Object {
    structs::Object {
        model: object.model.to_cols_array_2d(),
        normal_matrix: Mat4::from_mat3(normal_matrix(object.model)).to_cols_array_2d(),
        flags: if object.cull_back_faces { sc::OBJECT_CULL_BACK_FACES } else { 0 },
        pad0: 0,
        pad1: 0,
        pad2: 0,
    }
}

fn material_to_gpu(m: &Material, textures: &PackedTextures) -> structs::Material {
    structs::Material {
        ambient: m.ambient.extend(0.0).to_array(),
        diffuse: m.diffuse.extend(0.0).to_array(),
        specular: m.specular.to_array(),
        shininess: m.shininess,
        emission: m.emission.extend(0.0).to_array(),
        maps: m.maps().map(|map| textures.number(map)),
        cutout: match m.cutout {
            None => [0.0; 4],
            Some(c) => [c.cutoff, c.alpha, textures.number(c.map), 0.0],
        },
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
        LightKind::Spot { position, direction, cutoff_deg, exponent, inner_cutoff_deg } => {
            gpu.kind = sc::LIGHT_SPOT;
            gpu.position = position.extend(1.0).to_array();
            // w: the smooth cone's 1 / (cos θ_inner − cos θ_max), 0 for the hard cone.
            let cone = inner_cutoff_deg.map_or(0.0, |inner| {
                let (inner, outer) = ((inner as f64).to_radians().cos(), (cutoff_deg as f64).to_radians().cos());
                if inner > outer {
                    (1.0 / (inner - outer)) as f32
                } else {
                    0.0
                }
            });
            gpu.direction = direction.extend(cone).to_array();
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
                | if culls_lights(scene) { sc::SCENE_CULLED } else { 0 }
                | if flat.textures.maps.is_empty() { 0 } else { sc::SCENE_TEXTURES }
                | if flat.uvs.is_empty() { 0 } else { sc::SCENE_UVS }
                | if flat.colors.is_empty() { 0 } else { sc::SCENE_VERTEX_COLORS }
                | if flat.materials.iter().any(|m| m.cutout[0] > 0.0) { sc::SCENE_CUTOUT } else { 0 }
                | map_slots(&flat.materials),
            directional_first: first_of(&flat.lights, 1),
            point_first: first_of(&flat.lights, 2),
            spot_first: first_of(&flat.lights, 3),
            spot_end: flat.lights.len() as u32,
            ambient: ambient_sum(&flat.lights),
        }
    }
}

/// The `SCENE_*_MAPS` bits of the map slots some material uses.
fn map_slots(materials: &[structs::Material]) -> u32 {
    let bits = [sc::SCENE_DIFFUSE_MAPS, sc::SCENE_AMBIENT_MAPS, sc::SCENE_SPECULAR_MAPS, sc::SCENE_EMISSION_MAPS];
    (0..4).filter(|&k| materials.iter().any(|m| m.maps[k] > 0.0)).fold(0, |b, k| b | bits[k])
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
        // The pixel rays from the camera in f64 (scene::Rays).
        let rays = c.rays(view.width, view.height);
        let axis = |v: glam::DVec3| v.as_vec3().extend(0.0).to_array();
        ViewConstants {
            ray_forward: axis(rays.forward),
            ray_centre: axis(rays.centre),
            ray_right: axis(rays.right),
            ray_up: axis(rays.up),
            flags: if rays.orthographic { sc::VIEW_ORTHOGRAPHIC } else { 0 },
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
            ray_centre: [0.0; 4],
            ray_right: [0.0; 4],
            ray_up: [0.0; 4],
        }
    }
}
