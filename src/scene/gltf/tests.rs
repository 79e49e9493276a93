//! The loader's tests. Every file is written here: JSON with `serde_json::json!`,
//! buffers as data URIs or files, GLBs assembled by hand; expected values are computed
//! here from glTF's definitions, not by the loader's code.

use std::path::{Path, PathBuf};

use glam::{Mat3, Mat4, Quat, Vec2, Vec3, Vec4};
use serde_json::{json, Value};

use crate::error::SceneError;
use crate::scene::model::{self, Model, Options};
use crate::scene::texture::{Filter, Sampler, Wrap};
use crate::scene::{limits, LightKind, Material, Projection, Scene, DEFAULT_MATERIAL};

const U8: u32 = 5121;
const U16: u32 = 5123;
const U32: u32 = 5125;
const F32: u32 = 5126;

/// A test file's binary data, with the bufferViews and accessors into it.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    /// A bufferView of `data`, 4-byte aligned.
    fn view(&mut self, data: &[u8]) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        self.views.push(json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()}));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }

    /// An accessor of `count` elements over a new view of `data`, with `extra` fields.
    fn accessor(&mut self, data: &[u8], component: u32, ty: &str, count: usize, extra: Value) -> usize {
        let view = self.view(data);
        let mut accessor = json!({"bufferView": view, "componentType": component, "type": ty, "count": count});
        merge(&mut accessor, extra);
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// A VEC3 float accessor, with the min and max that POSITION needs.
    fn vec3(&mut self, v: &[Vec3]) -> usize {
        let lo = v.iter().fold(Vec3::INFINITY, |a, b| a.min(*b));
        let hi = v.iter().fold(Vec3::NEG_INFINITY, |a, b| a.max(*b));
        let bytes = floats(v.iter().flat_map(|p| p.to_array()));
        self.accessor(&bytes, F32, "VEC3", v.len(), json!({"min": lo.to_array(), "max": hi.to_array()}))
    }

    fn floats_of(&mut self, values: &[f32], ty: &str, per: usize) -> usize {
        self.accessor(&floats(values.iter().copied()), F32, ty, values.len() / per, json!({}))
    }

    fn u16s(&mut self, values: &[u16], ty: &str, per: usize, extra: Value) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, U16, ty, values.len() / per, extra)
    }

    fn indices(&mut self, values: &[u32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, U32, "SCALAR", values.len(), json!({}))
    }
}

fn floats(values: impl Iterator<Item = f32>) -> Vec<u8> {
    values.flat_map(f32::to_le_bytes).collect()
}

/// Copies `extra`'s fields into `target`, an object.
fn merge(target: &mut Value, extra: Value) {
    if let (Some(t), Value::Object(e)) = (target.as_object_mut(), extra) {
        t.extend(e);
    }
}

/// A document over `bin` (its buffer at `uri`, or the GLB's BIN chunk without one), with
/// the fields of `rest`.
fn document(bin: &Bin, uri: Option<String>, rest: Value) -> Value {
    let mut doc = json!({"asset": {"version": "2.0"}});
    if !bin.bytes.is_empty() {
        let mut buffer = json!({"byteLength": bin.bytes.len()});
        if let Some(uri) = uri {
            buffer["uri"] = uri.into();
        }
        merge(&mut doc, json!({"buffers": [buffer], "bufferViews": bin.views, "accessors": bin.accessors}));
    }
    merge(&mut doc, rest);
    doc
}

/// A document with its buffer embedded as a data URI.
fn embedded(bin: &Bin, rest: Value) -> Value {
    document(bin, Some(data_uri("application/octet-stream", &bin.bytes)), rest)
}

/// One node with mesh 0, of these primitives, and the fields of `rest`.
fn one_mesh(primitives: Value, rest: Value) -> Value {
    let mut doc =
        json!({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], "meshes": [{"primitives": primitives}]});
    merge(&mut doc, rest);
    doc
}

fn base64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!("data:{mime};base64,{}", base64(bytes))
}

/// A GLB of `doc` and `bin`, by the GLB specification: header, JSON chunk padded with
/// spaces, BIN chunk padded with zeros.
fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    if !bin.is_empty() {
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
    }
    out
}

