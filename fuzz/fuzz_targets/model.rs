//! What every target does: the input as a model file of one format, loaded as a scene's
//! object would be. Any outcome but a panic (or a hang, or unbounded memory) is a pass.

use std::io::Write;

pub fn load(bytes: &[u8], extension: &str) {
    let mut file = tempfile::Builder::new().suffix(extension).tempfile().expect("a temporary file");
    file.write_all(bytes).expect("the input written");
    let mut scene = tilelight::scene::Scene::default();
    let _ = tilelight::scene::model::load(file.path(), &mut scene, tilelight::scene::model::Options::default());
}
