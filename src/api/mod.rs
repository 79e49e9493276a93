//! The public API: the persistent [`Renderer`](renderer::Renderer) over the three
//! backends, and the encoders that write its frames to files.

pub mod output;
pub mod renderer;