/// A PNG of `w` × `h` texels from `f(x, y)`.
fn png(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Vec<u8> {
    let image = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(f(x, y)));
    let mut out = std::io::Cursor::new(Vec::new());
    image.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn load_path(path: &Path) -> Result<(Model, Scene), SceneError> {
    let mut scene = Scene::default();
    let model = model::load(path, &mut scene, Options::default())?;
    Ok((model, scene))
}

/// Loads `doc` written as `model.gltf` in a folder of its own.
fn try_load(doc: &Value) -> Result<(Model, Scene), SceneError> {
    let dir = tempfile::tempdir().unwrap();
    load_path(&write(dir.path(), "model.gltf", &serde_json::to_vec(doc).unwrap()))
}

fn load(doc: &Value) -> (Model, Scene) {
    try_load(doc).unwrap_or_else(|e| panic!("{e}"))
}

fn load_error(doc: &Value) -> String {
    match try_load(doc) {
        Ok(_) => panic!("loaded, but an error was expected"),
        Err(e) => e.to_string(),
    }
}

fn warnings(scene: &Scene) -> Vec<String> {
    scene.warnings.iter().map(|w| w.message.clone()).collect()
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5 * (1.0 + b.length())
}

/// A unit square in the XY plane, counter-clockwise seen from +Z.
fn square() -> Vec<Vec3> {
    vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
}

/// The square's two triangles, with normals, as an indexed primitive.
fn square_primitive(bin: &mut Bin) -> Value {
    let position = bin.vec3(&square());
    let normal = bin.vec3(&[Vec3::Z; 4]);
    let indices = bin.indices(&[0, 1, 2, 0, 2, 3]);
    json!({"attributes": {"POSITION": position, "NORMAL": normal}, "indices": indices})
}

fn only_mesh(model: &Model) -> &crate::scene::Mesh {
    assert_eq!(model.parts.len(), 1);
    &model.parts[0].mesh
}

/// The face normal of triangle `t` (unnormalized: twice its area).
fn face(mesh: &crate::scene::Mesh, t: usize) -> Vec3 {
    let [a, b, c] = mesh.indices[t].map(|i| mesh.positions[i as usize]);
    (b - a).cross(c - a)
}

#[test]
fn a_node_hierarchy_places_positions_and_normals() {
    let mut bin = Bin::default();
    let primitive = square_primitive(&mut bin);
    let (axis, angle) = (Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let rotation = Quat::from_axis_angle(axis, angle);
    let (t, s) = (Vec3::new(1.0, -2.0, 3.0), Vec3::new(2.0, 0.5, 3.0));
    // A child's matrix with shear, column-major as glTF stores it.
    let m = [1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 4.0, 5.0, 6.0, 1.0f32];
    let doc = embedded(
        &bin,
        json!({
            "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": [
                {"translation": t.to_array(), "rotation": rotation.to_array(), "scale": s.to_array(), "children": [1], "mesh": 0},
                {"matrix": m, "mesh": 0},
            ],
            "meshes": [{"primitives": [primitive]}],
        }),
    );
    let (model, _) = load(&doc);
    let mesh = only_mesh(&model);
    // T · R · S, built by hand from the rotation's axis and angle.
    let parent = Mat4::from_translation(t) * Mat4::from_axis_angle(axis, angle) * Mat4::from_scale(s);
    let child = parent * Mat4::from_cols_array(&m);
    assert_eq!(mesh.positions.len(), 8);
    for (k, world) in [parent, child].into_iter().enumerate() {
        let normal = (Mat3::from_mat4(world).inverse().transpose() * Vec3::Z).normalize();
        for (i, p) in square().into_iter().enumerate() {
            let v = 4 * k + i;
            assert!(close(mesh.positions[v], world.transform_point3(p)), "node {k} vertex {i}: {}", mesh.positions[v]);
            assert!(close(mesh.normals[v], normal), "node {k} normal {i}: {} vs {normal}", mesh.normals[v]);
        }
    }
}

#[test]
fn a_mirroring_node_flips_the_winding() {
    let mut bin = Bin::default();
    let primitive = square_primitive(&mut bin);
    let doc = embedded(
        &bin,
        json!({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"scale": [-1.0, 1.0, 1.0], "mesh": 0}],
               "meshes": [{"primitives": [primitive]}]}),
    );
    let (model, _) = load(&doc);
    let mesh = only_mesh(&model);
    assert_eq!(mesh.positions[1], Vec3::NEG_X);
    for t in 0..2 {
        // Mirrored but unflipped, the triangles would face −Z, away from their normals.
        let n = mesh.normals[mesh.indices[t][0] as usize];
        assert!(close(n, Vec3::Z), "{n}");
        assert!(face(mesh, t).dot(n) > 0.0, "triangle {t} is wound against its normal");
    }
}

#[test]
fn indexed_and_unindexed_triangles_are_the_same_surface() {
    let mut bin = Bin::default();
    let indexed = square_primitive(&mut bin);
    let s = square();
    let corners = [s[0], s[1], s[2], s[0], s[2], s[3]];
    let position = bin.vec3(&corners);
    let unindexed = json!({"attributes": {"POSITION": position}});
    let doc = embedded(&bin, one_mesh(json!([indexed, unindexed]), json!({})));
    let (model, _) = load(&doc);
    let mesh = only_mesh(&model);
    assert_eq!((mesh.positions.len(), mesh.indices.len()), (4 + 6, 4));
    for t in 0..2 {
        let a = mesh.indices[t].map(|i| mesh.positions[i as usize]);
        let b = mesh.indices[t + 2].map(|i| mesh.positions[i as usize]);
        assert_eq!(a, b);
    }
    // Flat generated normals for the unindexed square: +Z everywhere.
    assert!(mesh.normals[4..].iter().all(|n| close(*n, Vec3::Z)));
}

#[test]
fn strips_and_fans_become_triangles_as_gltf_defines() {
    let mut bin = Bin::default();
    // A strip zig-zagging along x, and a fan around the origin; all facing +Z.
    let strip: Vec<Vec3> = (0..5).map(|i| Vec3::new(i as f32, ((i + 1) % 2) as f32, 0.0)).collect();
    let fan: Vec<Vec3> = std::iter::once(Vec3::ZERO)
        .chain((0..4).map(|k| Vec3::new((k as f32 * 0.5).cos(), (k as f32 * 0.5).sin(), 0.0)))
        .collect();
    let (sp, fp) = (bin.vec3(&strip), bin.vec3(&fan));
    let doc = embedded(
        &bin,
        one_mesh(
            json!([{"attributes": {"POSITION": sp}, "mode": 5}, {"attributes": {"POSITION": fp}, "mode": 6}]),
            json!({}),
        ),
    );
    let (model, _) = load(&doc);
    let mesh = only_mesh(&model);
    // Strip: p_i = (v_i, v_{i+1+i%2}, v_{i+2−i%2}); fan: p_i = (v_{i+1}, v_{i+2}, v_0).
    let expected: Vec<[Vec3; 3]> = (0..3)
        .map(|i| [strip[i], strip[i + 1 + i % 2], strip[i + 2 - i % 2]])
        .chain((0..3).map(|i| [fan[i + 1], fan[i + 2], fan[0]]))
        .collect();
    let got: Vec<[Vec3; 3]> = mesh.indices.iter().map(|t| t.map(|i| mesh.positions[i as usize])).collect();
    assert_eq!(got, expected);
    for t in 0..mesh.indices.len() {
        assert!(face(mesh, t).z > 0.0, "triangle {t} faces away");
    }
}

