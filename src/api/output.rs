//! Image output: the color PNG, and the extra outputs (OpenEXR depth, the output planes
//! as their table says, normals PNG, 16-bit id PNGs, coverage mask). A file appears whole or not at all: the image is encoded in memory, written to a temporary file beside the target, then
//! renamed over it. Standard output (`-`), FIFOs and devices are written straight into
//! (see [`write_file`]).

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

use image::ImageEncoder;

use crate::error::{Error, Result};
use crate::gpu::constants::NO_TRIANGLE;
use crate::gpu::frame::{quantize_channel, Frame};
use crate::gpu::planes::{Encoding, PlaneId};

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

/// A PNG of `width × height` pixels of the given color type.
fn png(path: &Path, bytes: &[u8], width: u32, height: u32, color: image::ExtendedColorType) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(bytes, width, height, color)
        .map_err(|source| Error::Encode { path: path.to_path_buf(), source })?;
    Ok(out)
}

fn missing(path: &Path, what: &str) -> Error {
    Error::Misuse(format!(
        "{}: the frame has no {what} (the renderer was not asked for it: `Renderer::set_outputs`)",
        path.display()
    ))
}

/// The world-space normals as an RGB8 PNG of `round(255 · (0.5 · n + 0.5))` (black:
/// background).
pub fn encode_normals_png(path: &Path, frame: &Frame) -> Result<Vec<u8>> {
    if frame.normals.len() != 3 * frame.triangle.len() {
        return Err(missing(path, "normals"));
    }
    use rayon::prelude::*;
    const PIXELS: usize = 4096;
    let mut rgb = vec![0u8; frame.normals.len()];
    rgb.par_chunks_mut(3 * PIXELS).enumerate().for_each(|(chunk, rgb)| {
        for (k, px) in rgb.chunks_exact_mut(3).enumerate() {
            px.copy_from_slice(&frame.normal_rgb8(chunk * PIXELS + k));
        }
    });
    png(path, &rgb, frame.width, frame.height, image::ExtendedColorType::Rgb8)
}

/// Any RGB image (a debug view, say) as a PNG.
pub fn encode_rgb_png(path: &Path, image: &image::RgbImage) -> Result<Vec<u8>> {
    png(path, image.as_raw(), image.width(), image.height(), image::ExtendedColorType::Rgb8)
}

/// The coverage mask as an 8-bit grey PNG: 255 where a triangle is visible, 0 elsewhere.
pub fn encode_mask_png(path: &Path, frame: &Frame) -> Result<Vec<u8>> {
    let mask: Vec<u8> = frame.triangle.iter().map(|&t| if t == NO_TRIANGLE { 0 } else { 255 }).collect();
    png(path, &mask, frame.width, frame.height, image::ExtendedColorType::L8)
}

/// A 16-bit grey PNG of per-pixel ids: 0 for the background, else `1 + owner[triangle]`
/// (`owner` maps each triangle to its object, or to its material). `what` names the ids
/// in the error when there are too many for 16 bits. An `owner` without an entry for
/// every visible triangle (made for another scene) is [`Error::Misuse`].
pub fn encode_id_png(path: &Path, frame: &Frame, owner: &[u32], what: &str) -> Result<Vec<u8>> {
    if let Some(&t) = frame.triangle.iter().filter(|&&t| t != NO_TRIANGLE).find(|&&t| t as usize >= owner.len()) {
        return Err(Error::Misuse(format!(
            "{}: triangle {t} is visible, but the {what} list has {} triangles (made for another scene?)",
            path.display(),
            owner.len()
        )));
    }
    let count = owner.iter().max().map_or(0, |&m| m as u64 + 1);
    if count > u16::MAX as u64 {
        return Err(Error::TooLarge(format!(
            "{}: the scene has {count} {what}s; a 16-bit id image holds ids 1 to 65535",
            path.display()
        )));
    }
    let ids: Vec<u16> =
        frame.triangle.iter().map(|&t| if t == NO_TRIANGLE { 0 } else { 1 + owner[t as usize] as u16 }).collect();
    // The encoder takes 16-bit samples as bytes in native order.
    png(path, bytemuck::cast_slice(&ids), frame.width, frame.height, image::ExtendedColorType::L16)
}

/// OpenEXR of 32-bit float channels named `names`, one `Vec` of samples each (row-major,
/// row 0 at the top), in one layer named `layer`, losslessly compressed (ZIP).
fn encode_exr(path: &Path, width: u32, height: u32, layer: &str, channels: Vec<(&str, Vec<f32>)>) -> Result<Vec<u8>> {
    use exr::prelude::*;
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> =
        channels.into_iter().map(|(name, samples)| AnyChannel::new(name, FlatSamples::F32(samples))).collect();
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::named(layer),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut out).map_err(|e| crate::error::Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })?;
    Ok(out.into_inner())
}

/// The eye depth as a one-channel 32-bit float OpenEXR (channel `Z`; 0 for the background).
pub fn encode_depth_exr(path: &Path, frame: &Frame) -> Result<Vec<u8>> {
    if frame.eye_depth.len() != frame.triangle.len() {
        return Err(missing(path, "eye depth"));
    }
    encode_exr(path, frame.width, frame.height, "depth", vec![("Z", frame.eye_depth.clone())])
}

