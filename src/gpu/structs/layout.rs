//! The layout test: every block the host shares with a shader, read from the compiled
//! SPIR-V of every shader that declares it, against its Rust mirror (see the module docs of
//! [`super`]). [`table`] lists them all.
//!
//! The SPIR-V is read with `rspirv`: glslc compiles with debug info, so structs and their
//! members carry their GLSL names (`OpName`, `OpMemberName`), and their layout is in the
//! decorations the compiler wrote (`Offset`, `ArrayStride`, `MatrixStride`). A struct is
//! found through the block that holds it (`Light` through `LightBlock.lights`, say): one
//! GLSL struct is a different SPIR-V type in each layout it is used with (std430 in a
//! storage buffer, std140 in a uniform block).

use std::collections::{BTreeMap, HashMap};
use std::mem::{offset_of, size_of};

use rspirv::dr::{Instruction, Module, Operand};
use rspirv::spirv::{Decoration, Op, StorageClass, Word};

use super::*;
use crate::gpu::constants::{LIGHT_WORDS, UBO_LIGHTS};

/// The kind of a member's numbers, whatever its shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    F32,
    U32,
    I32,
    U64,
    /// Anything else (a struct, a bool, another width): never what a Rust field holds.
    Other,
}

/// The [`Scalar`] of a Rust field's type.
trait HasScalar {
    const SCALAR: Scalar;
}
impl HasScalar for f32 {
    const SCALAR: Scalar = Scalar::F32;
}
impl HasScalar for u32 {
    const SCALAR: Scalar = Scalar::U32;
}
impl HasScalar for i32 {
    const SCALAR: Scalar = Scalar::I32;
}
impl HasScalar for u64 {
    const SCALAR: Scalar = Scalar::U64;
}
impl<T: HasScalar, const N: usize> HasScalar for [T; N] {
    const SCALAR: Scalar = T::SCALAR;
}

/// One field of a Rust mirror: its name (the GLSL member's), offset, size and scalar kind.
#[derive(Debug)]
struct Field {
    name: &'static str,
    offset: usize,
    size: usize,
    scalar: Scalar,
}

fn field_size<S, F>(_: fn(&S) -> &F) -> usize {
    size_of::<F>()
}

fn field_scalar<S, F: HasScalar>(_: fn(&S) -> &F) -> Scalar {
    F::SCALAR
}

/// The fields of a Rust struct, named as its GLSL struct's members are, in their order.
macro_rules! fields {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        vec![$(Field {
            name: stringify!($field),
            offset: offset_of!($ty, $field),
            size: field_size(|s: &$ty| &s.$field),
            scalar: field_scalar(|s: &$ty| &s.$field),
        }),*]
    };
}

/// How many elements a block's member holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Count {
    /// One (not an array).
    One,
    /// A fixed-size array of this many.
    Fixed(u32),
    /// A runtime array (`T x[]`), sized by the buffer the host binds.
    Runtime,
}

impl std::fmt::Display for Count {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Count::One => write!(f, "one, not an array"),
            Count::Fixed(n) => write!(f, "an array of {n}"),
            Count::Runtime => write!(f, "a runtime array"),
        }
    }
}

