//! The outputs beside the color image (eye depth, normals, object and material ids, the
//! coverage mask, the linear float color, the albedo) and the sRGB encoding, on every backend that
//! makes them, against the geometry and the formulas computed here.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use glam::DVec3;
use tilelight::Backend;
use tilelight::FrameOutputs;

const W: u32 = 64;
const H: u32 = 48;

/// A plane through the origin, tilted 30° about x (normal (0, sin 30°, cos 30°)), seen from
/// z = 3; a sphere of radius 0.5 in front of it at (0.6, 0, 1); one point light.
fn scene_text(extra: &str) -> String {
    format!(
        r#"
        [output]
        width = {W}
        height = {H}
        background = [0.1, 0.2, 0.3]
        [camera]
        eye = [0.0, 0.0, 3.0]
        target = [0.0, 0.0, 0.0]
        fov_y = 45.0
        [[object]]
        shape = "plane"
        rotate = [60.0, 0.0, 0.0]
        scale = 4.0
        [object.material]
        ambient = [0.2, 0.3, 0.4]
        diffuse = [0.5, 0.5, 0.5]
        [[object]]
        shape = "sphere"
        segments = 96
        translate = [0.6, 0.0, 1.0]
        scale = 0.5
        [object.material]
        ambient = [0.4, 0.3, 0.2]
        diffuse = [0.9, 0.9, 0.9]
        {extra}
        [[light]]
        type = "ambient"
        ambient = [0.5, 0.5, 0.5]
        "#
    )
}

