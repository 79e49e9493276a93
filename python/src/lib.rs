//! The `tilelight` Python package's native module, `tilelight._native`: the library API
//! (`Renderer`, scenes, cameras, frames) over PyO3, arrays through the `numpy` crate.
//!
//! - `errors.rs`: the library's errors as the package's exception classes.
//! - `scene.rs`: `Scene` (loaded, or built from arrays), `Material`, the lights.
//! - `camera.rs`: `Camera`: look-at, intrinsics with a pose, orthographic.
//! - `render.rs`: `Renderer`, `GpuScene`, the outputs as numpy arrays, `render_many`.

mod camera;
mod errors;
mod render;
mod scene;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<render::Renderer>()?;
    m.add_class::<render::GpuScene>()?;
    m.add_class::<render::Frames>()?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<scene::Material>()?;
    m.add_class::<scene::Light>()?;
    m.add_class::<camera::Camera>()?;
    m.add_function(wrap_pyfunction!(render::devices, m)?)?;
    m.add_function(wrap_pyfunction!(camera::read_cameras, m)?)?;
    m.add_function(wrap_pyfunction!(scene::load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scene::suite_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scene::point_light, m)?)?;
    m.add_function(wrap_pyfunction!(scene::spot_light, m)?)?;
    m.add_function(wrap_pyfunction!(scene::directional_light, m)?)?;
    m.add_function(wrap_pyfunction!(scene::ambient_light, m)?)?;
    m.add("OUTPUTS", render::OUTPUT_NAMES.to_vec())?;
    m.add("SHADER_COMPILER", tilelight::SHADER_COMPILER)?;
    Ok(())
}