/// The distance along each pixel's ray ([`Frame::ray_distance`] for `camera`, the one
/// the frame was rendered with) as [`encode_depth_exr`] writes the eye depth.
pub fn encode_ray_distance_exr(path: &Path, frame: &Frame, camera: &crate::scene::Camera) -> Result<Vec<u8>> {
    if frame.eye_depth.len() != frame.triangle.len() {
        return Err(missing(path, "eye depth"));
    }
    encode_exr(path, frame.width, frame.height, "depth", vec![("Z", frame.ray_distance(camera))])
}

/// An output plane as its row of `gpu/planes.rs` says ([`Encoding`]): a 32-bit float
/// OpenEXR, or an 8-bit PNG stored as the frame's color is (with the sRGB curve when
/// [`Frame::srgb`]).
pub fn encode_plane(path: &Path, frame: &Frame, id: PlaneId) -> Result<Vec<u8>> {
    let srgb = frame.srgb;
    let plane = id.plane();
    let channels = plane.channels as usize;
    let samples = frame.plane(id);
    if samples.len() != channels * frame.triangle.len() || samples.is_empty() {
        return Err(missing(path, plane.what));
    }
    match plane.encoding {
        Encoding::Exr { layer, channels: names } => {
            let channel = |k: usize| samples.iter().skip(k).step_by(channels).copied().collect::<Vec<f32>>();
            let list = names.iter().enumerate().map(|(k, &name)| (name, channel(k))).collect();
            encode_exr(path, frame.width, frame.height, layer, list)
        }
        Encoding::Png8 => {
            let bytes: Vec<u8> = samples.iter().map(|&c| quantize_channel(c as f64, srgb)).collect();
            let color = if channels == 1 { image::ExtendedColorType::L8 } else { image::ExtendedColorType::Rgb8 };
            png(path, &bytes, frame.width, frame.height, color)
        }
    }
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
    stage(path, bytes)?.finish()
}

/// Writes several files as one: every regular file's temporary file is written first,
/// then the streams and devices, and only then are the temporary files renamed over
/// their targets. A failure before the renames leaves every target as it was (and no
/// temporary file behind).
pub fn write_files(files: Vec<(PathBuf, Vec<u8>)>) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    let mut direct = Vec::new();
    for (path, bytes) in &files {
        match stage(path, bytes)? {
            s @ Staged::Temp { .. } => staged.push(s),
            s => direct.push(s),
        }
    }
    for s in direct.into_iter().chain(staged) {
        s.finish()?;
    }
    Ok(())
}

/// A file on its way to its target ([`stage`]): a temporary file already written beside
/// it (removed if dropped unfinished), or bytes for a stream or device.
enum Staged<'a> {
    Temp { tmp: TempFile, target: PathBuf, path: &'a Path },
    Stdout { bytes: &'a [u8] },
    Device { target: PathBuf, bytes: &'a [u8], path: &'a Path },
}

fn stage<'a>(path: &'a Path, bytes: &'a [u8]) -> Result<Staged<'a>> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    if path == Path::new("-") {
        return Ok(Staged::Stdout { bytes });
    }
    let target = follow_links(path).map_err(io)?;
    match std::fs::metadata(&target) {
        Ok(meta) if meta.is_dir() => Err(io(std::io::Error::other("is a directory; give a file name"))),
        Ok(meta) if !meta.is_file() => Ok(Staged::Device { target, bytes, path }),
        existing => {
            let tmp = TempFile::write(&target, bytes, existing.ok().map(|m| m.permissions()))?;
            Ok(Staged::Temp { tmp, target, path })
        }
    }
}

impl Staged<'_> {
    /// Writes the stream or device, or renames the temporary file over the target.
    fn finish(self) -> Result<()> {
        match self {
            Staged::Stdout { bytes } => {
                let mut out = std::io::stdout().lock();
                out.write_all(bytes)
                    .and_then(|_| out.flush())
                    .map_err(|source| Error::Io { path: PathBuf::from("-"), source })
            }
            Staged::Device { target, bytes, path } => std::fs::OpenOptions::new()
                .write(true)
                .open(&target)
                .and_then(|mut f| f.write_all(bytes).and_then(|_| f.flush()))
                .map_err(|source| Error::Io { path: path.to_path_buf(), source }),
            Staged::Temp { tmp, target, path } => {
                tmp.rename(&target).map_err(|source| Error::Io { path: path.to_path_buf(), source })
            }
        }
    }
}

/// Checks that `path` can be written as [`write_file`] writes it, before the work that
/// makes its bytes: its directory exists, is a directory and is writable (a file is made
/// there and removed at once, as the write's temporary file will be), and the path is not
/// a directory. Standard output (`-`), devices and FIFOs pass.
pub fn check_destination(path: &Path) -> Result<()> {
    destination(path, &mut HashSet::new())
        .map(|_| ())
        .map_err(|problem| Error::Io { path: path.to_path_buf(), source: std::io::Error::other(problem) })
}