/// What a block's member (or the block itself) holds.
enum Contents {
    /// A struct: its GLSL name and the Rust fields that mirror its members.
    Struct { glsl: &'static str, fields: Vec<Field> },
    /// Numbers, vectors or matrices, no struct: the host uses a Rust array or number.
    Plain { scalar: Scalar },
}

/// One entry of the table: where a shared layout is found in the shaders, and its Rust
/// mirror.
struct Entry {
    /// The block (the GLSL block name: `LightBlock`).
    block: &'static str,
    /// The block's member that holds it; `None`: the block's own members are the struct.
    member: Option<&'static str>,
    count: Count,
    /// The Rust type.
    rust: &'static str,
    /// `size_of` the Rust type: an element's, for an array.
    size: usize,
    contents: Contents,
}

impl Entry {
    fn name(&self) -> String {
        let count = match self.count {
            Count::One => String::new(),
            Count::Fixed(n) => format!("[{n}]"),
            Count::Runtime => "[]".into(),
        };
        let place = match self.member {
            Some(member) => format!("{}.{member}{count}", self.block),
            None => self.block.to_string(),
        };
        match &self.contents {
            Contents::Struct { glsl, .. } if self.member.is_some() => {
                format!("GLSL {glsl} in {place} vs Rust {}", self.rust)
            }
            _ => format!("GLSL {place} vs Rust {}", self.rust),
        }
    }
}

/// A struct `S` at `block.member` (`count` of them), mirroring the GLSL struct `glsl`.
fn mirror<S>(block: &'static str, member: &'static str, count: Count, glsl: &'static str, fields: Vec<Field>) -> Entry {
    Entry {
        block,
        member: Some(member),
        count,
        rust: short_name::<S>(),
        size: size_of::<S>(),
        contents: Contents::Struct { glsl, fields },
    }
}

/// Plain numbers `T` at `block.member` (`count` of them).
fn plain<T: HasScalar>(block: &'static str, member: &'static str, count: Count) -> Entry {
    Entry {
        block,
        member: Some(member),
        count,
        rust: short_name::<T>(),
        size: size_of::<T>(),
        contents: Contents::Plain { scalar: T::SCALAR },
    }
}

fn short_name<T>() -> &'static str {
    let name = std::any::type_name::<T>();
    // `tilelight::gpu::structs::Light` -> `Light`; `[f32; 4]` stays.
    if name.starts_with('[') {
        name
    } else {
        name.rsplit("::").next().unwrap_or(name)
    }
}

