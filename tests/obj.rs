//! OBJ/MTL input: polygons triangulated, `usemtl` per face, MTL coefficients in the formula.

mod common;

use common::*;
use glam::DVec3;

const OBJ: &str = "\
# two quads and a pentagon, no normals (smooth, area-weighted normals are generated)
mtllib materials.mtl
v -2.0 -1.0 0.0
v  0.0 -1.0 0.0
v  0.0  1.0 0.0
v -2.0  1.0 0.0
v  2.0 -1.0 0.0
v  2.0  1.0 0.0
v -0.5  1.2 0.0
v  0.5  1.2 0.0
v  0.8  1.6 0.0
v  0.0  2.0 0.0
v -0.8  1.6 0.0
usemtl red
f 1 2 3 4
usemtl shiny_blue
f 2 5 6 3
usemtl red
f 7 8 9 10 11
";

const MTL: &str = "\
newmtl red
Ka 0.9 0.1 0.1
Kd 0.5 0.2 0.1
Ks 0.0 0.0 0.0
Ns 0

newmtl shiny_blue
Ka 0.1 0.2 0.8
Kd 0.2 0.3 0.6
Ks 0.5 0.5 0.5
Ns 20
";

fn write_files(dir: &std::path::Path, obj: &str, mtl: &str, scene: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/quads.obj"), obj).unwrap();
    std::fs::write(dir.join("meshes/materials.mtl"), mtl).unwrap();
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    dir.join("scene.toml")
}

const SCENE: &str = r#"
[output]
width = 80
height = 60
[camera]
eye = [0.0, 0.0, 6.0]
fov_y = 45.0
[[light]]
type = "ambient"
ambient = [0.5, 0.5, 0.5]
[[light]]
type = "directional"
direction = [-0.4, -0.2, -1.0]
diffuse = [0.8, 0.8, 0.8]
specular = [1.0, 1.0, 1.0]
[[object]]
mesh = "meshes/quads.obj"
"#;

#[test]
fn usemtl_assigns_mtl_coefficients_per_face() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), OBJ, MTL, SCENE);
    let scene = tilelight::scene::load(&path).unwrap();
    assert_eq!(scene.triangle_count(), 2 + 2 + 3, "quads and the pentagon are triangulated");
    let out = render(&scene);
    let cam = TestCamera::new([0.0, 0.0, 6.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, 80, 60);
    let lights = [
        TestLight::Ambient { ia: DVec3::splat(0.5) },
        TestLight::Directional {
            dir: DVec3::new(-0.4, -0.2, -1.0),
            ia: DVec3::ZERO,
            id: DVec3::splat(0.8),
            is: DVec3::ONE,
        },
    ];
    let red =
        TestMaterial { ka: DVec3::new(0.9, 0.1, 0.1), kd: DVec3::new(0.5, 0.2, 0.1), ks: DVec3::ZERO, alpha: 0.0 };
    let blue = TestMaterial {
        ka: DVec3::new(0.1, 0.2, 0.8),
        kd: DVec3::new(0.2, 0.3, 0.6),
        ks: DVec3::splat(0.5),
        alpha: 20.0,
    };
    for (world, material, what) in [
        (DVec3::new(-1.0, 0.0, 0.0), red, "left quad (red)"),
        (DVec3::new(1.0, 0.0, 0.0), blue, "right quad (shiny_blue)"),
        (DVec3::new(1.5, -0.5, 0.0), blue, "right quad, lower corner"),
        (DVec3::new(0.0, 1.6, 0.0), red, "pentagon (red again)"),
    ] {
        let (sx, sy) = cam.project(world);
        let (x, y) = (sx as u32, sy as u32);
        assert!(interior(&out, x, y), "{what} should be covered at ({x}, {y})");
        let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
        assert_close(out.pixel(x, y), phong(p, DVec3::Z, cam.eye, material, &lights), what);
    }
}

