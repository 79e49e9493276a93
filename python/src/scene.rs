//! Scenes: loaded from a file as the command line loads them, or built from numpy arrays
//! (`Scene.add_mesh`, `Scene.add_light`), with materials and lights as the scene format
//! defines them (README, "Scene files"; docs/lighting-model.md).

use glam::{Mat4, Vec2, Vec3, Vec4};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use tilelight::scene::texture::Texture;
use tilelight::scene::{self as ts, LightKind, Mesh, Object, Shadows, TextureMap};

use crate::camera::Camera;
use crate::errors;

/// A scene: meshes with their materials and transforms, lights, a camera and image size
/// (the file's, or the defaults), the background.
#[pyclass(module = "tilelight")]
#[derive(Clone)]
pub struct Scene {
    pub inner: ts::Scene,
}

/// A Phong material (docs/lighting-model.md): each factor an RGB triple of linear values.
#[pyclass(module = "tilelight", get_all)]
pub struct Material {
    pub diffuse: (f32, f32, f32),
    pub ambient: (f32, f32, f32),
    pub specular: (f32, f32, f32),
    pub shininess: f32,
    pub emission: (f32, f32, f32),
    /// The diffuse map's texels (H, W, 3 or 4) uint8, sRGB-encoded as image files are, or
    /// None.
    pub texture: Option<Py<PyAny>>,
}

/// A light of the scene format (build one with `point_light`, `spot_light`,
/// `directional_light` or `ambient_light`).
#[pyclass(module = "tilelight", frozen)]
#[derive(Clone)]
pub struct Light {
    pub inner: ts::Light,
}

/// An RGB triple or a point, as Python passes it.
type Triple = (f32, f32, f32);

fn vec3(v: (f32, f32, f32)) -> Vec3 {
    Vec3::new(v.0, v.1, v.2)
}

fn finite3(name: &str, v: (f32, f32, f32)) -> PyResult<Vec3> {
    let v = vec3(v);
    match v.is_finite() {
        true => Ok(v),
        false => Err(errors::scene(format!("{name} {v} is not finite"))),
    }
}

fn non_negative3(name: &str, v: (f32, f32, f32)) -> PyResult<Vec3> {
    let v = finite3(name, v)?;
    match v.min_element() >= 0.0 {
        true => Ok(v),
        false => Err(errors::scene(format!("{name} {v} has a negative channel; allowed: each channel >= 0"))),
    }
}

#[pymethods]
impl Material {
    /// `ambient` defaults to `diffuse` (the lecture's materials have k_a = k_d).
    #[new]
    #[pyo3(signature = (diffuse=(0.8, 0.8, 0.8), ambient=None, specular=(0.0, 0.0, 0.0), shininess=0.0, emission=(0.0, 0.0, 0.0), texture=None))]
    fn new(
        diffuse: (f32, f32, f32),
        ambient: Option<(f32, f32, f32)>,
        specular: (f32, f32, f32),
        shininess: f32,
        emission: (f32, f32, f32),
        texture: Option<Py<PyAny>>,
    ) -> Material {
        Material { diffuse, ambient: ambient.unwrap_or(diffuse), specular, shininess, emission, texture }
    }

    fn __repr__(&self) -> String {
        format!(
            "Material(diffuse={:?}, ambient={:?}, specular={:?}, shininess={}, emission={:?}, texture={})",
            self.diffuse,
            self.ambient,
            self.specular,
            self.shininess,
            self.emission,
            if self.texture.is_some() { "array" } else { "None" }
        )
    }
}

impl Material {
    /// The scene's material, with its texture appended to `textures`.
    fn to_scene(&self, py: Python<'_>, textures: &mut Vec<Texture>) -> PyResult<ts::Material> {
        let mut m = ts::Material::phong(
            non_negative3("material diffuse", self.diffuse)?,
            non_negative3("material ambient", self.ambient)?,
            non_negative3("material specular", self.specular)?,
            self.shininess,
        );
        if !(self.shininess >= 0.0 && self.shininess.is_finite()) {
            return Err(errors::scene(format!("material shininess {}; allowed: a finite number >= 0", self.shininess)));
        }
        m.emission = non_negative3("material emission", self.emission)?;
        if let Some(texture) = &self.texture {
            let texels = texture_texels(texture.bind(py))?;
            textures.push(texels);
            m.diffuse_map = Some(TextureMap::new(textures.len() as u32 - 1));
        }
        Ok(m)
    }
}

