//! PNG output (and any other file tilelight writes). The file appears whole or not at all: the image is encoded in memory,
//! written to a temporary file beside the target, then renamed over it.

use std::io::Write;
use std::path::Path;

use image::ImageEncoder;

use crate::error::{Error, Result};
use crate::render::Frame;

pub fn encode_png(image: &Frame, path: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(&image.rgb, image.width, image.height, image::ExtendedColorType::Rgb8)
        .map_err(|source| Error::Encode { path: path.to_path_buf(), source })?;
    Ok(bytes)
}

pub fn write_png(path: &Path, image: &Frame) -> Result<()> {
    write_file(path, &encode_png(image, path)?)
}

/// Writes `bytes` to `path` whole or not at all: a temporary file beside it, then a rename.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let file_name = path.file_name().ok_or_else(|| io(std::io::Error::other("not a file name")))?;
    let tmp = path.with_file_name(format!(".{}.{}.tmp", file_name.to_string_lossy(), std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}
