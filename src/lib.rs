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
//! See [`renderer`] for what lives how long.

pub mod backend;
pub mod batch;
pub mod bench;
pub mod bindings;
pub mod compare;
pub(crate) mod compute;
pub mod cpu;
pub mod debug_view;
pub mod error;
pub(crate) mod gpu_scene;
pub mod layout;
pub mod output;
pub(crate) mod pipeline;
pub mod render;
pub mod renderer;
pub mod scene;
pub mod shader_constants;
pub mod shadow;
pub mod vulkan;

pub use error::{Error, Result, SceneError};
pub use render::{Frame, FrameOutputs, FrameStats};
pub use renderer::{GpuScene, Renderer, RendererOptions};
pub use scene::View;
