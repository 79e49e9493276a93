//! Accessors: checked before the crate's reader sees them, then read.
//!
//! The reader trusts the file: it asserts (or hits `unreachable!`) on a component type
//! it does not expect, subtracts one from a count that may be zero, and slices with
//! offsets it has not bounded. So every accessor read here is checked first, with
//! checked arithmetic: its type, its count, and that its elements (and a sparse
//! accessor's indices and values) lie within their buffer views and buffers.

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::{Accessor, Primitive};
use glam::{Vec2, Vec3, Vec4};

use crate::scene::input;

/// What an accessor holds, which decides the types it may have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Position,
    Normal,
    TexCoord,
    Color,
    Index,
}

impl Role {
    /// The (component type, type) pairs glTF 2.0 allows, and whether integer components
    /// must be `normalized`.
    fn allowed(self) -> (&'static [(DataType, Dimensions)], bool, &'static str) {
        use DataType::{F32, U16, U32, U8};
        use Dimensions::{Scalar, Vec2, Vec3, Vec4};
        match self {
            Role::Position => (&[(F32, Vec3)], false, "VEC3 of FLOAT"),
            Role::Normal => (&[(F32, Vec3)], false, "VEC3 of FLOAT"),
            Role::TexCoord => (
                &[(F32, Vec2), (U8, Vec2), (U16, Vec2)],
                true,
                "VEC2 of FLOAT, or of normalized UNSIGNED_BYTE or UNSIGNED_SHORT",
            ),
            Role::Color => (
                &[(F32, Vec3), (F32, Vec4), (U8, Vec3), (U8, Vec4), (U16, Vec3), (U16, Vec4)],
                true,
                "VEC3 or VEC4 of FLOAT, or of normalized UNSIGNED_BYTE or UNSIGNED_SHORT",
            ),
            Role::Index => (
                &[(U8, Scalar), (U16, Scalar), (U32, Scalar)],
                false,
                "SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
            ),
        }
    }
}

/// Checks that the crate's reader can read `accessor` as `role` from `buffers` without
/// failing or panicking. The message says what is wrong (the caller says where).
pub fn check(accessor: &Accessor, role: Role, buffers: &[Vec<u8>]) -> Result<(), String> {
    let at = format!("accessors[{}]", accessor.index());
    let (types, normalized, allowed) = role.allowed();
    let (data_type, dimensions) = (accessor.data_type(), accessor.dimensions());
    if !types.contains(&(data_type, dimensions)) {
        return Err(format!("{at} is {}; allowed: {allowed}", type_name(data_type, dimensions)));
    }
    if normalized && data_type != DataType::F32 && !accessor.normalized() {
        return Err(format!("{at} is {} but not `normalized`; allowed: {allowed}", type_name(data_type, dimensions)));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!("{at} has count 0; an accessor holds at least one element"));
    }
    let size = accessor.size();
    match accessor.view() {
        Some(view) => check_span(&view, accessor.offset(), count, size, buffers).map_err(|m| format!("{at}: {m}"))?,
        None if accessor.sparse().is_none() => return Err(format!("{at} has neither a bufferView nor sparse values")),
        None => {
            if count.checked_mul(size).is_none_or(|bytes| bytes as u64 > input::MAX_MESH_BYTES) {
                return Err(format!("{at}: {count} elements of {size} bytes are more than tilelight reads"));
            }
        }
    }
    if let Some(sparse) = accessor.sparse() {
        check_sparse(&sparse, count, size, buffers).map_err(|m| format!("{at}.sparse: {m}"))?;
    }
    Ok(())
}

/// `count` elements of `size` bytes from byte `offset` of `view`, `view.stride()` apart
/// (or packed), lie within the view, and the view within its buffer.
fn check_span(
    view: &::gltf::buffer::View,
    offset: usize,
    count: usize,
    size: usize,
    buffers: &[Vec<u8>],
) -> Result<(), String> {
    let v = view.index();
    let b = view.buffer().index();
    let data = buffers.get(b).map_or(0, Vec::len);
    match view.offset().checked_add(view.length()) {
        Some(end) if end <= data => {}
        _ => {
            return Err(format!(
                "bufferViews[{v}] (byteOffset {}, byteLength {}) runs past the end of buffers[{b}], which has {data} \
                 bytes: the buffer is too short",
                view.offset(),
                view.length()
            ))
        }
    }
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!("bufferViews[{v}] has byteStride {stride}, less than an element's {size} bytes"));
    }
    let end = (count - 1).checked_mul(stride).and_then(|s| s.checked_add(size)).and_then(|s| s.checked_add(offset));
    match end {
        Some(end) if end <= view.length() => Ok(()),
        _ => Err(format!(
            "{count} elements of {size} bytes, {stride} apart from byte {offset}, run past the end of bufferViews[{v}] \
             ({} bytes): the accessor is out of range",
            view.length()
        )),
    }
}

