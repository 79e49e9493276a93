//! Reading the files a scene names: regular files only (a device, a FIFO or a directory
//! could block or never end), each under a documented size limit, read whole.

use std::path::Path;

use crate::error::SceneError;

/// Largest scene file (TOML) and material library (MTL) read: 16 MiB.
pub const MAX_TEXT_BYTES: u64 = 16 << 20;
/// Largest OBJ mesh read: 1 GiB (a 10 M-triangle OBJ is about 600 MB).
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// The whole of `path`, a regular file (or a link to one) of at most `limit` bytes.
/// `what` names the kind of file in errors ("scene file", "mesh", "texture").
pub fn read_bytes(path: &Path, what: &str, limit: u64) -> Result<Vec<u8>, SceneError> {
    let err = |message: String| SceneError { file: path.to_path_buf(), line: None, message };
    let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot read {what}: {e}")))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a directory" } else { "not a regular file (a device, FIFO or socket)" };
        return Err(err(format!("cannot read {what}: it is {kind}; a {what} must be a regular file")));
    }
    if meta.len() > limit {
        return Err(err(format!(
            "{what} is {} bytes; the largest allowed is {limit} bytes ({} MiB)",
            meta.len(),
            limit >> 20
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read {what}: {e}")))?;
    // The size can change between the check and the read.
    if bytes.len() as u64 > limit {
        return Err(err(format!("{what} grew past the largest allowed size, {limit} bytes, while it was read")));
    }
    Ok(bytes)
}

/// The whole text of `path`, as [`read_bytes`] reads it, which must be UTF-8.
pub fn read_text(path: &Path, what: &str, limit: u64) -> Result<String, SceneError> {
    let bytes = read_bytes(path, what, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..valid].iter().filter(|&&b| b == b'\n').count() + 1;
        SceneError { file: path.to_path_buf(), line: Some(line), message: format!("{what} is not UTF-8 text") }
    })
}
