//! The file itself: the JSON document (from a `.gltf` file or a GLB's JSON chunk), the
//! extensions it requires, the crate's validation, and the buffers' bytes.
//!
//! GLB chunks, data URIs and buffer files are read here rather than by the crate: its
//! GLB reader subtracts from a header length it has not checked, and its URI reader
//! unwraps a percent-decoding that fails on bytes that are not UTF-8.

use std::path::{Path, PathBuf};

use ::gltf::json;
use ::gltf::Document;

use super::Ctx;
use crate::error::SceneError;
use crate::scene::input;

/// The extensions a file may require: the ones this loader reads.
pub const READ_EXTENSIONS: [&str; 3] =
    ["KHR_lights_punctual", "KHR_texture_transform", "KHR_materials_emissive_strength"];

/// Validation problems listed in one error before "and N more".
const LISTED_PROBLEMS: usize = 5;

/// A parsed and validated glTF document and the bytes of its buffers, in order.
pub struct Loaded {
    pub document: Document,
    pub buffers: Vec<Vec<u8>>,
}

/// Parses `bytes` (a `.gltf` file's JSON, or a GLB), checks its version, required
/// extensions and structure, and reads its buffers.
pub fn open(ctx: &mut Ctx, bytes: &[u8]) -> Result<Loaded, SceneError> {
    let is_glb = bytes.starts_with(b"glTF");
    let wants_glb = ctx.path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if wants_glb && !is_glb {
        return Err(ctx.err("is not a GLB file: it does not start with the magic bytes `glTF`".into()));
    }
    let (root, blob) = if is_glb {
        let (json_chunk, bin) = split_glb(bytes).map_err(|m| ctx.err(format!("invalid GLB: {m}")))?;
        let root = json::deserialize::from_slice::<json::Root>(json_chunk).map_err(|e| {
            ctx.err(format!(
                "invalid glTF JSON in the GLB's JSON chunk (line {}, column {}): {e}",
                e.line(),
                e.column()
            ))
        })?;
        (root, bin)
    } else {
        let root = json::deserialize::from_slice::<json::Root>(bytes).map_err(|e| SceneError {
            file: ctx.path.to_path_buf(),
            line: (e.line() > 0).then_some(e.line()),
            message: format!("invalid glTF JSON: {e}"),
        })?;
        (root, None)
    };
    check_version(ctx, &root)?;
    check_required_extensions(ctx, &root)?;
    validate(ctx, &root)?;
    let document = Document::from_json_without_validation(root);
    let buffers = read_buffers(ctx, &document, blob)?;
    Ok(Loaded { document, buffers })
}

/// The JSON chunk and the BIN chunk (if any) of a GLB file. Chunks of other types after
/// the JSON chunk are skipped, as the GLB specification says.
pub fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    let word = |at: usize| -> Option<u32> { Some(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?)) };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(format!("the file is {} bytes, shorter than the 12-byte GLB header", bytes.len()));
    };
    if version != 2 {
        return Err(format!("GLB version {version}; tilelight reads version 2 (glTF 2.0)"));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(format!(
            "the header says the file is {length} bytes, but it is {} bytes: it is truncated",
            bytes.len()
        ));
    }
    let bytes = &bytes[..length];
    let mut at = 12;
    let mut chunks = Vec::new();
    while at < bytes.len() {
        let (Some(chunk_length), Some(kind)) = (word(at), bytes.get(at + 4..at + 8)) else {
            return Err(format!(
                "chunk {} at byte {at}: its 8-byte header runs past the end ({length} bytes)",
                chunks.len()
            ));
        };
        let start = at + 8;
        let end = start.checked_add(chunk_length as usize).filter(|&end| end <= bytes.len()).ok_or_else(|| {
            format!(
                "chunk {} at byte {at} says it holds {chunk_length} bytes, but only {} remain: the file is truncated",
                chunks.len(),
                bytes.len() - start
            )
        })?;
        chunks.push((kind, &bytes[start..end]));
        at = end;
    }
    match chunks.first() {
        Some((kind, json)) if *kind == b"JSON" => {
            let bin = chunks.get(1).filter(|(kind, _)| *kind == b"BIN\0").map(|(_, data)| *data);
            Ok((json, bin))
        }
        Some((kind, _)) => {
            Err(format!("the first chunk is of type {:?}; it must be the JSON chunk", String::from_utf8_lossy(kind)))
        }
        None => Err("it has no chunks; a GLB needs a JSON chunk".into()),
    }
}

/// glTF 2.x only: `asset.version` must have major version 2.
fn check_version(ctx: &Ctx, root: &json::Root) -> Result<(), SceneError> {
    let version = &root.asset.version;
    if version.split('.').next() != Some("2") {
        return Err(ctx.err(format!("asset.version is \"{version}\"; tilelight reads glTF 2.0")));
    }
    Ok(())
}

