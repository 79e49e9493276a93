//! The SPIR-V that `build.rs` compiled from `shaders/`, one constant per shader
//! (`TILES_COMP` for `tiles.comp`), and [`COMPILER`], the compiler that made it.

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
