//! PLY meshes through `ply-rs-bw`: ASCII, binary little-endian and binary big-endian.
//!
//! The `vertex` element gives positions (`x y z`, any numeric type) and, optionally,
//! normals (`nx ny nz`), colours (`red green blue [alpha]`, `r g b [a]` or
//! `diffuse_red diffuse_green diffuse_blue [diffuse_alpha]`) and texture coordinates
//! (`s t`, `u v`, `texture_u texture_v` or `texture_s texture_t`). The `face` element's
//! `vertex_indices` (or `vertex_index`) list makes polygons, triangulated as fans; a
//! face's `texcoord` list (MeshLab's per-corner coordinates, `u v` for each corner)
//! takes the place of per-vertex ones. Other elements and properties are read past.
//!
//! Colours are sRGB-encoded, as scanners and photo-based tools store them: RGB is decoded
//! to linear, alpha stays linear. Integer channels are divided by their type's maximum
//! (255 for `uchar`), float channels must lie in [0, 1]. PLY's texture v runs up the
//! image, the mesh's down, so v is flipped. A MeshLab `comment TextureFile name.png`
//! names the diffuse texture, relative to the PLY file's folder.
//!
//! Without normals in the file, normals are smooth and area-weighted. Elements are
//! numbered from 0 in messages, as face indices count vertices; for ASCII files the
//! error's line is the element's line.

use std::collections::{HashMap, HashSet};
use std::io::ErrorKind;
use std::path::Path;

use glam::{Vec2, Vec3, Vec4};
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType};

use super::texture::srgb_to_linear;
use super::{input, model::Options, Material, Mesh, Scene, Texture, TextureMap, DEFAULT_MATERIAL};
use crate::error::{SceneError, Warning};

/// The names a face's vertex index list goes by.
const INDEX_LISTS: [&str; 2] = ["vertex_indices", "vertex_index"];
/// The colour property sets, each red, green, blue and alpha.
const COLOUR_NAMES: [[&str; 4]; 3] = [
    ["red", "green", "blue", "alpha"],
    ["r", "g", "b", "a"],
    ["diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"],
];
/// The texture coordinate property pairs.
const UV_NAMES: [[&str; 2]; 4] = [["s", "t"], ["u", "v"], ["texture_u", "texture_v"], ["texture_s", "texture_t"]];

/// Loads the PLY file `path`: one mesh with one default material (its diffuse map the
/// `TextureFile` the header names, if any). Flat shading (`options.smooth == false`) is
/// left to the caller.
pub fn load(path: &Path, scene: &mut Scene, _options: Options) -> Result<Mesh, SceneError> {
    let bytes = input::read_bytes(path, "mesh", input::MAX_MESH_BYTES)?;
    let ply = parse(&bytes).map_err(|(line, message)| SceneError { file: path.to_path_buf(), line, message })?;
    scene.sources.push(super::Source { path: path.to_path_buf(), role: "a mesh of the scene".into() });
    let diffuse_map = texture(path, &ply, scene)?;
    let material = scene.add_material(Material { diffuse_map, ..DEFAULT_MATERIAL });
    let mut mesh = ply.mesh;
    mesh.tri_material = vec![material; mesh.indices.len()];
    Ok(mesh)
}

/// A parsed PLY file: its mesh (without materials), and the textures its header names
/// with the line of each.
#[derive(Debug)]
struct Parsed {
    mesh: Mesh,
    textures: Vec<(usize, String)>,
}

/// An error's line (ASCII files, and the header of any) and its message.
type Failure = (Option<usize>, String);

/// Parses a whole PLY file.
fn parse(bytes: &[u8]) -> Result<Parsed, Failure> {
    // The crate keeps elements and properties in maps by name, so a repeated name would
    // silently take another's place: check the header's names first.
    let textures = scan_header(bytes).map_err(|(line, message)| (Some(line), message))?;
    let mut reader = Reader::new(bytes);
    let header = Parser::<Ignored>::new().read_header(&mut reader).map_err(|e| header_error(bytes, &e))?;
    let layout = Layout::of(&header).map_err(|message| (None, message))?;

    let mut rows = Rows { input: reader.get_ref(), line: reader.line(), encoding: header.encoding };
    let (mut corners, mut faces) = (Vec::new(), Faces::default());
    for element in header.elements.values() {
        rows.check_size(element).map_err(|message| (None, message))?;
        match element.name.as_str() {
            "vertex" => rows.read(element, |row: VertexRow| layout.vertex(row).map(|c| corners.push(c)))?,
            "face" => rows.read(element, |row: FaceRow| faces.add(&layout, row))?,
            _ => rows.read(element, |_: Ignored| Ok(()))?,
        }
    }
    Ok(Parsed { mesh: build_mesh(&layout, corners, faces), textures })
}

/// The payload as it is read, row by row: what is left of it, the line it starts at
/// (for ASCII) and its encoding.
struct Rows<'a> {
    input: &'a [u8],
    line: usize,
    encoding: Encoding,
}

impl Rows<'_> {
    /// Reads `element`'s rows one by one, each handed to `each` as soon as it is read.
    /// An error, the crate's or `each`'s, names the row and, in ASCII, its line.
    fn read<E: PropertyAccess>(
        &mut self,
        element: &ElementDef,
        mut each: impl FnMut(E) -> Result<(), String>,
    ) -> Result<(), Failure> {
        let ascii = self.encoding == Encoding::Ascii;
        if !ascii && element.properties.is_empty() {
            return Ok(()); // nothing to read, however many rows
        }
        let parser = Parser::<E>::new();
        for i in 0..element.count {
            let line = ascii.then_some(self.line);
            let fail = |message: String| (line, format!("{} {i}: {message}", element.name));
            let row = self.next_row(&parser, element).map_err(|e| {
                fail(e.unwrap_or_else(|| {
                    format!(
                        "the file ends before this row is whole; the header declares {} `{}` elements (the file \
                         is truncated, or the count is wrong)",
                        element.count, element.name
                    )
                }))
            })?;
            each(row).map_err(fail)?;
        }
        Ok(())
    }

    /// The next row of `element`; the error is `None` where the file ends first.
    fn next_row<E: PropertyAccess>(&mut self, parser: &Parser<E>, element: &ElementDef) -> Result<E, Option<String>> {
        let binary = |result: Result<E, ParseError>| {
            result.map_err(|e| (e.kind() != ErrorKind::UnexpectedEof).then(|| reason(&e)))
        };
        match self.encoding {
            Encoding::Ascii => {
                let text = self.next_line().ok_or(None)?;
                let text = std::str::from_utf8(text).map_err(|_| Some("the line is not UTF-8 text".to_string()))?;
                parser.read_ascii_element(text, element).map_err(|e| {
                    Some(format!("cannot read `{}` as the header declares it: {}", text.trim(), reason(&e)))
                })
            }
            Encoding::BinaryLittleEndian => binary(parser.read_little_endian_element(&mut self.input, element)),
            Encoding::BinaryBigEndian => binary(parser.read_big_endian_element(&mut self.input, element)),
        }
    }

    /// The next line of an ASCII payload, without its `\n`; `None` at the end.
    fn next_line(&mut self) -> Option<&[u8]> {
        if self.input.is_empty() {
            return None;
        }
        let end = self.input.iter().position(|&b| b == b'\n').unwrap_or(self.input.len());
        let (line, rest) = self.input.split_at(end);
        self.input = rest.get(1..).unwrap_or(&[]);
        self.line += 1;
        Some(line)
    }

    /// Checks that a binary file has room for `element`'s rows before they are read: a
    /// count far beyond the file's size would otherwise be trusted. ASCII rows are one
    /// line each, so the end of the file stops them.
    fn check_size(&self, element: &ElementDef) -> Result<(), String> {
        if self.encoding == Encoding::Ascii {
            return Ok(());
        }
        let row: usize = element
            .properties
            .values()
            .map(|p| match &p.data_type {
                PropertyType::Scalar(t) => size_of(t),
                PropertyType::List(count, _) => size_of(count),
            })
            .sum();
        let remaining = self.input.len();
        match row.checked_mul(element.count) {
            Some(needed) if needed <= remaining => Ok(()),
            _ => Err(format!(
                "the header declares {} `{}` elements of at least {row} bytes each, but only {remaining} bytes are \
                 left in the file (the file is truncated, or the count is wrong)",
                element.count, element.name
            )),
        }
    }
}