#[test]
fn object_material_overrides_the_mtl() {
    let dir = tempfile::tempdir().unwrap();
    let scene = format!("{SCENE}[object.material]\nambient = [0.0, 1.0, 0.0]\ndiffuse = [0.0, 0.0, 0.0]\n");
    let path = write_files(dir.path(), OBJ, MTL, &scene);
    let out = render(&tilelight::scene::load(&path).unwrap());
    let cam = TestCamera::new([0.0, 0.0, 6.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, 80, 60);
    for world in [DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0)] {
        let (sx, sy) = cam.project(world);
        assert_eq!(out.pixel(sx as u32, sy as u32), [0, 128, 0]);
    }
}

#[test]
fn bad_obj_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), &OBJ.replace("f 2 5 6 3", "f 2 5 66 3"), MTL, SCENE);
    let e = tilelight::scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("quads.obj:17:") && e.contains("66"), "{e}");
}

/// The warnings of a loaded scene, as the command line prints them.
fn warnings(scene: &tilelight::scene::Scene) -> Vec<String> {
    scene.warnings.iter().map(|w| w.to_string()).collect()
}

/// The material of the triangles nearest `x` (object space) of the quads mesh.
fn material_at(scene: &tilelight::scene::Scene, x: f32) -> tilelight::scene::Material {
    let mesh = &scene.objects[0].mesh;
    let t = (0..mesh.indices.len())
        .min_by(|&a, &b| {
            let centre = |t: usize| mesh.indices[t].iter().map(|&i| mesh.positions[i as usize].x).sum::<f32>() / 3.0;
            (centre(a) - x).abs().total_cmp(&(centre(b) - x).abs())
        })
        .unwrap();
    scene.materials[mesh.tri_material[t] as usize]
}

#[test]
fn unknown_usemtl_takes_the_default_material_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), &OBJ.replace("usemtl shiny_blue", "usemtl shiny_green"), MTL, SCENE);
    let scene = tilelight::scene::load(&path).unwrap();
    let w = warnings(&scene);
    assert_eq!(w.len(), 1, "one warning for the mesh: {w:?}");
    assert!(
        w[0].contains("quads.obj:16:") && w[0].contains("`shiny_green` (line 16)") && w[0].contains("default"),
        "{}",
        w[0]
    );
    assert_eq!(material_at(&scene, 1.5), tilelight::scene::DEFAULT_MATERIAL, "the right quad");
    assert_eq!(material_at(&scene, -1.5).ambient, glam::Vec3::new(0.9, 0.1, 0.1), "the left quad keeps red");
    render(&scene);
}

#[test]
fn usemtl_without_any_mtllib_takes_the_default_material_with_one_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), &OBJ.replace("mtllib materials.mtl\n", ""), MTL, SCENE);
    let scene = tilelight::scene::load(&path).unwrap();
    let w = warnings(&scene);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("names no mtllib") && w[0].contains("`red` (line 13)") && w[0].contains("`shiny_blue`"),
        "{}",
        w[0]
    );
    assert!(scene.objects[0]
        .mesh
        .tri_material
        .iter()
        .all(|&m| scene.materials[m as usize] == tilelight::scene::DEFAULT_MATERIAL));
    render(&scene);
}

#[test]
fn a_missing_mtllib_file_is_a_warning_that_names_the_path_tried() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), &OBJ.replace("mtllib materials.mtl", "mtllib lost.mtl"), MTL, SCENE);
    let scene = tilelight::scene::load(&path).unwrap();
    let w = warnings(&scene);
    assert_eq!(w.len(), 2, "the missing library, then the materials it would have defined: {w:?}");
    let tried = dir.path().join("meshes").join("lost.mtl");
    assert!(w[0].contains("quads.obj:2:") && w[0].contains(&tried.display().to_string()), "{}", w[0]);
    assert!(w[1].contains("`red`") && w[1].contains("`shiny_blue`"), "{}", w[1]);
    render(&scene);
}

#[test]
fn the_command_line_prints_warnings_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), &OBJ.replace("mtllib materials.mtl\n", ""), MTL, SCENE);
    let out = dir.path().join("out.png");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args(["render", path.to_str().unwrap(), "--backend", "cpu", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("warning: ") && stderr.contains("quads.obj:13:"), "{stderr}");
    assert!(out.is_file());
}

