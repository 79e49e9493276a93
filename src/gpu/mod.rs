//! The contract between the host and the shaders, shared by the three backends: the
//! constants both sides use, the plain-data mirrors of the shader structs, the descriptor
//! binding table, the table of output planes, the packing of a scene into those structs, the shadow-map plan, the
//! compiled shaders, and the frame every backend fills.
//!
//! It imports the scene model and the generic Vulkan layer, and nothing above them.

pub mod bindings;
pub mod constants;
pub mod frame;
pub mod pack;
pub mod planes;
pub mod shaders;
pub mod shadow;
pub mod structs;
