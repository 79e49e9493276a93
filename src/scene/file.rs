//! The TOML scene format and its checks.
//!
//! Unknown fields and wrong types are rejected by serde (`deny_unknown_fields`), with the
//! line and column that `toml` reports. Values are then checked one by one; each error
//! names the file, the line of the table it sits in, the field, and what is allowed.
//! Mesh paths are relative to the scene file.

use std::path::{Path, PathBuf};

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::Deserialize;
use toml::Spanned;

use super::{
    limits, Camera, Convention, Intrinsics, Light, LightKind, Material, Mesh, Object, Projection, Scene, Shadows,
    DEFAULT_MATERIAL, MAX_EXTENT,
};
use crate::error::SceneError;

const MAX_SEGMENTS: u32 = 4096;
/// Texels a side of a shadow map: the smallest and largest allowed (`shadow_map`).
pub const MIN_SHADOW_MAP: u32 = 16;
pub const MAX_SHADOW_MAP: u32 = 4096;
/// The largest depth bias, in shadow-map texels (`shadow_bias`).
pub const MAX_SHADOW_BIAS: f32 = 64.0;

/// The scene file, with `C` one `[camera]` table or a `[[camera]]` array of them.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile<C> {
    /// `"phong"` (the default) or `"blinn-phong"`.
    reflection: Option<Spanned<ReflectionDef>>,
    output: Option<Spanned<OutputDef>>,
    camera: Option<C>,
    #[serde(default)]
    light: Vec<Spanned<LightDef>>,
    #[serde(default)]
    object: Vec<Spanned<ObjectDef>>,
    /// `[import] gltf = "scene.glb"`: a model file whole, its lights and cameras too.
    import: Option<Spanned<ImportDef>>,
}

