//! tilelight: a headless renderer that draws triangle meshes lit by the Phong reflection
//! model, with tiled rasterization and per-pixel lighting in Vulkan compute shaders.
//!
//! ```no_run
//! use tilelight::{Renderer, RendererOptions, View};
//! let scene = tilelight::scene::load("examples/lecture.toml".as_ref())?;
//! let mut renderer = Renderer::new(&RendererOptions::default())?;
//! let gpu_scene = renderer.upload(&scene)?;
//! let frame = renderer.render(&gpu_scene, &View::of(&scene))?;
//! tilelight::output::write_png("lecture.png".as_ref(), &frame)?;
//! # Ok::<(), tilelight::Error>(())
//! ```
//!
//! The modules are layers, and each imports only from the layers below it
//! (`scripts/check-layers` checks this; ARCHITECTURE.md draws it):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | 0 | [`error`] | the one error type every layer returns |
//! | 1 | [`scene`], [`vulkan`] | the scene model and its file formats; Vulkan with nothing of tilelight in it |
//! | 2 | `gpu` | the contract with the shaders: constants, structs, bindings, output [`planes`], packing, shadow plan, frame |
//! | 3 | `backend` | compute, pipeline and cpu |
//! | 4 | `api` | [`Renderer`] and the [`output`] encoders |
//! | 5 | [`tools`] | batches, the benchmark, comparison, debug views |
//!
//! See [`Renderer`] for what lives how long.

pub mod error;

pub mod scene;
pub mod vulkan;

pub(crate) mod gpu;

pub(crate) mod backend;

pub(crate) mod api;

pub mod tools;

pub use api::output;
pub use api::renderer::{FrameTicket, GpuScene, Renderer, RendererOptions, MAX_FRAMES_BEGUN};
pub use backend::{cpu, Backend};
pub use error::{Error, Result, SceneError, Setting};
pub use gpu::constants;
pub use gpu::frame::{DepthMeasure, Frame, FrameOutputs, FrameStats};
pub use gpu::planes;
/// The GLSL compiler that made the embedded SPIR-V, with its version (`build.rs`).
pub use gpu::shaders::COMPILER as SHADER_COMPILER;
pub use scene::View;
pub use tools::{batch, bench, compare, debug_view};