fn camera() -> TestCamera {
    TestCamera::new([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, W, H)
}

const SPHERE: DVec3 = DVec3::new(0.6, 0.0, 1.0);
const RADIUS: f64 = 0.5;

fn plane_normal() -> DVec3 {
    DVec3::new(0.0, 30f64.to_radians().sin(), 30f64.to_radians().cos())
}

/// What pixel (x, y) sees, from the geometry: the sphere (with its normal), the plane, or nothing.
fn seen(x: u32, y: u32) -> Option<(usize, DVec3, DVec3)> {
    let cam = camera();
    if let Some(p) = cam.hit_sphere(x, y, SPHERE, RADIUS) {
        return Some((1, p, (p - SPHERE) / RADIUS));
    }
    cam.hit_plane(x, y, plane_normal(), 0.0)
        .filter(|p| p.x.abs() < 3.9 && p.y.abs() < 3.4)
        .map(|p| (0, p, plane_normal()))
}

/// Pixels whose 3×3 neighbourhood sees the same object (away from the sphere's outline,
/// where the tessellated silhouette and the true sphere differ).
fn inside(x: u32, y: u32) -> Option<(usize, DVec3, DVec3)> {
    let here = seen(x, y)?;
    let same = (-1i32..=1).all(|dy| {
        (-1i32..=1).all(|dx| {
            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
            (0..W as i32).contains(&nx)
                && (0..H as i32).contains(&ny)
                && seen(nx as u32, ny as u32).map(|s| s.0) == Some(here.0)
        })
    });
    same.then_some(here)
}

const SURFACE: FrameOutputs = FrameOutputs { surface: true, planes: tilelight::planes::PlaneSet::EMPTY, srgb: false };

#[test]
fn eye_depth_is_the_distance_along_the_viewing_direction() {
    let scene = parse(&scene_text(""));
    let cam = camera();
    for backend in Backend::ALL {
        let out = render_outputs(backend, &scene, SURFACE);
        assert_eq!(out.eye_depth.len(), (W * H) as usize);
        let mut checked = [0; 2];
        for y in 0..H {
            for x in 0..W {
                let depth = out.eye_depth[out.index(x, y)];
                if out.triangle_at(x, y).is_none() {
                    assert_eq!(depth, 0.0, "{backend} ({x}, {y}): background");
                    continue;
                }
                let Some((object, p, _)) = inside(x, y) else { continue };
                let along = |p: DVec3| (p - cam.eye).dot(cam.forward);
                let want = along(p);
                if object == 0 {
                    // The plane: exact, up to f32.
                    assert!(
                        (depth as f64 - want).abs() <= 1e-5 * want,
                        "{backend} ({x}, {y}): {depth}, expected {want}"
                    );
                } else {
                    // The tessellated sphere (96 × 48 segments) lies between the sphere and
                    // the one through its triangles' circumcircles, within 0.05 rad of every corner.
                    let Some(inner) = cam.hit_sphere(x, y, SPHERE, RADIUS * 0.05f64.cos()) else { continue };
                    let (near, far) = (want - 1e-5, along(inner) + 1e-5);
                    assert!(
                        (near..=far).contains(&(depth as f64)),
                        "{backend} ({x}, {y}): {depth}, not in {near}..{far}"
                    );
                }
                checked[object] += 1;
            }
        }
        assert!(checked[0] > 500 && checked[1] > 100, "{backend}: {checked:?}");
    }
}

/// The normals output is the world-space unit normal in floats, to the precision of its
/// 32-bit octahedral encoding: the flat face's normal within 1e-4 a component, the
/// sphere's interpolated vertex normals within their tessellation's error of the true
/// normal; the normals PNG stores `round(255 · (0.5 · n + 0.5))` of it.
#[test]
fn normals_are_world_space_floats_and_their_png_half_n_plus_half() {
    let scene = parse(&scene_text(""));
    for backend in Backend::ALL {
        let out = render_outputs(backend, &scene, SURFACE);
        assert_eq!(out.normals.len(), 3 * (W * H) as usize);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("normals.png");
        let png = tilelight::output::encode_normals_png(&path, &out).unwrap();
        let png = image::load_from_memory(&png).unwrap().into_rgb8();
        let mut checked = [0; 2];
        for y in 0..H {
            for x in 0..W {
                let i = out.index(x, y);
                let got = DVec3::from_array([0, 1, 2].map(|k| out.normals[3 * i + k] as f64));
                let stored = png.get_pixel(x, y).0;
                if out.triangle_at(x, y).is_none() {
                    assert_eq!(got, DVec3::ZERO, "{backend} ({x}, {y}): background");
                    assert_eq!(stored, [0; 3], "{backend} ({x}, {y}): background in the PNG");
                    continue;
                }
                assert!((got.length() - 1.0).abs() < 1e-5, "{backend} ({x}, {y}): |n| = {}", got.length());
                let half = got.to_array().map(|c| ((0.5 * c + 0.5) * 255.0).round() as u8);
                assert_eq!(stored, half, "{backend} ({x}, {y}): the PNG of {got:?}");
                let Some((object, _, n)) = inside(x, y) else { continue };
                let tolerance = if object == 0 { 1e-4 } else { 0.025 };
                let error = (got - n).abs().max_element();
                assert!(error <= tolerance, "{backend} ({x}, {y}): normal {got:?}, expected {n:?}");
                checked[object] += 1;
            }
        }
        assert!(checked[0] > 500 && checked[1] > 100, "{backend}: {checked:?}");
    }
}

/// The sRGB curve, written here from IEC 61966-2-1.
fn srgb(c: f64) -> f64 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

#[test]
fn srgb_encodes_the_clamped_linear_value() {
    // Ambient light only: the plane is k_a · I_a = (0.1, 0.15, 0.2), the sphere (0.2,
    // 0.15, 0.1), the background (0.1, 0.2, 0.3); in sRGB 89, 108, 124 and so on.
    let scene = parse(&scene_text(""));
    let outputs = FrameOutputs { srgb: true, ..FrameOutputs::default() };
    for backend in Backend::ALL {
        let out = render_outputs(backend, &scene, outputs);
        let linear = render_with(backend, &scene);
        let mut checked = 0;
        for y in 0..H {
            for x in 0..W {
                let expected = match inside(x, y) {
                    Some((0, ..)) => DVec3::new(0.1, 0.15, 0.2),
                    Some(_) => DVec3::new(0.2, 0.15, 0.1),
                    None if linear.triangle_at(x, y).is_none() => DVec3::new(0.1, 0.2, 0.3),
                    None => continue,
                };
                let want = expected.to_array().map(|c| (srgb(c) * 255.0).round() as i32);
                let got = out.pixel(x, y).map(|c| c as i32);
                assert!(
                    got.iter().zip(want).all(|(g, w)| (g - w).abs() <= 1),
                    "{backend} ({x}, {y}): {got:?}, expected {want:?}"
                );
                // And without --srgb the spec's linear values.
                assert_close(linear.pixel(x, y), expected, &format!("{backend} linear ({x}, {y})"));
                checked += 1;
            }
        }
        assert!(checked > 2000, "{backend}: {checked}");
    }
    assert_eq!((srgb(0.1) * 255.0).round(), 89.0);
}

#[test]
fn hdr_is_the_unclamped_linear_color() {
    // A point light bright enough to overexpose the plane: R above 1 where the 8-bit image
    // holds 255.
    let light = "[[light]]\ntype = \"point\"\nposition = [0.0, 0.5, 1.5]\ndiffuse = [6.0, 6.0, 6.0]";
    let scene = parse(&scene_text(light));
    let cam = camera();
    let m = |o: usize| TestMaterial {
        ka: if o == 0 { DVec3::new(0.2, 0.3, 0.4) } else { DVec3::new(0.4, 0.3, 0.2) },
        kd: DVec3::splat(if o == 0 { 0.5 } else { 0.9 }),
        ks: DVec3::ZERO,
        alpha: 0.0,
    };
    let lights = [
        TestLight::Ambient { ia: DVec3::splat(0.5) },
        TestLight::Point { pos: DVec3::new(0.0, 0.5, 1.5), ia: DVec3::ZERO, id: DVec3::splat(6.0), is: DVec3::ZERO },
    ];
    for backend in [Backend::Compute, Backend::Cpu] {
        let out = render_outputs(backend, &scene, FrameOutputs::default().with(tilelight::planes::HDR));
        let hdr = out.plane(tilelight::planes::HDR);
        assert_eq!(hdr.len(), 3 * (W * H) as usize);
        let (mut checked, mut over_one) = (0, 0);
        for y in 0..H {
            for x in 0..W {
                let i = out.index(x, y);
                let got = DVec3::new(hdr[3 * i] as f64, hdr[3 * i + 1] as f64, hdr[3 * i + 2] as f64);
                if out.triangle_at(x, y).is_none() {
                    assert!(
                        (got - DVec3::new(0.1, 0.2, 0.3)).abs().max_element() < 1e-6,
                        "{backend}: background {got}"
                    );
                    continue;
                }
                let Some((0, p, n)) = inside(x, y) else { continue };
                let want = phong(p, n, cam.eye, m(0), &lights);
                assert!(
                    (got - want).abs().max_element() <= 1e-4 * want.max_element().max(1.0),
                    "{backend} ({x}, {y}): {got} vs {want}"
                );
                assert_close(out.pixel(x, y), want, &format!("{backend} 8-bit ({x}, {y})"));
                if want.min_element() > 1.05 {
                    over_one += 1;
                }
                checked += 1;
            }
        }
        assert!(checked > 500 && over_one > 20, "{backend}: {checked} checked, {over_one} over 1");
    }
}

#[test]
fn the_pipeline_backend_refuses_hdr_clearly() {
    let mut r = tilelight::Renderer::new(&tilelight::RendererOptions {
        backend: Backend::Pipeline,
        validation: true,
        device: None,
    })
    .unwrap();
    let e = r.set_outputs(FrameOutputs::default().with(tilelight::planes::HDR)).unwrap_err().to_string();
    assert!(e.contains("`planes::HDR`") && e.contains("compute or cpu"), "{e}");
}

/// The albedo plane is the visible surface's diffuse reflectance, unlit: exactly the
/// material's `k_d` on each object and 0 on the background, on both backends that make it.
#[test]
fn albedo_is_the_visible_materials_diffuse_reflectance() {
    use tilelight::planes::ALBEDO;
    let scene = parse(&scene_text(""));
    let kd = [0.5f32, 0.9f32];
    for backend in [Backend::Compute, Backend::Cpu] {
        let out = render_outputs(backend, &scene, FrameOutputs::default().with(ALBEDO));
        let albedo = out.plane(ALBEDO);
        assert_eq!(albedo.len(), 3 * (W * H) as usize, "{backend}");
        let mut checked = [0; 2];
        for y in 0..H {
            for x in 0..W {
                let i = out.index(x, y);
                let got = &albedo[3 * i..3 * i + 3];
                match (out.triangle_at(x, y), inside(x, y)) {
                    (None, _) => assert_eq!(got, [0.0; 3], "{backend} ({x}, {y}): background"),
                    (Some(_), Some((object, ..))) => {
                        assert_eq!(got, [kd[object]; 3], "{backend} ({x}, {y})");
                        checked[object] += 1;
                    }
                    (Some(_), None) => assert!(got == [kd[0]; 3] || got == [kd[1]; 3], "{backend} ({x}, {y}): {got:?}"),
                }
            }
        }
        assert!(checked.iter().all(|&n| n > 200), "{backend}: {checked:?}");
    }
}

/// `--albedo` writes the plane as an 8-bit PNG stored like the color: `round(255 k_d)`,
/// through the sRGB curve with `--srgb`; the pipeline backend refuses it by its flag, and
/// writes nothing.
#[test]
fn the_albedo_file_holds_k_d_as_the_color_is_stored() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, scene_text("")).unwrap();
    let (color, albedo) = (dir.path().join("c.png"), dir.path().join("a.png"));
    // The materials' k_d as the scene stores them (f32), through the color's rule.
    let store = |k: f32, curve: bool| {
        let c = k as f64;
        ((if curve { srgb(c) } else { c }) * 255.0).round_ties_even() as u8
    };
    for srgb_flag in [false, true] {
        let want = [store(0.5, srgb_flag), store(0.9, srgb_flag)];
        let mut command = tilelight();
        command.arg("render").arg(&scene).args(["--validation", "-o"]).arg(&color).arg("--albedo").arg(&albedo);
        if srgb_flag {
            command.arg("--srgb");
        }
        let run = command.output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let image = decode(&albedo).to_rgb8();
        assert_eq!(image.dimensions(), (W, H));
        let mut checked = 0;
        for (x, y, p) in image.enumerate_pixels() {
            match (seen(x, y), inside(x, y)) {
                (None, _) => assert_eq!(p.0, [0; 3], "({x}, {y})"),
                (Some(_), Some((object, ..))) => {
                    assert_eq!(p.0, [want[object]; 3], "srgb {srgb_flag} ({x}, {y})");
                    checked += 1;
                }
                _ => {}
            }
        }
        assert!(checked > 2000, "{checked}");
    }
    std::fs::remove_file(&color).unwrap();
    std::fs::remove_file(&albedo).unwrap();
    let run = tilelight()
        .arg("render")
        .arg(&scene)
        .args(["--backend", "pipeline", "-o"])
        .arg(&color)
        .arg("--albedo")
        .arg(&albedo)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("does not make the diffuse reflectance (albedo) (`--albedo`)"), "{err}");
    assert!(!color.exists() && !albedo.exists());
}