/// A texture from an (H, W, 3) or (H, W, 4) uint8 array of sRGB-encoded texels.
fn texture_texels(array: &Bound<'_, PyAny>) -> PyResult<Texture> {
    let array = array.cast::<PyArrayDyn<u8>>().map_err(|_| {
        errors::scene("material texture: not a uint8 numpy array; allowed: (H, W, 3) or (H, W, 4) uint8")
    })?;
    let shape = array.shape().to_vec();
    if shape.len() != 3 || !(shape[2] == 3 || shape[2] == 4) || shape[0] == 0 || shape[1] == 0 {
        return Err(errors::scene(format!(
            "material texture: shape {shape:?}; allowed: (H, W, 3) or (H, W, 4), H, W > 0"
        )));
    }
    let view = array.readonly();
    let data = view.as_array();
    let (h, w, c) = (shape[0], shape[1], shape[2]);
    let mut texels = Vec::with_capacity(h * w);
    for y in 0..h {
        for x in 0..w {
            let alpha = if c == 4 { data[[y, x, 3]] } else { 255 };
            texels.push([data[[y, x, 0]], data[[y, x, 1]], data[[y, x, 2]], alpha]);
        }
    }
    Texture::from_texels("a texture array", w as u32, h as u32, texels)
        .map_err(|e| errors::scene(format!("material texture: {e}")))
}

/// `name`: a C-contiguous-or-not (N, `cols`) array of float32, every value finite.
fn float_rows(array: &Bound<'_, PyAny>, name: &str, cols: usize) -> PyResult<Vec<f32>> {
    let array = array.cast::<PyArrayDyn<f32>>().map_err(|_| {
        errors::scene(format!("{name}: not a float32 numpy array; allowed: an (N, {cols}) float32 array (np.float32)"))
    })?;
    let shape = array.shape().to_vec();
    if shape.len() != 2 || shape[1] != cols {
        return Err(errors::scene(format!("{name}: shape {shape:?}; allowed: (N, {cols})")));
    }
    let view = array.readonly();
    let values: Vec<f32> = view.as_array().iter().copied().collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(errors::scene(format!("{name}: row {} has {}; allowed: finite numbers", i / cols, values[i])));
    }
    Ok(values)
}

/// Faces: an (M, 3) array of int32 or int64 vertex indices, each in 0 … `vertices` − 1.
fn faces(array: &Bound<'_, PyAny>, vertices: usize) -> PyResult<Vec<[u32; 3]>> {
    let shape_error = |shape: &[usize]| errors::scene(format!("faces: shape {shape:?}; allowed: (M, 3)"));
    let indices: Vec<i64> = if let Ok(a) = array.cast::<PyArrayDyn<i64>>() {
        if a.ndim() != 2 || a.shape()[1] != 3 {
            return Err(shape_error(a.shape()));
        }
        a.readonly().as_array().iter().copied().collect()
    } else if let Ok(a) = array.cast::<PyArrayDyn<i32>>() {
        if a.ndim() != 2 || a.shape()[1] != 3 {
            return Err(shape_error(a.shape()));
        }
        a.readonly().as_array().iter().map(|&i| i as i64).collect()
    } else {
        return Err(errors::scene("faces: not an int32 or int64 numpy array; allowed: (M, 3) int32 or int64"));
    };
    if let Some(k) = indices.iter().position(|&i| i < 0 || i as u64 >= vertices as u64) {
        return Err(errors::scene(format!(
            "faces: face {} refers to vertex {}; allowed: 0 to {} (there are {vertices} vertices)",
            k / 3,
            indices[k],
            vertices as i64 - 1
        )));
    }
    Ok(indices.chunks_exact(3).map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect())
}

/// A 4×4 transform from a (4, 4) array-like, row-major as numpy prints it.
pub fn matrix4(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat4> {
    let rows: Vec<Vec<f64>> = value
        .call_method0("tolist")
        .and_then(|l| l.extract())
        .or_else(|_| value.extract())
        .map_err(|_| errors::scene(format!("{name}: not a (4, 4) array of numbers")))?;
    if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
        return Err(errors::scene(format!("{name}: not a (4, 4) array of numbers")));
    }
    if rows.iter().flatten().any(|v| !v.is_finite()) {
        return Err(errors::scene(format!("{name}: has a value that is not finite")));
    }
    let cols: [[f32; 4]; 4] = std::array::from_fn(|c| std::array::from_fn(|r| rows[r][c] as f32));
    Ok(Mat4::from_cols_array_2d(&cols))
}

