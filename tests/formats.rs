//! The model formats end to end: the same geometry in every PLY encoding and both STL
//! encodings renders the same image; PLY vertex colours against the sRGB formula; a model
//! file renders with no scene file, framed and lit.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use glam::DVec3;
use tilelight::Backend;

/// Two triangles side by side facing +Z, in the square [-1, 1]²: the left one wound
/// (0, 1, 2), the right one (3, 4, 5).
const CORNERS: [[f32; 3]; 6] =
    [[-1.0, -1.0, 0.0], [-0.1, -1.0, 0.0], [-0.1, 1.0, 0.0], [0.1, -1.0, 0.0], [1.0, 1.0, 0.0], [0.1, 1.0, 0.0]];
/// The sRGB bytes of each triangle's corners.
const COLOURS: [[u8; 3]; 2] = [[200, 120, 30], [20, 90, 250]];

enum Ply {
    Ascii,
    Little,
    Big,
}

/// The two triangles as PLY, with uchar colours, written by hand from the format's spec.
fn ply(encoding: Ply) -> Vec<u8> {
    let format = match encoding {
        Ply::Ascii => "ascii",
        Ply::Little => "binary_little_endian",
        Ply::Big => "binary_big_endian",
    };
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment written by tilelight's tests\nelement vertex 6\nproperty float x\n\
         property float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face 2\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    for (i, p) in CORNERS.iter().enumerate() {
        let c = COLOURS[i / 3];
        match encoding {
            Ply::Ascii => out.extend(format!("{} {} {} {} {} {}\n", p[0], p[1], p[2], c[0], c[1], c[2]).bytes()),
            Ply::Little => {
                p.iter().for_each(|v| out.extend(v.to_le_bytes()));
                out.extend(c);
            }
            Ply::Big => {
                p.iter().for_each(|v| out.extend(v.to_be_bytes()));
                out.extend(c);
            }
        }
    }
    for t in [[0i32, 1, 2], [3, 4, 5]] {
        match encoding {
            Ply::Ascii => out.extend(format!("3 {} {} {}\n", t[0], t[1], t[2]).bytes()),
            Ply::Little => {
                out.push(3);
                t.iter().for_each(|v| out.extend(v.to_le_bytes()));
            }
            Ply::Big => {
                out.push(3);
                t.iter().for_each(|v| out.extend(v.to_be_bytes()));
            }
        }
    }
    out
}