#[test]
fn sparse_accessors_replace_their_elements() {
    let mut bin = Bin::default();
    let indices = bin.indices(&[0, 1, 2, 0, 2, 3]);
    // The base positions, with vertices 1 and 2 replaced.
    let base = bin.vec3(&[Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::Y]);
    let replaced = bin.view(&[1u8, 2]);
    let values = bin.view(&floats([1.0, 0.0, 0.0, 1.0, 1.0, 0.0].into_iter()));
    bin.accessors[base]["sparse"] = json!({"count": 2, "indices": {"bufferView": replaced, "componentType": U8},
                                          "values": {"bufferView": values}});
    bin.accessors[base]["max"] = json!([1.0, 1.0, 0.0]);
    // Texture coordinates from zeros (no bufferView), with vertex 3 replaced.
    let uv_index = bin.view(&[3u8]);
    let uv_value = bin.view(&floats([0.25, 0.75].into_iter()));
    bin.accessors.push(json!({"componentType": F32, "type": "VEC2", "count": 4,
        "sparse": {"count": 1, "indices": {"bufferView": uv_index, "componentType": U8}, "values": {"bufferView": uv_value}}}));
    let uv = bin.accessors.len() - 1;
    let doc = embedded(
        &bin,
        one_mesh(json!([{"attributes": {"POSITION": base, "TEXCOORD_0": uv}, "indices": indices}]), json!({})),
    );
    let (model, _) = load(&doc);
    let mesh = only_mesh(&model);
    assert_eq!(mesh.positions, square());
    assert_eq!(mesh.uvs, vec![Vec2::ZERO, Vec2::ZERO, Vec2::ZERO, Vec2::new(0.25, 0.75)]);

    // Sparse indices that do not increase are refused, naming the accessor.
    let mut bad = bin;
    bad.bytes[bad.views[replaced]["byteOffset"].as_u64().unwrap() as usize] = 2;
    let e = load_error(&embedded(
        &bad,
        one_mesh(json!([{"attributes": {"POSITION": base}, "indices": indices}]), json!({})),
    ));
    assert!(e.contains("meshes[0].primitives[0].attributes.POSITION") && e.contains("increase strictly"), "{e}");
}

#[test]
fn normalized_texture_coordinates_and_colours_are_read_as_fractions() {
    let mut bin = Bin::default();
    let indices = bin.indices(&[0, 1, 2, 0, 2, 3]);
    let position = bin.vec3(&square());
    let uv8 = bin.accessor(&[0, 255, 51, 0, 255, 255, 0, 102], U8, "VEC2", 4, json!({"normalized": true}));
    let uv16 = bin.u16s(&[0, 65535, 13107, 0, 65535, 65535, 0, 26214], "VEC2", 2, json!({"normalized": true}));
    let rgb = bin.floats_of(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 0.0, 0.5], "VEC3", 3);
    let rgba8 = bin.accessor(
        &[255, 0, 51, 102, 0, 255, 0, 255, 0, 0, 255, 0, 255, 255, 255, 255],
        U8,
        "VEC4",
        4,
        json!({"normalized": true}),
    );
    let uv_expected = [Vec2::new(0.0, 1.0), Vec2::new(0.2, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 0.4)];
    for (uv, color, colors) in [
        (
            uv8,
            rgb,
            vec![
                Vec4::new(0.1, 0.2, 0.3, 1.0),
                Vec4::new(0.4, 0.5, 0.6, 1.0),
                Vec4::new(0.7, 0.8, 0.9, 1.0),
                Vec4::new(1.0, 0.0, 0.5, 1.0),
            ],
        ),
        (
            uv16,
            rgba8,
            vec![
                Vec4::new(1.0, 0.0, 0.2, 0.4),
                Vec4::new(0.0, 1.0, 0.0, 1.0),
                Vec4::new(0.0, 0.0, 1.0, 0.0),
                Vec4::ONE,
            ],
        ),
    ] {
        let doc = embedded(
            &bin,
            one_mesh(
                json!([{"attributes": {"POSITION": position, "TEXCOORD_0": uv, "COLOR_0": color}, "indices": indices}]),
                json!({}),
            ),
        );
        let (model, _) = load(&doc);
        let mesh = only_mesh(&model);
        for (got, want) in mesh.uvs.iter().zip(uv_expected) {
            assert!((*got - want).length() < 1e-6, "{got} vs {want}");
        }
        for (got, want) in mesh.colors.iter().zip(&colors) {
            assert!((*got - *want).length() < 1e-6, "{got} vs {want}");
        }
    }
    // Integer coordinates must be normalized (KHR_mesh_quantization is not read).
    bin.accessors[uv8]["normalized"] = json!(false);
    let e = load_error(&embedded(
        &bin,
        one_mesh(json!([{"attributes": {"POSITION": position, "TEXCOORD_0": uv8}, "indices": indices}]), json!({})),
    ));
    assert!(e.contains("attributes.TEXCOORD_0") && e.contains("not `normalized`"), "{e}");
}

#[test]
fn missing_normals_are_smooth_area_weighted_and_welded_across_primitives() {
    let mut bin = Bin::default();
    // Two triangles sharing the edge from the origin to (0, 1, 0), in separate primitives
    // (so without shared vertices): a big one facing +Z, a small one facing +X.
    let big = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::Y];
    let small = [Vec3::ZERO, Vec3::Y, Vec3::new(0.0, 0.0, 0.5)];
    let (a, b) = (bin.vec3(&big), bin.vec3(&small));
    let doc =
        embedded(&bin, one_mesh(json!([{"attributes": {"POSITION": a}}, {"attributes": {"POSITION": b}}]), json!({})));
    let (model, _) = load(&doc);
    let mesh = only_mesh(&model);
    // Areas 1 and 0.25: at the shared corners the normal ∝ 1·(+Z) + 0.25·(+X).
    let shared = Vec3::new(0.25, 0.0, 1.0).normalize();
    let expected = [shared, Vec3::Z, shared, shared, shared, Vec3::X];
    for (got, want) in mesh.normals.iter().zip(expected) {
        assert!(close(*got, want), "{got} vs {want}");
    }
}

/// A document of the square and these nodes (after node 0, which holds the mesh),
/// with the fields of `rest`; the scene holds every node given.
fn with_nodes(nodes: Vec<Value>, rest: Value) -> Value {
    let mut bin = Bin::default();
    let primitive = square_primitive(&mut bin);
    let all: Vec<Value> = std::iter::once(json!({"mesh": 0})).chain(nodes).collect();
    let roots: Vec<usize> = (0..all.len()).collect();
    let mut doc =
        json!({"scene": 0, "scenes": [{"nodes": roots}], "nodes": all, "meshes": [{"primitives": [primitive]}]});
    merge(&mut doc, rest);
    embedded(&bin, doc)
}