fn tilelight() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
}

fn decode(path: &Path) -> image::DynamicImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// One `render` writes every output: ids as 16-bit PNGs that match the objects and
/// materials the geometry puts at each pixel, the mask, depth as a one-channel OpenEXR,
/// normals and the color as PNGs, all the same size.
#[test]
fn render_writes_every_output_and_the_ids_match_the_objects() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, scene_text("")).unwrap();
    let file = |name: &str| dir.path().join(name);
    for backend in ["compute", "pipeline", "cpu"] {
        let status = tilelight()
            .arg("render")
            .arg(&scene)
            .args(["--backend", backend, "--validation", "-o"])
            .arg(file("color.png"))
            .arg("--depth")
            .arg(file("depth.exr"))
            .arg("--normals")
            .arg(file("normals.png"))
            .arg("--object-ids")
            .arg(file("objects.png"))
            .arg("--material-ids")
            .arg(file("materials.png"))
            .arg("--mask")
            .arg(file("mask.png"))
            .output()
            .unwrap();
        assert!(status.status.success(), "{backend}: {}", String::from_utf8_lossy(&status.stderr));
        let objects = decode(&file("objects.png")).into_luma16();
        let materials = decode(&file("materials.png")).into_luma16();
        let mask = decode(&file("mask.png")).into_luma8();
        assert_eq!(objects.dimensions(), (W, H));
        assert_eq!(decode(&file("normals.png")).into_rgb8().dimensions(), (W, H));
        assert_eq!(decode(&file("color.png")).into_rgb8().dimensions(), (W, H));
        // The plane's material and the sphere's, numbered by the scene's material list.
        let parsed = parse(&scene_text(""));
        let material_of = |object: usize| 1 + parsed.objects[object].mesh.tri_material[0] as u16;
        assert_ne!(material_of(0), material_of(1));
        let mut checked = 0;
        for y in 0..H {
            for x in 0..W {
                let (o, m, k) = (objects.get_pixel(x, y)[0], materials.get_pixel(x, y)[0], mask.get_pixel(x, y)[0]);
                assert_eq!(k == 255, o != 0, "{backend} ({x}, {y}): mask {k}, object {o}");
                assert!(k == 0 || k == 255);
                match inside(x, y) {
                    Some((object, ..)) => {
                        assert_eq!(o as usize, object + 1, "{backend} ({x}, {y})");
                        assert_eq!(m, material_of(object), "{backend} ({x}, {y})");
                        checked += 1;
                    }
                    None if seen(x, y).is_none() => assert_eq!((o, m, k), (0, 0, 0), "{backend} ({x}, {y})"),
                    None => {}
                }
            }
        }
        assert!(checked > 2000, "{backend}: {checked}");
        let depth = read_exr_z(&file("depth.exr"));
        assert_eq!(depth.len(), (W * H) as usize);
        let centre = depth[(H / 2 * W + W / 4) as usize];
        let cam = camera();
        let p = cam.hit_plane(W / 4, H / 2, plane_normal(), 0.0).unwrap();
        assert!((centre as f64 - (p - cam.eye).dot(cam.forward)).abs() < 1e-4, "{backend}: depth {centre}");
    }
}