/// Where writing a path goes ([`destination`]).
pub(crate) enum Destination {
    Stdout,
    /// An existing file, device or FIFO, links followed.
    Existing(PathBuf),
    /// A file to be made: its directory's canonical path joined with its name.
    New(PathBuf),
}

/// Where writing `path` would write, once it is known that it can be written; else what
/// is wrong. `writable` holds the directories already found writable (checked once each).
pub(crate) fn destination(path: &Path, writable: &mut HashSet<PathBuf>) -> std::result::Result<Destination, String> {
    if path == Path::new("-") {
        return Ok(Destination::Stdout);
    }
    let target = follow_links(path).map_err(|e| e.to_string())?;
    match std::fs::metadata(&target) {
        Ok(meta) if meta.is_dir() => return Err("is a directory; give a file name".into()),
        // A stream or a device is written into, where it is.
        Ok(meta) if !meta.is_file() => return Ok(Destination::Existing(target)),
        Ok(_) => {}
        // Missing, or a file where a directory should be: the directory says which below.
        Err(e) if matches!(e.kind(), std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory) => {}
        Err(e) => return Err(e.to_string()),
    }
    let name = target.file_name().ok_or("does not end in a file name")?;
    let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => return Err(format!("`{}` is not a directory", dir.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(format!("the directory `{}` does not exist", dir.display()))
        }
        Err(e) => return Err(format!("the directory `{}`: {e}", dir.display())),
    }
    let canonical = std::fs::canonicalize(dir).map_err(|e| format!("the directory `{}`: {e}", dir.display()))?;
    if !writable.contains(&canonical) {
        probe_writable(&canonical).map_err(|e| {
            format!(
                "cannot create the temporary file beside it: the directory `{}` is not writable ({e})",
                dir.display()
            )
        })?;
        writable.insert(canonical.clone());
    }
    match std::fs::metadata(&target) {
        Ok(_) => Ok(Destination::Existing(target)),
        Err(_) => Ok(Destination::New(canonical.join(name))),
    }
}

/// Whether a file can be made in `dir`: made and removed at once, as the writes' temporary
/// files will be.
fn probe_writable(dir: &Path) -> std::io::Result<()> {
    let probe = dir.join(format!(".tilelight-probe.{}.tmp", std::process::id()));
    std::fs::OpenOptions::new().write(true).create_new(true).open(&probe)?;
    std::fs::remove_file(&probe)
}

/// `path` with every symbolic link along its last component followed (a dangling link
/// gives the path it points to, which the write then creates).
pub(crate) fn follow_links(path: &Path) -> std::io::Result<PathBuf> {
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

/// The temporary files written and not yet renamed or removed, process-wide, so that a
/// signal handler can remove them ([`remove_temp_files`]).
static LIVE_TEMP_FILES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes every temporary file of this process that is not yet renamed over its target:
/// for a front end that stops on a signal (SIGINT, SIGTERM) while files are being written.
pub fn remove_temp_files() {
    let mut live = LIVE_TEMP_FILES.lock().unwrap_or_else(|p| p.into_inner());
    for tmp in live.drain(..) {
        let _ = std::fs::remove_file(tmp);
    }
}

/// A temporary file beside a target (`.<name>.<pid>.tmp`), written and synced; removed
/// when dropped unless renamed.
struct TempFile {
    path: Option<PathBuf>,
}

impl TempFile {
    fn write(target: &Path, bytes: &[u8], mode: Option<std::fs::Permissions>) -> Result<TempFile> {
        let file_name = target.file_name().ok_or_else(|| Error::Io {
            path: target.to_path_buf(),
            source: std::io::Error::other("not a file name"),
        })?;
        let path = target.with_file_name(format!(".{}.{}.tmp", file_name.to_string_lossy(), std::process::id()));
        LIVE_TEMP_FILES.lock().unwrap_or_else(|p| p.into_inner()).push(path.clone());
        let tmp = TempFile { path: Some(path.clone()) };
        let dir = || path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let mut file = std::fs::File::create(&path).map_err(|source| Error::Io {
            path: target.to_path_buf(),
            source: std::io::Error::new(
                source.kind(),
                format!("cannot create the temporary file beside it in `{}`: {source}", dir().display()),
            ),
        })?;
        let written = file.write_all(bytes).and_then(|_| match mode {
            Some(mode) => file.set_permissions(mode),
            None => Ok(()),
        });
        written.and_then(|_| file.sync_all()).map_err(|source| Error::Io { path: target.to_path_buf(), source })?;
        Ok(tmp)
    }

    fn rename(mut self, target: &Path) -> std::io::Result<()> {
        let path = self.path.take().expect("a temporary file is renamed once");
        let renamed = std::fs::rename(&path, target);
        if renamed.is_err() {
            let _ = std::fs::remove_file(&path);
        }
        forget(&path);
        renamed
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(path) = self.path.take() {
            let _ = std::fs::remove_file(&path);
            forget(&path);
        }
    }
}

/// Takes a temporary file off the list of live ones.
fn forget(path: &Path) {
    let mut live = LIVE_TEMP_FILES.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(i) = live.iter().position(|p| p == path) {
        live.swap_remove(i);
    }
}