/// Every extension in `extensionsRequired` must be one this loader reads.
fn check_required_extensions(ctx: &Ctx, root: &json::Root) -> Result<(), SceneError> {
    for (i, name) in root.extensions_required.iter().enumerate() {
        if !READ_EXTENSIONS.contains(&name.as_str()) {
            let hint = match name.as_str() {
                "KHR_draco_mesh_compression" | "EXT_meshopt_compression" | "KHR_mesh_quantization" => {
                    "; export the model without mesh compression or quantization"
                }
                _ => "",
            };
            return Err(ctx.err(format!(
                "extensionsRequired[{i}] is `{name}`, an extension tilelight does not read; it reads {}{hint}",
                READ_EXTENSIONS.join(", ")
            )));
        }
    }
    Ok(())
}

/// The crate's checks (indices in range, required fields present, enumerations known),
/// which its accessors rely on.
fn validate(ctx: &Ctx, root: &json::Root) -> Result<(), SceneError> {
    use json::validation::Validate;
    check_primitive_accessors(ctx, root)?;
    let mut problems = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| problems.push(format!("{}: {error}", path())));
    if problems.is_empty() {
        return Ok(());
    }
    let more = problems.len().saturating_sub(LISTED_PROBLEMS);
    problems.truncate(LISTED_PROBLEMS);
    let more = if more > 0 { format!("; and {more} more") } else { String::new() };
    Err(ctx.err(format!("invalid glTF: {}{more}", problems.join("; "))))
}

/// Every primitive's accessors exist: the crate's own validation indexes the accessors by
/// a primitive's `POSITION` without checking it first (a panic its fuzzing found).
fn check_primitive_accessors(ctx: &Ctx, root: &json::Root) -> Result<(), SceneError> {
    let count = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let at = |what: String, index: usize| {
                ctx.err(format!(
                    "meshes[{m}].primitives[{p}].{what} is accessor {index}, but the file has {count} accessors"
                ))
            };
            for (semantic, index) in &primitive.attributes {
                if index.value() >= count {
                    let name = match semantic {
                        json::validation::Checked::Valid(s) => s.to_string(),
                        json::validation::Checked::Invalid => "(an unknown attribute)".to_string(),
                    };
                    return Err(at(format!("attributes.{name}"), index.value()));
                }
            }
            if let Some(index) = primitive.indices.filter(|i| i.value() >= count) {
                return Err(at("indices".to_string(), index.value()));
            }
        }
    }
    Ok(())
}

/// The bytes of every buffer: the GLB's BIN chunk, a data URI, or a file beside the
/// model; each at least as long as its `byteLength`.
fn read_buffers(ctx: &mut Ctx, document: &Document, blob: Option<&[u8]>) -> Result<Vec<Vec<u8>>, SceneError> {
    let mut buffers = Vec::with_capacity(document.buffers().len());
    for buffer in document.buffers() {
        let at = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob.map(<[u8]>::to_vec).ok_or_else(|| {
                ctx.err(format!("{at} has no uri, so it is the GLB's BIN chunk, but the file has no BIN chunk"))
            })?,
            ::gltf::buffer::Source::Uri(uri) => match resolve(ctx.dir, uri) {
                Ok(Uri::Data(data)) => data,
                Ok(Uri::File(path)) => {
                    let data = input::read_bytes(&path, "buffer", input::MAX_MESH_BYTES)
                        .map_err(|e| ctx.err(format!("{at}.uri \"{uri}\": {} (`{}`)", e.message, path.display())))?;
                    ctx.add_source(path, "buffer");
                    data
                }
                Err(m) => return Err(ctx.err(format!("{at}.uri: {m}"))),
            },
        };
        if data.len() < buffer.length() {
            return Err(ctx.err(format!(
                "{at} is {} bytes long, but its byteLength is {}: the buffer is too short",
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Where a URI's bytes are.
pub enum Uri {
    /// A `data:` URI's bytes, decoded.
    Data(Vec<u8>),
    /// A file, relative to the model's folder.
    File(PathBuf),
}

/// Resolves a buffer's or image's URI: a base64 data URI, or a relative path
/// (percent-decoded) against `dir`, the model's folder.
pub fn resolve(dir: &Path, uri: &str) -> Result<Uri, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or_else(|| {
            "a data URI that is not base64 (`data:<type>;base64,<data>`); only base64 is read".to_string()
        })?;
        return base64_decode(data).map(Uri::Data).map_err(|m| format!("invalid base64 in the data URI: {m}"));
    }
    let scheme = uri.split(['/', '?', '#']).next().is_some_and(|head| head.contains(':'));
    if scheme {
        return Err(format!(
            "\"{uri}\" has a URI scheme tilelight does not read; allowed: data: URIs and paths relative to the model"
        ));
    }
    let path = percent_decode(uri).ok_or_else(|| format!("\"{uri}\" is not a valid percent-encoded UTF-8 path"))?;
    Ok(Uri::File(dir.join(path)))
}

/// `%XX` escapes decoded; `None` for a bad escape or bytes that are not UTF-8.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Standard base64 (RFC 4648, `+` and `/`), with or without `=` padding.
pub fn base64_decode(text: &str) -> Result<Vec<u8>, String> {
    use base64::engine::{general_purpose::GeneralPurposeConfig, DecodePaddingMode, GeneralPurpose};
    use base64::Engine;
    const ENGINE: GeneralPurpose = GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
    );
    ENGINE.decode(text).map_err(|e| e.to_string())
}
