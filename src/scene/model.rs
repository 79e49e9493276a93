//! Model files, whatever their format: OBJ/MTL (`obj.rs`), glTF 2.0 and GLB (`gltf.rs`),
//! PLY (`ply.rs`) and STL (`stl.rs`). The format comes from the file's extension; each
//! loader adds its materials and textures to the scene, its warnings to
//! `Scene::warnings` and the files it read to `Scene::sources`, and returns the model's
//! triangles in the model's own space, with its lights and cameras when it has them.

use std::path::Path;

use super::{Light, Mesh, NamedCamera, Scene};
use crate::error::SceneError;

/// A model file's format, known by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.obj`, with its MTL material libraries.
    Obj,
    /// `.gltf` (JSON, with external or embedded buffers) or `.glb` (binary).
    Gltf,
    /// `.ply`: ASCII or binary, either byte order.
    Ply,
    /// `.stl`: ASCII or binary.
    Stl,
}

/// The extensions tilelight reads, for messages.
pub const EXTENSIONS: &str = ".obj, .gltf, .glb, .ply and .stl";

impl Format {
    /// The format of `path` by its extension (in any case); an unknown one is an error
    /// that lists the formats.
    pub fn of(path: &Path) -> Result<Format, SceneError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("obj") => Ok(Format::Obj),
            Some("gltf" | "glb") => Ok(Format::Gltf),
            Some("ply") => Ok(Format::Ply),
            Some("stl") => Ok(Format::Stl),
            other => Err(SceneError {
                file: path.to_path_buf(),
                line: None,
                message: format!(
                    "{}; tilelight reads models whose names end in {EXTENSIONS} (OBJ, glTF 2.0, GLB, PLY, STL)",
                    match other {
                        Some(e) => format!("unknown model format `.{e}`"),
                        None => "the file name has no extension to tell its format".to_string(),
                    }
                ),
            }),
        }
    }
}

/// Triangles that are drawn alike: one mesh, and whether its back faces are culled
/// (glTF's `doubleSided: false`).
#[derive(Clone, Debug)]
pub struct Part {
    pub mesh: Mesh,
    pub cull_back_faces: bool,
}

/// What a model file holds, in the model's own space (a glTF file's scene space, its
/// node transforms applied).
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// At least one part, with at least one triangle in all.
    pub parts: Vec<Part>,
    /// The file's own lights (glTF `KHR_lights_punctual`), in the model's space.
    pub lights: Vec<Light>,
    /// The file's own cameras (glTF), in the model's space, named.
    pub cameras: Vec<NamedCamera>,
}

/// How a model's normals are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// `true`: the file's normals, or smooth ones where it gives none (area-weighted, over
    /// the faces that share a position). `false`: each triangle's own normal (STL: the
    /// file's facet normals, where they are not zero).
    pub smooth: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { smooth: true }
    }
}

/// Loads the model file `path` into `scene` (its materials, textures, warnings and
/// sources), returning its parts, lights and cameras.
pub fn load(path: &Path, scene: &mut Scene, options: Options) -> Result<Model, SceneError> {
    let format = Format::of(path)?;
    let mut model = match format {
        Format::Obj => {
            let mesh = super::obj::load(path, scene)?;
            Model { parts: vec![Part { mesh, cull_back_faces: false }], ..Model::default() }
        }
        Format::Gltf => super::gltf::load(path, scene, options)?,
        Format::Ply => Model {
            parts: vec![Part { mesh: super::ply::load(path, scene, options)?, cull_back_faces: false }],
            ..Model::default()
        },
        Format::Stl => Model {
            parts: vec![Part { mesh: super::stl::load(path, scene, options)?, cull_back_faces: false }],
            ..Model::default()
        },
    };
    for part in &mut model.parts {
        // STL's loader uses the file's own facet normals for flat shading.
        if !options.smooth && format != Format::Stl {
            part.mesh = part.mesh.flat_shaded();
        }
        part.mesh.check().map_err(|message| SceneError { file: path.to_path_buf(), line: None, message })?;
    }
    Ok(model)
}
