//! Property tests over random scenes, meshes and scene text (proptest): loading never
//! panics, and the compute backend draws what the cpu backend draws.

mod common;

use common::*;
use glam::{Mat4, Quat, Vec3};
use proptest::prelude::*;
use tilelight::scene::{Light, LightKind, Material, Mesh, Object, Scene};
use tilelight::Backend;

fn vec3(range: f32) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn unit() -> impl Strategy<Value = Vec3> {
    vec3(1.0).prop_filter("a direction", |v| v.length() > 0.1).prop_map(|v| v.normalize())
}

fn light() -> impl Strategy<Value = Light> {
    let level = 0.0f32..3.0;
    prop_oneof![
        level.clone().prop_map(|a| Light {
            kind: LightKind::Ambient,
            ambient: Vec3::splat(a * 0.1),
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            range: None,
            shadows: None
        }),
        (unit(), level.clone()).prop_map(|(d, i)| Light {
            kind: LightKind::Directional { direction: d },
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(i * 0.3),
            specular: Vec3::splat(i * 0.3),
            range: None,
            shadows: None
        }),
        (vec3(4.0), level).prop_map(|(p, i)| Light {
            kind: LightKind::Point { position: p + Vec3::new(0.0, 0.0, 2.0) },
            ambient: Vec3::splat(0.02),
            diffuse: Vec3::splat(i * 3.0),
            specular: Vec3::splat(i * 3.0),
            range: None,
            shadows: None
        }),
    ]
}

/// A mesh of random triangles near the origin, some sharing corners, some degenerate
/// (a repeated corner), with random normals (a few of zero length).
fn mesh() -> impl Strategy<Value = Mesh> {
    (prop::collection::vec(vec3(1.5), 3..40), prop::collection::vec((0usize..64, 0usize..64, 0usize..64), 1..60))
        .prop_map(|(positions, corners)| {
            let n = positions.len();
            let normals = positions
                .iter()
                .enumerate()
                .map(|(k, p)| if k % 7 == 3 { Vec3::ZERO } else { (*p + Vec3::Z).normalize_or_zero() })
                .collect();
            let indices: Vec<[u32; 3]> =
                corners.iter().map(|&(a, b, c)| [a % n, b % n, c % n].map(|i| i as u32)).collect();
            Mesh { tri_material: vec![0; indices.len()], positions, normals, indices, ..Default::default() }
        })
}

