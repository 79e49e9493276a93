//! glTF 2.0 and GLB models, through the `gltf` crate.

use std::path::Path;

use super::model::{Model, Options};
use super::Scene;
use crate::error::SceneError;

pub fn load(path: &Path, _scene: &mut Scene, _options: Options) -> Result<Model, SceneError> {
    Err(SceneError { file: path.to_path_buf(), line: None, message: "glTF is not read yet".into() })
}