impl<C> SceneFile<C> {
    /// The file without its cameras, and its cameras as the list `cameras` makes of them.
    fn split(
        self,
        cameras: impl FnOnce(Option<C>) -> Vec<Spanned<CameraDef>>,
    ) -> (SceneFile<()>, Vec<Spanned<CameraDef>>) {
        let SceneFile { reflection, output, camera, light, object, import } = self;
        (SceneFile { reflection, output, camera: None, light, object, import }, cameras(camera))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImportDef {
    gltf: String,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum ReflectionDef {
    Phong,
    BlinnPhong,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputDef {
    width: Option<u32>,
    height: Option<u32>,
    background: Option<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDef {
    /// The view's name, for output file names (`{name}`).
    name: Option<String>,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    fov_y: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
    projection: Option<ProjectionDef>,
    /// An orthographic camera's view height, in world units.
    height: Option<f32>,
    /// K, in pixels of `[output]`'s size.
    intrinsics: Option<IntrinsicsDef>,
    /// Row-major 4×4 poses, in `convention`'s axes.
    camera_to_world: Option<[[f64; 4]; 4]>,
    world_to_camera: Option<[[f64; 4]; 4]>,
    convention: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IntrinsicsDef {
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    skew: Option<f32>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Debug)]
#[serde(rename_all = "lowercase")]
enum ProjectionDef {
    Perspective,
    Orthographic,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Debug)]
#[serde(rename_all = "lowercase")]
enum LightType {
    Ambient,
    Point,
    Spot,
    Directional,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightDef {
    #[serde(rename = "type")]
    kind: LightType,
    position: Option<[f32; 3]>,
    direction: Option<[f32; 3]>,
    cutoff: Option<f32>,
    inner_cutoff: Option<f32>,
    exponent: Option<f32>,
    range: Option<f32>,
    /// Casts shadows (point, spot, directional lights); off by default.
    shadows: Option<bool>,
    /// Texels a side of each of its shadow maps.
    shadow_map: Option<u32>,
    /// Depth bias in shadow-map texels.
    shadow_bias: Option<f32>,
    ambient: Option<[f32; 3]>,
    diffuse: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Debug)]
#[serde(rename_all = "lowercase")]
enum ShapeDef {
    Sphere,
    Cube,
    Plane,
}

#[derive(Deserialize)]
#[serde(untagged, expecting = "a number or an array of three numbers")]
enum ScaleDef {
    Uniform(f32),
    PerAxis([f32; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDef {
    mesh: Option<String>,
    shape: Option<ShapeDef>,
    segments: Option<u32>,
    translate: Option<[f32; 3]>,
    rotate: Option<[f32; 3]>,
    scale: Option<ScaleDef>,
    smooth: Option<bool>,
    cull_back_faces: Option<bool>,
    material: Option<MaterialDef>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialDef {
    ambient: Option<[f32; 3]>,
    diffuse: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
    shininess: Option<f32>,
}

/// "a" or "an" before `word`, by its first letter.
fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Reads and loads a scene file, with the meshes it names.
/// Reads a TOML scene file.
pub fn load_toml(path: &Path) -> Result<Scene, SceneError> {
    let text = super::input::read_text(path, "scene file", super::input::MAX_TEXT_BYTES)?;
    let mut scene = parse(&text, path)?;
    scene.sources.insert(0, super::Source { path: path.to_path_buf(), role: "the scene file".into() });
    Ok(scene)
}

/// Parses scene text; `path` names the file in errors and anchors relative mesh paths.
pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
    let toml_error = |e: toml::de::Error| SceneError {
        file: path.to_path_buf(),
        line: e.span().map(|s| line_of(text, s.start)),
        message: toml_message(text, &e),
    };
    // `[camera]` is one table, `[[camera]]` an array of them: look first, then read the
    // file with the field of that shape, so that every error keeps its line.
    #[derive(Deserialize)]
    struct Shape {
        camera: Option<toml::Value>,
    }
    let several = matches!(toml::from_str::<Shape>(text).map_err(toml_error)?.camera, Some(toml::Value::Array(_)));
    let (file, cameras) = if several {
        toml::from_str::<SceneFile<Vec<Spanned<CameraDef>>>>(text).map_err(toml_error)?.split(Option::unwrap_or_default)
    } else {
        toml::from_str::<SceneFile<Spanned<CameraDef>>>(text).map_err(toml_error)?.split(|c| c.into_iter().collect())
    };
    let ctx = Ctx::new(text, path);
    let mut scene = Scene::default();
    if let Some(reflection) = &file.reflection {
        scene.reflection = match reflection.get_ref() {
            ReflectionDef::Phong => super::Reflection::Phong,
            ReflectionDef::BlinnPhong => super::Reflection::BlinnPhong,
        };
    }

    if let Some(output) = &file.output {
        let at = ctx.at(output, "output");
        let o = output.get_ref();
        if let Some(w) = o.width {
            scene.width = at.extent("width", w)?;
        }
        if let Some(h) = o.height {
            scene.height = at.extent("height", h)?;
        }
        if let Some(bg) = o.background {
            scene.background = at.color("background", bg)?;
        }
    }

    // The names so far, and where each was first given: one look-up a camera.
    let mut names: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (i, camera) in cameras.iter().enumerate() {
        let table = if several { format!("camera[{i}]") } else { "camera".to_string() };
        let at = ctx.at(camera, &table);
        let view = at.camera(camera.get_ref(), (scene.width, scene.height))?;
        let name = match &camera.get_ref().name {
            Some(name) => at.view_name(name)?,
            None if cameras.len() == 1 => "camera".to_string(),
            None => {
                return Err(
                    at.err("name", "missing; each of several cameras needs a name (for `{name}` in output paths)")
                )
            }
        };
        if let Some(first) = names.insert(name.clone(), i) {
            return Err(at.err("name", format!("`{name}` is already the name of camera[{first}]; names must differ")));
        }
        if i == 0 {
            scene.camera = view;
        }
        scene.views.push(super::NamedCamera { name, camera: view });
    }

    for (i, light) in file.light.iter().enumerate() {
        let at = ctx.at(light, &format!("light[{i}]"));
        scene.lights.push(at.light(light.get_ref())?);
    }

    for (i, object) in file.object.iter().enumerate() {
        let at = ctx.at(object, &format!("object[{i}]"));
        let objects = at.object(object.get_ref(), &mut scene)?;
        scene.objects.extend(objects);
    }
    if let Some(import) = &file.import {
        ctx.at(import, "import").import(import.get_ref(), &mut scene)?;
    }
    // Each camera against each object's reach (limits::MAX_REACH), at the camera's line.
    let corners = limits::object_corners(&scene);
    for (i, (camera, view)) in cameras.iter().zip(&scene.views).enumerate() {
        let table = if several { format!("camera[{i}]") } else { "camera".to_string() };
        limits::check_reach(&corners, &view.camera).map_err(|e| ctx.at(camera, &table).err("near", e))?;
    }
    Ok(scene)
}

/// The TOML parser's message on one line, and a message where it gives none (a value
/// missing at the very end of the file).
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(": ");
    if !message.is_empty() {
        return message;
    }
    let at_end = e.span().is_some_and(|s| text[s.start.min(text.len())..].trim().is_empty());
    if at_end {
        "the file ends where a value is expected (after `=`): give the value, e.g. a number, a string in quotes, \
         or an array in brackets"
            .into()
    } else {
        "invalid TOML here".into()
    }
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1
}

struct Ctx<'a> {
    path: &'a Path,
    text: &'a str,
    /// Byte offsets of the text's line breaks, so that finding a table's line is a binary
    /// search (counting from the start each time made loading quadratic in the tables).
    breaks: Vec<usize>,
}

impl<'a> Ctx<'a> {
    fn new(text: &'a str, path: &'a Path) -> Ctx<'a> {
        Ctx { path, text, breaks: text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i).collect() }
    }

    fn at<T>(&self, spanned: &Spanned<T>, table: &str) -> At<'_> {
        let span = spanned.span();
        let line = self.line_of(span.start);
        At { path: self.path, line, table: table.to_string(), ctx: self, span }
    }

    fn line_of(&self, offset: usize) -> usize {
        self.breaks.partition_point(|&b| b < offset) + 1
    }

    /// The line of `field = …` inside the table spanning `span`, if it is written there.
    fn field_line(&self, span: &std::ops::Range<usize>, field: &str) -> Option<usize> {
        let body = self.text.get(span.clone())?;
        let mut offset = span.start;
        for line in body.split_inclusive('\n') {
            let rest = line.trim_start();
            if let Some(after) = rest.strip_prefix(field) {
                if after.trim_start().starts_with('=') {
                    return Some(self.line_of(offset + (line.len() - rest.len())));
                }
            }
            offset += line.len();
        }
        None
    }
}

/// Where a value sits: file, line of its table, and the table's name.
struct At<'a> {
    path: &'a Path,
    line: usize,
    table: String,
    ctx: &'a Ctx<'a>,
    span: std::ops::Range<usize>,
}

impl At<'_> {
    /// An error in `field` of the table (the table itself when empty), at the field's own
    /// line when the table writes it, else at the table's.
    fn err(&self, field: &str, message: impl std::fmt::Display) -> SceneError {
        let place = if field.is_empty() { self.table.clone() } else { format!("{}.{field}", self.table) };
        let line = if field.is_empty() { None } else { self.ctx.field_line(&self.span, field) };
        SceneError {
            file: self.path.to_path_buf(),
            line: Some(line.unwrap_or(self.line)),
            message: format!("{place}: {message}"),
        }
    }

