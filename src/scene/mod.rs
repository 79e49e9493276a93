//! The scene: camera, lights and triangle meshes with Phong materials, as every backend sees it.
//!
//! [`load`] reads a TOML scene file (see `file.rs` for the format and its checks), loads
//! OBJ/MTL meshes (`obj.rs`) and built-in shapes (`mesh.rs`). It knows nothing of the GPU:
//! `gpu/pack.rs` packs it into the arrays the passes read.

mod camera;
pub mod camera_file;
mod file;
pub mod framing;
mod gltf;
pub mod input;
pub mod limits;
mod mesh;
pub mod model;
mod mtl_maps;
mod obj;
mod ply;
mod stl;
#[cfg(test)]
mod test_bytes;
pub mod texture;

use glam::{Mat3, Mat4, Vec3};

pub use camera::{Camera, Convention, Intrinsics, Orientation, Projection, Rays, ROTATION_TOLERANCE};
pub use file::{parse, MAX_SHADOW_MAP, MIN_SHADOW_MAP};
pub use framing::{Direction, Framing};
pub use mesh::Mesh;
pub use texture::{Texture, TextureMap};

/// Reads a scene: a TOML scene file (`.toml`), or a model file (`.obj`, `.gltf`, `.glb`,
/// `.ply`, `.stl`) as a scene of its own, framed from the front ([`framing`]).
pub fn load(path: &std::path::Path) -> Result<Scene, crate::error::SceneError> {
    load_with(path, &framing::Framing::default())
}

/// [`load`], a model file framed as `framing` says (unless it has cameras of its own).
pub fn load_with(path: &std::path::Path, framing: &framing::Framing) -> Result<Scene, crate::error::SceneError> {
    let toml = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    match toml {
        true => file::load_toml(path),
        false => {
            model::Format::of(path).map_err(|mut e| {
                e.message.push_str("; a scene file ends in .toml");
                e
            })?;
            framing::model_scene(path, framing)
        }
    }
}

/// OpenGL's default material: ambient 0.2, diffuse 0.8, specular 0, shininess 0; no
/// emission and no textures.
pub const DEFAULT_MATERIAL: Material = Material::phong(Vec3::splat(0.2), Vec3::splat(0.8), Vec3::ZERO, 0.0);

/// A Phong material (docs/lighting-model.md). Each map, when given, multiplies its
/// factor by the texture's linear colour at the point; vertex colours multiply `k_d`
/// and `k_a` as well.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// k_a.
    pub ambient: Vec3,
    /// k_d.
    pub diffuse: Vec3,
    /// k_s.
    pub specular: Vec3,
    /// α.
    pub shininess: f32,
    /// k_e: light the surface gives off itself, added unlit.
    pub emission: Vec3,
    /// Multiplies `k_d`, and `k_a` too unless `ambient_map` is given (MTL `map_Kd`, glTF
    /// `baseColorTexture`).
    pub diffuse_map: Option<TextureMap>,
    /// Multiplies `k_a` (MTL `map_Ka`).
    pub ambient_map: Option<TextureMap>,
    /// Multiplies `k_s` (MTL `map_Ks`).
    pub specular_map: Option<TextureMap>,
    /// Multiplies `k_e` (MTL `map_Ke`, glTF `emissiveTexture`).
    pub emission_map: Option<TextureMap>,
    /// Alpha cutout (glTF `alphaMode = MASK`, MTL `map_d`): where the surface's alpha is
    /// below the cutoff, the triangle is not there at all. `None`: opaque.
    pub cutout: Option<Cutout>,
}

/// A material's alpha cutout, as docs/lighting-model.md ("Alpha cutout") defines it: at a
/// sample, alpha = `alpha` × the map's alpha at level 0 × the vertex colour's alpha; the
/// sample is hit only where alpha ≥ `cutoff`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cutout {
    /// The cutoff (glTF `alphaCutoff`, 0.5 by default and for MTL).
    pub cutoff: f32,
    /// The alpha factor (glTF base colour factor's alpha, MTL `d`).
    pub alpha: f32,
    /// The map whose alpha channel multiplies it (glTF `baseColorTexture`, MTL `map_d`).
    pub map: Option<TextureMap>,
}

impl Material {
    /// The lecture's material: the four Phong factors, no emission, no textures.
    pub const fn phong(ambient: Vec3, diffuse: Vec3, specular: Vec3, shininess: f32) -> Material {
        Material {
            ambient,
            diffuse,
            specular,
            shininess,
            emission: Vec3::ZERO,
            diffuse_map: None,
            ambient_map: None,
            specular_map: None,
            emission_map: None,
            cutout: None,
        }
    }