#[test]
fn punctual_lights_are_placed_by_their_nodes() {
    // A quarter turn about −X carries −Z to −Y: straight down.
    let down = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let doc = with_nodes(
        vec![
            json!({"translation": [1.0, 2.0, 3.0], "extensions": {"KHR_lights_punctual": {"light": 0}}}),
            json!({"translation": [0.0, 5.0, 0.0], "rotation": down.to_array(), "extensions": {"KHR_lights_punctual": {"light": 1}}}),
            json!({"rotation": down.to_array(), "extensions": {"KHR_lights_punctual": {"light": 2}}}),
        ],
        json!({
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 8.0, "range": 20.0},
                {"type": "spot", "intensity": 3.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
                {"type": "directional", "color": [0.5, 0.5, 1.0], "intensity": 2.0},
            ]}},
        }),
    );
    let (model, _) = load(&doc);
    let [point, spot, sun] = model.lights[..] else { panic!("{:?}", model.lights) };
    assert_eq!(point.kind, LightKind::Point { position: Vec3::new(1.0, 2.0, 3.0) });
    assert_eq!(
        (point.diffuse, point.specular, point.ambient),
        (Vec3::new(8.0, 4.0, 2.0), Vec3::new(8.0, 4.0, 2.0), Vec3::ZERO)
    );
    assert_eq!(point.range, Some(20.0));
    let LightKind::Spot { position, direction, cutoff_deg, exponent, inner_cutoff_deg } = spot.kind else { panic!() };
    assert!(close(position, Vec3::new(0.0, 5.0, 0.0)) && close(direction, Vec3::NEG_Y), "{position} {direction}");
    assert!((cutoff_deg - 0.5f32 * 180.0 / std::f32::consts::PI).abs() < 1e-4);
    assert!((inner_cutoff_deg.unwrap() - 0.2f32 * 180.0 / std::f32::consts::PI).abs() < 1e-4);
    assert_eq!((exponent, spot.diffuse, spot.range), (0.0, Vec3::splat(3.0), None));
    let LightKind::Directional { direction } = sun.kind else { panic!() };
    assert!(close(direction, Vec3::NEG_Y), "{direction}");
    assert_eq!(sun.diffuse, Vec3::new(1.0, 1.0, 2.0));
}