#[pymethods]
impl Scene {
    /// An empty scene: no meshes, no lights, the default camera, a `width` × `height`
    /// image on `background`.
    #[new]
    #[pyo3(signature = (width=640, height=480, background=(0.0, 0.0, 0.0)))]
    fn new(width: u32, height: u32, background: (f32, f32, f32)) -> PyResult<Scene> {
        let inner =
            ts::Scene { width, height, background: non_negative3("background", background)?, ..ts::Scene::default() };
        Ok(Scene { inner })
    }

    /// Adds a mesh: `vertices` (N, 3) float32, `faces` (M, 3) int32 or int64 (counter-
    /// clockwise seen from the front), optional `normals` (N, 3) float32 (else smooth,
    /// area-weighted ones), `uvs` (N, 2) float32 ((0, 0) the texture's top-left corner),
    /// `colors` (N, 3) or (N, 4) float32 linear vertex colours multiplying k_d and k_a,
    /// a `Material`, a (4, 4) object-to-world `transform`. Returns its object id: the
    /// value the `object_ids` output holds where it is visible (1 for the first).
    #[pyo3(signature = (vertices, faces, normals=None, uvs=None, colors=None, material=None, transform=None, cull_back_faces=false))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        material: Option<PyRef<'_, Material>>,
        transform: Option<&Bound<'_, PyAny>>,
        cull_back_faces: bool,
    ) -> PyResult<u32> {
        let positions: Vec<Vec3> = float_rows(vertices, "vertices", 3)?.chunks_exact(3).map(Vec3::from_slice).collect();
        let n = positions.len();
        let indices = self::faces(faces, n)?;
        let per_vertex = |name: &str, rows: usize| {
            if rows != n {
                return Err(errors::scene(format!("{name}: {rows} rows for {n} vertices; allowed: one per vertex")));
            }
            Ok(())
        };
        let normals = match normals {
            Some(a) => {
                let v = float_rows(a, "normals", 3)?;
                per_vertex("normals", v.len() / 3)?;
                v.chunks_exact(3).map(|c| Vec3::from_slice(c).normalize_or_zero()).collect()
            }
            None => Mesh::area_weighted_normals(&positions, &indices),
        };
        let uvs: Vec<Vec2> = match uvs {
            Some(a) => {
                let v = float_rows(a, "uvs", 2)?;
                per_vertex("uvs", v.len() / 2)?;
                v.chunks_exact(2).map(Vec2::from_slice).collect()
            }
            None => Vec::new(),
        };
        let colors: Vec<Vec4> = match colors {
            Some(a) => {
                let cols =
                    a.getattr("shape").and_then(|s| s.extract::<Vec<usize>>()).ok().and_then(|s| s.get(1).copied());
                let cols = if cols == Some(4) { 4 } else { 3 };
                let v = float_rows(a, "colors", cols)?;
                per_vertex("colors", v.len() / cols)?;
                if v.iter().any(|&c| c < 0.0) {
                    return Err(errors::scene("colors: a negative value; allowed: linear colours >= 0"));
                }
                v.chunks_exact(cols)
                    .map(|c| if cols == 4 { Vec4::from_slice(c) } else { Vec3::from_slice(c).extend(1.0) })
                    .collect()
            }
            None => Vec::new(),
        };
        let default;
        let material: &Material = match &material {
            Some(m) => m,
            None => {
                default = Material::new((0.8, 0.8, 0.8), None, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0), None);
                &default
            }
        };
        if material.texture.is_some() && uvs.is_empty() {
            return Err(errors::scene("material texture: the mesh has no uvs to map it with; give uvs=(N, 2)"));
        }
        let model = match transform {
            Some(t) => matrix4(t, "transform")?,
            None => Mat4::IDENTITY,
        };
        // Everything checked before the scene changes: an error leaves it as it was.
        let mut textures = Vec::new();
        let mut m = material.to_scene(py, &mut textures)?;
        if let Some(map) = &mut m.diffuse_map {
            map.texture += self.inner.textures.len() as u32;
        }
        let index = self.inner.materials.len() as u32;
        let tri_material = vec![index; indices.len()];
        let mesh = Mesh { positions, normals, indices, tri_material, uvs, colors };
        mesh.check().map_err(|e| errors::scene(format!("mesh: {e}")))?;
        self.inner.textures.extend(textures);
        self.inner.materials.push(m);
        self.inner.objects.push(Object { mesh, model, cull_back_faces });
        Ok(self.inner.objects.len() as u32)
    }

    /// Adds a light (`point_light(...)`, `spot_light(...)`, `directional_light(...)`,
    /// `ambient_light(...)`).
    fn add_light(&mut self, light: &Light) {
        self.inner.lights.push(light.inner);
    }

    /// Moves object `object_id` (as `add_mesh` returned it) to `transform` (4, 4), object
    /// to world. A scene uploaded already keeps its transforms: set them on the
    /// `GpuScene` (`GpuScene.set_transform`), which moves it without uploading its
    /// geometry again.
    fn set_transform(&mut self, object_id: u32, transform: &Bound<'_, PyAny>) -> PyResult<()> {
        let model = matrix4(transform, "transform")?;
        let count = self.inner.objects.len();
        let object =
            (object_id as usize).checked_sub(1).and_then(|i| self.inner.objects.get_mut(i)).ok_or_else(|| {
                errors::usage(format!("object id {object_id}; allowed: 1 to {count} (the ids add_mesh returned)"))
            })?;
        object.model = model;
        Ok(())
    }

    /// The scene's own camera (a scene file's `[camera]`, or the first `[[camera]]`).
    #[getter]
    fn camera(&self) -> Camera {
        Camera::of(self.inner.camera)
    }

    #[setter]
    fn set_camera(&mut self, camera: &Camera) -> PyResult<()> {
        self.inner.camera = camera.at(self.inner.width, self.inner.height)?;
        Ok(())
    }

    /// The scene file's named cameras, by name, in order.
    #[getter]
    fn cameras(&self) -> Vec<(String, Camera)> {
        self.inner.views.iter().map(|v| (v.name.clone(), Camera::of(v.camera))).collect()
    }

    /// The image size the scene file gives (`[output]`), or the constructor's.
    #[getter]
    fn size(&self) -> (u32, u32) {
        (self.inner.width, self.inner.height)
    }

    #[getter]
    fn object_count(&self) -> usize {
        self.inner.objects.len()
    }

    #[getter]
    fn triangle_count(&self) -> usize {
        self.inner.objects.iter().map(|o| o.mesh.indices.len()).sum()
    }

    #[getter]
    fn light_count(&self) -> usize {
        self.inner.lights.len()
    }

    /// What loading tolerated (a missing texture, a material library), one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.iter().map(|w| w.to_string()).collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({} objects, {} triangles, {} lights, {}x{})",
            self.object_count(),
            self.triangle_count(),
            self.light_count(),
            self.inner.width,
            self.inner.height
        )
    }
}