/// The one channel, `Z`, of a depth OpenEXR.
fn read_exr_z(path: &Path) -> Vec<f32> {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    assert_eq!(layer.channel_data.list.len(), 1);
    assert_eq!(layer.channel_data.list[0].name, Text::from("Z"));
    match &layer.channel_data.list[0].sample_data {
        FlatSamples::F32(v) => v.clone(),
        other => panic!("not f32: {other:?}"),
    }
}

#[test]
fn two_outputs_naming_one_file_are_refused_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, scene_text("")).unwrap();
    let out = dir.path().join("a.png");
    let run = tilelight().arg("render").arg(&scene).arg("-o").arg(&out).arg("--mask").arg(&out).output().unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("--output and --mask both name"), "{err}");
    assert!(!out.exists());
    // The pipeline backend and --hdr: an error, and nothing written.
    let run = tilelight()
        .arg("render")
        .arg(&scene)
        .args(["--backend", "pipeline", "-o"])
        .arg(&out)
        .arg("--hdr")
        .arg(dir.path().join("h.exr"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("does not make the unclamped linear color"));
    assert!(!out.exists() && !dir.path().join("h.exr").exists());
}

/// Runs `render` in `dir` (relative paths are the test's own) with `args`.
fn render_in(dir: &Path, args: &[&str]) -> std::process::Output {
    tilelight().current_dir(dir).arg("render").args(args).output().unwrap()
}