/// The two triangles as STL, ASCII or binary, written by hand from the format's layout.
fn stl(binary: bool) -> Vec<u8> {
    if !binary {
        let mut s = String::from("solid two\n");
        for t in CORNERS.chunks(3) {
            s.push_str("facet normal 0 0 1\nouter loop\n");
            for p in t {
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
        s.push_str("endsolid two\n");
        return s.into_bytes();
    }
    let mut out = vec![0u8; 80];
    out[..5].copy_from_slice(b"solid"); // the header trap: binary all the same
    out.extend(2u32.to_le_bytes());
    for t in CORNERS.chunks(3) {
        [0.0f32, 0.0, 1.0].iter().for_each(|v| out.extend(v.to_le_bytes()));
        t.iter().flatten().for_each(|v| out.extend(v.to_le_bytes()));
        out.extend([0, 0]);
    }
    out
}

/// A scene of one mesh file, lit by ambient light 1 only, with k_a = 1 (and k_d = 0): a
/// pixel shows its vertex colour (or white).
fn scene_of(mesh: &Path) -> String {
    format!(
        "[output]\nwidth = 96\nheight = 64\n[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45.0\n\
         [[light]]\ntype = \"ambient\"\nambient = [1.0, 1.0, 1.0]\n\
         [[object]]\nmesh = \"{}\"\n[object.material]\nambient = [1.0, 1.0, 1.0]\ndiffuse = [0.0, 0.0, 0.0]\n",
        mesh.display()
    )
}

fn render_file(dir: &Path, name: &str, bytes: &[u8], backend: Backend) -> tilelight::Frame {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let scene_path = dir.join(format!("{name}.toml"));
    std::fs::write(&scene_path, scene_of(&path)).unwrap();
    let scene = tilelight::scene::load(&scene_path).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(scene.warnings.is_empty(), "{name}: {:?}", scene.warnings);
    render_with(backend, &scene)
}

fn ply_encodings_render_alike_and_colours_follow_the_formula(backend: Backend) {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<_> = [("ascii.ply", Ply::Ascii), ("little.ply", Ply::Little), ("big.ply", Ply::Big)]
        .into_iter()
        .map(|(name, encoding)| render_file(dir.path(), name, &ply(encoding), backend))
        .collect();
    for f in &frames[1..] {
        assert_eq!(f.rgb, frames[0].rgb, "every PLY encoding makes the same image");
    }
    // Each triangle's colour: its bytes decoded from sRGB, times k_a = 1 and ambient 1.
    let cam = TestCamera::new([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, 96, 64);
    let mut seen = [0; 2];
    for y in 0..64 {
        for x in 0..96 {
            let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
            let inside_left =
                p.x > -0.97 && p.x < -0.13 && p.y.abs() < 0.97 && p.y < -1.0 + 2.0 * (p.x + 1.0) / 0.9 - 0.05;
            let inside_right =
                p.x > 0.13 && p.x < 0.97 && p.y.abs() < 0.97 && p.y > -1.0 + 2.0 * (p.x - 0.1) / 0.9 + 0.05;
            for (k, inside) in [inside_left, inside_right].into_iter().enumerate() {
                if inside {
                    let c = COLOURS[k].map(srgb_decode);
                    assert_close(frames[0].pixel(x, y), DVec3::from_array(c), &format!("pixel ({x}, {y})"));
                    seen[k] += 1;
                }
            }
        }
    }
    assert!(seen.iter().all(|&n| n > 100), "pixels checked per triangle: {seen:?}");
}

fn stl_encodings_render_alike_and_as_the_ply(backend: Backend) {
    let dir = tempfile::tempdir().unwrap();
    let ascii = render_file(dir.path(), "two.stl", &stl(false), backend);
    let binary = render_file(dir.path(), "two-binary.stl", &stl(true), backend);
    assert_eq!(ascii.rgb, binary.rgb, "both STL encodings make the same image");
    // The same geometry as the PLY's, with no colours: white where the PLY is coloured.
    let ply = render_file(dir.path(), "same.ply", &ply(Ply::Little), backend);
    let covered = |f: &tilelight::Frame| (0..f.width * f.height).map(|i| f.rgb[3 * i as usize] > 0).collect::<Vec<_>>();
    assert_eq!(covered(&ascii), covered(&ply), "the STL covers the PLY's pixels");
    assert!(ascii.rgb.chunks(3).all(|c| c == [0, 0, 0] || c == [255, 255, 255]));
}

on_every_backend!(ply_encodings_render_alike_and_colours_follow_the_formula, stl_encodings_render_alike_and_as_the_ply);

/// The share of the image's width and height that the pixels unlike the background span.
fn spans(png: &Path) -> (f64, f64, f64) {
    let image = image::open(png).unwrap().into_rgb8();
    let (w, h) = image.dimensions();
    let (mut lo, mut hi) = ((w, h), (0, 0));
    let mut sum = 0.0;
    let mut count = 0;
    for (x, y, p) in image.enumerate_pixels() {
        if p.0 != [0, 0, 0] {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
            sum += p.0.iter().map(|&c| c as f64).sum::<f64>() / 3.0;
            count += 1;
        }
    }
    assert!(count > 0, "{}: nothing drawn", png.display());
    ((hi.0 - lo.0 + 1) as f64 / w as f64, (hi.1 - lo.1 + 1) as f64 / h as f64, sum / count as f64)
}

/// `tilelight render MODEL -o OUT.png` with no scene file: the model framed (covering 60 to
/// 95 % of the image's width or height) and lit, for each format, from several sides.
#[test]
fn a_model_file_renders_in_one_line_framed_and_lit() {
    let dir = tempfile::tempdir().unwrap();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models");
    let obj = dir.path().join("two.obj");
    std::fs::write(&obj, "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 0 1.5\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n")
        .unwrap();
    let models = [
        (fixtures.join("textured-box.glb"), "front"),
        (fixtures.join("colored-sphere.glb"), "iso"),
        (fixtures.join("icosphere.ply"), "top"),
        (fixtures.join("icosphere.stl"), "left"),
        (obj, "front"),
    ];
    for (i, (model, view)) in models.iter().enumerate() {
        let out = dir.path().join(format!("{i}.png"));
        let status = Command::new(env!("CARGO_BIN_EXE_tilelight"))
            .args(["render", model.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "200", "--height", "150"])
            .args(["--view", view])
            .status()
            .unwrap();
        assert!(status.success(), "{}", model.display());
        let (w, h, mean) = spans(&out);
        let fill = w.max(h);
        assert!((0.6..=0.95).contains(&fill), "{} from {view}: spans {w:.2} × {h:.2} of the image", model.display());
        assert!(mean > 20.0, "{}: lit (mean level {mean:.0})", model.display());
    }
}

/// A model name whose extension tells no format is an error listing the formats, and an
/// unknown `--view` lists the views.
#[test]
fn unknown_formats_and_views_are_errors_that_list_what_is_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.fbx");
    std::fs::write(&model, "not read").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args(["render", model.to_str().unwrap(), "-o", dir.path().join("o.png").to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains(".fbx") && err.contains(".obj, .gltf, .glb, .ply and .stl"), "{err}");
    assert!(err.contains(".toml"), "{err}");
    assert!(!dir.path().join("o.png").exists());
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/icosphere.ply");
    let out = Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args(["render", fixtures.to_str().unwrap(), "-o", dir.path().join("o.png").to_str().unwrap(), "--view", "up"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("front, back, left, right, top, bottom, iso"), "{err}");
}

/// Standard base64 (RFC 4648, with padding), for glTF data URIs.
fn base64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// A glTF node hierarchy (a parent with rotation, scale and translation, a child with a
/// matrix) placing the square [-1, 1]² (facing +Z in its own space): the depth and normal
/// outputs against the plane that the matrices, composed here with glam from the file's
/// numbers, put it in, by ray casting each pixel.
#[test]
fn a_gltf_node_hierarchy_places_its_mesh_exactly() {
    use glam::{DMat4, DQuat, DVec3};
    let dir = tempfile::tempdir().unwrap();
    let corners = [[-1.0f32, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
    let mut buffer: Vec<u8> = corners.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    buffer.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let rotation = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.6);
    let (scale, translation) = (DVec3::new(1.5, 0.8, 1.0), DVec3::new(0.2, -0.1, -0.5));
    let child =
        DMat4::from_cols_array(&[0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.1, 0.3, 0.2, 1.0]);
    let q = rotation.to_array();
    let gltf = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"rotation": [{}, {}, {}, {}], "scale": [{}, {}, {}], "translation": [{}, {}, {}], "children": [1]}},
                  {{"matrix": [{}], "mesh": 0}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]}},
                      {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}],
        "buffers": [{{"byteLength": 60, "uri": "data:application/octet-stream;base64,{}"}}]}}"#,
        q[0],
        q[1],
        q[2],
        q[3],
        scale.x,
        scale.y,
        scale.z,
        translation.x,
        translation.y,
        translation.z,
        child.to_cols_array().map(|v| v.to_string()).join(", "),
        base64(&buffer)
    );
    std::fs::write(dir.path().join("nodes.gltf"), gltf).unwrap();
    let scene_path = dir.path().join("scene.toml");
    std::fs::write(
        &scene_path,
        "[output]\nwidth = 80\nheight = 60\n[camera]\neye = [0.5, 0.4, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 50.0\n\
         [[light]]\ntype = \"ambient\"\nambient = [1.0, 1.0, 1.0]\n[import]\ngltf = \"nodes.gltf\"\n",
    )
    .unwrap();
    let scene = tilelight::scene::load(&scene_path).unwrap();
    let world = DMat4::from_scale_rotation_translation(scale, rotation, translation) * child;
    let normal = (world.inverse().transpose().transform_vector3(DVec3::Z)).normalize();
    let origin = world.transform_point3(DVec3::ZERO);
    let to_square = world.inverse();
    let cam = TestCamera::new([0.5, 0.4, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 50.0, 80, 60);
    for backend in [Backend::Compute, Backend::Cpu, Backend::Pipeline] {
        let out = render_outputs(backend, &scene, tilelight::FrameOutputs { surface: true, ..Default::default() });
        let mut checked = 0;
        for y in 0..60 {
            for x in 0..80 {
                let Some(p) = cam.hit_plane(x, y, normal, normal.dot(origin)) else { continue };
                let local = to_square.transform_point3(p);
                let i = (y * 80 + x) as usize;
                if local.x.abs() > 1.02 || local.y.abs() > 1.02 {
                    assert_eq!(out.triangle_at(x, y), None, "{backend}: ({x}, {y}) lies off the square");
                    continue;
                }
                if local.x.abs() > 0.98 || local.y.abs() > 0.98 {
                    continue; // the edge: coverage decides
                }
                let depth = (p - cam.eye).dot(cam.forward);
                let got = out.eye_depth[i] as f64;
                assert!((got - depth).abs() < 1e-4 * depth, "{backend}: ({x}, {y}) depth {got}, expected {depth}");
                let side = if normal.dot(cam.eye - p) < 0.0 { -normal } else { normal };
                let n = &out.normals[3 * i..3 * i + 3];
                assert!(
                    n.iter().zip(side.to_array()).all(|(&g, w)| (g as f64 - w).abs() <= 1e-4),
                    "{backend}: ({x}, {y}) normal {n:?}, expected {side:?}"
                );
                checked += 1;
            }
        }
        assert!(checked > 500, "{backend}: {checked} pixels checked");
    }
}

