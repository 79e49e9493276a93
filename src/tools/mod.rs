//! What is built on the public API: batches of views, the benchmark, backend comparison,
//! debug views and the font they draw text with. Nothing below imports from here.

pub mod batch;
pub mod bench;
pub mod compare;
pub mod debug_view;
mod font;