    /// The maps it uses, in the order `diffuse`, `ambient`, `specular`, `emission`.
    pub fn maps(&self) -> [Option<TextureMap>; 4] {
        [self.diffuse_map, self.ambient_map, self.specular_map, self.emission_map]
    }

    /// Every map it samples: the four of [`Material::maps`], then the cutout's.
    pub fn all_maps(&self) -> [Option<TextureMap>; 5] {
        let [d, a, s, e] = self.maps();
        [d, a, s, e, self.cutout.and_then(|c| c.map)]
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Ambient,
    Point {
        position: Vec3,
    },
    /// `direction` is unit length and points the way the light travels.
    Spot {
        position: Vec3,
        direction: Vec3,
        cutoff_deg: f32,
        exponent: f32,
        /// The smooth cone of `KHR_lights_punctual`: within this angle the spot factor is
        /// full, and it falls smoothly to zero at `cutoff_deg` (docs/lighting-model.md).
        /// `None`: the lecture's hard cone.
        inner_cutoff_deg: Option<f32>,
    },
    /// `direction` is unit length and points the way the light travels.
    Directional {
        direction: Vec3,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Point and spot lights only: beyond this distance the light contributes nothing
    /// (docs/lighting-model.md). `None`: it reaches everywhere.
    pub range: Option<f32>,
    /// Point, spot and directional lights only: the light casts shadows, from shadow maps
    /// with these settings (docs/lighting-model.md, "Shadows"). `None`: no shadows, the
    /// lecture's model.
    pub shadows: Option<Shadows>,
}

/// How a light's shadows are made (`shadows = true` in a scene file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shadows {
    /// Texels along each side of each of the light's shadow maps (`shadow_map`).
    pub map_size: u32,
    /// The depth bias, in shadow-map texels at the shaded point (`shadow_bias`).
    pub bias: f32,
}

impl Default for Shadows {
    fn default() -> Self {
        Shadows { map_size: 1024, bias: 1.5 }
    }
}

impl Light {
    /// An ambient light of `level` in every channel.
    pub fn ambient(level: f32) -> Light {
        Light {
            kind: LightKind::Ambient,
            ambient: Vec3::splat(level),
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            range: None,
            shadows: None,
        }
    }

    /// Where a point or spot light stands; `None` for the others.
    pub fn position(&self) -> Option<Vec3> {
        match self.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => Some(position),
            _ => None,
        }
    }

    /// Whether the light casts shadows: it asks for them and is not ambient (ambient
    /// light has no direction to be blocked from).
    pub fn casts_shadows(&self) -> bool {
        self.shadows.is_some() && self.kind != LightKind::Ambient
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
}

impl View {
    /// The scene file's own camera and `[output]` size.
    pub fn of(scene: &Scene) -> View {
        View { camera: scene.camera, width: scene.width, height: scene.height }
    }

    pub fn pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// The rules a scene file's `[camera]` and `[output]` follow, for views made in code.
    pub fn check(&self) -> Result<(), crate::Error> {
        let bad = |what: String| Err(crate::Error::InvalidView(what));
        let c = &self.camera;
        if !(1..=MAX_EXTENT).contains(&self.width) || !(1..=MAX_EXTENT).contains(&self.height) {
            return bad(format!("{}x{} pixels; allowed: 1 to {MAX_EXTENT} on each side", self.width, self.height));
        }
        if !(c.eye.is_finite() && c.target.is_finite() && c.up.is_finite()) {
            return bad("camera eye, target and up must be finite".into());
        }
        let forward = c.target - c.eye;
        if forward.length_squared() == 0.0 {
            return bad("camera target must differ from eye".into());
        }
        if c.up.length_squared() == 0.0 || forward.normalize().cross(c.up.normalize()).length_squared() < 1e-12 {
            return bad("camera up must be non-zero and not parallel to target - eye".into());
        }
        match c.projection {
            Projection::Perspective if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) => {
                return bad(format!("fov_y {} degrees; allowed: 0 < fov_y < 180", c.fov_y_deg));
            }
            Projection::Orthographic { height } if !(height > 0.0 && height.is_finite()) => {
                return bad(format!("orthographic height {height}; allowed: a finite height > 0"));
            }
            Projection::Intrinsics(k) | Projection::OrthographicIntrinsics(k) => {
                k.check().map_err(|e| crate::Error::InvalidView(format!("intrinsics: {e}")))?;
                if k.width == 0 || k.height == 0 {
                    return bad(format!("intrinsics for a {}x{} image; allowed: at least 1x1", k.width, k.height));
                }
            }
            _ => {}
        }
        if !(c.near > 0.0 && c.near.is_finite() && c.far > c.near && c.far.is_finite()) {
            return bad(format!("near {} and far {}; allowed: 0 < near < far, both finite", c.near, c.far));
        }
        limits::check_depth_range(c).map_err(crate::Error::InvalidView)?;
        limits::check_point("camera eye", c.eye).map_err(crate::Error::InvalidView)?;
        limits::check_point("camera target", c.target).map_err(crate::Error::InvalidView)?;
        limits::check_pixel_pitch(c, self.height).map_err(crate::Error::InvalidView)?;
        Ok(())
    }
}