#[test]
fn perspective_cameras_look_along_their_nodes_minus_z() {
    // Turned a quarter about +Y: −Z becomes −X, +Y stays.
    let turn = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let doc = with_nodes(
        vec![
            json!({"name": "side", "translation": [10.0, 1.0, 0.5], "rotation": turn.to_array(), "camera": 0}),
            json!({"translation": [0.0, 0.0, 5.0], "camera": 1}),
            json!({"camera": 2}),
            json!({"camera": 0}),
            json!({"camera": 0}),
            json!({"camera": 3}),
        ],
        json!({"cameras": [
            {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 50.0}},
            {"type": "perspective", "name": "wide", "perspective": {"yfov": 1.2, "znear": 0.5}},
            {"type": "orthographic", "name": "plan", "orthographic": {"xmag": 2.0, "ymag": 1.5, "znear": 0.1, "zfar": 10.0}},
            {"type": "orthographic", "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.0, "zfar": 8.0}},
        ]}),
    );
    let (model, _) = load(&doc);
    let names: Vec<&str> = model.cameras.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["side", "wide", "plan", "camera0", "camera0-2", "camera3"]);
    // Orthographic: the window 2 · ymag tall; znear 0 moved to zfar · 2^-20.
    let plan = model.cameras[2].camera;
    assert_eq!((plan.projection, plan.near, plan.far), (Projection::Orthographic { height: 3.0 }, 0.1, 10.0));
    let zero_near = model.cameras[5].camera;
    assert_eq!((zero_near.projection, zero_near.near), (Projection::Orthographic { height: 2.0 }, 8.0 / 1048576.0));
    let side = model.cameras[0].camera;
    assert!(close(side.eye, Vec3::new(10.0, 1.0, 0.5)), "{}", side.eye);
    assert!(close((side.target - side.eye).normalize(), Vec3::NEG_X) && close(side.up, Vec3::Y));
    assert!((side.fov_y_deg - 0.8f32.to_degrees()).abs() < 1e-4);
    assert_eq!((side.near, side.far), (0.1, 50.0));
    // Infinite: the farthest corner of the square's box from (0, 0, 5), times 1.05.
    let wide = model.cameras[1].camera;
    let farthest = Vec3::new(1.0, 1.0, -5.0).length();
    assert!((wide.far - farthest * 1.05).abs() < 1e-5, "{}", wide.far);
    assert_eq!((wide.near, wide.projection), (0.5, Projection::Perspective));
    // A bad orthographic window or depth range names the camera and the field.
    for (orthographic, what) in [
        (json!({"xmag": 1.0, "ymag": 0.0, "znear": 0.1, "zfar": 1.0}), "ymag 0"),
        (json!({"xmag": 1.0, "ymag": 1.0, "znear": 2.0, "zfar": 1.0}), "znear 2 and zfar 1"),
    ] {
        let doc = with_nodes(
            vec![json!({"camera": 0})],
            json!({"cameras": [{"type": "orthographic", "orthographic": orthographic}]}),
        );
        let e = load_error(&doc);
        assert!(e.contains("cameras[0]") && e.contains(what), "{e}");
    }
    // A type whose object is missing is an error (the crate would unwrap it).
    let orthographic = json!({"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 1.0});
    let doc = with_nodes(
        vec![json!({"camera": 0})],
        json!({"cameras": [{"type": "perspective", "orthographic": orthographic}]}),
    );
    assert!(load_error(&doc).contains("no `perspective` object"));
}

#[test]
fn a_depth_range_beyond_f32_raises_near_with_a_warning() {
    let doc = with_nodes(
        vec![json!({"translation": [0.0, 0.0, 5.0], "camera": 0})],
        json!({"cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 1e-7, "zfar": 1000.0}}]}),
    );
    let (model, scene) = load(&doc);
    let camera = model.cameras[0].camera;
    assert!(camera.near > 1e-7 && camera.far == 1000.0);
    limits::check_depth_range(&camera).unwrap();
    assert!(warnings(&scene).iter().any(|w| w.contains("near raised")), "{:?}", scene.warnings);
}

/// A material document of the square, its primitive using material 0.
fn with_material(material: Value, rest: Value) -> Value {
    let mut bin = Bin::default();
    let mut primitive = square_primitive(&mut bin);
    primitive["material"] = json!(0);
    let mut doc = one_mesh(json!([primitive]), json!({"materials": [material]}));
    merge(&mut doc, rest);
    embedded(&bin, doc)
}

fn material_of(doc: &Value) -> (Material, Scene) {
    let (model, scene) = load(doc);
    let id = only_mesh(&model).tri_material[0];
    (scene.materials[id as usize], scene)
}

#[test]
fn metallic_roughness_becomes_phong_by_the_documented_formula() {
    let base = Vec3::new(0.5, 0.25, 1.0);
    for (metallic, roughness) in [(0.3f32, 0.5f32), (1.0, 0.0), (0.0, 1.0)] {
        let doc = with_material(
            json!({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 0.5], "metallicFactor": metallic, "roughnessFactor": roughness}}),
            json!({}),
        );
        let (m, _) = material_of(&doc);
        assert_eq!((m.diffuse, m.ambient), (base, base));
        let specular = Vec3::splat(0.04) * (1.0 - metallic) + base * metallic;
        assert!(close(m.specular, specular), "{} vs {specular}", m.specular);
        // r = clamp(roughness, 0.05, 1), α = r², n = 2/α² − 2, shininess = n / 4.
        let r = roughness.max(0.05);
        let n = 2.0 / (r * r * r * r) - 2.0;
        assert!((m.shininess - n / 4.0).abs() <= 1e-3 * (n / 4.0).max(1.0), "{} vs {}", m.shininess, n / 4.0);
    }
    // Spot values: roughness 0.5 gives 7.5; 1 gives 0; 0 is clamped, to 79 999.5.
    assert_eq!(super::material::shininess(0.5), 7.5);
    assert_eq!(super::material::shininess(1.0), 0.0);
    assert!((super::material::shininess(0.0) - 79999.5).abs() < 1.0);
    // glTF's defaults: white, fully metallic, fully rough.
    let (m, _) = material_of(&with_material(json!({}), json!({})));
    assert_eq!((m.diffuse, m.specular, m.shininess), (Vec3::ONE, Vec3::ONE, 0.0));
}

#[test]
fn mask_materials_cut_out_by_the_base_colour_alpha() {
    // The cutoff, the base colour factor's alpha, and the base colour texture's alpha.
    let (bin, mut doc) = textured(json!({"uri": data_uri("image/png", &red_png())}), None, None);
    doc["materials"][0]["alphaMode"] = json!("MASK");
    doc["materials"][0]["alphaCutoff"] = json!(0.3);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = json!([1.0, 1.0, 1.0, 0.8]);
    let (m, _) = material_of(&embedded(&bin, doc.clone()));
    let cutout = m.cutout.expect("MASK cuts out");
    assert_eq!((cutout.cutoff, cutout.alpha), (0.3, 0.8));
    assert_eq!(cutout.map, m.diffuse_map, "the base colour texture's alpha");
    assert!(cutout.map.is_some());
    // glTF's default cutoff, and no texture: the factor alone.
    let (m, _) = material_of(&with_material(json!({"alphaMode": "MASK"}), json!({})));
    assert_eq!(m.cutout, Some(crate::scene::Cutout { cutoff: 0.5, alpha: 1.0, map: None }));
    // OPAQUE and BLEND do not cut.
    for mode in ["OPAQUE", "BLEND"] {
        assert_eq!(material_of(&with_material(json!({"alphaMode": mode}), json!({}))).0.cutout, None);
    }
    // A cutoff below 0 and an alpha over 1 are errors naming the field.
    let e = load_error(&with_material(json!({"alphaMode": "MASK", "alphaCutoff": -0.5}), json!({})));
    assert!(e.contains("materials[0].alphaCutoff is -0.5"), "{e}");
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = json!([1.0, 1.0, 1.0, 1.5]);
    let e = load_error(&embedded(&bin, doc));
    assert!(e.contains("baseColorFactor[3]"), "{e}");
}

#[test]
fn emission_is_the_factor_times_the_strength() {
    let doc = with_material(
        json!({"emissiveFactor": [1.0, 0.5, 0.25], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}}),
        json!({"extensionsUsed": ["KHR_materials_emissive_strength"]}),
    );
    assert_eq!(material_of(&doc).0.emission, Vec3::new(4.0, 2.0, 1.0));
    let plain = with_material(json!({"emissiveFactor": [1.0, 0.5, 0.25]}), json!({}));
    assert_eq!(material_of(&plain).0.emission, Vec3::new(1.0, 0.5, 0.25));
}

#[test]
fn double_sided_materials_make_a_part_of_their_own() {
    let mut bin = Bin::default();
    let mut a = square_primitive(&mut bin);
    let mut b = square_primitive(&mut bin);
    let c = square_primitive(&mut bin);
    a["material"] = json!(0);
    b["material"] = json!(1);
    let doc = embedded(&bin, one_mesh(json!([a, b, c]), json!({"materials": [{"doubleSided": true}, {}]})));
    let (model, scene) = load(&doc);
    assert_eq!(model.parts.len(), 2);
    let culled = model.parts.iter().find(|p| p.cull_back_faces).unwrap();
    let two_sided = model.parts.iter().find(|p| !p.cull_back_faces).unwrap();
    assert_eq!((culled.mesh.indices.len(), two_sided.mesh.indices.len()), (4, 2));
    // The primitive without material takes the default one.
    let default = culled.mesh.tri_material[2];
    assert_eq!(scene.materials[default as usize], DEFAULT_MATERIAL);
    // All double-sided: one part.
    let mut bin = Bin::default();
    let mut a = square_primitive(&mut bin);
    a["material"] = json!(0);
    let (model, _) = load(&embedded(&bin, one_mesh(json!([a]), json!({"materials": [{"doubleSided": true}]}))));
    assert_eq!(model.parts.len(), 1);
    assert!(!model.parts[0].cull_back_faces);
}