/// Loads a scene file (.toml) or a model file (.obj, .gltf, .glb, .ply, .stl) as
/// `tilelight render` does: a model without cameras or lights is framed and lit by the
/// default rig (README, "Rendering a model file").
#[pyfunction]
pub fn load_scene(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Scene> {
    let scene = py.detach(|| ts::load(&path)).map_err(|e| errors::from(e.into()))?;
    Ok(Scene { inner: scene })
}

/// A scene of `tilelight bench --suite standard` by its name ("medium", "textured",
/// "lecture", ...), with its camera and size, for measuring.
#[pyfunction]
pub fn suite_scene(py: Python<'_>, name: &str) -> PyResult<Scene> {
    let suite = tilelight::bench::suite::standard();
    let Some(entry) = suite.iter().find(|e| e.name == name) else {
        let names: Vec<&str> = suite.iter().map(|e| e.name.as_str()).collect();
        return Err(errors::usage(format!("suite scene \"{name}\"; allowed: {}", names.join(", "))));
    };
    let scene = py.detach(|| entry.build()).map_err(errors::from)?;
    Ok(Scene { inner: scene })
}

/// A light's three intensities, checked: ambient, diffuse, and specular (the diffuse
/// unless given).
fn intensity(ambient: Triple, diffuse: Triple, specular: Option<Triple>) -> PyResult<[Vec3; 3]> {
    Ok([
        non_negative3("ambient", ambient)?,
        non_negative3("diffuse", diffuse)?,
        non_negative3("specular", specular.unwrap_or(diffuse))?,
    ])
}

fn light(
    kind: LightKind,
    [ambient, diffuse, specular]: [Vec3; 3],
    range: Option<f32>,
    shadows: bool,
) -> PyResult<Light> {
    if let Some(r) = range {
        if !(r > 0.0 && r.is_finite()) {
            return Err(errors::scene(format!("range {r}; allowed: a finite distance > 0")));
        }
    }
    let shadows = shadows.then(Shadows::default);
    Ok(Light { inner: ts::Light { kind, ambient, diffuse, specular, range, shadows } })
}

fn unit(name: &str, v: (f32, f32, f32)) -> PyResult<Vec3> {
    let v = finite3(name, v)?;
    match v.length_squared() > 0.0 {
        true => Ok(v.normalize()),
        false => Err(errors::scene(format!("{name} is zero; a light's direction must not be"))),
    }
}

/// A point light at `position`: `diffuse` and `specular` (default: `diffuse`) fall off
/// with 1/d² (docs/lighting-model.md); `range` cuts it off; `shadows` from shadow maps.
#[pyfunction]
#[pyo3(signature = (position, diffuse=(1.0, 1.0, 1.0), specular=None, ambient=(0.0, 0.0, 0.0), range=None, shadows=false))]
pub fn point_light(
    position: (f32, f32, f32),
    diffuse: (f32, f32, f32),
    specular: Option<(f32, f32, f32)>,
    ambient: (f32, f32, f32),
    range: Option<f32>,
    shadows: bool,
) -> PyResult<Light> {
    let kind = LightKind::Point { position: finite3("position", position)? };
    light(kind, intensity(ambient, diffuse, specular)?, range, shadows)
}

/// A spot light at `position` shining along `direction`, a cone of half-angle `cutoff`
/// degrees with the lecture's `exponent`, or the smooth cone from `inner_cutoff`.
#[pyfunction]
#[pyo3(signature = (position, direction, cutoff=30.0, exponent=0.0, inner_cutoff=None, diffuse=(1.0, 1.0, 1.0), specular=None, ambient=(0.0, 0.0, 0.0), range=None, shadows=false))]
#[allow(clippy::too_many_arguments)]
pub fn spot_light(
    position: (f32, f32, f32),
    direction: (f32, f32, f32),
    cutoff: f32,
    exponent: f32,
    inner_cutoff: Option<f32>,
    diffuse: (f32, f32, f32),
    specular: Option<(f32, f32, f32)>,
    ambient: (f32, f32, f32),
    range: Option<f32>,
    shadows: bool,
) -> PyResult<Light> {
    if !(cutoff > 0.0 && cutoff <= 180.0) {
        return Err(errors::scene(format!("cutoff {cutoff}; allowed: 0 < cutoff <= 180 degrees")));
    }
    if !(exponent >= 0.0 && exponent.is_finite()) {
        return Err(errors::scene(format!("exponent {exponent}; allowed: a finite number >= 0")));
    }
    if let Some(i) = inner_cutoff {
        if !(i >= 0.0 && i < cutoff) {
            return Err(errors::scene(format!("inner_cutoff {i}; allowed: 0 <= inner_cutoff < cutoff ({cutoff})")));
        }
    }
    let kind = LightKind::Spot {
        position: finite3("position", position)?,
        direction: unit("direction", direction)?,
        cutoff_deg: cutoff,
        exponent,
        inner_cutoff_deg: inner_cutoff,
    };
    light(kind, intensity(ambient, diffuse, specular)?, range, shadows)
}

/// A directional light travelling along `direction`, of constant intensity.
#[pyfunction]
#[pyo3(signature = (direction, diffuse=(1.0, 1.0, 1.0), specular=None, ambient=(0.0, 0.0, 0.0), shadows=false))]
pub fn directional_light(
    direction: (f32, f32, f32),
    diffuse: (f32, f32, f32),
    specular: Option<(f32, f32, f32)>,
    ambient: (f32, f32, f32),
    shadows: bool,
) -> PyResult<Light> {
    let kind = LightKind::Directional { direction: unit("direction", direction)? };
    light(kind, intensity(ambient, diffuse, specular)?, None, shadows)
}

/// Ambient light of `ambient` (RGB), reaching every point alike.
#[pyfunction]
#[pyo3(signature = (ambient=(0.2, 0.2, 0.2)))]
pub fn ambient_light(ambient: (f32, f32, f32)) -> PyResult<Light> {
    light(LightKind::Ambient, [non_negative3("ambient", ambient)?, Vec3::ZERO, Vec3::ZERO], None, false)
}

#[pymethods]
impl Light {
    fn __repr__(&self) -> String {
        format!("{:?}", self.inner)
    }
}