/// Every block the shaders declare, with what it holds and the Rust type the host reads,
/// writes or sizes it by. A block missing here fails the test, so a new one must be added.
fn table() -> Vec<Entry> {
    use Count::*;
    let ubo_lights = Fixed(UBO_LIGHTS);
    vec![
        // The scene set.
        mirror::<SceneConstants>(
            "SceneBlock",
            "scene",
            One,
            "SceneConstants",
            fields!(SceneConstants {
                background,
                vertex_count,
                triangle_count,
                light_count,
                flags,
                directional_first,
                point_first,
                spot_first,
                spot_end,
                ambient,
            }),
        ),
        mirror::<VertexPosition>(
            "VertexBlock",
            "vertices",
            Runtime,
            "VertexPosition",
            fields!(VertexPosition { position, object }),
        ),
        plain::<[f32; 4]>("NormalBlock", "vertex_normals", Runtime),
        plain::<u32>("IndexBlock", "indices", Runtime),
        plain::<u32>("TriMaterialBlock", "tri_material", Runtime),
        mirror::<Material>(
            "MaterialBlock",
            "materials",
            Runtime,
            "Material",
            fields!(Material { ambient, diffuse, specular, shininess, emission, maps, cutout }),
        ),
        mirror::<Object>(
            "ObjectBlock",
            "objects",
            Runtime,
            "Object",
            fields!(Object { model, normal_matrix, flags, pad0, pad1, pad2 }),
        ),
        // Light, std430 (the storage buffer) and std140 (the uniform block).
        mirror::<Light>("LightBlock", "lights", Runtime, "Light", light_fields()),
        mirror::<Light>("LightUniformBlock", "ubo_lights", ubo_lights, "Light", light_fields()),
        // The same bytes as LIGHT_WORDS words a light (SUBGROUP_LIGHTS).
        plain::<[f32; 4]>("LightBlock", "light_words", Runtime),
        plain::<[f32; 4]>("LightUniformBlock", "ubo_light_words", Fixed(LIGHT_WORDS * UBO_LIGHTS)),
        mirror::<ShadowLayer>(
            "ShadowLayerBlock",
            "shadow_layers",
            Runtime,
            "ShadowLayer",
            fields!(ShadowLayer {
                view_proj,
                near,
                far,
                texel_size,
                depth_bias,
                size,
                first_texel,
                orthographic,
                detail,
                cascade_splits,
                pad0,
                pad1,
            }),
        ),
        plain::<f32>("ShadowMapBlock", "shadow_maps", Runtime),
        // The view set.
        mirror::<ViewConstants>(
            "ViewBlock",
            "view",
            One,
            "ViewConstants",
            fields!(ViewConstants {
                view_proj,
                inv_view_proj,
                eye,
                extent,
                tiles,
                tile_total,
                flags,
                ssaa,
                shadow_layer,
                guard,
                ray_forward,
                ray_centre,
                ray_right,
                ray_up,
            }),
        ),
        // The targets set.
        plain::<[f32; 4]>("ClipBlock", "clip_positions", Runtime),
        plain::<[f32; 4]>("WorldBlock", "world_positions", Runtime),
        plain::<[f32; 4]>("NormalOutBlock", "world_normals", Runtime),
        mirror::<Prim>(
            "PrimBlock",
            "prims",
            Runtime,
            "Prim",
            fields!(Prim { v, depth_slope, depth_origin, pad0, tile_first, tile_last, count, triangle, pad1, pad2 }),
        ),
        mirror::<Job>("JobBlock", "jobs", Runtime, "Job", fields!(Job { prim, first_tile })),
        Entry {
            block: "QueueBlock",
            member: None,
            count: One,
            rust: "Queue",
            size: size_of::<Queue>(),
            contents: Contents::Struct {
                glsl: "QueueBlock",
                fields: fields!(Queue {
                    prim_count,
                    job_count,
                    wrapped,
                    pad0,
                    dispatch,
                    pad1,
                    hit_segments,
                    miss_segments,
                    pad2,
                    pad3,
                    shade_dispatch,
                    pad4,
                    background_dispatch,
                    pad5,
                    large_dispatch,
                    large_count
                }),
            },
        },
        plain::<u64>("VisibilityBlock", "visibility", Runtime),
        plain::<u32>("CoverageBlock", "coverage", Runtime),
        plain::<u32>("TileLightCountBlock", "tile_light_count", Runtime),
        plain::<u32>("TileLightBlock", "tile_lights", Runtime),
        plain::<u32>("SegmentHitBlock", "segment_hits", Runtime),
        plain::<u32>("SegmentBlock", "segments", Runtime),
        plain::<[u32; 2]>("SurfaceBlock", "surface", Runtime),
        plain::<u32>("ResolvedColorBlock", "resolved_color", Runtime),
        plain::<u64>("ResolvedVisibilityBlock", "resolved_visibility", Runtime),
        plain::<u32>("ResolvedCoverageBlock", "resolved_coverage", Runtime),
        plain::<[u32; 2]>("ResolvedSurfaceBlock", "resolved_surface", Runtime),
    ]
    .into_iter()
    .chain(plane_entries())
    .collect()
}

/// The output planes' buffers, as `build.rs` generates them from `gpu/planes.rs`: floats,
/// `<name>_plane` in `<Name>PlaneBlock` and `resolved_<name>` in `Resolved<Name>PlaneBlock`.
fn plane_entries() -> Vec<Entry> {
    let leak = |text: String| -> &'static str { Box::leak(text.into_boxed_str()) };
    crate::gpu::planes::PLANES
        .iter()
        .flat_map(|p| {
            let block = p.name[..1].to_uppercase() + &p.name[1..];
            [
                plain::<f32>(leak(format!("{block}PlaneBlock")), leak(format!("{}_plane", p.name)), Count::Runtime),
                plain::<f32>(
                    leak(format!("Resolved{block}PlaneBlock")),
                    leak(format!("resolved_{}", p.name)),
                    Count::Runtime,
                ),
            ]
        })
        .collect()
}