/// The square with a base colour texture of the given sampler and transform; the image
/// `images[0]` given by `image`.
fn textured(image: Value, sampler: Option<Value>, transform: Option<Value>) -> (Bin, Value) {
    let mut bin = Bin::default();
    let mut primitive = square_primitive(&mut bin);
    let uv = bin.floats_of(&[0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0], "VEC2", 2);
    primitive["attributes"]["TEXCOORD_0"] = json!(uv);
    primitive["material"] = json!(0);
    let mut info = json!({"index": 0});
    if let Some(t) = transform {
        info["extensions"] = json!({"KHR_texture_transform": t});
    }
    let mut texture = json!({"source": 0});
    let mut rest = json!({"images": [image], "materials": [{"pbrMetallicRoughness": {"baseColorTexture": info, "baseColorFactor": [0.5, 0.5, 0.5, 1.0]}}]});
    if let Some(s) = sampler {
        texture["sampler"] = json!(0);
        rest["samplers"] = json!([s]);
    }
    rest["textures"] = json!([texture]);
    let doc = one_mesh(json!([primitive]), rest);
    (bin, doc)
}

fn red_png() -> Vec<u8> {
    png(2, 2, |x, y| [255, (x * 100) as u8, (y * 100) as u8, 255])
}

#[test]
fn samplers_map_wraps_and_filters() {
    let (nearest, linear) = (9728, 9729);
    let cases = [
        (json!({}), Sampler::default()),
        (
            json!({"wrapS": 33071, "wrapT": 33648, "magFilter": nearest, "minFilter": nearest}),
            Sampler {
                wrap_u: Wrap::ClampToEdge,
                wrap_v: Wrap::MirroredRepeat,
                mag: Filter::Nearest,
                min: Filter::Nearest,
                mip: None,
            },
        ),
        (json!({"minFilter": linear}), Sampler { mip: None, ..Sampler::default() }),
        (
            json!({"minFilter": 9984}),
            Sampler { min: Filter::Nearest, mip: Some(Filter::Nearest), ..Sampler::default() },
        ),
        (json!({"minFilter": 9985}), Sampler { min: Filter::Linear, mip: Some(Filter::Nearest), ..Sampler::default() }),
        (json!({"minFilter": 9986}), Sampler { min: Filter::Nearest, mip: Some(Filter::Linear), ..Sampler::default() }),
        (json!({"minFilter": 9987, "wrapS": 10497, "magFilter": linear}), Sampler::default()),
    ];
    for (sampler, expected) in cases {
        let (bin, doc) = textured(json!({"uri": data_uri("image/png", &red_png())}), Some(sampler.clone()), None);
        let (m, scene) = material_of(&embedded(&bin, doc));
        let map = m.diffuse_map.expect("a diffuse map");
        assert_eq!(scene.textures[map.texture as usize].sampler, expected, "{sampler}");
    }
    // No sampler at all: repeat, trilinear.
    let (bin, doc) = textured(json!({"uri": data_uri("image/png", &red_png())}), None, None);
    let (m, scene) = material_of(&embedded(&bin, doc));
    let texture = &scene.textures[m.diffuse_map.unwrap().texture as usize];
    assert_eq!(texture.sampler, Sampler::default());
    assert_eq!((texture.width, texture.height, texture.texels[1]), (2, 2, [255, 100, 0, 255]));
}

#[test]
fn texture_transforms_follow_the_extension_s_glsl() {
    let (offset, rotation, scale) = ([0.25f32, -0.5f32], 0.6f32, [2.0f32, 3.0f32]);
    let (bin, doc) = textured(
        json!({"uri": data_uri("image/png", &red_png())}),
        None,
        Some(json!({"offset": offset, "rotation": rotation, "scale": scale})),
    );
    let (m, _) = material_of(&embedded(&bin, doc));
    let map = m.diffuse_map.unwrap();
    // The extension's GLSL: mat3 constructors take columns.
    let (c, s) = (rotation.cos(), rotation.sin());
    let translation = Mat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, offset[0], offset[1], 1.0]);
    let rot = Mat3::from_cols_array(&[c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0]);
    let scaling = Mat3::from_cols_array(&[scale[0], 0.0, 0.0, 0.0, scale[1], 0.0, 0.0, 0.0, 1.0]);
    let matrix = translation * rot * scaling;
    for uv in [Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::new(0.3, 0.7)] {
        let want = (matrix * uv.extend(1.0)).truncate();
        assert!((map.apply(uv) - want).length() < 1e-6, "{uv}: {} vs {want}", map.apply(uv));
    }
    // Another coordinate set is warned about, and the first used.
    let (bin, doc) = textured(json!({"uri": data_uri("image/png", &red_png())}), None, Some(json!({"texCoord": 1})));
    let (m, scene) = material_of(&embedded(&bin, doc));
    assert!(m.diffuse_map.is_some());
    assert!(warnings(&scene).iter().any(|w| w.contains("other than TEXCOORD_0")), "{:?}", scene.warnings);
}

#[test]
fn one_texture_per_image_and_sampler_pair() {
    let (bin, mut doc) = textured(json!({"uri": data_uri("image/png", &red_png())}), None, None);
    doc["samplers"] = json!([{"magFilter": 9728}]);
    doc["textures"] = json!([{"source": 0}, {"source": 0}, {"source": 0, "sampler": 0}]);
    let material =
        |t: usize| json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}, "emissiveTexture": {"index": t}});
    doc["materials"] = json!([material(0), material(1), material(2)]);
    let mut primitives = vec![];
    for k in 0..3 {
        let mut p = doc["meshes"][0]["primitives"][0].clone();
        p["material"] = json!(k);
        primitives.push(p);
    }
    doc["meshes"][0]["primitives"] = json!(primitives);
    let (_, scene) = load(&embedded(&bin, doc));
    assert_eq!(scene.textures.len(), 2);
    let maps: Vec<u32> = scene
        .materials
        .iter()
        .flat_map(|m| [m.diffuse_map.unwrap().texture, m.emission_map.unwrap().texture])
        .collect();
    assert_eq!(maps, [0, 0, 0, 0, 1, 1]);
}