fn scene() -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec(mesh(), 1..3),
        prop::collection::vec(light(), 1..5),
        (0.0f32..6.3, -0.6f32..0.6, 0.1f32..2.0),
        vec3(0.4),
        (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0, 0.0f32..64.0),
        any::<bool>(),
    )
        .prop_map(|(meshes, lights, (yaw, pitch, scale), eye_offset, (ka, kd, ks, shininess), cull)| {
            let mut scene = Scene { width: 48, height: 32, background: Vec3::new(0.1, 0.2, 0.3), ..Scene::default() };
            scene.camera.eye = Vec3::new(0.0, 0.0, 5.0) + eye_offset;
            scene.add_material(Material {
                ambient: Vec3::splat(ka),
                diffuse: Vec3::splat(kd),
                specular: Vec3::splat(ks),
                shininess,
                ..tilelight::scene::DEFAULT_MATERIAL
            });
            scene.lights = lights;
            for mesh in meshes {
                let model = Mat4::from_scale_rotation_translation(
                    Vec3::splat(scale),
                    Quat::from_rotation_y(yaw) * Quat::from_rotation_x(pitch),
                    Vec3::ZERO,
                );
                scene.objects.push(Object { mesh, model, cull_back_faces: cull });
            }
            scene
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random scenes: the same visible triangle at every pixel, colors within 1/255, except
    /// where the model itself steps: Phong's specular term is gated by i · n > 0, so at a
    /// terminator where r · v > 0 it jumps (small shininess makes it a step too), and f32
    /// and f64 may put a pixel on either side. Such a pixel must show what the cpu backend
    /// shows right beside it (in its 3 × 3 neighbourhood), and be one of few.
    #[test]
    fn compute_draws_what_the_cpu_draws(scene in scene()) {
        let cpu = render_with(Backend::Cpu, &scene);
        let compute = render_with(Backend::Compute, &scene);
        prop_assert_eq!(&compute.triangle, &cpu.triangle);
        let mut stepped = 0;
        for y in 0..cpu.height {
            for x in 0..cpu.width {
                let (g, c) = (compute.pixel(x, y), cpu.pixel(x, y));
                if g.iter().zip(c).all(|(&a, b)| a.abs_diff(b) <= 1) {
                    continue;
                }
                stepped += 1;
                let beside = (y.saturating_sub(1)..=(y + 1).min(cpu.height - 1))
                    .flat_map(|yy| (x.saturating_sub(1)..=(x + 1).min(cpu.width - 1)).map(move |xx| (xx, yy)))
                    .any(|(xx, yy)| g.iter().zip(cpu.pixel(xx, yy)).all(|(&a, b)| a.abs_diff(b) <= 1));
                prop_assert!(beside, "pixel ({}, {}): compute {:?}, cpu {:?}, and no cpu pixel beside it shows that", x, y, g, c);
            }
        }
        prop_assert!(stepped * 100 <= cpu.rgb.len() / 3, "{} pixels differ by more than 1/255", stepped);
    }

    /// Scene text, valid or not: parsing ends in a scene or an error, never a panic.
    #[test]
    fn scene_text_never_panics(text in scene_text()) {
        let _ = tilelight::scene::parse(&text, std::path::Path::new("prop.toml"));
    }

    /// OBJ text of random lines, valid or not: loading ends in a mesh or an error.
    #[test]
    fn obj_text_never_panics(lines in prop::collection::vec(obj_line(), 0..30)) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.obj"), lines.join("\n")).unwrap();
        let scene = format!("[[object]]\nmesh = \"{}\"\n", dir.path().join("m.obj").display());
        let _ = tilelight::scene::parse(&scene, &dir.path().join("s.toml"));
    }
}

/// Scene files made of plausible keys and values in random combinations, with junk.
fn scene_text() -> impl Strategy<Value = String> {
    let table = prop::sample::select(vec![
        "[output]",
        "[camera]",
        "[[light]]",
        "[[object]]",
        "[object.material]",
        "[bogus]",
        "",
    ]);
    let key = prop::sample::select(vec![
        "width",
        "height",
        "background",
        "eye",
        "target",
        "up",
        "fov_y",
        "near",
        "far",
        "type",
        "position",
        "direction",
        "cutoff",
        "exponent",
        "range",
        "ambient",
        "diffuse",
        "specular",
        "shininess",
        "shape",
        "mesh",
        "scale",
        "rotate",
        "translate",
        "segments",
        "smooth",
        "cull_back_faces",
        "shadows",
        "shadow_map",
        "shadow_bias",
    ]);
    let value = prop::sample::select(vec![
        "1",
        "0",
        "-1",
        "1e40",
        "nan",
        "inf",
        "-0.0",
        "16385",
        "true",
        "4097",
        "\"sphere\"",
        "\"point\"",
        "\"spot\"",
        "\"nowhere.obj\"",
        "[1, 2, 3]",
        "[0, 0, 0]",
        "[1e38, 1, 1]",
        "[1, 2]",
        "true",
        "\"",
        "[",
        "{}",
    ]);
    prop::collection::vec((table, key, value), 0..12)
        .prop_map(|items| items.into_iter().map(|(t, k, v)| format!("{t}\n{k} = {v}\n")).collect::<String>())
}

fn obj_line() -> impl Strategy<Value = String> {
    let word =
        prop::sample::select(vec!["v", "vn", "vt", "f", "usemtl", "mtllib", "o", "g", "s", "#", "l", "p", "bogus"]);
    let arg = prop::sample::select(vec![
        "1", "2", "3", "-1", "0", "1/1", "1//1", "2/2/2", "1e39", "nan", "x", "a.mtl", "/", "//",
    ]);
    (word, prop::collection::vec(arg, 0..5)).prop_map(|(w, args)| format!("{w} {}", args.join(" ")))
}