fn light_fields() -> Vec<Field> {
    fields!(Light {
        kind,
        cos_cutoff,
        exponent,
        range,
        position,
        direction,
        ambient,
        shadow_first,
        diffuse,
        shadow_count,
        specular,
    })
}

/// What the test needs of one SPIR-V module.
struct Spirv {
    names: HashMap<Word, String>,
    member_names: HashMap<(Word, u32), String>,
    /// Struct member decorations with one literal (`Offset`, `MatrixStride`).
    member_decorations: HashMap<(Word, u32, Decoration), u32>,
    /// `ArrayStride` of array types.
    array_strides: HashMap<Word, u32>,
    /// The block types of the module's buffers and uniform blocks (not its stage
    /// interface, such as `gl_PerVertex`), in the order declared.
    blocks: Vec<Word>,
    types: HashMap<Word, Instruction>,
    constants: HashMap<Word, u32>,
}

fn literal(op: &Operand) -> u32 {
    match op {
        Operand::LiteralBit32(v) => *v,
        other => panic!("a literal expected, found {other:?}"),
    }
}

fn id(op: &Operand) -> Word {
    match op {
        Operand::IdRef(v) => *v,
        other => panic!("an id expected, found {other:?}"),
    }
}

fn string(op: &Operand) -> String {
    match op {
        Operand::LiteralString(s) => s.clone(),
        other => panic!("a string expected, found {other:?}"),
    }
}

/// The words of a SPIR-V module, less its embedded source text: `-g` puts the GLSL source
/// in `OpSource` and `OpSourceContinued`, cut at any byte (a UTF-8 character may straddle
/// two instructions), and `rspirv` refuses strings that are not UTF-8 on their own.
fn without_source(bytes: &[u8]) -> Vec<u32> {
    let words: Vec<u32> = bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
    assert_eq!(words.first(), Some(&rspirv::spirv::MAGIC_NUMBER), "little-endian SPIR-V");
    let mut kept = words[..5].to_vec();
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let opcode = words[at] & 0xFFFF;
        assert!(count > 0 && at + count <= words.len(), "a well-formed instruction at word {at}");
        if opcode != Op::Source as u32 && opcode != Op::SourceContinued as u32 {
            kept.extend_from_slice(&words[at..at + count]);
        }
        at += count;
    }
    kept
}

impl Spirv {
    fn parse(bytes: &[u8]) -> Spirv {
        let module: Module = rspirv::dr::load_words(without_source(bytes)).expect("the embedded SPIR-V parses");
        let mut s = Spirv {
            names: HashMap::new(),
            member_names: HashMap::new(),
            member_decorations: HashMap::new(),
            array_strides: HashMap::new(),
            blocks: Vec::new(),
            types: HashMap::new(),
            constants: HashMap::new(),
        };
        for i in &module.debug_names {
            match i.class.opcode {
                Op::Name => {
                    s.names.insert(id(&i.operands[0]), string(&i.operands[1]));
                }
                Op::MemberName => {
                    s.member_names.insert((id(&i.operands[0]), literal(&i.operands[1])), string(&i.operands[2]));
                }
                _ => {}
            }
        }
        let mut blocks = Vec::new();
        for i in &module.annotations {
            match (i.class.opcode, &i.operands[..]) {
                (Op::Decorate, [target, Operand::Decoration(Decoration::Block), ..]) => blocks.push(id(target)),
                (Op::Decorate, [target, Operand::Decoration(Decoration::ArrayStride), stride, ..]) => {
                    s.array_strides.insert(id(target), literal(stride));
                }
                (Op::MemberDecorate, [target, member, Operand::Decoration(d), Operand::LiteralBit32(v), ..]) => {
                    s.member_decorations.insert((id(target), literal(member), *d), *v);
                }
                _ => {}
            }
        }
        for i in module.types_global_values {
            match (i.class.opcode, i.result_id) {
                (Op::Constant, Some(result)) => {
                    if let [Operand::LiteralBit32(v)] = i.operands[..] {
                        s.constants.insert(result, v);
                    }
                }
                (Op::Variable, _) => {
                    let shared = [StorageClass::Uniform, StorageClass::StorageBuffer, StorageClass::PushConstant];
                    if matches!(i.operands[0], Operand::StorageClass(c) if shared.contains(&c)) {
                        let pointer = &s.types[&i.result_type.expect("a variable has a type")];
                        let pointee = id(&pointer.operands[1]);
                        if blocks.contains(&pointee) && !s.blocks.contains(&pointee) {
                            s.blocks.push(pointee);
                        }
                    }
                }
                (_, Some(result)) => {
                    s.types.insert(result, i);
                }
                _ => {}
            }
        }
        s
    }