    fn finite(&self, field: &str, v: [f32; 3]) -> Result<Vec3, SceneError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(Vec3::from_array(v))
        } else {
            Err(self.err(field, format!("{v:?} is not finite; allowed: finite numbers")))
        }
    }

    fn direction(&self, field: &str, v: [f32; 3]) -> Result<Vec3, SceneError> {
        let d = self.finite(field, v)?;
        d.try_normalize()
            .filter(|_| d.length_squared() > 1e-20)
            .ok_or_else(|| self.err(field, format!("{v:?} has zero length; a direction must be a non-zero vector")))
    }

    fn color(&self, field: &str, v: [f32; 3]) -> Result<Vec3, SceneError> {
        let c = self.finite(field, v)?;
        if c.min_element() < 0.0 {
            return Err(self.err(field, format!("{v:?} has a negative channel; allowed: each channel >= 0")));
        }
        Ok(c)
    }

    fn unit_color(&self, field: &str, v: [f32; 3]) -> Result<Vec3, SceneError> {
        let c = self.color(field, v)?;
        if c.max_element() > 1.0 {
            return Err(self.err(field, format!("{v:?} is out of range; allowed: each channel in [0, 1]")));
        }
        Ok(c)
    }

    fn extent(&self, field: &str, v: u32) -> Result<u32, SceneError> {
        if (1..=MAX_EXTENT).contains(&v) {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} is out of range; allowed: 1 to {MAX_EXTENT} pixels")))
        }
    }

    /// A view name: what `{name}` puts into an output path, so one path component.
    fn view_name(&self, name: &str) -> Result<String, SceneError> {
        let bad = name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\', '\0']);
        if bad || name.chars().any(char::is_control) {
            return Err(self.err(
                "name",
                format!("{name:?} cannot be part of a file name; allowed: a non-empty name without `/`, `\\` or control characters, not `.` or `..`"),
            ));
        }
        Ok(name.to_string())
    }

    fn camera(&self, c: &CameraDef, size: (u32, u32)) -> Result<Camera, SceneError> {
        let mut cam = Camera::default();
        if let Some(v) = c.eye {
            cam.eye = self.finite("eye", v)?;
        }
        if let Some(v) = c.target {
            cam.target = self.finite("target", v)?;
        }
        if let Some(v) = c.up {
            cam.up = self.direction("up", v)?;
        }
        self.pose(c, &mut cam)?;
        if let Some(k) = &c.intrinsics {
            let intrinsics = Intrinsics {
                fx: k.fx,
                fy: k.fy,
                cx: k.cx,
                cy: k.cy,
                skew: k.skew.unwrap_or(0.0),
                width: size.0,
                height: size.1,
            };
            intrinsics.check().map_err(|e| self.err("intrinsics", e))?;
            for (field, given) in [("fov_y", c.fov_y.is_some()), ("height", c.height.is_some())] {
                if given {
                    return Err(self.err(field, "is not for a camera with `intrinsics`, whose K sets its view"));
                }
            }
            cam.projection = match c.projection {
                Some(ProjectionDef::Orthographic) => Projection::OrthographicIntrinsics(intrinsics),
                _ => Projection::Intrinsics(intrinsics),
            };
        }
        match (c.projection.unwrap_or(ProjectionDef::Perspective), c.height) {
            _ if c.intrinsics.is_some() => {}
            (ProjectionDef::Perspective, Some(_)) => {
                return Err(self.err(
                    "height",
                    "is an orthographic camera's (`projection = \"orthographic\"`); a perspective camera's view is \
                     set by fov_y",
                ))
            }
            (ProjectionDef::Orthographic, None) => {
                return Err(self.err(
                    "projection",
                    "an orthographic camera needs `height`, its view's height in world units (its width follows the \
                     image's aspect)",
                ))
            }
            (ProjectionDef::Orthographic, Some(h)) => {
                if c.fov_y.is_some() {
                    return Err(
                        self.err("fov_y", "is a perspective camera's; an orthographic camera's view is set by height")
                    );
                }
                if !(h > 0.0 && h.is_finite()) {
                    return Err(self.err("height", format!("{h} is out of range; allowed: a finite height > 0")));
                }
                cam.projection = Projection::Orthographic { height: h };
            }
            (ProjectionDef::Perspective, None) => {}
        }
        if let Some(f) = c.fov_y {
            if !(f > 0.0 && f < 180.0) {
                return Err(self.err("fov_y", format!("{f} is out of range; allowed: 0 < fov_y < 180 degrees")));
            }
            cam.fov_y_deg = f;
        }
        if let Some(n) = c.near {
            if !(n > 0.0 && n.is_finite()) {
                return Err(self.err("near", format!("{n} is out of range; allowed: near > 0")));
            }
            cam.near = n;
        }
        if let Some(f) = c.far {
            if !f.is_finite() {
                return Err(self.err("far", format!("{f} is not finite")));
            }
            cam.far = f;
        }
        if cam.far <= cam.near {
            return Err(self.err("far", format!("{} must be greater than near ({})", cam.far, cam.near)));
        }
        limits::check_depth_range(&cam).map_err(|e| self.err(if c.far.is_some() { "far" } else { "near" }, e))?;
        limits::check_point("is", cam.eye).map_err(|e| self.err("eye", e))?;
        limits::check_point("is", cam.target).map_err(|e| self.err("target", e))?;
        let view = cam.target - cam.eye;
        if view.length_squared() < 1e-20 {
            return Err(self.err("target", "equals eye; the camera needs a direction to look in"));
        }
        if view.normalize().cross(cam.up).length() < 1e-6 {
            return Err(
                self.err("up", "is parallel to the view direction (target - eye); allowed: any other direction")
            );
        }
        Ok(cam)
    }

    /// A pose matrix (`camera_to_world` or `world_to_camera`, with its `convention`) in
    /// place of `eye`, `target` and `up`.
    fn pose(&self, c: &CameraDef, cam: &mut Camera) -> Result<(), SceneError> {
        let (field, rows, camera_to_world) = match (c.camera_to_world, c.world_to_camera) {
            (None, None) => {
                return match &c.convention {
                    Some(_) => Err(self.err("convention", "names the axes of a pose matrix, and there is none")),
                    None => Ok(()),
                };
            }
            (Some(_), Some(_)) => {
                return Err(self.err("world_to_camera", "and camera_to_world are the same pose; give one of them"))
            }
            (Some(m), None) => ("camera_to_world", m, true),
            (None, Some(m)) => ("world_to_camera", m, false),
        };
        for (other, given) in [("eye", c.eye.is_some()), ("target", c.target.is_some()), ("up", c.up.is_some())] {
            if given {
                return Err(self.err(other, format!("is not for a camera posed by `{field}`, which sets it")));
            }
        }
        let allowed = Convention::NAMES.map(|n| format!("\"{n}\"")).join(", ");
        let Some(name) = &c.convention else {
            return Err(self.err(
                "convention",
                format!("is required with `{field}` (the camera's axes in the matrix); allowed: {allowed}"),
            ));
        };
        let Some(convention) = Convention::named(name) else {
            return Err(self.err("convention", format!("\"{name}\" is not one; allowed: {allowed}")));
        };
        let (eye, orientation) = convention.pose(rows, camera_to_world).map_err(|e| self.err(field, e))?;
        // The pose replaces eye, target and up only.
        *cam = Camera {
            fov_y_deg: cam.fov_y_deg,
            near: cam.near,
            far: cam.far,
            projection: cam.projection,
            ..Camera::posed(eye, orientation)
        };
        Ok(())
    }

    fn light(&self, l: &LightDef) -> Result<Light, SceneError> {
        let name = format!("{:?}", l.kind).to_lowercase();
        let allowed: &[&str] = match l.kind {
            LightType::Ambient => &["ambient"],
            LightType::Point => {
                &["position", "range", "shadows", "shadow_map", "shadow_bias", "ambient", "diffuse", "specular"]
            }
            LightType::Spot => &[
                "position",
                "direction",
                "cutoff",
                "inner_cutoff",
                "exponent",
                "range",
                "shadows",
                "shadow_map",
                "shadow_bias",
                "ambient",
                "diffuse",
                "specular",
            ],
            LightType::Directional => {
                &["direction", "shadows", "shadow_map", "shadow_bias", "ambient", "diffuse", "specular"]
            }
        };
        let given = [
            ("position", l.position.is_some()),
            ("direction", l.direction.is_some()),
            ("cutoff", l.cutoff.is_some()),
            ("inner_cutoff", l.inner_cutoff.is_some()),
            ("exponent", l.exponent.is_some()),
            ("range", l.range.is_some()),
            ("shadows", l.shadows.is_some()),
            ("shadow_map", l.shadow_map.is_some()),
            ("shadow_bias", l.shadow_bias.is_some()),
            ("diffuse", l.diffuse.is_some()),
            ("specular", l.specular.is_some()),
        ];
        for (field, present) in given {
            if present && !allowed.contains(&field) {
                return Err(self.err(
                    field,
                    format!(
                        "{} {name} light has no `{field}`; its fields: type, {}",
                        article(&name),
                        allowed.join(", ")
                    ),
                ));
            }
        }
        let need = |field: &str, v: Option<[f32; 3]>| {
            v.ok_or_else(|| self.err(field, format!("is missing; a {name} light needs `{field}`")))
        };
        let color = |field: &str, v: Option<[f32; 3]>| {
            v.map(|v| self.color(field, v)).transpose().map(|c| c.unwrap_or(Vec3::ZERO))
        };
        let kind = match l.kind {
            LightType::Ambient => LightKind::Ambient,
            LightType::Point => LightKind::Point { position: self.finite("position", need("position", l.position)?)? },
            LightType::Directional => {
                LightKind::Directional { direction: self.direction("direction", need("direction", l.direction)?)? }
            }
            LightType::Spot => {
                let cutoff =
                    l.cutoff.ok_or_else(|| self.err("cutoff", "is missing; a spot light needs `cutoff` (degrees)"))?;
                if !(cutoff > 0.0 && cutoff <= 180.0) {
                    return Err(
                        self.err("cutoff", format!("{cutoff} is out of range; allowed: 0 < cutoff <= 180 degrees"))
                    );
                }
                let exponent = l.exponent.unwrap_or(0.0);
                if !(exponent >= 0.0 && exponent.is_finite()) {
                    return Err(self.err("exponent", format!("{exponent} is out of range; allowed: exponent >= 0")));
                }
                LightKind::Spot {
                    position: self.finite("position", need("position", l.position)?)?,
                    direction: self.direction("direction", need("direction", l.direction)?)?,
                    cutoff_deg: cutoff,
                    exponent,
                    inner_cutoff_deg: match l.inner_cutoff {
                        Some(inner) if !(inner >= 0.0 && inner < cutoff) => {
                            return Err(self.err(
                                "inner_cutoff",
                                format!(
                                    "{inner} is out of range; allowed: 0 <= inner_cutoff < cutoff ({cutoff}) degrees"
                                ),
                            ))
                        }
                        inner => inner,
                    },
                }
            }
        };
        if let Some(r) = l.range {
            if !(r > 0.0 && r.is_finite()) {
                return Err(self.err("range", format!("{r} is out of range; allowed: range > 0 (scene units)")));
            }
        }
        if let LightKind::Point { position } | LightKind::Spot { position, .. } = kind {
            limits::check_point("is", position).map_err(|e| self.err("position", e))?;
        }
        Ok(Light {
            kind,
            ambient: color("ambient", l.ambient)?,
            diffuse: color("diffuse", l.diffuse)?,
            specular: color("specular", l.specular)?,
            range: l.range,
            shadows: self.shadows(l)?,
        })
    }

    /// A light's shadow settings: `shadow_map` and `shadow_bias` only with `shadows = true`.
    fn shadows(&self, l: &LightDef) -> Result<Option<Shadows>, SceneError> {
        if l.shadows != Some(true) {
            for (field, given) in [("shadow_map", l.shadow_map.is_some()), ("shadow_bias", l.shadow_bias.is_some())] {
                if given {
                    return Err(self.err(field, "applies only to a light with `shadows = true`"));
                }
            }
            return Ok(None);
        }
        let mut shadows = Shadows::default();
        if let Some(size) = l.shadow_map {
            if !(MIN_SHADOW_MAP..=MAX_SHADOW_MAP).contains(&size) {
                return Err(self.err(
                    "shadow_map",
                    format!("{size} is out of range; allowed: {MIN_SHADOW_MAP} to {MAX_SHADOW_MAP} texels a side"),
                ));
            }
            shadows.map_size = size;
        }
        if let Some(bias) = l.shadow_bias {
            if !(0.0..=MAX_SHADOW_BIAS).contains(&bias) {
                return Err(self.err(
                    "shadow_bias",
                    format!("{bias} is out of range; allowed: 0 to {MAX_SHADOW_BIAS} shadow-map texels"),
                ));
            }
            shadows.bias = bias;
        }
        Ok(Some(shadows))
    }

    fn material(&self, m: &MaterialDef) -> Result<Material, SceneError> {
        let mut mat = DEFAULT_MATERIAL;
        if let Some(v) = m.ambient {
            mat.ambient = self.unit_color("material.ambient", v)?;
        }
        if let Some(v) = m.diffuse {
            mat.diffuse = self.unit_color("material.diffuse", v)?;
        }
        if let Some(v) = m.specular {
            mat.specular = self.unit_color("material.specular", v)?;
        }
        if let Some(s) = m.shininess {
            if !(s >= 0.0 && s.is_finite()) {
                return Err(self.err("material.shininess", format!("{s} is out of range; allowed: shininess >= 0")));
            }
            mat.shininess = s;
        }
        Ok(mat)
    }

    /// `[import]`: the model file's parts as objects, after the scene file's, its lights
    /// after the scene file's, and its cameras after the scene file's (the first of them
    /// the scene's camera when the scene file has none). Names that a camera of the scene
    /// file has already are an error.
    fn import(&self, i: &ImportDef, scene: &mut Scene) -> Result<(), SceneError> {
        let full = resolve(self.path, &i.gltf);
        let model = super::model::load(&full, scene, super::model::Options::default())?;
        for part in model.parts {
            limits::check_object(&part.mesh, &Mat4::IDENTITY).map_err(|e| self.err("gltf", e))?;
            scene.objects.push(Object {
                mesh: part.mesh,
                model: Mat4::IDENTITY,
                cull_back_faces: part.cull_back_faces,
            });
        }
        scene.lights.extend(model.lights);
        let had_cameras = !scene.views.is_empty();
        for camera in model.cameras {
            if scene.views.iter().any(|v| v.name == camera.name) {
                return Err(self.err(
                    "gltf",
                    format!(
                        "the file's camera `{}` has the name of a camera of the scene file; names must differ",
                        camera.name
                    ),
                ));
            }
            scene.views.push(camera);
        }
        if !had_cameras {
            if let Some(first) = scene.views.first() {
                scene.camera = first.camera;
            }
        }
        Ok(())
    }

    /// One object of the scene file: a model file's parts (one object each, under the
    /// object's transform), or a built-in shape.
    fn object(&self, o: &ObjectDef, scene: &mut Scene) -> Result<Vec<Object>, SceneError> {
        let override_material = o.material.as_ref().map(|m| self.material(m)).transpose()?;
        if o.segments.is_some() && o.shape != Some(ShapeDef::Sphere) {
            return Err(self.err("segments", "applies only to shape = \"sphere\""));
        }
        let smooth = o.smooth != Some(false);
        let parts = match (&o.mesh, o.shape) {
            (Some(_), Some(_)) => return Err(self.err("", "has both `mesh` and `shape`; give exactly one")),
            (None, None) => {
                return Err(self.err(
                    "",
                    format!(
                        "needs `mesh` (a model file: {}) or `shape` (\"sphere\", \"cube\" or \"plane\")",
                        super::model::EXTENSIONS
                    ),
                ))
            }
            (Some(mesh_path), None) => {
                let full = resolve(self.path, mesh_path);
                super::model::load(&full, scene, super::model::Options { smooth })?.parts
            }
            (None, Some(shape)) => {
                let material = scene.add_material(override_material.unwrap_or(DEFAULT_MATERIAL));
                let mesh = match shape {
                    ShapeDef::Sphere => {
                        let segments = o.segments.unwrap_or(64);
                        if !(3..=MAX_SEGMENTS).contains(&segments) {
                            return Err(self
                                .err("segments", format!("{segments} is out of range; allowed: 3 to {MAX_SEGMENTS}")));
                        }
                        Mesh::sphere(segments, material)
                    }
                    ShapeDef::Cube => Mesh::cube(material),
                    ShapeDef::Plane => Mesh::plane(material),
                };
                vec![super::model::Part { mesh, cull_back_faces: false }]
            }
        };

        let translate = self.finite("translate", o.translate.unwrap_or([0.0; 3]))?;
        let rotate = self.finite("rotate", o.rotate.unwrap_or([0.0; 3]))?;
        let scale = match o.scale {
            None => Vec3::ONE,
            Some(ScaleDef::Uniform(s)) => self.finite("scale", [s; 3])?,
            Some(ScaleDef::PerAxis(v)) => self.finite("scale", v)?,
        };
        if scale.abs().min_element() < 1e-12 {
            return Err(self.err(
                "scale",
                format!("{scale} has a component under 1e-12 in magnitude; allowed: scale factors of at least 1e-12"),
            ));
        }
        // Rotate about X, then Y, then Z: R = Rz · Ry · Rx.
        let r = rotate * (std::f32::consts::PI / 180.0);
        let rotation = Quat::from_euler(EulerRot::ZYX, r.z, r.y, r.x);
        let model = Mat4::from_scale_rotation_translation(scale, rotation, translate);
        let override_material = match (override_material, &o.mesh) {
            (Some(m), Some(_)) => Some(scene.add_material(m)),
            _ => None,
        };
        let mut objects = Vec::with_capacity(parts.len());
        for part in parts {
            let mut mesh = part.mesh;
            if let Some(material) = override_material {
                mesh.tri_material.iter_mut().for_each(|t| *t = material);
            }
            if !smooth && o.shape.is_some() {
                mesh = mesh.flat_shaded(); // a model file's loader made its own flat normals
            }
            limits::check_object(&mesh, &model).map_err(|e| self.err("", e))?;
            let cull_back_faces = o.cull_back_faces.unwrap_or(false) || part.cull_back_faces;
            objects.push(Object { mesh, model, cull_back_faces });
        }
        Ok(objects)
    }
}