/// Every file under `dir` whose name ends in `.tmp`.
fn temp_files(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.file_type().unwrap().is_dir() {
            found.extend(temp_files(&entry.path()));
        } else if name.ends_with(".tmp") {
            found.push(name);
        }
    }
    found
}

/// Two paths that differ as text but name one file are refused before anything
/// renders, whatever the spelling: `./`, `sub/..`, absolute, a symbolic link, standard
/// output under two names, and in a batch. An existing file is left as it was.
#[test]
fn outputs_that_are_one_file_are_refused_however_they_are_spelled() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), scene_text("")).unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::write(d.join("a.png"), b"keep me").unwrap();
    std::os::unix::fs::symlink("a.png", d.join("link.png")).unwrap();
    let absolute = d.join("a.png").display().to_string();
    for other in ["./a.png", "sub/../a.png", absolute.as_str(), "link.png"] {
        let run = render_in(d, &["s.toml", "-o", "a.png", "--normals", other]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{other}: {err}");
        assert!(err.contains("--output `a.png` and --normals") && err.contains("are the same file"), "{other}: {err}");
        assert_eq!(std::fs::read(d.join("a.png")).unwrap(), b"keep me", "{other}");
    }
    // A file that does not exist yet, by two spellings.
    let run = render_in(d, &["s.toml", "-o", "new.png", "--mask", "sub/../new.png"]);
    assert_eq!(run.status.code(), Some(1), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(!d.join("new.png").exists());
    // Standard output under two names (the test's stdout is a pipe).
    let run = render_in(d, &["s.toml", "-o", "/dev/stdout", "--mask", "/proc/self/fd/1"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(run.stdout.is_empty());
    let run = render_in(d, &["s.toml", "-o", "-", "--mask", "/dev/stdout"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(run.stdout.is_empty());
    // The null device may take several outputs.
    let run = render_in(d, &["s.toml", "-o", "/dev/null", "--mask", "/dev/null"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // A batch whose two patterns name one file per view.
    std::fs::create_dir(d.join("out")).unwrap();
    let run = render_in(d, &["s.toml", "--turntable", "2", "-o", "out/{name}.png", "--mask", "./out/{name}.png"]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(err.contains("are the same file"), "{err}");
    assert_eq!(std::fs::read_dir(d.join("out")).unwrap().count(), 0);
}

/// A run never overwrites what it reads: the scene file, its OBJ or the OBJ's MTL, named
/// by any output; the message names both roles, and the input is unchanged.
#[test]
fn outputs_that_are_inputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mesh = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    let mtl = "newmtl red\nKd 0.8 0.1 0.1\n";
    std::fs::write(d.join("t.obj"), mesh).unwrap();
    std::fs::write(d.join("m.mtl"), mtl).unwrap();
    let scene = format!("{}\n[[object]]\nmesh = \"t.obj\"\n", scene_text(""));
    std::fs::write(d.join("victim.toml"), &scene).unwrap();
    let cases = [
        (vec!["-o", "victim.toml"], "--output `victim.toml` is the scene file"),
        (vec!["-o", "a.png", "--mask", "./victim.toml"], "--mask `./victim.toml` is the scene file"),
        (vec!["-o", "t.obj"], "--output `t.obj` is a mesh of the scene"),
        (vec!["-o", "a.png", "--depth", "m.mtl"], "--depth `m.mtl` is a material library of `t.obj`"),
    ];
    for (args, want) in cases {
        let run = render_in(d, &[&["victim.toml"], &args[..]].concat());
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want) && err.contains("refusing to overwrite an input"), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read_to_string(d.join("victim.toml")).unwrap(), scene);
    assert_eq!(std::fs::read_to_string(d.join("t.obj")).unwrap(), mesh);
    assert_eq!(std::fs::read_to_string(d.join("m.mtl")).unwrap(), mtl);
    assert!(!d.join("a.png").exists());
}

/// Every destination is checked before rendering: a missing directory, a directory, a
/// file where a directory should be, or a directory that takes no new file, for any
/// output, writes nothing and leaves an existing color file as it was.
#[test]
fn a_destination_that_cannot_be_written_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), scene_text("")).unwrap();
    std::fs::create_dir(d.join("adir")).unwrap();
    std::fs::write(d.join("plain"), b"x").unwrap();
    let cases = [
        (vec!["--depth", "nodir/d.exr"], "the directory `nodir` does not exist"),
        (vec!["--normals", "adir"], "is a directory"),
        (vec!["--mask", "nodir/m.png"], "the directory `nodir` does not exist"),
        (vec!["--hdr", "adir/"], "is a directory"),
        (vec!["--albedo", "plain/a.png"], "`plain` is not a directory"),
        (vec!["--debug-view", "tiles", "adir"], "is a directory"),
        // A directory no one may create files in (sysfs refuses even root): the message
        // says that the temporary file beside the output could not be made, and why.
        (
            vec!["--depth", "/sys/d.exr"],
            "cannot create the temporary file beside it: the directory `/sys` is not writable",
        ),
    ];
    for fresh in [true, false] {
        if !fresh {
            std::fs::write(d.join("a.png"), b"old").unwrap();
        }
        for (args, want) in &cases {
            let run = render_in(d, &[&["s.toml", "-o", "a.png"], &args[..]].concat());
            let err = String::from_utf8_lossy(&run.stderr);
            assert_eq!(run.status.code(), Some(1), "{args:?}: {err}");
            assert!(err.contains(want) && err.contains("nothing was written"), "{args:?}: {err}");
            match fresh {
                true => assert!(!d.join("a.png").exists(), "{args:?}"),
                false => assert_eq!(std::fs::read(d.join("a.png")).unwrap(), b"old", "{args:?}"),
            }
        }
    }
    assert!(temp_files(d).is_empty());
}

/// The library writes a view's files as one: when one cannot be written, none is, and
/// no temporary file stays behind.
#[test]
fn write_files_writes_all_or_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("a.png"), b"old").unwrap();
    let files = vec![(d.join("a.png"), b"new".to_vec()), (d.join("nodir/b.png"), b"new".to_vec())];
    assert!(tilelight::output::write_files(files).is_err());
    assert_eq!(std::fs::read(d.join("a.png")).unwrap(), b"old");
    assert!(temp_files(d).is_empty());
    let files = vec![(d.join("a.png"), b"new".to_vec()), (d.join("b.png"), b"new".to_vec())];
    tilelight::output::write_files(files).unwrap();
    assert_eq!(std::fs::read(d.join("b.png")).unwrap(), b"new");
    assert_eq!(std::fs::read(d.join("a.png")).unwrap(), b"new");
}

/// SIGTERM (and SIGINT) stop a batch between views: exit status 128 + the signal, no
/// temporary file behind, every file written whole; `--skip-existing` then renders only
/// the views that are missing.
#[test]
fn a_signal_stops_a_batch_cleanly_and_skip_existing_resumes_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), scene_text("")).unwrap();
    std::fs::create_dir(d.join("out")).unwrap();
    let args = ["render", "s.toml", "--turntable", "400", "-o", "out/{index:04}.png", "--depth", "out/{index:04}.exr"];
    for (signal, status) in [("TERM", 143), ("INT", 130)] {
        let child = tilelight().current_dir(d).args(args).stderr(std::process::Stdio::piped()).spawn().unwrap();
        let pngs = || {
            std::fs::read_dir(d.join("out"))
                .unwrap()
                .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
                .count()
        };
        let start = std::time::Instant::now();
        let before = pngs();
        while pngs() < before + 5 && start.elapsed() < std::time::Duration::from_secs(120) {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let killed = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
        assert!(killed.success());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "SIG{signal}: {err}");
        assert!(err.contains(&format!("stopped by SIG{signal}")) && err.contains("--skip-existing"), "{err}");
        assert!(temp_files(d).is_empty(), "SIG{signal}: {:?}", temp_files(d));
        let written = pngs();
        assert!(written < 401, "the batch finished before the signal ({written} views)");
        // Each view has both files, and each file is whole.
        for entry in std::fs::read_dir(d.join("out")).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|x| x == "png") {
                decode(&path);
                assert!(path.with_extension("exr").exists(), "{}", path.display());
            }
        }
    }
    // Resume: only the missing views render, and the files already there are kept.
    let kept = d.join("out/0000.png");
    let modified = std::fs::metadata(&kept).unwrap().modified().unwrap();
    let run = tilelight().current_dir(d).args(args).arg("--skip-existing").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(std::fs::read_dir(d.join("out")).unwrap().count(), 2 * 401);
    assert_eq!(std::fs::metadata(&kept).unwrap().modified().unwrap(), modified);
}