    fn ty(&self, ty: Word) -> &Instruction {
        &self.types[&ty]
    }

    fn name(&self, ty: Word) -> &str {
        self.names.get(&ty).map(String::as_str).unwrap_or("")
    }

    fn members(&self, strukt: Word) -> Vec<Word> {
        self.ty(strukt).operands.iter().map(id).collect()
    }

    fn member_name(&self, strukt: Word, member: u32) -> &str {
        self.member_names.get(&(strukt, member)).map(String::as_str).unwrap_or("")
    }

    fn offset(&self, strukt: Word, member: u32) -> u32 {
        self.member_decorations[&(strukt, member, Decoration::Offset)]
    }

    /// Bytes that member `member` of `strukt` spans.
    fn member_size(&self, strukt: Word, member: u32) -> u32 {
        let ty = self.members(strukt)[member as usize];
        let matrix_stride = self.member_decorations.get(&(strukt, member, Decoration::MatrixStride)).copied();
        self.size(ty, matrix_stride)
    }

    /// Bytes a value of type `ty` spans in a block (a matrix's columns `matrix_stride` apart).
    fn size(&self, ty: Word, matrix_stride: Option<u32>) -> u32 {
        let i = self.ty(ty);
        match i.class.opcode {
            Op::TypeInt | Op::TypeFloat => literal(&i.operands[0]) / 8,
            Op::TypeVector => literal(&i.operands[1]) * self.size(id(&i.operands[0]), None),
            Op::TypeMatrix => literal(&i.operands[1]) * matrix_stride.expect("a matrix member has a MatrixStride"),
            Op::TypeArray => self.array_strides[&ty] * self.constants[&id(&i.operands[1])],
            Op::TypeStruct => {
                let n = i.operands.len() as u32;
                (0..n).map(|m| self.offset(ty, m) + self.member_size(ty, m)).max().unwrap_or(0)
            }
            other => panic!("no size for a {other:?} in a block"),
        }
    }

    /// The kind of the numbers a value of type `ty` holds.
    fn scalar(&self, ty: Word) -> Scalar {
        let i = self.ty(ty);
        match i.class.opcode {
            Op::TypeInt => match (literal(&i.operands[0]), literal(&i.operands[1])) {
                (32, 0) => Scalar::U32,
                (32, 1) => Scalar::I32,
                (64, 0) => Scalar::U64,
                _ => Scalar::Other,
            },
            Op::TypeFloat if literal(&i.operands[0]) == 32 => Scalar::F32,
            Op::TypeVector | Op::TypeMatrix | Op::TypeArray | Op::TypeRuntimeArray => self.scalar(id(&i.operands[0])),
            _ => Scalar::Other,
        }
    }