/// The innermost reason of the crate's error: it nests its messages ("Couldn't read
/// element line … Error: …").
fn reason(e: &ParseError) -> String {
    let (_, message) = crate_error("", e);
    let inner = message.rsplit("Error: ").next().unwrap_or(&message);
    inner.trim_start_matches([':', ' ']).trim_end_matches([' ', ',', ';']).to_string()
}

/// The crate's error, in one line: `what: message`, with its line.
fn crate_error(what: &str, e: &ParseError) -> Failure {
    let text = e.to_string();
    // The crate's `Display` puts "Line N: " before its message; the line goes apart.
    let text = match e.line() {
        Some(n) => text.strip_prefix(&format!("Line {n}: ")).unwrap_or(&text).to_string(),
        None => text,
    };
    let text: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    (e.line(), format!("{what}: {}", text.join("; ")))
}

/// An error in the header, with the text of its line: the crate's own message for what
/// it checks (the magic number, contradicting formats, the end of the file), and the
/// forms allowed where a line is none of them.
fn header_error(bytes: &[u8], e: &ParseError) -> Failure {
    let (line, message) = crate_error("invalid PLY header", e);
    let text = line.and_then(|l| bytes.split(|&b| b == b'\n').nth(l - 1)).map(String::from_utf8_lossy);
    let Some(text) = text.filter(|t| !t.trim().is_empty()) else {
        return (line, message);
    };
    let first = message.split("; ").next().unwrap_or(&message);
    let reason = if first.ends_with("Couldn't parse line.") {
        "it is none of `ply`, `format ascii|binary_little_endian|binary_big_endian 1.0`, `comment …`, \
         `obj_info …`, `element NAME COUNT`, `property TYPE NAME`, `property list COUNT_TYPE TYPE NAME` and \
         `end_header`, with TYPE one of char uchar short ushort int uint float double (or int8 … float64)"
            .to_string()
    } else {
        first.strip_prefix("invalid PLY header: ").unwrap_or(first).to_string()
    };
    (line, format!("invalid PLY header line `{}`: {reason}", text.trim()))
}

/// A property type as a PLY header writes it.
fn type_name(t: &PropertyType) -> String {
    let scalar = |t: &ScalarType| format!("{t:?}").to_ascii_lowercase();
    match t {
        PropertyType::Scalar(t) => scalar(t),
        PropertyType::List(count, t) => format!("list {} {}", scalar(count), scalar(t)),
    }
}

