//! STL meshes.

use std::path::Path;

use super::{model::Options, Mesh, Scene};
use crate::error::SceneError;

pub fn load(path: &Path, _scene: &mut Scene, _options: Options) -> Result<Mesh, SceneError> {
    Err(SceneError { file: path.to_path_buf(), line: None, message: "STL is not read yet".into() })
}
