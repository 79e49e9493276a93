//! PNG output (and any other file tilelight writes). A file appears whole or not at all:
//! the image is encoded in memory, written to a temporary file beside the target, then
//! renamed over it. Standard output (`-`), FIFOs and devices are written straight into
//! (see [`write_file`]).

use std::io::Write;
use std::path::{Path, PathBuf};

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

/// Writes `bytes` to `path`:
/// - `-`: to standard output, for piping;
/// - a FIFO, a character or block device (`/dev/null`, `/dev/stdout`): straight into it,
///   so the node stays what it is;
/// - a regular file or a path that does not exist yet: whole or not at all, through a
///   temporary file beside it that is renamed over it (an existing file keeps its mode);
/// - a symbolic link: the same, at the file it points to (the link stays a link).
///
/// A write that fails (no space left, `/dev/full`, a closed pipe) is an error.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        return out.write_all(bytes).and_then(|_| out.flush()).map_err(io);
    }
    let target = follow_links(path).map_err(io)?;
    match std::fs::metadata(&target) {
        Ok(meta) if meta.is_dir() => Err(io(std::io::Error::other("is a directory; give a file name"))),
        Ok(meta) if !meta.is_file() => std::fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .and_then(|mut f| f.write_all(bytes).and_then(|_| f.flush()))
            .map_err(io),
        existing => replace_whole(&target, bytes, existing.ok().map(|m| m.permissions())).map_err(io),
    }
}

/// `path` with every symbolic link along its last component followed (a dangling link
/// gives the path it points to, which the write then creates).
fn follow_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = std::fs::read_link(&current)?;
                current = current.parent().unwrap_or(Path::new("")).join(link);
            }
            _ => return Ok(current),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// A temporary file beside `path`, written and synced, then renamed over it.
fn replace_whole(path: &Path, bytes: &[u8], mode: Option<std::fs::Permissions>) -> std::io::Result<()> {
    let file_name = path.file_name().ok_or_else(|| std::io::Error::other("not a file name"))?;
    let tmp = path.with_file_name(format!(".{}.{}.tmp", file_name.to_string_lossy(), std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| {
            f.write_all(bytes)?;
            if let Some(mode) = mode {
                f.set_permissions(mode)?;
            }
            f.sync_all()
        })
        .and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