/// Bytes of one binary value of type `t`.
fn size_of(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Checks the header's element and property names for repeats (a repeated one would
/// take the other's place in the crate's maps) and returns the `comment TextureFile`
/// names with their lines. Stops at `end_header`; the crate reports a header without one.
fn scan_header(bytes: &[u8]) -> Result<Vec<(usize, String)>, (usize, String)> {
    let mut textures = Vec::new();
    let mut elements: HashMap<String, usize> = HashMap::new();
    let mut properties: HashMap<String, usize> = HashMap::new();
    let mut element = String::new();
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n + 1;
        let text = String::from_utf8_lossy(raw);
        let words: Vec<&str> = text.split_whitespace().collect();
        match words.as_slice() {
            ["end_header", ..] => break,
            ["comment", "TextureFile", ..] => {
                let name = text.trim().strip_prefix("comment").unwrap_or("").trim_start();
                let name = name.strip_prefix("TextureFile").unwrap_or("").trim();
                textures.push((line, name.to_string()));
            }
            ["element", name, ..] => {
                if let Some(first) = elements.insert(name.to_string(), line) {
                    return Err((line, format!("element `{name}` is declared twice (first on line {first})")));
                }
                element = name.to_string();
                properties.clear();
            }
            ["property", .., name] => {
                if let Some(first) = properties.insert(name.to_string(), line) {
                    return Err((
                        line,
                        format!("element `{element}` declares property `{name}` twice (first on line {first})"),
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(textures)
}

/// The vertex attributes a row feeds, as indices into [`VertexRow`].
mod slot {
    pub const X: usize = 0;
    pub const NX: usize = 3;
    pub const RED: usize = 6;
    pub const ALPHA: usize = 9;
    pub const U: usize = 10;
    pub const COUNT: usize = 12;
}

/// The slot of a vertex property name, if tilelight reads it.
fn slot_of(name: &str) -> Option<usize> {
    Some(match name {
        "x" => slot::X,
        "y" => slot::X + 1,
        "z" => slot::X + 2,
        "nx" => slot::NX,
        "ny" => slot::NX + 1,
        "nz" => slot::NX + 2,
        _ => {
            if let Some(set) = COLOUR_NAMES.iter().find_map(|set| set.iter().position(|&n| n == name)) {
                slot::RED + set
            } else {
                slot::U + UV_NAMES.iter().find_map(|pair| pair.iter().position(|&n| n == name))?
            }
        }
    })
}

/// Which of the optional vertex attributes a file has, found from its header, and the
/// names it gives them (for messages).
#[derive(Debug)]
struct Layout {
    /// The header's vertex count, which face indices must stay below.
    vertex_count: usize,
    normals: bool,
    /// The colour names the file uses, and whether it has alpha.
    colours: Option<([&'static str; 4], bool)>,
    uvs: Option<[&'static str; 2]>,
    /// Whether faces carry per-corner texture coordinates (`texcoord`).
    corner_uvs: bool,
}

impl Layout {
    /// Checks the header's `vertex` and `face` elements and finds what they hold. The
    /// message says what is missing or wrong and what is allowed.
    fn of(header: &Header) -> Result<Layout, String> {
        let vertex = header
            .elements
            .get("vertex")
            .ok_or("has no `vertex` element; a mesh needs `element vertex N` with properties x, y and z")?;
        // Every property tilelight reads must be a number, not a list.
        for (name, p) in &vertex.properties {
            if slot_of(name).is_some() && !matches!(p.data_type, PropertyType::Scalar(_)) {
                return Err(format!("vertex property `{name}` is a list; allowed: a number (any numeric type)"));
            }
        }
        let has = |name: &str| vertex.properties.contains_key(name);
        let group = |names: &[&str], what: &str| -> Result<bool, String> {
            let present: Vec<&str> = names.iter().copied().filter(|n| has(n)).collect();
            match present.len() {
                0 => Ok(false),
                n if n == names.len() => Ok(true),
                _ => Err(format!(
                    "the vertex element has {} but not all of {}; {what} need all of them",
                    present.join(", "),
                    names.join(", ")
                )),
            }
        };
        if !group(&["x", "y", "z"], "positions")? {
            return Err("the vertex element has no positions; it needs properties x, y and z".into());
        }
        let normals = group(&["nx", "ny", "nz"], "normals")?;
        let mut colours = None;
        for set in COLOUR_NAMES {
            if group(&set[..3], "colours")? && colours.is_none() {
                colours = Some((set, has(set[3])));
            }
        }
        let mut uvs = None;
        for pair in UV_NAMES {
            if group(&pair, "texture coordinates")? && uvs.is_none() {
                uvs = Some(pair);
            }
        }
        let corner_uvs = Layout::check_faces(header)?;
        Ok(Layout { vertex_count: vertex.count, normals, colours, uvs, corner_uvs })
    }

    /// Checks the `face` element: at least one, with an integer index list. Returns
    /// whether faces carry a `texcoord` list.
    fn check_faces(header: &Header) -> Result<bool, String> {
        let no_faces = "has no faces; a mesh needs at least one triangle";
        let face = match header.elements.get("face") {
            Some(face) if face.count > 0 => face,
            Some(_) => return Err(format!("{no_faces} (its `face` element has a count of 0)")),
            None => return Err(format!("{no_faces} (it has no `face` element; a point cloud cannot be drawn)")),
        };
        let Some(list) = INDEX_LISTS.iter().find_map(|&n| face.properties.get(n)) else {
            return Err("the face element has no `vertex_indices` (or `vertex_index`) list".into());
        };
        let integer = |t: &ScalarType| !matches!(t, ScalarType::Float | ScalarType::Double);
        match &list.data_type {
            PropertyType::List(_, t) if integer(t) => {}
            other => {
                return Err(format!(
                    "face property `{}` is `{}`; allowed: a list of integers (`property list uchar int {}`)",
                    list.name,
                    type_name(other),
                    list.name
                ))
            }
        }
        match face.properties.get("texcoord").map(|p| &p.data_type) {
            None => Ok(false),
            Some(PropertyType::List(_, ScalarType::Float | ScalarType::Double)) => Ok(true),
            Some(other) => {
                Err(format!("face property `texcoord` is `{}`; allowed: a list of floats or doubles", type_name(other)))
            }
        }
    }
}

/// A vertex row as read: each attribute tilelight reads, in its slot; colour channels
/// already divided by their integer type's maximum.
#[derive(Clone, Copy, Debug)]
struct VertexRow([f32; slot::COUNT]);

impl VertexRow {
    /// Stores `value` in `name`'s slot; a colour channel of an integer type is divided by
    /// the type's maximum, `max` (1 for floats).
    fn set(&mut self, name: &str, value: f64, max: f64) -> PropertyAccessResult {
        match slot_of(name) {
            Some(s) => {
                let colour = (slot::RED..=slot::ALPHA).contains(&s);
                self.0[s] = (if colour { value / max } else { value }) as f32;
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::Ignored,
        }
    }
}

impl PropertyAccess for VertexRow {
    fn new() -> Self {
        VertexRow([0.0; slot::COUNT])
    }
    fn set_char(&mut self, name: &str, v: i8) -> PropertyAccessResult {
        self.set(name, v.into(), i8::MAX.into())
    }
    fn set_uchar(&mut self, name: &str, v: u8) -> PropertyAccessResult {
        self.set(name, v.into(), u8::MAX.into())
    }
    fn set_short(&mut self, name: &str, v: i16) -> PropertyAccessResult {
        self.set(name, v.into(), i16::MAX.into())
    }
    fn set_ushort(&mut self, name: &str, v: u16) -> PropertyAccessResult {
        self.set(name, v.into(), u16::MAX.into())
    }
    fn set_int(&mut self, name: &str, v: i32) -> PropertyAccessResult {
        self.set(name, v.into(), i32::MAX.into())
    }
    fn set_uint(&mut self, name: &str, v: u32) -> PropertyAccessResult {
        self.set(name, v.into(), u32::MAX.into())
    }
    fn set_float(&mut self, name: &str, v: f32) -> PropertyAccessResult {
        self.set(name, v.into(), 1.0)
    }
    fn set_double(&mut self, name: &str, v: f64) -> PropertyAccessResult {
        self.set(name, v, 1.0)
    }
}

/// A face row as read: its vertex indices, the first negative one if any, and its
/// per-corner texture coordinates (empty without them).
#[derive(Clone, Debug, Default)]
struct FaceRow {
    indices: Vec<u32>,
    negative: Option<i64>,
    texcoord: Vec<f32>,
}

impl FaceRow {
    /// Stores an index list of any integer type.
    fn set_indices<T: Copy + Into<i64>>(&mut self, name: &str, values: Vec<T>) -> PropertyAccessResult {
        if !INDEX_LISTS.contains(&name) {
            return PropertyAccessResult::Ignored;
        }
        let wide = |v: T| -> i64 { v.into() };
        self.negative = values.iter().map(|&v| wide(v)).find(|&v| v < 0);
        // Negative indices are reported from `negative`; the rest fit in u32.
        self.indices = values.into_iter().map(|v| wide(v).max(0) as u32).collect();
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for FaceRow {
    fn new() -> Self {
        FaceRow::default()
    }
    fn set_list_char(&mut self, name: &str, v: Vec<i8>) -> PropertyAccessResult {
        self.set_indices(name, v)
    }
    fn set_list_uchar(&mut self, name: &str, v: Vec<u8>) -> PropertyAccessResult {
        self.set_indices(name, v)
    }
    fn set_list_short(&mut self, name: &str, v: Vec<i16>) -> PropertyAccessResult {
        self.set_indices(name, v)
    }
    fn set_list_ushort(&mut self, name: &str, v: Vec<u16>) -> PropertyAccessResult {
        self.set_indices(name, v)
    }
    fn set_list_int(&mut self, name: &str, v: Vec<i32>) -> PropertyAccessResult {
        self.set_indices(name, v)
    }
    fn set_list_uint(&mut self, name: &str, v: Vec<u32>) -> PropertyAccessResult {
        self.set_indices(name, v)
    }
    fn set_list_float(&mut self, name: &str, v: Vec<f32>) -> PropertyAccessResult {
        if name != "texcoord" {
            return PropertyAccessResult::Ignored;
        }
        self.texcoord = v;
        PropertyAccessResult::Set
    }
    fn set_list_double(&mut self, name: &str, v: Vec<f64>) -> PropertyAccessResult {
        self.set_list_float(name, v.into_iter().map(|x| x as f32).collect())
    }
}

/// The rows of an element tilelight reads past.
struct Ignored;

impl PropertyAccess for Ignored {
    fn new() -> Self {
        Ignored
    }
}

/// A vertex as the mesh takes it.
#[derive(Clone, Copy, Debug)]
struct Corner {
    position: Vec3,
    normal: Vec3,
    colour: Vec4,
    uv: Vec2,
}

impl Layout {
    /// Checks and converts a vertex row; the error says what is wrong with it.
    fn vertex(&self, VertexRow(v): VertexRow) -> Result<Corner, String> {
        let finite = |what: &str, names: &[&str], values: &[f32]| {
            if values.iter().all(|v| v.is_finite()) {
                return Ok(());
            }
            Err(format!("{what} ({}) {values:?} is not finite; allowed: finite numbers", names.join(", ")))
        };
        let mut corner = Corner { position: Vec3::ZERO, normal: Vec3::ZERO, colour: Vec4::ONE, uv: Vec2::ZERO };
        finite("the position", &["x", "y", "z"], &v[slot::X..slot::X + 3])?;
        corner.position = Vec3::from_slice(&v[slot::X..]);
        if self.normals {
            finite("the normal", &["nx", "ny", "nz"], &v[slot::NX..slot::NX + 3])?;
            corner.normal = Vec3::from_slice(&v[slot::NX..]).normalize_or_zero();
        }
        if let Some((names, alpha)) = self.colours {
            let channels = if alpha { 4 } else { 3 };
            let c = &v[slot::RED..slot::RED + channels];
            if !c.iter().all(|c| (0.0..=1.0).contains(c)) {
                return Err(format!(
                    "the colour ({}) {c:?} is out of range; allowed: 0 to the type's maximum for integers (255 for \
                     uchar), 0 to 1 for floats",
                    names[..channels].join(", ")
                ));
            }
            let a = if alpha { c[3] } else { 1.0 };
            corner.colour = Vec4::new(srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), a);
        }
        if let Some(names) = self.uvs {
            finite("the texture coordinates", &names, &v[slot::U..slot::U + 2])?;
            corner.uv = Vec2::new(v[slot::U], 1.0 - v[slot::U + 1]);
        }
        Ok(corner)
    }
}

/// The faces as they are read: their polygons fanned into triangles (0, i, i + 1), and
/// each triangle's corners' texture coordinates where faces carry them.
#[derive(Debug, Default)]
struct Faces {
    triangles: Vec<[u32; 3]>,
    uvs: Vec<[Vec2; 3]>,
}

impl Faces {
    /// Checks a face row and adds its triangles; the error says what is wrong with it.
    fn add(&mut self, layout: &Layout, face: FaceRow) -> Result<(), String> {
        check_face(&face, layout.vertex_count, layout.corner_uvs)?;
        let uv = |k: usize| Vec2::new(face.texcoord[2 * k], 1.0 - face.texcoord[2 * k + 1]);
        for k in 1..face.indices.len() - 1 {
            let [a, b, c] = [0, k, k + 1];
            self.triangles.push([face.indices[a], face.indices[b], face.indices[c]]);
            if layout.corner_uvs {
                self.uvs.push([uv(a), uv(b), uv(c)]);
            }
        }
        Ok(())
    }
}

/// The mesh of the vertices and the faces' triangles. Per-corner texture coordinates
/// give a vertex for each distinct (vertex, coordinates) pair.
fn build_mesh(layout: &Layout, corners: Vec<Corner>, faces: Faces) -> Mesh {
    let positions: Vec<Vec3> = corners.iter().map(|c| c.position).collect();
    let normals = if layout.normals {
        corners.iter().map(|c| c.normal).collect()
    } else {
        Mesh::area_weighted_normals(&positions, &faces.triangles)
    };
    let mut mesh = Mesh { positions, normals, indices: faces.triangles, ..Mesh::default() };
    if layout.colours.is_some() {
        mesh.colors = corners.iter().map(|c| c.colour).collect();
    }
    if layout.corner_uvs {
        split_by_uv(&mut mesh, &faces.uvs);
    } else if layout.uvs.is_some() {
        mesh.uvs = corners.iter().map(|c| c.uv).collect();
    }
    mesh
}

/// Checks a face: at least 3 indices, none negative or out of range (`vertices` is the
/// header's count), and two texture coordinates per corner if faces have them.
fn check_face(face: &FaceRow, vertices: usize, corner_uvs: bool) -> Result<(), String> {
    if let Some(index) = face.negative {
        return Err(format!("index {index} is negative; indices count vertices from 0"));
    }
    let count = face.indices.len();
    if count < 3 {
        return Err(format!("{count} vertices; a face needs at least 3"));
    }
    if let Some(&index) = face.indices.iter().find(|&&i| i as usize >= vertices) {
        return Err(format!("index {index} out of range; the file has {vertices} vertices"));
    }
    if corner_uvs {
        if face.texcoord.len() != 2 * count {
            return Err(format!(
                "{count} vertices but {} texcoord values; allowed: two (u v) per vertex",
                face.texcoord.len()
            ));
        }
        if !face.texcoord.iter().all(|t| t.is_finite()) {
            return Err(format!("texcoord {:?} is not finite; allowed: finite numbers", face.texcoord));
        }
    }
    Ok(())
}

/// Gives every triangle corner its texture coordinates from `corner_uvs`: one vertex for
/// each distinct (vertex, coordinates) pair, with the vertex's position, normal and
/// colour (so the normals stay smooth across texture seams).
fn split_by_uv(mesh: &mut Mesh, corner_uvs: &[[Vec2; 3]]) {
    let source = std::mem::take(mesh);
    let mut remap: HashMap<(u32, [u32; 2]), u32> = HashMap::new();
    for (t, uvs) in source.indices.iter().zip(corner_uvs) {
        let mut triangle = [0; 3];
        for k in 0..3 {
            let (i, uv) = (t[k], uvs[k]);
            triangle[k] = *remap.entry((i, uv.to_array().map(f32::to_bits))).or_insert_with(|| {
                mesh.positions.push(source.positions[i as usize]);
                mesh.normals.push(source.normals[i as usize]);
                if !source.colors.is_empty() {
                    mesh.colors.push(source.colors[i as usize]);
                }
                mesh.uvs.push(uv);
                (mesh.positions.len() - 1) as u32
            });
        }
        mesh.indices.push(triangle);
    }
}

/// The diffuse map the header's `comment TextureFile` names, added to the scene: `None`
/// when it names none, when the mesh has no texture coordinates, or when the file is
/// missing (those two with a warning). An image that cannot be decoded is an error.
fn texture(path: &Path, ply: &Parsed, scene: &mut Scene) -> Result<Option<TextureMap>, SceneError> {
    let Some((line, name)) = ply.textures.first() else {
        return Ok(None);
    };
    let warn = |message: String| Warning { file: path.to_path_buf(), line: Some(*line), message };
    let mut warnings = Vec::new();
    if ply.textures.len() > 1 {
        let names: HashSet<&str> = ply.textures.iter().map(|(_, n)| n.as_str()).collect();
        if names.len() > 1 {
            warnings.push(warn(format!(
                "the header names {} textures (comment TextureFile); tilelight uses the first, `{name}`, for every \
                 face",
                ply.textures.len()
            )));
        }
    }
    let full = path.parent().unwrap_or(Path::new("")).join(name);
    let result = if ply.mesh.uvs.is_empty() {
        warnings.push(warn(format!(
            "TextureFile `{name}` is not used: the vertices have no texture coordinates (s t, u v, texture_u \
             texture_v or texture_s texture_t) and the faces no texcoord list"
        )));
        None
    } else if name.is_empty() {
        warnings.push(warn("comment TextureFile names no file; the material's diffuse colour is used".into()));
        None
    } else if !full.exists() {
        warnings.push(warn(format!(
            "TextureFile `{name}`: no such file (tried `{}`); the material's diffuse colour is used",
            full.display()
        )));
        None
    } else {
        let texture = Texture::open(&full).map_err(|message| SceneError {
            file: path.to_path_buf(),
            line: Some(*line),
            message: format!("TextureFile `{name}`: {message}"),
        })?;
        let of = path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        scene.sources.push(super::Source { path: full, role: format!("a texture of `{of}`") });
        Some(TextureMap::new(scene.add_texture(texture)))
    };
    scene.warnings.extend(warnings);
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PLY scalar type, as a test file declares and encodes it.
    #[derive(Clone, Copy, Debug)]
    enum T {
        Char,
        UChar,
        Short,
        UShort,
        Int,
        UInt,
        Float,
        Double,
    }

    impl T {
        fn name(self) -> &'static str {
            match self {
                T::Char => "char",
                T::UChar => "uchar",
                T::Short => "short",
                T::UShort => "ushort",
                T::Int => "int",
                T::UInt => "uint",
                T::Float => "float",
                T::Double => "double",
            }
        }

        /// `v` in this type, in the byte order `big` says.
        fn bytes(self, v: f64, big: bool) -> Vec<u8> {
            macro_rules! enc {
                ($t:ty) => {{
                    let x = v as $t;
                    if big {
                        x.to_be_bytes().to_vec()
                    } else {
                        x.to_le_bytes().to_vec()
                    }
                }};
            }
            match self {
                T::Char => enc!(i8),
                T::UChar => enc!(u8),
                T::Short => enc!(i16),
                T::UShort => enc!(u16),
                T::Int => enc!(i32),
                T::UInt => enc!(u32),
                T::Float => enc!(f32),
                T::Double => enc!(f64),
            }
        }

        fn text(self, v: f64) -> String {
            match self {
                T::Float => format!("{}", v as f32),
                T::Double => format!("{v}"),
                _ => format!("{}", v as i64),
            }
        }
    }

    /// A property of a test element: a scalar, or a list with its count type.
    #[derive(Clone, Copy, Debug)]
    enum P {
        S(T, &'static str),
        L(T, T, &'static str),
    }

    /// A test element: its properties and rows, each row one value list per property
    /// (one value for a scalar).
    #[derive(Clone)]
    struct El {
        name: &'static str,
        props: Vec<P>,
        rows: Vec<Vec<Vec<f64>>>,
    }

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Enc {
        Ascii,
        Little,
        Big,
    }

    const ENCODINGS: [Enc; 3] = [Enc::Ascii, Enc::Little, Enc::Big];

    /// A PLY file of `elements` in `encoding`, its header with `comments`: written here,
    /// byte by byte, not by the crate that reads it.
    fn encode(encoding: Enc, comments: &[&str], elements: &[El]) -> Vec<u8> {
        let format = match encoding {
            Enc::Ascii => "ascii",
            Enc::Little => "binary_little_endian",
            Enc::Big => "binary_big_endian",
        };
        let mut out = format!("ply\nformat {format} 1.0\n");
        for c in comments {
            out += &format!("comment {c}\n");
        }
        for e in elements {
            out += &format!("element {} {}\n", e.name, e.rows.len());
            for p in &e.props {
                out += &match p {
                    P::S(t, name) => format!("property {} {name}\n", t.name()),
                    P::L(c, t, name) => format!("property list {} {} {name}\n", c.name(), t.name()),
                };
            }
        }
        out += "end_header\n";
        let mut bytes = out.into_bytes();
        for e in elements {
            for row in &e.rows {
                let mut words = Vec::new();
                for (p, values) in e.props.iter().zip(row) {
                    let (count, t) = match *p {
                        P::S(t, _) => (None, t),
                        P::L(c, t, _) => (Some(c), t),
                    };
                    match encoding {
                        Enc::Ascii => {
                            if count.is_some() {
                                words.push(values.len().to_string());
                            }
                            words.extend(values.iter().map(|&v| t.text(v)));
                        }
                        _ => {
                            let big = encoding == Enc::Big;
                            if let Some(c) = count {
                                bytes.extend(c.bytes(values.len() as f64, big));
                            }
                            values.iter().for_each(|&v| bytes.extend(t.bytes(v, big)));
                        }
                    }
                }
                if encoding == Enc::Ascii {
                    bytes.extend(words.join(" ").into_bytes());
                    bytes.push(b'\n');
                }
            }
        }
        bytes
    }

    fn xyz(t: T) -> Vec<P> {
        vec![P::S(t, "x"), P::S(t, "y"), P::S(t, "z")]
    }

    /// A unit square (vertices 0 to 3) and a pentagon (4 to 8) beside it, in z = 0.
    fn square_and_pentagon_positions() -> Vec<[f64; 3]> {
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
            [3.5, 1.0, 0.0],
            [2.5, 2.0, 0.0],
            [1.5, 1.0, 0.0],
        ]
    }

    fn vertex_element(t: T, extra: Vec<P>, extra_values: impl Fn(usize) -> Vec<Vec<f64>>) -> El {
        let positions = square_and_pentagon_positions();
        let mut props = xyz(t);
        props.extend(extra);
        let rows = (positions.iter().enumerate())
            .map(|(i, p)| {
                let mut row: Vec<Vec<f64>> = p.iter().map(|&c| vec![c]).collect();
                row.extend(extra_values(i));
                row
            })
            .collect();
        El { name: "vertex", props, rows }
    }

    fn face_element(faces: &[&[f64]]) -> El {
        El {
            name: "face",
            props: vec![P::L(T::UChar, T::Int, "vertex_indices")],
            rows: faces.iter().map(|f| vec![f.to_vec()]).collect(),
        }
    }

    fn square_and_pentagon_faces() -> El {
        face_element(&[&[0.0, 1.0, 2.0, 3.0], &[4.0, 5.0, 6.0, 7.0, 8.0]])
    }

    /// The two polygons fanned from their first corner.
    const FANNED: [[u32; 3]; 5] = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [4, 7, 8]];

    /// Writes `bytes` as `name` in `dir` and loads it.
    fn load_bytes(dir: &Path, name: &str, bytes: &[u8]) -> (Result<Mesh, SceneError>, Scene) {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let mut scene = Scene::default();
        let mesh = load(&path, &mut scene, Options::default());
        (mesh, scene)
    }

    fn load_ok(bytes: &[u8]) -> (Mesh, Scene) {
        let dir = tempfile::tempdir().unwrap();
        let (mesh, scene) = load_bytes(dir.path(), "m.ply", bytes);
        (mesh.unwrap_or_else(|e| panic!("{e}")), scene)
    }

    /// The error of loading `bytes`, checked to name the file.
    fn load_err(bytes: &[u8]) -> SceneError {
        let dir = tempfile::tempdir().unwrap();
        let (mesh, _) = load_bytes(dir.path(), "bad.ply", bytes);
        let e = mesh.expect_err("the file should not load");
        assert!(e.to_string().contains("bad.ply"), "{e}");
        e
    }

    /// The sRGB decoding formula (IEC 61966-2-1), written out here.
    fn srgb(c: f32) -> f32 {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    }

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    #[test]
    fn the_three_encodings_load_alike() {
        let normal = |i: usize| vec![vec![0.0], vec![0.0], vec![if i.is_multiple_of(2) { 1.0 } else { 2.0 }]];
        let extra = vec![P::S(T::Float, "nx"), P::S(T::Float, "ny"), P::S(T::Float, "nz")];
        let mut meshes = Vec::new();
        for encoding in ENCODINGS {
            let elements = [vertex_element(T::Float, extra.clone(), normal), square_and_pentagon_faces()];
            let (mesh, scene) = load_ok(&encode(encoding, &[], &elements));
            assert_eq!(scene.materials, vec![DEFAULT_MATERIAL]);
            assert_eq!(scene.sources.len(), 1);
            assert_eq!(scene.sources[0].role, "a mesh of the scene");
            meshes.push(mesh);
        }
        let expected: Vec<Vec3> =
            square_and_pentagon_positions().iter().map(|p| Vec3::from_array(p.map(|c| c as f32))).collect();
        assert_eq!(meshes[0].positions, expected);
        assert_eq!(meshes[0].indices, FANNED);
        assert_eq!(meshes[0].tri_material, vec![0; 5]);
        // Given normals (0, 0, 1) and (0, 0, 2), both normalized.
        assert!(meshes[0].normals.iter().all(|&n| n == Vec3::Z));
        assert!(meshes[0].uvs.is_empty() && meshes[0].colors.is_empty());
        assert_eq!(meshes[0], meshes[1]);
        assert_eq!(meshes[0], meshes[2]);
    }

    #[test]
    fn positions_of_any_numeric_type_in_either_byte_order() {
        let expected: Vec<Vec3> =
            square_and_pentagon_positions().iter().map(|p| Vec3::from_array(p.map(|c| c as f32))).collect();
        for t in [T::Float, T::Double] {
            for encoding in [Enc::Big, Enc::Little] {
                let elements = [vertex_element(t, vec![], |_| vec![]), square_and_pentagon_faces()];
                let (mesh, _) = load_ok(&encode(encoding, &[], &elements));
                assert_eq!(mesh.positions, expected, "{t:?} {encoding:?}");
            }
        }
        // Whole-number positions fit every integer type (3.5 and 2.5 are left out).
        for t in [T::Char, T::UChar, T::Short, T::UShort, T::Int, T::UInt] {
            let positions = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 3.0, 7.0]];
            let vertices = El {
                name: "vertex",
                props: xyz(t),
                rows: positions.iter().map(|p| p.iter().map(|&c| vec![c]).collect()).collect(),
            };
            let (mesh, _) = load_ok(&encode(Enc::Big, &[], &[vertices, face_element(&[&[0.0, 1.0, 2.0]])]));
            assert_eq!(mesh.positions, [Vec3::ZERO, Vec3::new(4.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 7.0)], "{t:?}");
        }
    }

    #[test]
    fn big_endian_double_positions_keep_their_value() {
        // 0.1 as a double, read to the nearest f32.
        let vertices = El {
            name: "vertex",
            props: xyz(T::Double),
            rows: vec![
                vec![vec![0.1], vec![-1e10], vec![0.0]],
                vec![vec![1.0], vec![0.0], vec![0.0]],
                vec![vec![0.0], vec![1.0], vec![0.0]],
            ],
        };
        let (mesh, _) = load_ok(&encode(Enc::Big, &[], &[vertices, face_element(&[&[0.0, 1.0, 2.0]])]));
        assert_eq!(mesh.positions[0], Vec3::new(0.1f32, -1e10f32, 0.0));
    }

    #[test]
    fn integer_colours_are_divided_by_their_maximum_and_decoded_from_srgb() {
        // uchar (255, 128, 0, 64) and ushort (65535, 32768, 10, 16384) on alternate vertices.
        for (t, rgba) in [(T::UChar, [255.0, 128.0, 0.0, 64.0]), (T::UShort, [65535.0, 32768.0, 10.0, 16384.0])] {
            let max = if matches!(t, T::UChar) { 255.0 } else { 65535.0 };
            let props = ["red", "green", "blue", "alpha"].map(|n| P::S(t, n)).to_vec();
            for encoding in ENCODINGS {
                let elements = [
                    vertex_element(T::Float, props.clone(), |_| rgba.map(|c| vec![c]).to_vec()),
                    square_and_pentagon_faces(),
                ];
                let (mesh, _) = load_ok(&encode(encoding, &[], &elements));
                let c = rgba.map(|c| (c / max) as f32);
                let expected = Vec4::new(srgb(c[0]), srgb(c[1]), srgb(c[2]), c[3]);
                assert_eq!(mesh.colors.len(), 9);
                assert!(
                    mesh.colors.iter().all(|&got| close(got, expected)),
                    "{t:?} {encoding:?}: {:?} vs {expected}",
                    mesh.colors[0]
                );
            }
        }
        // Spot values: 128/255 is 0.2158605 linear, 10/65535 (below the knee) is 10/65535/12.92.
        assert!((srgb(128.0 / 255.0) - 0.2158605).abs() < 1e-6);
    }

    #[test]
    fn float_colours_are_taken_as_given_and_decoded_from_srgb() {
        let props = ["red", "green", "blue"].map(|n| P::S(T::Float, n)).to_vec();
        let elements =
            [vertex_element(T::Float, props, |_| vec![vec![0.5], vec![1.0], vec![0.02]]), square_and_pentagon_faces()];
        let (mesh, _) = load_ok(&encode(Enc::Little, &[], &elements));
        // Without alpha, alpha is 1.
        let expected = Vec4::new(((0.5 + 0.055) / 1.055f32).powf(2.4), 1.0, 0.02 / 12.92, 1.0);
        assert!(mesh.colors.iter().all(|&c| close(c, expected)), "{:?}", mesh.colors[0]);
    }

    #[test]
    fn every_colour_name_set_is_read() {
        for names in [["r", "g", "b", "a"], ["diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"]] {
            let props = names.map(|n| P::S(T::UChar, n)).to_vec();
            let elements = [
                vertex_element(T::Float, props, |_| vec![vec![255.0], vec![0.0], vec![0.0], vec![51.0]]),
                square_and_pentagon_faces(),
            ];
            let (mesh, _) = load_ok(&encode(Enc::Ascii, &[], &elements));
            assert!(
                mesh.colors.iter().all(|&c| close(c, Vec4::new(1.0, 0.0, 0.0, 0.2))),
                "{names:?}: {:?}",
                mesh.colors[0]
            );
        }
    }

    #[test]
    fn every_uv_name_pair_is_read_and_v_flipped() {
        for [u, v] in [["s", "t"], ["u", "v"], ["texture_u", "texture_v"], ["texture_s", "texture_t"]] {
            let props = vec![P::S(T::Float, u), P::S(T::Float, v)];
            let elements = [
                vertex_element(T::Float, props, |i| vec![vec![0.25], vec![i as f64 / 8.0]]),
                square_and_pentagon_faces(),
            ];
            let (mesh, _) = load_ok(&encode(Enc::Little, &[], &elements));
            let expected: Vec<Vec2> = (0..9).map(|i| Vec2::new(0.25, 1.0 - i as f32 / 8.0)).collect();
            assert_eq!(mesh.uvs, expected, "{u} {v}");
        }
    }

    #[test]
    fn polygons_are_fanned_from_their_first_corner() {
        // A hexagon 0..6 and a triangle in ushort/uint lists.
        let positions: Vec<Vec<Vec<f64>>> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 6.0;
                vec![vec![a.cos()], vec![a.sin()], vec![0.0]]
            })
            .collect();
        let vertices = El { name: "vertex", props: xyz(T::Float), rows: positions };
        let faces = El {
            name: "face",
            props: vec![P::L(T::UShort, T::UInt, "vertex_index")],
            rows: vec![vec![vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]], vec![vec![5.0, 0.0, 3.0]]],
        };
        let (mesh, _) = load_ok(&encode(Enc::Big, &[], &[vertices, faces]));
        assert_eq!(mesh.indices, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5], [5, 0, 3]]);
    }

    #[test]
    fn missing_normals_are_smooth_and_area_weighted() {
        // Vertex 0 is shared by a big face in XY (area 8, normal +Z) and a small one
        // facing −Y (area 2): its normal is (0, −2, 8) normalized. Vertex 2 is on the big
        // face alone, vertex 3 on the small one alone.
        let rows = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, -1.0]];
        let vertices = El {
            name: "vertex",
            props: xyz(T::Float),
            rows: rows.iter().map(|p| p.iter().map(|&c| vec![c]).collect()).collect(),
        };
        let (mesh, _) =
            load_ok(&encode(Enc::Ascii, &[], &[vertices, face_element(&[&[0.0, 1.0, 2.0], &[0.0, 3.0, 1.0]])]));
        let expected = Vec3::new(0.0, -2.0, 8.0).normalize();
        assert!((mesh.normals[0] - expected).length() < 1e-6, "{}", mesh.normals[0]);
        assert!((mesh.normals[2] - Vec3::Z).length() < 1e-6);
        assert!((mesh.normals[3] - Vec3::NEG_Y).length() < 1e-6);
    }

    #[test]
    fn given_normals_are_normalized_and_zero_ones_kept() {
        let props = vec![P::S(T::Double, "nx"), P::S(T::Double, "ny"), P::S(T::Double, "nz")];
        let normal = |i: usize| match i {
            0 => vec![vec![0.0], vec![0.0], vec![0.0]],
            _ => vec![vec![3.0], vec![0.0], vec![-4.0]],
        };
        let (mesh, _) =
            load_ok(&encode(Enc::Little, &[], &[vertex_element(T::Float, props, normal), square_and_pentagon_faces()]));
        assert_eq!(mesh.normals[0], Vec3::ZERO);
        assert!(mesh.normals[1..].iter().all(|n| (*n - Vec3::new(0.6, 0.0, -0.8)).length() < 1e-6));
    }

    #[test]
    fn other_elements_and_properties_are_read_past() {
        let mut vertices =
            vertex_element(T::Float, vec![P::S(T::UChar, "quality"), P::L(T::UChar, T::Float, "junk")], |_| {
                vec![vec![7.0], vec![1.0, 2.0]]
            });
        vertices.props.insert(0, P::S(T::Double, "confidence"));
        vertices.rows.iter_mut().for_each(|r| r.insert(0, vec![0.5]));
        let mut faces = square_and_pentagon_faces();
        faces.props.push(P::S(T::UChar, "red"));
        faces.rows.iter_mut().for_each(|r| r.push(vec![9.0]));
        let edges = El {
            name: "edge",
            props: vec![P::S(T::Int, "vertex1"), P::S(T::Int, "vertex2")],
            rows: vec![vec![vec![0.0], vec![1.0]]],
        };
        let empty = El { name: "nothing", props: vec![], rows: vec![vec![], vec![]] };
        // ASCII gives an element without properties an empty line per row.
        for encoding in ENCODINGS {
            let elements = [edges.clone(), vertices.clone(), faces.clone(), empty.clone()];
            let bytes = encode(encoding, &["made by a test"], &elements);
            let (mesh, _) = load_ok(&bytes);
            assert_eq!(mesh.indices, FANNED, "{encoding:?}");
            assert_eq!(mesh.positions[6], Vec3::new(3.5, 1.0, 0.0));
        }
        let (mesh, _) = load_ok(&encode(Enc::Ascii, &[], &[edges, vertices, faces]));
        assert_eq!(mesh.indices, FANNED);
    }

    /// A square with texture coordinates in each corner, and a `TextureFile` comment.
    fn textured_square(comments: &[&str]) -> Vec<u8> {
        let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let vertices = El {
            name: "vertex",
            props: [xyz(T::Float), vec![P::S(T::Float, "s"), P::S(T::Float, "t")]].concat(),
            rows: square_and_pentagon_positions()[..4]
                .iter()
                .zip(uv)
                .map(|(p, uv)| p.iter().chain(&uv).map(|&c| vec![c]).collect())
                .collect(),
        };
        encode(Enc::Ascii, comments, &[vertices, face_element(&[&[0.0, 1.0, 2.0, 3.0]])])
    }

    fn write_png(path: &Path) {
        let image = image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 0, 255, 0, 255]).unwrap();
        image.save(path).unwrap();
    }

    #[test]
    fn a_texture_file_comment_gives_the_diffuse_map() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("maps")).unwrap();
        write_png(&dir.path().join("maps/wood grain.png"));
        let (mesh, scene) = load_bytes(dir.path(), "m.ply", &textured_square(&["TextureFile maps/wood grain.png"]));
        let mesh = mesh.unwrap();
        assert_eq!(scene.textures.len(), 1);
        assert_eq!((scene.textures[0].width, scene.textures[0].height), (2, 1));
        assert_eq!(scene.materials, vec![Material { diffuse_map: Some(TextureMap::new(0)), ..DEFAULT_MATERIAL }]);
        assert_eq!(scene.sources[1].path, dir.path().join("maps/wood grain.png"));
        assert_eq!(scene.sources[1].role, "a texture of `m.ply`");
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
        assert_eq!(mesh.uvs, [Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)]);
    }

    #[test]
    fn a_missing_texture_file_is_a_warning_and_a_corrupt_one_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let (mesh, scene) = load_bytes(dir.path(), "m.ply", &textured_square(&["TextureFile gone.png"]));
        mesh.unwrap();
        assert_eq!(scene.materials, vec![DEFAULT_MATERIAL]);
        assert_eq!(scene.warnings.len(), 1);
        let w = &scene.warnings[0];
        assert_eq!((w.file.clone(), w.line), (dir.path().join("m.ply"), Some(3)));
        assert!(w.message.contains(&dir.path().join("gone.png").display().to_string()), "{}", w.message);

        std::fs::write(dir.path().join("bad.png"), b"not an image at all").unwrap();
        let (mesh, _) = load_bytes(dir.path(), "m.ply", &textured_square(&["TextureFile bad.png"]));
        let e = mesh.unwrap_err();
        assert!(e.message.contains("bad.png") && e.file.ends_with("m.ply"), "{e}");
    }

    #[test]
    fn a_texture_file_without_texture_coordinates_is_a_warning() {
        let elements = [vertex_element(T::Float, vec![], |_| vec![]), square_and_pentagon_faces()];
        let (_, scene) = load_ok(&encode(Enc::Ascii, &["TextureFile t.png"], &elements));
        assert!(scene.textures.is_empty());
        assert!(scene.warnings[0].message.contains("no texture coordinates"), "{:?}", scene.warnings);
    }

    #[test]
    fn per_corner_texture_coordinates_split_vertices_at_seams() {
        // Two triangles share the edge 0–2; the second gives vertex 0 other coordinates.
        let rows = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let vertices = El {
            name: "vertex",
            props: xyz(T::Float),
            rows: rows.iter().map(|p| p.iter().map(|&c| vec![c]).collect()).collect(),
        };
        let faces = El {
            name: "face",
            props: vec![P::L(T::UChar, T::Int, "vertex_indices"), P::L(T::UChar, T::Float, "texcoord")],
            rows: vec![
                vec![vec![0.0, 1.0, 2.0], vec![0.0, 0.0, 0.5, 0.0, 0.5, 0.5]],
                vec![vec![0.0, 2.0, 3.0], vec![0.75, 0.0, 0.5, 0.5, 0.0, 0.5]],
            ],
        };
        for encoding in ENCODINGS {
            let dir = tempfile::tempdir().unwrap();
            write_png(&dir.path().join("t.png"));
            let (mesh, scene) = load_bytes(
                dir.path(),
                "m.ply",
                &encode(encoding, &["TextureFile t.png"], &[vertices.clone(), faces.clone()]),
            );
            let mesh = mesh.unwrap();
            assert_eq!(scene.textures.len(), 1);
            // Vertex 0 twice (two coordinates), 1, 2 (same coordinates in both), 3.
            assert_eq!(mesh.positions.len(), 5, "{encoding:?}");
            assert_eq!(mesh.indices, [[0, 1, 2], [3, 2, 4]]);
            assert_eq!(mesh.positions[3], Vec3::ZERO);
            assert_eq!(mesh.uvs[0], Vec2::new(0.0, 1.0));
            assert_eq!(mesh.uvs[3], Vec2::new(0.75, 1.0));
            assert_eq!(mesh.uvs[4], Vec2::new(0.0, 0.5));
            assert!(mesh.normals.iter().all(|&n| (n - Vec3::Z).length() < 1e-6));
            mesh.check().unwrap();
        }
    }

    #[test]
    fn several_texture_files_use_the_first_with_a_warning() {
        let dir = tempfile::tempdir().unwrap();
        write_png(&dir.path().join("a.png"));
        let (mesh, scene) =
            load_bytes(dir.path(), "m.ply", &textured_square(&["TextureFile a.png", "TextureFile b.png"]));
        mesh.unwrap();
        assert_eq!(scene.textures.len(), 1);
        assert_eq!(scene.sources[1].path, dir.path().join("a.png"));
        assert_eq!(scene.warnings.len(), 1);
        assert!(scene.warnings[0].message.contains("uses the first, `a.png`"), "{:?}", scene.warnings);
    }

    #[test]
    fn per_corner_texture_coordinates_must_match_the_corners() {
        let faces = El {
            name: "face",
            props: vec![P::L(T::UChar, T::Int, "vertex_indices"), P::L(T::UChar, T::Float, "texcoord")],
            rows: vec![vec![vec![0.0, 1.0, 2.0], vec![0.0, 0.0, 0.5, 0.0]]],
        };
        let e = load_err(&encode(Enc::Little, &[], &[vertex_element(T::Float, vec![], |_| vec![]), faces]));
        assert!(e.message.contains("face 0: 3 vertices but 4 texcoord values"), "{e}");
    }

    fn fixture(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models").join(name)
    }

    #[test]
    fn trimesh_binary_icosphere_with_colours() {
        let mut scene = Scene::default();
        let mesh = load(&fixture("icosphere.ply"), &mut scene, Options::default()).unwrap();
        mesh.check().unwrap();
        // An icosphere of subdivision 1: 12 + 30 vertices, 20 · 4 triangles, radius 1.
        assert_eq!((mesh.positions.len(), mesh.indices.len()), (42, 80));
        assert!(mesh.positions.iter().all(|p| (p.length() - 1.0).abs() < 1e-5));
        // Smooth normals of a closed convex mesh point outward, close to the positions.
        assert!(mesh.normals.iter().zip(&mesh.positions).all(|(n, p)| n.dot(*p) > 0.95));
        // (255, 0, 0, 255) above y = 0, (0, 0, 255, 128) elsewhere: sRGB 0 and 1 are
        // linear 0 and 1, alpha 128/255 stays as it is.
        for (p, c) in mesh.positions.iter().zip(&mesh.colors) {
            let expected =
                if p.y > 0.0 { Vec4::new(1.0, 0.0, 0.0, 1.0) } else { Vec4::new(0.0, 0.0, 1.0, 128.0 / 255.0) };
            assert!(close(*c, expected), "{p}: {c}");
        }
    }

    #[test]
    fn trimesh_ascii_box() {
        let mut scene = Scene::default();
        let mesh = load(&fixture("box_ascii.ply"), &mut scene, Options::default()).unwrap();
        assert_eq!((mesh.positions.len(), mesh.indices.len()), (8, 12));
        let (min, max) = mesh.positions.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        assert_eq!((min, max), (Vec3::new(-1.0, -0.5, -0.25), Vec3::new(1.0, 0.5, 0.25)));
        // Each corner's smooth normal points away from the centre, along its octant.
        assert!(mesh.normals.iter().zip(&mesh.positions).all(|(n, p)| n.dot(*p) > 0.0));
        // The triangles wind counter-clockwise seen from outside.
        for t in &mesh.indices {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            assert!((b - a).cross(c - a).dot((a + b + c) / 3.0) > 0.0, "{t:?}");
        }
    }

    /// A small valid binary file: the square and pentagon with normals and colours.
    fn valid_binary(encoding: Enc) -> Vec<u8> {
        let props = vec![
            P::S(T::Float, "nx"),
            P::S(T::Float, "ny"),
            P::S(T::Float, "nz"),
            P::S(T::UChar, "red"),
            P::S(T::UChar, "green"),
            P::S(T::UChar, "blue"),
        ];
        let values = |_| vec![vec![0.0], vec![0.0], vec![1.0], vec![10.0], vec![20.0], vec![30.0]];
        encode(encoding, &[], &[vertex_element(T::Double, props, values), square_and_pentagon_faces()])
    }

    #[test]
    fn every_truncation_of_a_file_is_an_error() {
        for encoding in [Enc::Little, Enc::Big] {
            let bytes = valid_binary(encoding);
            parse(&bytes).unwrap();
            for len in 0..bytes.len() {
                assert!(parse(&bytes[..len]).is_err(), "{encoding:?} cut to {len} bytes");
            }
        }
        // ASCII, cut anywhere before its last row's line.
        let bytes = valid_binary(Enc::Ascii);
        let last_line = bytes[..bytes.len() - 1].iter().rposition(|&b| b == b'\n').unwrap();
        for len in 0..=last_line {
            assert!(parse(&bytes[..len]).is_err(), "ASCII cut to {len} bytes");
        }
    }

    #[test]
    fn a_truncated_file_names_the_element_and_the_count() {
        let bytes = valid_binary(Enc::Little);
        // The last face is 1 + 5 · 4 bytes; cut it in half.
        let e = load_err(&bytes[..bytes.len() - 10]);
        assert!(e.message.contains("face 1") && e.message.contains("declares 2"), "{e}");
        assert_eq!(e.line, None);
        // Vertices cut: the count cannot fit what is left of the file.
        let header = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let e = load_err(&bytes[..header + 100]);
        assert!(e.message.contains("9 `vertex` elements") && e.message.contains("truncated"), "{e}");
    }

    #[test]
    fn wrong_counts_are_errors() {
        let text = String::from_utf8(valid_binary(Enc::Ascii)).unwrap();
        // One vertex more than the file has: the faces' first line is read as a vertex
        // (too few numbers), or the file ends.
        let e = load_err(text.replace("element vertex 9", "element vertex 10").as_bytes());
        assert!(e.message.contains("vertex 9"), "{e}");
        let e = load_err(text.replace("element face 2", "element face 3").as_bytes());
        assert!(e.message.contains("face 2") && e.message.contains("ends"), "{e}");
        // 15 header lines, 9 vertices, 2 faces: the third face would be on line 27.
        assert_eq!(e.line, Some(15 + 9 + 2 + 1));
        // A huge count in a small binary file fails at once, before any reading.
        let bytes = valid_binary(Enc::Big);
        let huge = String::from_utf8_lossy(&bytes).replace("element vertex 9", "element vertex 4000000000");
        let start = bytes.windows(16).position(|w| w == b"element vertex 9").unwrap();
        let mut patched = bytes[..start].to_vec();
        patched.extend(b"element vertex 4000000000");
        patched.extend(&bytes[start + 16..]);
        assert!(huge.contains("4000000000"));
        let e = load_err(&patched);
        assert!(e.message.contains("4000000000"), "{e}");
    }

    #[test]
    fn bad_headers_are_errors_with_their_line() {
        let e = load_err(b"hello world\n");
        assert_eq!(e.line, Some(1));
        assert!(e.message.contains("header") && e.message.contains("ply"), "{e}");
        let e = load_err(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty floot x\nend_header\n");
        assert_eq!(e.line, Some(4), "{e}");
        let e = load_err(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
        assert!(e.message.contains("end_header"), "{e}");
        let e = load_err(b"");
        assert!(e.message.contains("header"), "{e}");
        let e = load_err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nend_header\n");
        assert_eq!(e.line, Some(5));
        assert!(e.message.contains("`x` twice"), "{e}");
        let e = load_err(b"ply\nformat ascii 1.0\nelement vertex 1\nelement face 0\nelement vertex 2\nend_header\n");
        assert_eq!(e.line, Some(5));
        assert!(e.message.contains("`vertex` is declared twice"), "{e}");
        let e = load_err(b"ply\nformat binary_middle_endian 1.0\nend_header\n");
        assert_eq!(e.line, Some(2));
    }

    #[test]
    fn missing_or_partial_elements_are_errors() {
        let faces = || square_and_pentagon_faces();
        let e = load_err(&encode(Enc::Ascii, &[], &[faces()]));
        assert!(e.message.contains("no `vertex` element"), "{e}");
        let no_z = El {
            name: "vertex",
            props: vec![P::S(T::Float, "x"), P::S(T::Float, "y")],
            rows: vec![vec![vec![0.0], vec![0.0]]],
        };
        let e = load_err(&encode(Enc::Ascii, &[], &[no_z, faces()]));
        assert!(e.message.contains("x, y") && e.message.contains("z"), "{e}");
        let e = load_err(&encode(Enc::Ascii, &[], &[vertex_element(T::Float, vec![], |_| vec![])]));
        assert!(e.message.contains("has no faces; a mesh needs at least one triangle"), "{e}");
        let e = load_err(&encode(Enc::Little, &[], &[vertex_element(T::Float, vec![], |_| vec![]), face_element(&[])]));
        assert!(e.message.contains("has no faces"), "{e}");
        let half_normal = vec![P::S(T::Float, "nx"), P::S(T::Float, "ny")];
        let e = load_err(&encode(
            Enc::Ascii,
            &[],
            &[vertex_element(T::Float, half_normal, |_| vec![vec![0.0], vec![1.0]]), faces()],
        ));
        assert!(e.message.contains("nx, ny") && e.message.contains("normals"), "{e}");
        let float_faces = El {
            name: "face",
            props: vec![P::L(T::UChar, T::Float, "vertex_indices")],
            rows: vec![vec![vec![0.0, 1.0, 2.0]]],
        };
        let e = load_err(&encode(Enc::Ascii, &[], &[vertex_element(T::Float, vec![], |_| vec![]), float_faces]));
        assert!(e.message.contains("list of integers"), "{e}");
        let no_list = El { name: "face", props: vec![P::S(T::Int, "material")], rows: vec![vec![vec![0.0]]] };
        let e = load_err(&encode(Enc::Ascii, &[], &[vertex_element(T::Float, vec![], |_| vec![]), no_list]));
        assert!(e.message.contains("vertex_indices"), "{e}");
    }

    #[test]
    fn bad_faces_name_the_face() {
        let vertices = || vertex_element(T::Float, vec![], |_| vec![]);
        let cases: [(&[&[f64]], &str); 3] = [
            (&[&[0.0, 1.0, 2.0], &[0.0, 9.0, 902.0]], "face 1: index 9 out of range; the file has 9 vertices"),
            (&[&[0.0, 1.0, 2.0], &[0.0, 1.0, 2.0], &[0.0, -1.0, 2.0]], "face 2: index -1 is negative"),
            (&[&[0.0, 1.0]], "face 0: 2 vertices; a face needs at least 3"),
        ];
        for (faces, message) in cases {
            for encoding in ENCODINGS {
                let e = load_err(&encode(encoding, &[], &[vertices(), face_element(faces)]));
                assert!(e.message.contains(message), "{encoding:?}: {e}");
                // ASCII: the bad (last) face's own line, after 9 header lines and 9 vertices.
                let expected_line = (encoding == Enc::Ascii).then(|| 9 + 9 + faces.len());
                assert_eq!(e.line, expected_line, "{e}");
            }
        }
    }

    #[test]
    fn non_finite_values_name_the_vertex() {
        let nan_at_2 = |i: usize| if i == 2 { vec![vec![f64::NAN]] } else { vec![vec![0.0]] };
        for encoding in [Enc::Little, Enc::Big] {
            let mut vertices = vertex_element(T::Float, vec![], |_| vec![]);
            vertices.rows[2][1] = vec![f64::INFINITY];
            let e = load_err(&encode(encoding, &[], &[vertices, square_and_pentagon_faces()]));
            assert!(e.message.contains("vertex 2") && e.message.contains("position"), "{e}");
            let normal = vec![P::S(T::Float, "nx"), P::S(T::Float, "ny"), P::S(T::Double, "nz")];
            let normal_values = |i| [vec![vec![0.0], vec![0.0]], nan_at_2(i)].concat();
            let e = load_err(&encode(
                encoding,
                &[],
                &[vertex_element(T::Float, normal, normal_values), square_and_pentagon_faces()],
            ));
            assert!(e.message.contains("vertex 2") && e.message.contains("normal"), "{e}");
            let colour = ["red", "green", "blue"].map(|n| P::S(T::Float, n)).to_vec();
            let colour_values = |i| [vec![vec![0.0], vec![0.0]], nan_at_2(i)].concat();
            let e = load_err(&encode(
                encoding,
                &[],
                &[vertex_element(T::Float, colour, colour_values), square_and_pentagon_faces()],
            ));
            assert!(e.message.contains("vertex 2") && e.message.contains("colour"), "{e}");
        }
        // ASCII has no way to write NaN: the crate's number syntax refuses it, with the line.
        let text = String::from_utf8(encode(
            Enc::Ascii,
            &[],
            &[vertex_element(T::Float, vec![], |_| vec![]), square_and_pentagon_faces()],
        ))
        .unwrap();
        let e = load_err(text.replacen("1 1 0\n", "1 nan 0\n", 1).as_bytes());
        assert_eq!(e.line, Some(9 + 3), "{e}");
        assert!(e.message.contains("`1 nan 0`"), "{e}");
        assert!(e.message.contains("vertex 2"), "{e}");
    }

    #[test]
    fn colours_out_of_range_are_errors() {
        let colour = ["red", "green", "blue"].map(|n| P::S(T::Float, n)).to_vec();
        let e = load_err(&encode(
            Enc::Ascii,
            &[],
            &[
                vertex_element(T::Float, colour, |i| vec![vec![0.5], vec![if i == 4 { 1.5 } else { 0.5 }], vec![0.0]]),
                square_and_pentagon_faces(),
            ],
        ));
        assert!(e.message.contains("vertex 4") && e.message.contains("out of range"), "{e}");
        assert_eq!(e.line, Some(12 + 4 + 1));
        let signed = ["red", "green", "blue"].map(|n| P::S(T::Char, n)).to_vec();
        let e = load_err(&encode(
            Enc::Big,
            &[],
            &[
                vertex_element(T::Float, signed, |_| vec![vec![-1.0], vec![0.0], vec![0.0]]),
                square_and_pentagon_faces(),
            ],
        ));
        assert!(e.message.contains("vertex 0") && e.message.contains("out of range"), "{e}");
    }

    use crate::scene::test_bytes::noise;

    #[test]
    fn damaged_files_never_panic() {
        // Every byte of valid files set to a few values, garbage after a valid header,
        // and garbage alone: each parse returns, whatever it returns.
        for encoding in ENCODINGS {
            let bytes = valid_binary(encoding);
            for i in 0..bytes.len() {
                for v in [0x00, 0x20, 0x31, 0x7f, 0xff] {
                    let mut damaged = bytes.clone();
                    damaged[i] = v;
                    let _ = parse(&damaged);
                }
            }
            let header = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
            for seed in 0..200 {
                let mut damaged = bytes[..header].to_vec();
                damaged.extend(noise(seed, 40 + seed as usize));
                let _ = parse(&damaged);
            }
        }
        for seed in 0..200 {
            let mut garbage = b"ply\n".to_vec();
            garbage.extend(noise(seed, 300));
            assert!(parse(&garbage).is_err());
            assert!(parse(&noise(seed, 300)).is_err());
        }
    }
}
