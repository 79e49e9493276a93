//! The three ways to render a scene, behind one switch.
//!
//! - `compute`: tiled rasterization and shading in compute shaders (the product);
//! - `pipeline`: Vulkan's graphics pipeline, the driver's own rasterizer, with the same
//!   lighting code in the fragment shader: the oracle for coverage and a speed baseline;
//! - `cpu`: the reference renderer in Rust, with no Vulkan at all.
//!
//! Every backend is driven through [`crate::Renderer`]. The two Vulkan backends share
//! [`upload`]: the scene and view buffers on the device.

pub(crate) mod compute;
pub mod cpu;
pub(crate) mod pipeline;
pub(crate) mod upload;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    Compute,
    Pipeline,
    Cpu,
}

impl Backend {
    pub const ALL: [Backend; 3] = [Backend::Compute, Backend::Pipeline, Backend::Cpu];

    pub fn name(self) -> &'static str {
        match self {
            Backend::Compute => "compute",
            Backend::Pipeline => "pipeline",
            Backend::Cpu => "cpu",
        }
    }

    pub fn needs_vulkan(self) -> bool {
        self != Backend::Cpu
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| format!("unknown backend `{s}`; the backends are compute, pipeline and cpu"))
    }
}