#[test]
fn a_malformed_mtl_number_names_the_mtl_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), OBJ, &MTL.replace("Ns 20", "Ns twenty"), SCENE);
    let e = tilelight::scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("materials.mtl:11:") && e.contains("`Ns`") && e.contains("twenty"), "{e}");
    let path = write_files(dir.path(), OBJ, &MTL.replace("Kd 0.5 0.2 0.1", "Kd 0.5 0.2"), SCENE);
    let e = tilelight::scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("materials.mtl:3:") && e.contains("`Kd`"), "{e}");
}

#[cfg(unix)]
#[test]
fn meshes_must_be_regular_files_within_the_size_limit() {
    let dir = tempfile::tempdir().unwrap();
    let scene_with = |mesh: &std::path::Path| {
        let path = dir.path().join("scene.toml");
        std::fs::write(&path, format!("[[object]]\nmesh = \"{}\"\n", mesh.display())).unwrap();
        tilelight::scene::load(&path)
    };
    // A device that never ends, and a FIFO that would block: refused before any read.
    let zero = dir.path().join("zero.obj");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let e = scene_with(&zero).unwrap_err().to_string();
    assert!(e.contains("zero.obj") && e.contains("not a regular file"), "{e}");
    // A mesh whose name tells no format.
    let e = scene_with(std::path::Path::new("/dev/zero")).unwrap_err().to_string();
    assert!(e.contains("/dev/zero") && e.contains(".obj, .gltf, .glb, .ply and .stl"), "{e}");
    let fifo = dir.path().join("pipe.obj");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let e = scene_with(&fifo).unwrap_err().to_string();
    assert!(e.contains("pipe.obj") && e.contains("not a regular file"), "{e}");
    // Over the limit (a sparse file: nothing is written).
    let big = dir.path().join("big.obj");
    std::fs::File::create(&big).unwrap().set_len(tilelight::scene::input::MAX_MESH_BYTES + 1).unwrap();
    let e = scene_with(&big).unwrap_err().to_string();
    assert!(e.contains("big.obj") && e.contains("largest allowed is 1073741824 bytes"), "{e}");
    // A scene file is held to its own limit.
    let big_scene = dir.path().join("big.toml");
    std::fs::File::create(&big_scene).unwrap().set_len(tilelight::scene::input::MAX_TEXT_BYTES + 1).unwrap();
    let e = tilelight::scene::load(&big_scene).unwrap_err().to_string();
    assert!(e.contains("big.toml") && e.contains("largest allowed"), "{e}");
}

#[test]
fn out_of_range_mtl_value_names_the_material() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), OBJ, &MTL.replace("Kd 0.2 0.3 0.6", "Kd 0.2 3.0 0.6"), SCENE);
    let e = tilelight::scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("materials.mtl") && e.contains("shiny_blue") && e.contains("Kd"), "{e}");
}

#[test]
fn missing_mesh_file_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), "[[object]]\nmesh = \"nowhere.obj\"\n").unwrap();
    let e = tilelight::scene::load(&dir.path().join("scene.toml")).unwrap_err().to_string();
    assert!(e.contains("nowhere.obj") && e.contains("cannot read"), "{e}");
}