    /// Through an array type: the element type, its stride and the count.
    fn element(&self, ty: Word) -> (Word, Option<u32>, Count) {
        let i = self.ty(ty);
        match i.class.opcode {
            Op::TypeArray => {
                (id(&i.operands[0]), Some(self.array_strides[&ty]), Count::Fixed(self.constants[&id(&i.operands[1])]))
            }
            Op::TypeRuntimeArray => (id(&i.operands[0]), Some(self.array_strides[&ty]), Count::Runtime),
            _ => (ty, None, Count::One),
        }
    }
}

/// Where an entry was found: the block type, and the member (`None`: the block itself).
fn find(spirv: &Spirv, entry: &Entry) -> Vec<(Word, Option<u32>)> {
    let blocks = spirv.blocks.iter().copied().filter(|&b| spirv.name(b) == entry.block);
    match entry.member {
        None => blocks.map(|b| (b, None)).collect(),
        Some(member) => blocks
            .filter_map(|b| {
                let n = spirv.members(b).len() as u32;
                (0..n).find(|&m| spirv.member_name(b, m) == member).map(|m| (b, Some(m)))
            })
            .collect(),
    }
}

/// What disagrees between `entry` and its instance in a shader, one line each.
fn compare(spirv: &Spirv, entry: &Entry, block: Word, member: Option<u32>) -> Vec<String> {
    let mut problems = Vec::new();
    // The type held, through any array.
    let (ty, stride, count) = match member {
        Some(m) => spirv.element(spirv.members(block)[m as usize]),
        None => (block, None, Count::One),
    };
    if count != entry.count {
        problems.push(format!("{count} in the shader, {} in Rust", entry.count));
    }
    let (size, size_what) = match (stride, member) {
        (Some(stride), _) => (stride, "bytes an element in the shader (its array stride)"),
        (None, Some(m)) => (spirv.member_size(block, m), "bytes in the shader"),
        (None, None) => (spirv.size(block, None), "bytes in the shader"),
    };
    if size as usize != entry.size {
        problems.push(format!("{size} {size_what}, {} in Rust (size_of)", entry.size));
    }
    match &entry.contents {
        Contents::Plain { scalar } => {
            let found = spirv.scalar(ty);
            if found != *scalar {
                problems.push(format!("holds {found:?} in the shader, {scalar:?} in Rust"));
            }
        }
        Contents::Struct { glsl, fields } => {
            if spirv.ty(ty).class.opcode != Op::TypeStruct || spirv.name(ty) != *glsl {
                problems.push(format!("holds `{}` in the shader, not the struct {glsl}", spirv.name(ty)));
                return problems;
            }
            let n = spirv.members(ty).len() as u32;
            let by_name: BTreeMap<&str, u32> = (0..n).map(|m| (spirv.member_name(ty, m), m)).collect();
            for f in fields {
                let Some(&m) = by_name.get(f.name) else {
                    problems.push(format!(
                        "Rust field `{}` (offset {}, {} bytes) has no member in the shader",
                        f.name, f.offset, f.size
                    ));
                    continue;
                };
                let (offset, size) = (spirv.offset(ty, m), spirv.member_size(ty, m));
                if offset as usize != f.offset {
                    problems.push(format!("member `{}`: offset {offset} in the shader, {} in Rust", f.name, f.offset));
                }
                if size as usize != f.size {
                    problems.push(format!("member `{}`: {size} bytes in the shader, {} in Rust", f.name, f.size));
                }
                let scalar = spirv.scalar(spirv.members(ty)[m as usize]);
                if scalar != f.scalar {
                    problems.push(format!("member `{}`: {scalar:?} in the shader, {:?} in Rust", f.name, f.scalar));
                }
            }
            for m in 0..n {
                let name = spirv.member_name(ty, m);
                if !fields.iter().any(|f| f.name == name) {
                    let (offset, size) = (spirv.offset(ty, m), spirv.member_size(ty, m));
                    problems.push(format!(
                        "member `{name}` (offset {offset}, {size} bytes) in the shader has no Rust field"
                    ));
                }
            }
        }
    }
    problems
}

