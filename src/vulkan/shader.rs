//! Decoding SPIR-V, and the little reflection a pipeline needs from it.

use crate::error::{Error, Result};

/// Decodes embedded SPIR-V (fixing alignment and checking the magic number).
pub fn words(name: &str, bytes: &[u8]) -> Result<Vec<u32>> {
    ash::util::read_spv(&mut std::io::Cursor::new(bytes))
        .map_err(|e| Error::Shader { name: name.to_string(), message: format!("invalid SPIR-V: {e}") })
}

/// The `LocalSize` execution mode of a compute shader, read from its SPIR-V.
pub fn local_size(words: &[u32]) -> Option<[u32; 3]> {
    const OP_EXECUTION_MODE: u32 = 16;
    const EXECUTION_MODE_LOCAL_SIZE: u32 = 17;
    let mut at = 5; // past the header
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let opcode = words[at] & 0xffff;
        if count == 0 || at + count > words.len() {
            return None;
        }
        if opcode == OP_EXECUTION_MODE && count >= 6 && words[at + 2] == EXECUTION_MODE_LOCAL_SIZE {
            return Some([words[at + 3], words[at + 4], words[at + 5]]);
        }
        at += count;
    }
    None
}