#[test]
fn smooth_normals_are_shared_across_usemtl_groups() {
    // A roof of two quads with different materials meeting at the ridge (x = 0). Each
    // ridge vertex must get the sum of the cross products (twice the area times the unit
    // normal) of every triangle around it, from both groups, not from its own group only.
    let obj = "mtllib materials.mtl\nv -1 0 0\nv 0 1 0\nv 0 1 -1\nv -1 0 -1\nv 1 0 0\nv 1 0 -1\n\
               usemtl red\nf 1 2 3 4\nusemtl shiny_blue\nf 2 5 6 3\n";
    let dir = tempfile::tempdir().unwrap();
    let path = write_files(dir.path(), obj, MTL, SCENE);
    let scene = tilelight::scene::load(&path).unwrap();
    let mesh = &scene.objects[0].mesh;
    // Fans: left (1,2,3), (1,3,4), each with cross product (-1, 1, 0); right (2,5,6),
    // (2,6,3), each (1, 1, 0). Vertex 2 touches one left and two right triangles, vertex 3
    // two left and one right.
    let expected = |p: glam::Vec3| {
        if p.z == 0.0 { glam::Vec3::new(1.0, 3.0, 0.0) } else { glam::Vec3::new(-1.0, 3.0, 0.0) }.normalize()
    };
    let ridge: Vec<_> = mesh.positions.iter().zip(&mesh.normals).filter(|(p, _)| p.x == 0.0).collect();
    assert_eq!(ridge.len(), 4, "each ridge position appears once per group");
    for (&p, &n) in ridge {
        assert!((n - expected(p)).length() < 1e-6, "normal at {p} is {n}, expected {}", expected(p));
    }
}

/// An OBJ of `n` triangles, each after a `usemtl` of its own: material `m{i % materials}`
/// (`materials` of them in the MTL), or an undefined one when `materials` is 0.
fn switching(dir: &std::path::Path, n: usize, materials: usize) -> tilelight::scene::Scene {
    use std::fmt::Write as _;
    let mut mtl = String::new();
    for i in 0..materials {
        writeln!(mtl, "newmtl m{i}\nKd 0.5 0.5 0.5").unwrap();
    }
    let mut obj = String::from("mtllib m.mtl\n");
    for i in 0..n {
        let name = if materials == 0 { format!("nope{i}") } else { format!("m{}", i % materials) };
        writeln!(obj, "v {i} 0 0\nv {i} 1 0\nv {i}.5 0 1\nusemtl {name}\nf {} {} {}", 3 * i + 1, 3 * i + 2, 3 * i + 3)
            .unwrap();
    }
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    std::fs::write(dir.join("m.mtl"), mtl).unwrap();
    std::fs::write(dir.join("s.toml"), "[[object]]\nmesh = \"m.obj\"\n").unwrap();
    tilelight::scene::load(&dir.join("s.toml")).unwrap()
}

/// Loading stays linear in the `usemtl` switches and the materials: 80 000 switches
/// among 4 materials, 80 000 materials each used once, 40 000 undefined names (which took
/// 25 s, 63 s and 3.5 s when each switch searched every material). The bound is far
/// above the linear time (about a second each in a debug build) and far below the
/// quadratic one.
#[test]
fn many_usemtl_switches_and_materials_load_in_linear_time() {
    let dir = tempfile::tempdir().unwrap();
    for (n, materials, bound) in [(80_000, 4, 10.0), (80_000, 80_000, 15.0), (40_000, 0, 5.0)] {
        let start = std::time::Instant::now();
        let scene = switching(dir.path(), n, materials);
        let seconds = start.elapsed().as_secs_f64();
        assert_eq!(scene.triangle_count(), n);
        assert!(seconds < bound, "{n} switches among {materials} materials took {seconds:.1} s");
        if materials == 0 {
            // One warning, of bounded length: the first names and a count.
            let w = warnings(&scene);
            assert_eq!(w.len(), 1, "{w:?}");
            assert!(w[0].len() < 600 && w[0].contains("`nope9` (line 50), and 39990 more"), "{}", w[0]);
        }
    }
}

/// A PNG of `w` × `h` from `f(x, y)` in the colour type `color`.
fn png(path: &std::path::Path, w: u32, h: u32, color: image::ColorType, f: impl Fn(u32, u32) -> [u8; 4]) {
    let rgba = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(f(x, y)));
    let img = image::DynamicImage::ImageRgba8(rgba);
    let img = match color {
        image::ColorType::L8 => image::DynamicImage::ImageLuma8(img.to_luma8()),
        image::ColorType::Rgb8 => image::DynamicImage::ImageRgb8(img.to_rgb8()),
        _ => img,
    };
    img.save(path).unwrap();
}

