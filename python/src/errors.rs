//! The library's errors as Python exceptions. The classes live in `tilelight/_errors.py`
//! (so that they can also derive from `ValueError`, `RuntimeError`): every one derives
//! from `tilelight.TilelightError`, and carries the message the command line prints.

use pyo3::prelude::*;
use tilelight::Error;

/// The exception class `name` of `tilelight._errors`, raised with `message`.
pub fn raise(py: Python<'_>, name: &str, message: String) -> PyErr {
    match py.import("tilelight._errors").and_then(|m| m.getattr(name)) {
        Ok(class) => PyErr::from_type(class.cast_into().expect("an exception class"), message),
        Err(e) => e,
    }
}

/// `SceneError`: a scene, a mesh's arrays, a material or a light is wrong.
pub fn scene(message: impl Into<String>) -> PyErr {
    Python::attach(|py| raise(py, "SceneError", message.into()))
}

/// `UsageError`: an argument is wrong (a camera, a size, an output's name or buffer).
pub fn usage(message: impl Into<String>) -> PyErr {
    Python::attach(|py| raise(py, "UsageError", message.into()))
}

/// The exception for a library error: its class by what failed, its text the library's.
pub fn from(e: Error) -> PyErr {
    let class = match &e {
        Error::Scene(_) => "SceneError",
        Error::NoLoader(_)
        | Error::NoDevice(_)
        | Error::Vulkan { .. }
        | Error::Timeout { .. }
        | Error::DeviceLost(_)
        | Error::OutOfMemory { .. }
        | Error::Allocation { .. }
        | Error::Shader { .. } => "DeviceError",
        Error::Usage(_)
        | Error::Misuse(_)
        | Error::Unsupported(_)
        | Error::TooLarge(_)
        | Error::InvalidView(_)
        | Error::InvalidOption(_) => "UsageError",
        _ => "TilelightError",
    };
    Python::attach(|py| raise(py, class, python_wording(&e.to_string())))
}

/// The library's messages name its settings as a Rust program sets them; in Python they
/// are the keyword arguments of `Renderer.render`.
fn python_wording(text: &str) -> String {
    use tilelight::Setting;
    Setting::ALL.iter().fold(text.to_string(), |text, &setting| {
        let python = match setting {
            Setting::Device => "`Renderer(device=...)`",
            Setting::FrameTimeout => "`Renderer.set_frame_timeout`",
            Setting::Ssaa => "`ssaa=`",
            Setting::CpuBackend => "`Renderer(\"cpu\")`",
            Setting::NoShadows => "lights without `shadows=True`",
        };
        text.replace(setting.api_name(), python)
    })
}