fn resolve(scene_path: &Path, mesh: &str) -> PathBuf {
    let mesh = Path::new(mesh);
    if mesh.is_absolute() {
        mesh.to_path_buf()
    } else {
        scene_path.parent().unwrap_or(Path::new("")).join(mesh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_of(text: &str) -> String {
        parse(text, Path::new("scene.toml")).unwrap_err().to_string()
    }

    /// 160 000 named cameras load in linear time: each name is checked against the ones
    /// before it through a map (a search of every earlier name took 63 s). The bound is
    /// far above the linear time and far below the quadratic one.
    #[test]
    fn many_cameras_load_in_linear_time() {
        use std::fmt::Write as _;
        let mut text = String::new();
        for i in 0..160_000 {
            writeln!(text, "[[camera]]\nname = \"c{i}\"\neye = [0.0, 0.0, 5.0]").unwrap();
        }
        let start = std::time::Instant::now();
        let scene = parse(&text, Path::new("scene.toml")).unwrap();
        let seconds = start.elapsed().as_secs_f64();
        assert_eq!(scene.views.len(), 160_000);
        assert!(seconds < 30.0, "160 000 cameras took {seconds:.1} s");
        // And a repeated name is still found, and named with its first place.
        text.push_str("[[camera]]\nname = \"c7\"\neye = [0.0, 0.0, 5.0]\n");
        let e = parse(&text, Path::new("scene.toml")).unwrap_err().to_string();
        assert!(e.contains("`c7` is already the name of camera[7]"), "{e}");
    }

    #[test]
    fn reflection_is_phong_unless_asked_and_a_wrong_one_names_the_choices() {
        let at = Path::new("scene.toml");
        assert_eq!(parse("", at).unwrap().reflection, super::super::Reflection::Phong);
        let blinn = parse("reflection = \"blinn-phong\"\n[camera]\neye = [0, 0, 5]\n", at).unwrap();
        assert_eq!(blinn.reflection, super::super::Reflection::BlinnPhong);
        let e = error_of("reflection = \"blinn\"\n");
        assert!(e.starts_with("scene.toml:1:") && e.contains("`phong`") && e.contains("`blinn-phong`"), "{e}");
    }

    #[test]
    fn an_orthographic_camera_takes_a_height_and_no_fov() {
        let at = Path::new("scene.toml");
        let scene =
            parse("[camera]\nprojection = \"orthographic\"\nheight = 2.5\nnear = 0.01\nfar = 1e5\n", at).unwrap();
        assert_eq!(scene.camera.projection, Projection::Orthographic { height: 2.5 });
        // far / near beyond 2^20 is fine: orthographic depth is linear.
        assert_eq!((scene.camera.near, scene.camera.far), (0.01, 1e5));
        let list = "[[camera]]\nname = \"top\"\nprojection = \"orthographic\"\nheight = 4\n[[camera]]\nname = \"p\"\n";
        let views = parse(list, at).unwrap().views;
        assert_eq!(views[0].camera.projection, Projection::Orthographic { height: 4.0 });
        assert_eq!(views[1].camera.projection, Projection::Perspective);
        for (text, what) in [
            ("[camera]\nprojection = \"orthographic\"\n", "camera.projection: an orthographic camera needs `height`"),
            ("[camera]\nprojection = \"orthographic\"\nheight = 0\n", "camera.height: 0 is out of range"),
            ("[camera]\nprojection = \"orthographic\"\nheight = 2\nfov_y = 30\n", "camera.fov_y: is a perspective"),
            ("[camera]\nheight = 2\n", "camera.height: is an orthographic camera's"),
            ("[camera]\nprojection = \"fisheye\"\n", "`orthographic`"),
        ] {
            let e = error_of(text);
            assert!(e.contains(what), "{text}: {e}");
        }
    }

    #[test]
    fn unknown_field_names_line_and_field() {
        let e = error_of("[camera]\neye = [0, 0, 5]\ncolour = 1\n");
        assert!(e.starts_with("scene.toml:3:"), "{e}");
        assert!(e.contains("colour"), "{e}");
    }

    #[test]
    fn wrong_type_is_reported() {
        let e = error_of("[output]\nwidth = \"wide\"\n");
        assert!(e.starts_with("scene.toml:2:"), "{e}");
    }

    #[test]
    fn zero_direction_is_rejected() {
        let e = error_of("[[light]]\ntype = \"directional\"\ndirection = [0, 0, -1]\n[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n");
        // At the field's line, as a type error is (not the table's, line 4).
        assert!(e.starts_with("scene.toml:6:"), "{e}");
        assert!(e.contains("light[1].direction") && e.contains("zero length"), "{e}");
    }

    #[test]
    fn out_of_range_values_are_rejected() {
        for (text, field) in [
            ("[[light]]\ntype = \"spot\"\nposition = [0,0,0]\ndirection = [0,-1,0]\ncutoff = 200\n", "cutoff"),
            ("[[light]]\ntype = \"point\"\nposition = [0,0,0]\nrange = 0\n", "range"),
            ("[[light]]\ntype = \"point\"\nposition = [0,0,0]\nrange = -2\n", "range"),
            ("[[object]]\nshape = \"cube\"\n[object.material]\ndiffuse = [1.5, 0, 0]\n", "material.diffuse"),
            ("[output]\nwidth = 0\n", "width"),
            ("[camera]\nnear = 1\nfar = 0.5\n", "far"),
            ("[camera]\nfov_y = 180\n", "fov_y"),
            ("[[object]]\nshape = \"cube\"\nscale = [1, 0, 1]\n", "scale"),
        ] {
            let e = error_of(text);
            assert!(e.contains(field) && e.contains("allowed") || e.contains("must be"), "{field}: {e}");
        }
    }

    #[test]
    fn shadows_are_off_unless_asked_and_their_settings_are_checked() {
        let at = Path::new("scene.toml");
        let light = |extra: &str| format!("[[light]]\ntype = \"point\"\nposition = [0, 3, 0]\n{extra}");
        assert_eq!(parse(&light(""), at).unwrap().lights[0].shadows, None);
        assert_eq!(parse(&light("shadows = false\n"), at).unwrap().lights[0].shadows, None);
        let on = parse(&light("shadows = true\n"), at).unwrap().lights[0].shadows;
        assert_eq!(on, Some(Shadows { map_size: 1024, bias: 1.5 }));
        let set = parse(&light("shadows = true\nshadow_map = 512\nshadow_bias = 3\n"), at).unwrap();
        assert_eq!(set.lights[0].shadows, Some(Shadows { map_size: 512, bias: 3.0 }));
        for (extra, expected) in [
            ("shadows = true\nshadow_map = 8\n", "light[0].shadow_map: 8 is out of range; allowed: 16 to 4096"),
            ("shadows = true\nshadow_map = 5000\n", "allowed: 16 to 4096 texels a side"),
            ("shadows = true\nshadow_bias = -1\n", "light[0].shadow_bias: -1 is out of range; allowed: 0 to 64"),
            ("shadows = true\nshadow_bias = nan\n", "shadow_bias: NaN is out of range"),
            ("shadow_map = 512\n", "light[0].shadow_map: applies only to a light with `shadows = true`"),
            ("shadows = false\nshadow_bias = 2\n", "shadow_bias: applies only to a light with `shadows = true`"),
        ] {
            let e = error_of(&light(extra));
            assert!(e.starts_with("scene.toml:") && e.contains(expected), "{extra:?}: {e}");
        }
        let e = error_of("[[light]]\ntype = \"ambient\"\nshadows = true\n");
        assert!(e.contains("an ambient light has no `shadows`"), "{e}");
        let e = error_of("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\ndirection = [0, 1, 0]\n");
        assert!(e.contains("a point light has no `direction`"), "{e}");
    }

    #[test]
    fn a_tiny_scale_is_named_for_what_it_is() {
        let e = error_of("[[object]]\nshape = \"cube\"\nscale = 1e-20\n");
        assert!(e.contains("has a component under 1e-12 in magnitude") && !e.contains("zero"), "{e}");
    }

    #[test]
    fn fields_foreign_to_a_light_type_are_rejected() {
        let e = error_of("[[light]]\ntype = \"point\"\nposition = [0,0,0]\ndirection = [0,1,0]\n");
        assert!(e.contains("point light has no `direction`"), "{e}");
        let e = error_of("[[light]]\ntype = \"directional\"\ndirection = [0,1,0]\nrange = 3\n");
        assert!(e.contains("directional light has no `range`"), "{e}");
    }

    #[test]
    fn full_example_parses() {
        let scene = parse(
            r#"
            [output]
            width = 64
            height = 48
            background = [0.1, 0.2, 0.3]
            [camera]
            eye = [0, 0, 5]
            fov_y = 45
            [[light]]
            type = "ambient"
            ambient = [0.2, 0.2, 0.2]
            [[light]]
            type = "spot"
            position = [0.0, 3.0, 0.0]
            direction = [0.0, -2.0, 0.0]
            cutoff = 30.0
            exponent = 10.0
            diffuse = [5.0, 5.0, 5.0]
            [[object]]
            shape = "sphere"
            segments = 8
            scale = [1, 2, 3]
            rotate = [90, 0, 0]
            [object.material]
            shininess = 32.0
            "#,
            Path::new("scene.toml"),
        )
        .unwrap();
        assert_eq!((scene.width, scene.height), (64, 48));
        assert_eq!(scene.lights.len(), 2);
        match scene.lights[1].kind {
            LightKind::Spot { direction, .. } => assert_eq!(direction, Vec3::NEG_Y),
            ref k => panic!("not a spot: {k:?}"),
        }
        assert_eq!(scene.materials[0].shininess, 32.0);
        assert_eq!(scene.materials[0].diffuse, Vec3::splat(0.8));
        // rotate 90° about X takes +Y to +Z; then scale applies first: (0,1,0) -> (0,2,0) -> (0,0,2).
        let p = scene.objects[0].model.transform_point3(Vec3::Y);
        assert!((p - Vec3::new(0.0, 0.0, 2.0)).length() < 1e-5, "{p}");
    }

    #[test]
    fn rotation_order_is_x_then_y_then_z() {
        let scene = parse("[[object]]\nshape = \"cube\"\nrotate = [90, 90, 0]\n", Path::new("s.toml")).unwrap();
        // X first: +Y -> +Z; then Y by 90°: +Z -> +X.
        let p = scene.objects[0].model.transform_point3(Vec3::Y);
        assert!((p - Vec3::X).length() < 1e-5, "{p}");
    }
}