/// MTL texture maps: `map_Kd`, `map_Ks` and `map_Ke` set their maps, `map_d` the alpha
/// cutout (the image's alpha where it has one, the same texture; a grey image's value
/// otherwise, with `d` as the factor and a cutoff of 0.5). A missing file is a warning
/// naming the library's line and the path tried; options and `map_Tr` are warned about;
/// a file that is no image is an error naming it.
#[test]
fn mtl_maps_set_textures_and_the_alpha_cutout() {
    use tilelight::scene::Cutout;
    let dir = tempfile::tempdir().unwrap();
    let meshes = dir.path().join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    png(&meshes.join("leaf.png"), 4, 2, image::ColorType::Rgba8, |x, y| [10 * x as u8, 20, 30 * y as u8, 60 * x as u8]);
    png(&meshes.join("mask.png"), 2, 2, image::ColorType::L8, |x, y| [if x == y { 255 } else { 0 }; 4]);
    png(&meshes.join("shine.png"), 2, 2, image::ColorType::Rgb8, |_, _| [200, 100, 50, 255]);
    let obj = OBJ.replace("v -2.0 -1.0 0.0\n", "v -2.0 -1.0 0.0\nvt 0 0\n").replace("f 1 2 3 4", "f 1/1 2/1 3/1 4/1");
    let mtl = MTL.replace(
        "Ns 0\n",
        "Ns 0\nmap_Kd leaf.png\nmap_d leaf.png\nmap_Ks -s 2 2 1 shine.png\nmap_Ke absent.png\nmap_Tr mask.png\n",
    ) + "d 0.8\nmap_d mask.png\n";
    let path = write_files(dir.path(), &obj, &mtl, SCENE);
    let scene = tilelight::scene::load(&path).unwrap();
    let red = material_at(&scene, -1.5);
    let leaf = red.diffuse_map.expect("map_Kd");
    assert_eq!(scene.textures[leaf.texture as usize].texels[1], [10, 20, 0, 60]);
    assert_eq!(red.cutout, Some(Cutout { cutoff: 0.5, alpha: 1.0, map: Some(leaf) }), "the RGBA image's own alpha");
    assert_eq!(scene.textures[red.specular_map.expect("map_Ks").texture as usize].texels[0], [200, 100, 50, 255]);
    assert_eq!(red.emission_map, None, "the missing file is left out");
    let blue = material_at(&scene, 1.5);
    let cutout = blue.cutout.expect("map_d");
    assert_eq!((cutout.cutoff, cutout.alpha), (0.5, 0.8));
    let mask = &scene.textures[cutout.map.unwrap().texture as usize];
    assert_eq!(mask.texels, [[255, 255, 255, 255], [255, 255, 255, 0], [255, 255, 255, 0], [255, 255, 255, 255]]);
    let w = warnings(&scene);
    let tried = meshes.join("absent.png");
    assert!(w.iter().any(|m| m.contains("materials.mtl:9:") && m.contains(&tried.display().to_string())), "{w:?}");
    assert!(w.iter().any(|m| m.contains("materials.mtl:8:") && m.contains("`-s 2 2 1` are not read")), "{w:?}");
    assert!(w.iter().any(|m| m.contains("materials.mtl:10:") && m.contains("`map_Tr`")), "{w:?}");
    assert_eq!(w.len(), 3, "{w:?}");
    render(&scene);

    std::fs::write(meshes.join("mask.png"), b"not a png").unwrap();
    let e = tilelight::scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("mask.png"), "{e}");
    // `d` out of range with a `map_d`.
    png(&meshes.join("mask.png"), 2, 2, image::ColorType::L8, |_, _| [255; 4]);
    let path = write_files(dir.path(), &obj, &mtl.replace("d 0.8", "d 1.5"), SCENE);
    let e = tilelight::scene::load(&path).unwrap_err().to_string();
    assert!(e.contains("`d` 1.5 is out of range"), "{e}");
}
