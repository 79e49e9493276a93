//! The SPIR-V that `build.rs` compiled from `shaders/`, one constant per shader
//! (`TILES_COMP` for `tiles.comp`), all of them by file name in [`ALL`], and [`COMPILER`],
//! the compiler that made them.

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