/// Largest image side a scene or view may ask for.
pub const MAX_EXTENT: u32 = 16384;

/// One object of the scene: a mesh in object space and its model transform.
#[derive(Clone, Debug)]
pub struct Object {
    pub mesh: Mesh,
    pub model: Mat4,
    /// Skip triangles whose back faces the camera: those wound clockwise as seen on
    /// screen (OBJ and the built-in shapes wind front faces counter-clockwise).
    pub cull_back_faces: bool,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub background: Vec3,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub objects: Vec<Object>,
    /// Every material of the scene; meshes refer to them by index.
    pub materials: Vec<Material>,
    /// Every texture of the scene; materials refer to them by index.
    pub textures: Vec<Texture>,
    /// What loading the scene's files tolerated (see [`Warning`](crate::error::Warning)).
    pub warnings: Vec<crate::error::Warning>,
    /// The specular term's form (docs/lighting-model.md): Phong, the spec's model, unless
    /// the scene asks for Blinn–Phong.
    pub reflection: Reflection,
    /// The scene file's cameras in order, each with its name (`[[camera]]`); one
    /// `[camera]` is named `camera` unless it says otherwise. Empty for a scene made in
    /// code, which has only `camera`. `camera` is the first of them.
    pub views: Vec<NamedCamera>,
    /// Every file the scene was read from, in the order read: the scene file, its
    /// meshes and their material libraries. Empty for a scene made in code. A run that
    /// writes files refuses to overwrite one of them.
    pub sources: Vec<Source>,
}

/// A file a scene was read from, and what it is to the scene.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Source {
    pub path: std::path::PathBuf,
    /// "the scene file", "a mesh of the scene", "a material library of `chair.obj`".
    pub role: String,
}

/// A camera with the name that output paths use for its view (`{name}`).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedCamera {
    pub name: String,
    pub camera: Camera,
}

/// The form of the specular term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Reflection {
    /// `max(r · v, 0)^α`, with `r` the mirror direction of the light: the lecture's model.
    #[default]
    Phong,
    /// `max(n · h, 0)^α`, with `h` the unit halfway vector between the light and the eye.
    BlinnPhong,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            width: 640,
            height: 480,
            background: Vec3::ZERO,
            camera: Camera::default(),
            lights: Vec::new(),
            objects: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
            warnings: Vec::new(),
            reflection: Reflection::Phong,
            views: Vec::new(),
            sources: Vec::new(),
        }
    }
}

impl Scene {
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.indices.len()).sum()
    }

    pub fn vertex_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.positions.len()).sum()
    }

    /// Turns every light's shadows off.
    pub fn remove_shadows(&mut self) {
        self.lights.iter_mut().for_each(|l| l.shadows = None);
    }

    /// Whether any light casts shadows.
    pub fn has_shadows(&self) -> bool {
        self.lights.iter().any(Light::casts_shadows)
    }

    /// Adds a texture and returns its index.
    pub fn add_texture(&mut self, texture: Texture) -> u32 {
        self.textures.push(texture);
        (self.textures.len() - 1) as u32
    }

    /// Adds a material and returns its index.
    pub fn add_material(&mut self, material: Material) -> u32 {
        self.materials.push(material);
        (self.materials.len() - 1) as u32
    }

    /// The object (its index in `objects`, the scene file's order) of each triangle, in
    /// the order frames number triangles ([`crate::Frame::triangle`]).
    pub fn triangle_objects(&self) -> Vec<u32> {
        (self.objects.iter().enumerate())
            .flat_map(|(i, o)| std::iter::repeat_n(i as u32, o.mesh.indices.len()))
            .collect()
    }

    /// The material (its index in `materials`) of each triangle, numbered as frames do.
    pub fn triangle_materials(&self) -> Vec<u32> {
        self.objects.iter().flat_map(|o| o.mesh.tri_material.iter().copied()).collect()
    }
}

/// The matrix that carries normals to world space: the inverse transpose of the upper 3×3.
pub fn normal_matrix(model: Mat4) -> Mat3 {
    Mat3::from_mat4(model).inverse().transpose()
}
