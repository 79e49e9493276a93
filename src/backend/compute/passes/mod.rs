//! The compute passes, one module each. Every module says what its pass reads and
//! writes, builds its pipeline (checking the shader's workgroup size against the host's),
//! and records its dispatch, counted in threads (or read from the queue, for the tile path).

pub mod background;
pub mod cull;
pub mod queue;
pub mod resolve;
pub mod segments;
pub mod setup;
pub mod shade;
pub mod shadow_store;
pub mod tiles;
pub mod transform;