/// Every block member of every shader has its entry, and agrees with it; every entry is
/// found in some shader.
#[test]
fn every_shared_block_has_the_layout_of_its_rust_mirror() {
    let table = table();
    // Each problem, in the order found, with the shaders it was found in (one line for all).
    let mut problems: Vec<(String, Vec<&str>)> = Vec::new();
    let mut report = |problem: String, shader: Option<&'static str>| {
        let at = match problems.iter().position(|(p, _)| *p == problem) {
            Some(at) => at,
            None => {
                problems.push((problem, Vec::new()));
                problems.len() - 1
            }
        };
        problems[at].1.extend(shader);
    };
    let mut found = vec![Vec::new(); table.len()];
    for &(shader, bytes) in crate::gpu::shaders::ALL {
        let spirv = Spirv::parse(bytes);
        for (k, entry) in table.iter().enumerate() {
            for (block, member) in find(&spirv, entry) {
                found[k].push(shader);
                for p in compare(&spirv, entry, block, member) {
                    report(format!("{}: {p}", entry.name()), Some(shader));
                }
            }
        }
        for &block in &spirv.blocks {
            let name = spirv.name(block);
            let n = spirv.members(block).len() as u32;
            let whole = table.iter().any(|e| e.block == name && e.member.is_none());
            for m in 0..n {
                let member = spirv.member_name(block, m);
                if !whole && !table.iter().any(|e| e.block == name && e.member == Some(member)) {
                    report(format!("{name}.{member}: a block member with no entry in the layout table"), Some(shader));
                }
            }
        }
    }
    for (entry, shaders) in table.iter().zip(&found) {
        if shaders.is_empty() {
            report(format!("{}: found in no compiled shader", entry.name()), None);
        }
    }
    let line = |(problem, shaders): &(String, Vec<&str>)| match shaders.is_empty() {
        true => format!("  {problem}"),
        false => format!("  {problem} [{}]", shaders.join(", ")),
    };
    let lines: Vec<String> = problems.iter().map(line).collect();
    assert!(
        lines.is_empty(),
        "the Rust mirrors of src/gpu/structs.rs disagree with the compiled shaders (shaders/common.glsl):\n{}",
        lines.join("\n")
    );
}

/// The test sees a change to a Rust struct too: a field moved is caught by its offset.
#[test]
fn a_rust_struct_out_of_step_is_reported() {
    #[repr(C)]
    struct Swapped {
        prim_count: u32,
        wrapped: u32,
        job_count: u32,
        pad0: u32,
        dispatch: [u32; 3],
        pad1: u32,
        hit_segments: u32,
        miss_segments: u32,
        pad2: u32,
        pad3: u32,
        shade_dispatch: [u32; 3],
        pad4: u32,
        background_dispatch: [u32; 3],
        pad5: u32,
        large_dispatch: [u32; 3],
        large_count: u32,
    }
    let entry = Entry {
        block: "QueueBlock",
        member: None,
        count: Count::One,
        rust: "Swapped",
        size: size_of::<Swapped>(),
        contents: Contents::Struct {
            glsl: "QueueBlock",
            fields: fields!(Swapped {
                prim_count,
                job_count,
                wrapped,
                pad0,
                dispatch,
                pad1,
                hit_segments,
                miss_segments,
                pad2,
                pad3,
                shade_dispatch,
                pad4,
                background_dispatch,
                pad5,
                large_dispatch,
                large_count
            }),
        },
    };
    let spirv = Spirv::parse(crate::gpu::shaders::QUEUE_COMP);
    let [(block, member)] = find(&spirv, &entry)[..] else { panic!("one QueueBlock in queue.comp") };
    assert_eq!(
        compare(&spirv, &entry, block, member),
        [
            "member `job_count`: offset 4 in the shader, 8 in Rust",
            "member `wrapped`: offset 8 in the shader, 4 in Rust"
        ]
    );
}