/// A sparse accessor's indices and values lie within their views, and the indices
/// increase strictly and stay below the accessor's `count`.
fn check_sparse(
    sparse: &::gltf::accessor::sparse::Sparse,
    count: usize,
    size: usize,
    buffers: &[Vec<u8>],
) -> Result<(), String> {
    let n = sparse.count();
    if n == 0 {
        return Err("count is 0; a sparse accessor holds at least one value".into());
    }
    let indices = sparse.indices();
    let index_size = indices.index_type().size();
    let view = indices.view();
    check_span(&view, indices.offset(), n, index_size, buffers).map_err(|m| format!("indices: {m}"))?;
    check_span(&sparse.values().view(), sparse.values().offset(), n, size, buffers)
        .map_err(|m| format!("values: {m}"))?;
    let stride = view.stride().unwrap_or(index_size);
    let start = view.offset() + indices.offset();
    let bytes = &buffers[view.buffer().index()];
    let mut previous = None;
    for k in 0..n {
        let at = start + k * stride;
        let digits = &bytes[at..at + index_size];
        let index = digits.iter().rev().fold(0u64, |acc, &d| (acc << 8) | d as u64);
        if previous.is_some_and(|p| index <= p) || index >= count as u64 {
            return Err(format!(
                "indices[{k}] is {index}; sparse indices must increase strictly and stay below the accessor's count, {count}"
            ));
        }
        previous = Some(index);
    }
    Ok(())
}

/// An accessor's type as glTF writes it: "VEC3 of FLOAT".
fn type_name(data_type: DataType, dimensions: Dimensions) -> String {
    let component = match data_type {
        DataType::I8 => "BYTE",
        DataType::U8 => "UNSIGNED_BYTE",
        DataType::I16 => "SHORT",
        DataType::U16 => "UNSIGNED_SHORT",
        DataType::U32 => "UNSIGNED_INT",
        DataType::F32 => "FLOAT",
    };
    format!("{} of {component}", format!("{dimensions:?}").to_uppercase())
}

/// A primitive's vertices and triangles, in the file's own space.
#[derive(Debug, Default)]
pub struct Attributes {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
    pub colors: Option<Vec<Vec4>>,
    /// The vertex indices in order (`0..n` for a primitive without `indices`), not yet
    /// assembled into triangles.
    pub indices: Vec<u32>,
}

/// Reads a triangle primitive's attributes, each checked first. The error names the
/// attribute (`attributes.NORMAL`, `indices`) and what is wrong.
pub fn read(primitive: &Primitive, buffers: &[Vec<u8>]) -> Result<Attributes, String> {
    let attribute = |semantic: Semantic, name: &str, role: Role| -> Result<Option<Accessor>, String> {
        match primitive.get(&semantic) {
            Some(a) => check(&a, role, buffers).map(|()| Some(a)).map_err(|m| format!("attributes.{name} ({m})")),
            None => Ok(None),
        }
    };
    let positions = attribute(Semantic::Positions, "POSITION", Role::Position)?
        .ok_or_else(|| "attributes.POSITION is missing; a primitive needs positions".to_string())?;
    let n = positions.count();
    let mut counted = vec![];
    for (semantic, name, role) in [
        (Semantic::Normals, "NORMAL", Role::Normal),
        (Semantic::TexCoords(0), "TEXCOORD_0", Role::TexCoord),
        (Semantic::Colors(0), "COLOR_0", Role::Color),
    ] {
        if let Some(a) = attribute(semantic, name, role)? {
            if a.count() != n {
                return Err(format!("attributes.{name} has {} elements, but POSITION has {n}", a.count()));
            }
            counted.push(name);
        }
    }
    if let Some(indices) = primitive.indices() {
        check(&indices, Role::Index, buffers).map_err(|m| format!("indices ({m})"))?;
    }
    let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let missing = |name: &str| format!("attributes.{name} could not be read");
    let mut out = Attributes {
        positions: reader.read_positions().ok_or_else(|| missing("POSITION"))?.map(Vec3::from_array).collect(),
        ..Attributes::default()
    };
    if counted.contains(&"NORMAL") {
        out.normals = Some(reader.read_normals().ok_or_else(|| missing("NORMAL"))?.map(Vec3::from_array).collect());
    }
    if counted.contains(&"TEXCOORD_0") {
        let uvs = reader.read_tex_coords(0).ok_or_else(|| missing("TEXCOORD_0"))?.into_f32();
        out.uvs = Some(uvs.map(Vec2::from_array).collect());
    }
    if counted.contains(&"COLOR_0") {
        let colors = reader.read_colors(0).ok_or_else(|| missing("COLOR_0"))?.into_rgba_f32();
        out.colors = Some(colors.map(Vec4::from_array).collect());
    }
    out.indices = match reader.read_indices() {
        Some(indices) => indices.into_u32().collect(),
        None if primitive.indices().is_some() => return Err("indices could not be read".into()),
        None => (0..n as u32).collect(),
    };
    if let Some(&i) = out.indices.iter().find(|&&i| i as usize >= n) {
        return Err(format!("indices refer to vertex {i}, but POSITION has {n} vertices"));
    }
    Ok(out)
}

/// The triangles of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive's vertex
/// sequence, as glTF 2.0 (section 3.7.2.1) defines them; `Err` for a TRIANGLES list
/// whose length is not a multiple of 3.
pub fn assemble(mode: Mode, v: &[u32]) -> Result<Vec<[u32; 3]>, String> {
    let n = v.len();
    Ok(match mode {
        Mode::Triangles => {
            if !n.is_multiple_of(3) {
                return Err(format!("a TRIANGLES primitive of {n} vertices; it needs a multiple of 3"));
            }
            v.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
        }
        // p_i = (v_i, v_{i+(1+i%2)}, v_{i+(2−i%2)}): every other triangle reversed, so all
        // keep the first one's orientation.
        Mode::TriangleStrip => (0..n.saturating_sub(2)).map(|i| [v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]]).collect(),
        // p_i = (v_{i+1}, v_{i+2}, v_0).
        Mode::TriangleFan => (0..n.saturating_sub(2)).map(|i| [v[i + 1], v[i + 2], v[0]]).collect(),
        _ => Vec::new(),
    })
}