/// The textured square as `.gltf` with `model.bin` and `wood.png` beside it, and as a
/// `.glb` with both inside; the same model either way.
#[test]
fn glb_and_gltf_with_external_files_give_the_same_model() {
    let dir = tempfile::tempdir().unwrap();
    let image = red_png();
    let (bin, doc) = textured(json!({"uri": "wood.png"}), Some(json!({"magFilter": 9728})), None);
    write(dir.path(), "wood.png", &image);
    write(dir.path(), "model.bin", &bin.bytes);
    let gltf = write(
        dir.path(),
        "model.gltf",
        &serde_json::to_vec(&document(&bin, Some("model.bin".into()), doc.clone())).unwrap(),
    );

    let mut inside = Bin { bytes: bin.bytes.clone(), views: bin.views.clone(), accessors: bin.accessors.clone() };
    let view = inside.view(&image);
    let mut glb_doc = document(&inside, None, doc);
    glb_doc["images"] = json!([{"bufferView": view, "mimeType": "image/png"}]);
    let glb_path = write(dir.path(), "packed.glb", &glb(&glb_doc, &inside.bytes));

    let (a, scene_a) = load_path(&gltf).unwrap();
    let (b, scene_b) = load_path(&glb_path).unwrap();
    assert_eq!(a.parts[0].mesh, b.parts[0].mesh);
    assert_eq!(scene_a.materials, scene_b.materials);
    let texels =
        |s: &Scene| s.textures.iter().map(|t| (t.width, t.height, t.texels.clone(), t.sampler)).collect::<Vec<_>>();
    assert_eq!(texels(&scene_a), texels(&scene_b));
    assert_eq!(scene_a.textures.len(), 1);
    let roles: Vec<(&Path, &str)> = scene_a.sources.iter().map(|s| (s.path.as_path(), s.role.as_str())).collect();
    assert_eq!(
        roles,
        [
            (gltf.as_path(), "a mesh of the scene"),
            (dir.path().join("model.bin").as_path(), "a buffer of `model.gltf`"),
            (dir.path().join("wood.png").as_path(), "a texture of `model.gltf`"),
        ]
    );
    assert_eq!(scene_b.sources.len(), 1);
}

#[test]
fn a_missing_image_is_a_warning_and_its_map_is_left_out() {
    let (bin, doc) = textured(json!({"uri": "wood%20grain.png"}), None, None);
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "model.gltf", &serde_json::to_vec(&embedded(&bin, doc)).unwrap());
    let (model, scene) = load_path(&path).unwrap();
    let m = scene.materials[only_mesh(&model).tri_material[0] as usize];
    assert_eq!((m.diffuse_map, m.diffuse), (None, Vec3::splat(0.5)));
    let w = warnings(&scene);
    let tried = dir.path().join("wood grain.png");
    assert!(
        w.iter().any(|w| w.contains("images[0].uri \"wood%20grain.png\"") && w.contains(&tried.display().to_string())),
        "{w:?}"
    );
}

#[test]
fn a_corrupt_image_is_an_error_naming_it() {
    let (bin, doc) = textured(json!({"uri": data_uri("image/png", b"\x89PNG\r\n\x1a\nnot really")}), None, None);
    let e = load_error(&embedded(&bin, doc));
    assert!(e.contains("images[0]"), "{e}");
}

#[test]
fn unknown_required_extensions_are_errors_naming_them() {
    for name in ["KHR_draco_mesh_compression", "EXT_meshopt_compression"] {
        let mut doc = with_nodes(vec![], json!({}));
        doc["extensionsUsed"] = json!([name]);
        doc["extensionsRequired"] = json!([name]);
        let e = load_error(&doc);
        assert!(e.contains(name) && e.contains("extensionsRequired[0]"), "{e}");
    }
    // Used but not required: ignored.
    let mut doc = with_nodes(vec![], json!({}));
    doc["extensionsUsed"] = json!(["EXT_something_new"]);
    load(&doc);
    // Required and read: fine.
    doc["extensionsRequired"] = json!(["KHR_texture_transform"]);
    load(&doc);
}

#[test]
fn malformed_files_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let e =
        load_path(&write(dir.path(), "bad.gltf", b"{\"asset\": {\"version\": \"2.0\"},\n \"nodes\": [}")).unwrap_err();
    assert_eq!(e.line, Some(2), "{e}");
    assert!(e.to_string().contains("invalid glTF JSON"), "{e}");
    assert!(load_path(&write(dir.path(), "text.glb", b"{}")).unwrap_err().to_string().contains("not a GLB"));

    // A valid GLB, cut at every length, and with a header that claims less than itself.
    let mut bin = Bin::default();
    let primitive = square_primitive(&mut bin);
    let whole = glb(&document(&bin, None, one_mesh(json!([primitive]), json!({}))), &bin.bytes);
    load_path(&write(dir.path(), "whole.glb", &whole)).unwrap();
    for cut in 0..whole.len() {
        let path = write(dir.path(), "cut.glb", &whole[..cut]);
        assert!(load_path(&path).is_err(), "cut at {cut} loaded");
    }
    let mut short = whole.clone();
    short[8..12].copy_from_slice(&4u32.to_le_bytes());
    assert!(load_path(&write(dir.path(), "short.glb", &short)).is_err());
    let e = load_path(&write(dir.path(), "cut.glb", &whole[..whole.len() - 4])).unwrap_err().to_string();
    assert!(e.contains("truncated"), "{e}");

    // A primitive naming an accessor the file does not have (the crate's validation would
    // index past its accessors: found by fuzzing).
    let mut bin = Bin::default();
    let mut primitive = square_primitive(&mut bin);
    primitive["attributes"]["POSITION"] = json!(7);
    let e = try_load(&embedded(&bin, one_mesh(json!([primitive]), json!({})))).unwrap_err().to_string();
    assert!(e.contains("meshes[0].primitives[0].attributes.POSITION is accessor 7"), "{e}");
}