/// `[import] gltf = "…"`: the file's meshes, lights and cameras join the scene file's; with
/// no camera in the scene file, the file's first camera is the scene's.
#[test]
fn an_import_brings_the_files_lights_and_cameras() {
    let dir = tempfile::tempdir().unwrap();
    // One triangle, a point light and a camera on nodes, as glTF 2.0 writes them.
    let positions: Vec<u8> = [[-1.0f32, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let b64 = base64(&positions);
    let gltf = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0, 1, 2]}}],
        "nodes": [{{"mesh": 0}}, {{"extensions": {{"KHR_lights_punctual": {{"light": 0}}}}, "translation": [0, 0, 2]}},
                  {{"camera": 0, "translation": [0, 0, 4], "name": "front"}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "material": 0}}]}}],
        "materials": [{{"doubleSided": true, "pbrMetallicRoughness": {{"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0}}}}],
        "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.7, "znear": 0.5, "zfar": 20}}}}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "point", "color": [1, 0.5, 0.25], "intensity": 4}}]}}}},
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]}}],
        "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
        "buffers": [{{"byteLength": 36, "uri": "data:application/octet-stream;base64,{b64}"}}]}}"#
    );
    std::fs::write(dir.path().join("tri.gltf"), gltf).unwrap();
    let scene_path = dir.path().join("scene.toml");
    std::fs::write(
        &scene_path,
        "[output]\nwidth = 64\nheight = 64\n[[light]]\ntype = \"ambient\"\nambient = [0.1, 0.1, 0.1]\n\
         [[object]]\nshape = \"sphere\"\ntranslate = [5.0, 0.0, 0.0]\n[import]\ngltf = \"tri.gltf\"\n",
    )
    .unwrap();
    let scene = tilelight::scene::load(&scene_path).unwrap();
    assert_eq!(scene.objects.len(), 2, "the sphere, then the file's triangle");
    assert_eq!(scene.lights.len(), 2, "the scene file's ambient light, then the file's point light");
    let light = scene.lights[1];
    assert_eq!(light.kind, tilelight::scene::LightKind::Point { position: glam::Vec3::new(0.0, 0.0, 2.0) });
    assert_eq!(light.diffuse, glam::Vec3::new(4.0, 2.0, 1.0));
    assert_eq!(scene.views.len(), 1);
    assert_eq!(scene.views[0].name, "front");
    assert_eq!(scene.camera.eye, glam::Vec3::new(0.0, 0.0, 4.0));
    assert!((scene.camera.fov_y_deg - 0.7f32.to_degrees()).abs() < 1e-4);
    // And it renders: the triangle is lit at the centre, the corners are background.
    let out = render_with(Backend::Compute, &scene);
    assert!(out.triangle_at(32, 36).is_some() && out.pixel(32, 36)[0] > 0);
    assert_eq!(out.triangle_at(0, 0), None);
}
