//! The library's one error type. Every variant says what failed and, where it helps,
//! what to do about it; nothing a user's input or a driver can break is `unwrap()`ed.
//!
//! Messages speak of the library's API: where one names a setting that would avoid the
//! error, it names it as a Rust program sets it, one of the [`Setting`]s. A front end
//! with names of its own for them (the command line's flags) puts its names in their
//! place.

use std::path::PathBuf;

use ash::vk;

pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A problem in a scene file or a file it refers to: which file, where, what was wrong.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct SceneError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub message: String,
}

/// Something a scene file or a file it refers to got wrong that loading tolerates, with a
/// documented fallback (an OBJ's missing material library, say): which file, where, what.
/// Loading keeps them in [`Scene::warnings`](crate::scene::Scene::warnings); the command
/// line prints each as `warning: …` on stderr.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}{}: {}", self.file.display(), self.line.map(|l| format!(":{l}")).unwrap_or_default(), self.message)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Scene(#[from] SceneError),

    #[error(
        "the Vulkan loader (libvulkan) could not be loaded: {0}\n\
         install a loader and a driver, e.g. `apt-get install libvulkan1 mesa-vulkan-drivers` \
         (or run scripts/setup.sh)"
    )]
    NoLoader(String),

    #[error("{0}")]
    NoDevice(String),

    /// A value that cannot be carried out as given (an output path pattern, an SSAA
    /// factor out of range): the value is wrong, whoever chose it.
    #[error("{0}")]
    Usage(String),

    /// The caller broke the API's contract: a scene rendered by a renderer that did not
    /// upload it, an encoder asked for an output the frame was not rendered with, a GPU
    /// renderer made without a context. A bug in the calling program, not in tilelight
    /// (that is [`Error::Internal`]) and not in the scene.
    #[error("misuse of the API: {0}")]
    Misuse(String),

    /// Something this backend does not make (the message names what, and which backend does).
    #[error("{0}")]
    Unsupported(String),

    #[error(
        "the Khronos validation layer was requested but is not installed \
         (`apt-get install vulkan-validationlayers`)"
    )]
    NoValidationLayer,

    #[error("{call} failed: {result}")]
    Vulkan { call: &'static str, result: vk::Result },

    /// The device did not finish `work` ("the frame", "the upload (its copies and shadow
    /// maps)", or "its work" where no caller said) within `limit`.
    #[error(
        "the GPU did not finish {work} within {} s (the frame timeout; `Renderer::set_frame_timeout` sets it): the \
         device may be hung; this renderer can no longer be used",
        .limit.as_secs_f64()
    )]
    Timeout { work: &'static str, limit: std::time::Duration },

    #[error("the Vulkan device was lost ({0}): the driver or GPU failed; this renderer can no longer be used")]
    DeviceLost(String),

    #[error("{call} failed: out of {} memory", if *.host { "host" } else { "device" })]
    OutOfMemory { call: &'static str, host: bool },

    #[error(
        "GPU memory for `{what}` ({size} bytes asked for; the device's largest memory heap has {heap} bytes): {source}"
    )]
    Allocation {
        what: String,
        size: u64,
        heap: u64,
        #[source]
        source: gpu_allocator::AllocationError,
    },

    #[error("{0}")]
    TooLarge(String),

    #[error("invalid view: {0}")]
    InvalidView(String),

    #[error("invalid option: {0}")]
    InvalidOption(String),

    #[error("buffer `{0}` is not host-visible, so the host cannot read or write it")]
    NotMapped(String),

    /// A broken invariant inside tilelight itself (a bug, not a bad input, and not the
    /// caller's misuse, which is [`Error::Misuse`]).
    #[error("internal error: {0}")]
    Internal(String),

    #[error("shader `{name}`: {message}")]
    Shader { name: String, message: String },

    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("encoding {}: {source}", path.display())]
    Encode {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
}

/// A setting of the library's API that an error message names as the way around it
/// ("use the cpu backend (`Backend::Cpu`)", say), written as a Rust program sets it: its
/// `Display`, [`Setting::api_name`]. A front end that offers the settings under names
/// of its own (the command line's flags) replaces each of [`Setting::ALL`] in the
/// message by its own name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Setting {
    /// Which Vulkan device: `RendererOptions::device`, `ContextDesc::device`.
    Device,
    /// How long a frame may take on the device: `Renderer::set_frame_timeout`.
    FrameTimeout,
    /// Samples a pixel along each axis: `Renderer::set_ssaa`.
    Ssaa,
    /// The cpu backend, which needs no Vulkan: `Backend::Cpu`.
    CpuBackend,
    /// Every light's shadows off: `Scene::remove_shadows`.
    NoShadows,
}

impl Setting {
    pub const ALL: [Setting; 5] =
        [Setting::Device, Setting::FrameTimeout, Setting::Ssaa, Setting::CpuBackend, Setting::NoShadows];

    /// How messages name it: the Rust item, in backticks.
    pub fn api_name(self) -> &'static str {
        match self {
            Setting::Device => "`ContextDesc::device`",
            Setting::FrameTimeout => "`Renderer::set_frame_timeout`",
            Setting::Ssaa => "`Renderer::set_ssaa`",
            Setting::CpuBackend => "`Backend::Cpu`",
            Setting::NoShadows => "`Scene::remove_shadows`",
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.api_name())
    }
}

impl Error {
    /// A timeout, said of `work` ("the frame"); any other error as it is.
    pub fn while_waiting_for(self, work: &'static str) -> Error {
        match self {
            // A wait for an earlier frame (`Context::settle`) keeps its name.
            Error::Timeout { limit, work: "its work" } => Error::Timeout { work, limit },
            other => other,
        }
    }
}

/// Attaches the name of the Vulkan call to a raw `vk::Result`.
pub trait VkResultExt<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| match result {
            vk::Result::ERROR_DEVICE_LOST => Error::DeviceLost(call.into()),
            vk::Result::ERROR_OUT_OF_HOST_MEMORY => Error::OutOfMemory { call, host: true },
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => Error::OutOfMemory { call, host: false },
            result => Error::Vulkan { call, result },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_is_listed_once_with_a_name_of_its_own() {
        // A new setting must get a place here (the match is exhaustive) and in `ALL`.
        let place = |s: Setting| match s {
            Setting::Device => 0,
            Setting::FrameTimeout => 1,
            Setting::Ssaa => 2,
            Setting::CpuBackend => 3,
            Setting::NoShadows => 4,
        };
        let mut places: Vec<usize> = Setting::ALL.iter().map(|&s| place(s)).collect();
        places.sort();
        assert_eq!(places, (0..Setting::ALL.len()).collect::<Vec<_>>());
        // Quoted as code, so that a front end's replacement cannot hit plain words.
        for s in Setting::ALL {
            assert!(s.api_name().len() > 2 && s.api_name().starts_with('`') && s.api_name().ends_with('`'), "{s}");
        }
    }
}