#[test]
fn out_of_range_accessors_and_short_buffers_are_errors_naming_the_place() {
    let mut bin = Bin::default();
    let primitive = square_primitive(&mut bin);
    let position = primitive["attributes"]["POSITION"].as_u64().unwrap() as usize;
    let doc = |bin: &Bin| embedded(bin, one_mesh(json!([primitive.clone()]), json!({})));
    let mut long = Bin { bytes: bin.bytes.clone(), views: bin.views.clone(), accessors: bin.accessors.clone() };
    long.accessors[position]["count"] = json!(5);
    let e = load_error(&doc(&long));
    assert!(e.contains("meshes[0].primitives[0].attributes.POSITION") && e.contains("out of range"), "{e}");
    let mut wrong = Bin { bytes: bin.bytes.clone(), views: bin.views.clone(), accessors: bin.accessors.clone() };
    wrong.accessors[position]["componentType"] = json!(U16);
    let e = load_error(&doc(&wrong));
    assert!(e.contains("attributes.POSITION") && e.contains("allowed: VEC3 of FLOAT"), "{e}");
    let mut zero = Bin { bytes: bin.bytes.clone(), views: bin.views.clone(), accessors: bin.accessors.clone() };
    zero.accessors[position]["count"] = json!(0);
    assert!(load_error(&doc(&zero)).contains("count 0"));
    // The buffer is shorter than its byteLength.
    let mut d = doc(&bin);
    d["buffers"][0]["uri"] = json!(data_uri("application/octet-stream", &bin.bytes[..bin.bytes.len() - 8]));
    let e = load_error(&d);
    assert!(e.contains("buffers[0]") && e.contains("too short"), "{e}");
    // An index past the vertices.
    let mut bad = Bin { bytes: bin.bytes.clone(), views: bin.views.clone(), accessors: bin.accessors.clone() };
    let indices = bad.indices(&[0, 1, 7]);
    let e = load_error(&embedded(
        &bad,
        one_mesh(json!([{"attributes": {"POSITION": position}, "indices": indices}]), json!({})),
    ));
    assert!(e.contains("meshes[0].primitives[0].indices") && e.contains("vertex 7"), "{e}");
    // A missing external buffer and an undecodable file name.
    let mut d = doc(&bin);
    d["buffers"][0]["uri"] = json!("absent.bin");
    assert!(load_error(&d).contains("buffers[0].uri \"absent.bin\""));
    d["buffers"][0]["uri"] = json!("%FF.bin");
    assert!(load_error(&d).contains("percent-encoded"));
}

#[test]
fn points_lines_and_blending_are_warned_once_per_file() {
    let mut bin = Bin::default();
    let mut triangles = square_primitive(&mut bin);
    triangles["material"] = json!(0);
    let mut points = triangles.clone();
    points["mode"] = json!(0);
    let mut lines = triangles.clone();
    lines["mode"] = json!(1);
    let materials = json!([{"alphaMode": "BLEND", "pbrMetallicRoughness": {"metallicRoughnessTexture": {"index": 0}}}, {"alphaMode": "MASK"}]);
    let mut masked = triangles.clone();
    masked["material"] = json!(1);
    let rest = json!({"materials": materials, "textures": [{"source": 0}], "images": [{"uri": data_uri("image/png", &red_png())}]});
    let (_, scene) = load(&embedded(&bin, one_mesh(json!([triangles, points.clone(), lines, points, masked]), rest)));
    let w = warnings(&scene);
    let once = |what: &str| w.iter().filter(|m| m.contains(what)).count();
    assert_eq!(once("points and lines"), 1, "{w:?}");
    assert!(w.iter().any(|m| m.contains("points and lines") && m.contains("3 in all")), "{w:?}");
    assert_eq!(once("a visibility buffer keeps one surface per sample"), 1);
    assert_eq!(once("alphaMode"), 1, "MASK is no warning: {w:?}");
    assert_eq!(once("metallicRoughnessTexture is not read"), 1);
}

#[test]
fn geometry_that_is_not_finite_or_absent_is_an_error() {
    let doc = with_nodes(vec![], json!({}));
    let mut huge = doc.clone();
    huge["nodes"][0]["scale"] = json!([1e38, 1e38, 1e38]);
    huge["nodes"][0]["translation"] = json!([3e38, 0.0, 0.0]);
    let e = load_error(&huge);
    assert!(e.contains("not finite"), "{e}");
    let mut empty = doc;
    empty["scenes"] = json!([{"nodes": []}]);
    assert!(load_error(&empty).contains("has no triangles"));
    let cycle = with_nodes(vec![json!({"children": [0]})], json!({}));
    assert!(load_error(&cycle).contains("nodes[0] is reached twice"));
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models").join(name)
}

/// Files exported by trimesh (scripts/make-gltf-fixtures).
#[test]
fn files_from_another_exporter_load() {
    let (model, scene) = load_path(&fixture("textured-box.glb")).unwrap();
    let mesh = only_mesh(&model);
    assert!(model.parts[0].cull_back_faces);
    assert_eq!((mesh.positions.len(), mesh.indices.len(), mesh.uvs.len()), (24, 12, 24));
    assert!(mesh.positions.iter().all(|p| p.abs().max_element() == 0.5));
    assert!(mesh.uvs.iter().all(|uv| uv.min_element() >= 0.0 && uv.max_element() <= 1.0));
    for t in 0..12 {
        let [a, b, c] = mesh.indices[t].map(|i| mesh.positions[i as usize]);
        assert!(face(mesh, t).dot((a + b + c) / 3.0) > 0.0, "triangle {t} faces inward");
    }
    let texture = &scene.textures[scene.materials[mesh.tri_material[0] as usize].diffuse_map.unwrap().texture as usize];
    assert_eq!((texture.width, texture.height), (4, 4));
    assert_eq!((texture.texels[0], texture.texels[3]), ([0, 0, 200, 255], [240, 0, 200, 255]));

    let (model, _) = load_path(&fixture("colored-sphere.glb")).unwrap();
    let mesh = only_mesh(&model);
    assert_eq!((mesh.positions.len(), mesh.indices.len()), (42, 80));
    for (p, (n, c)) in mesh.positions.iter().zip(mesh.normals.iter().zip(&mesh.colors)) {
        assert!(n.dot(*p) > 0.9, "{n} at {p}");
        let want = ((*p + 1.0) / 2.0 * 255.0).round() / 255.0;
        assert!((c.truncate() - want).abs().max_element() < 1e-6 && c.w == 1.0, "{c} at {p}");
    }
}

#[test]
fn base64_decodes_with_and_without_padding() {
    for bytes in [&b""[..], b"a", b"ab", b"abc", b"abcd", &[0, 255, 128, 7, 9]] {
        let text = base64(bytes);
        assert_eq!(super::container::base64_decode(&text).unwrap(), bytes);
        assert_eq!(super::container::base64_decode(text.trim_end_matches('=')).unwrap(), bytes);
    }
    assert!(super::container::base64_decode("ab$d").is_err());
    assert!(super::container::base64_decode("abcde").is_err());
}
