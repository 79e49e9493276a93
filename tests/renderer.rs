//! The library API across frames: what lives how long, and that reuse changes nothing in
//! what is rendered.
//!
//! - 1 000 frames create no Vulkan object and no device memory after the first, counted
//!   by the context (every object is created through it), and resident memory stays flat.
//! - Targets reused across views and extents, and tile lists grown mid-frame, give the
//!   same images as the independent cpu backend.
//! - Bad uses of the API are clear errors.
//!
//! Each test makes its own renderers with validation on, and fails on any message.

mod common;

use common::*;
use glam::{Mat4, Quat, Vec3};
use tilelight::scene::{Mesh, Object, Scene, View};
use tilelight::vulkan::ContextDesc;
use tilelight::Backend;
use tilelight::{Frame, Renderer, RendererOptions};

// Every test of this file runs one at a time (`one_at_a_time`): resident memory is the
// whole process's, and a test allocating beside `thousand_frames` would show as growth there.

fn assert_no_messages(renderer: &Renderer) {
    let messages = renderer.take_messages();
    assert!(messages.is_empty(), "{}: validation messages:\n{}", renderer.backend(), messages.join("\n"));
}

/// A lit sphere and a floor: enough work per frame to use every pass, small enough for
/// a thousand frames.
fn small_scene() -> Scene {
    parse(
        r#"
        [output]
        width = 64
        height = 48
        background = [0.1, 0.1, 0.2]
        [camera]
        eye = [0.0, 1.0, 4.0]
        target = [0.0, 0.0, 0.0]
        [[light]]
        type = "ambient"
        ambient = [0.2, 0.2, 0.2]
        [[light]]
        type = "point"
        position = [2.0, 3.0, 2.0]
        diffuse = [8.0, 8.0, 8.0]
        specular = [8.0, 8.0, 8.0]
        [[object]]
        shape = "sphere"
        segments = 24
        [object.material]
        diffuse = [0.8, 0.3, 0.2]
        specular = [0.5, 0.5, 0.5]
        shininess = 20.0
        [[object]]
        shape = "plane"
        scale = 3.0
        translate = [0.0, -1.0, 0.0]
        "#,
    )
}

/// The view orbiting the target by `degrees`.
fn orbit(scene: &Scene, degrees: f32) -> View {
    let mut view = View::of(scene);
    view.camera.eye = Quat::from_rotation_y(degrees.to_radians()) * scene.camera.eye;
    view
}

fn thousand_frames(backend: Backend) {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let mut renderer = validated(backend);
    let gpu_scene = renderer.upload(&scene).unwrap();
    let mut frame = Frame::default();
    renderer.render_into(&gpu_scene, &orbit(&scene, 0.0), &mut frame).unwrap();
    let after_first = device_counts(&renderer);
    if backend != Backend::Cpu {
        let (objects, allocations) = after_first.unwrap();
        assert!(objects > 0 && allocations > 0, "the counters count: {objects} objects, {allocations} allocations");
    }
    let first = frame.clone();
    let mut resident_early = 0;
    for i in 1..1000 {
        renderer.render_into(&gpu_scene, &orbit(&scene, i as f32 * 0.36), &mut frame).unwrap();
        if i == 20 {
            resident_early = resident_bytes();
        }
    }
    assert_eq!(device_counts(&renderer), after_first, "{backend}: objects or allocations were created after frame 1");
    let resident_late = resident_bytes();
    assert!(
        resident_late as f64 <= resident_early as f64 * 1.05,
        "{backend}: resident memory grew from {resident_early} to {resident_late} bytes over 980 frames"
    );
    // The views differ, so the frames did: nothing was skipped.
    assert_ne!(frame.rgb, first.rgb, "{backend}: the 1000th view looks like the first");
    // And frame 1000 is what a fresh renderer makes of the same view.
    let mut fresh = validated(backend);
    let fresh_scene = fresh.upload(&scene).unwrap();
    let expected = fresh.render(&fresh_scene, &orbit(&scene, 999.0 * 0.36)).unwrap();
    assert_eq!(frame.rgb, expected.rgb, "{backend}: a reused renderer drew something else");
    assert_eq!(frame.triangle, expected.triangle);
    assert_no_messages(&renderer);
    assert_no_messages(&fresh);
}

on_every_backend!(thousand_frames, frames_begun_ahead);

/// Views and extents changing back and forth reuse and reallocate targets; every frame
/// must match the cpu backend's render of the same view exactly.
#[test]
fn targets_follow_the_view_and_match_the_cpu_backend() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let mut cpu = Renderer::new(&RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap();
    let cpu_scene = cpu.upload(&scene).unwrap();
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        let gpu_scene = renderer.upload(&scene).unwrap();
        let sizes = [(64, 48), (33, 17), (64, 48), (128, 96), (64, 48)];
        for (i, &(width, height)) in sizes.iter().enumerate() {
            let view = View { width, height, ..orbit(&scene, 40.0 * i as f32) };
            let got = renderer.render(&gpu_scene, &view).unwrap();
            let want = cpu.render(&cpu_scene, &view).unwrap();
            assert_eq!((got.width, got.height), (width, height));
            if backend == Backend::Compute {
                assert_eq!(got.triangle, want.triangle, "view {i} ({width}x{height})");
            } else {
                let differ = got.triangle.iter().zip(&want.triangle).filter(|(a, b)| a != b).count();
                assert!(differ * 100 < got.triangle.len(), "view {i}: {differ} pixels differ in coverage");
            }
            let worst = got.rgb.iter().zip(&want.rgb).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
            let same_triangle = got.triangle.iter().zip(&want.triangle).all(|(a, b)| a == b);
            if same_triangle {
                assert!(worst <= 2, "{backend} view {i}: colors differ by {worst}/255");
            }
        }
        assert_no_messages(&renderer);
    }
}

/// One renderer, scenes of different sizes in turn: the scene-sized targets grow for the
/// larger one and are reused for the smaller; every frame matches the cpu backend.
#[test]
fn scenes_of_different_sizes_share_one_renderer() {
    let _serial = one_at_a_time();
    let small = small_scene();
    let mut large = small_scene();
    large.objects[0].mesh = Mesh::sphere(160, large.objects[0].mesh.tri_material[0]);
    assert!(large.triangle_count() > 10 * small.triangle_count());
    let mut renderer = validated(Backend::Compute);
    for scene in [&small, &large, &small, &large] {
        let gpu_scene = renderer.upload(scene).unwrap();
        let got = renderer.render(&gpu_scene, &View::of(scene)).unwrap();
        let want = tilelight::cpu::render(scene);
        assert_eq!(got.triangle, want.triangle, "{} triangles", scene.triangle_count());
        let worst = got.rgb.iter().zip(&want.rgb).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
        assert!(worst <= 1, "colors differ by {worst}/255");
    }
    assert_no_messages(&renderer);
}

/// `count` overlapping quads of flat colors, each covering most of a `size`² image: large
/// triangles, many tiles each.
fn overlapping_quads(size: u32, count: u32) -> Scene {
    let mut scene = ambient_scene(size, size);
    let mut mesh = Mesh::default();
    for i in 0..count {
        let m = flat_color(&mut scene, [(i % 7) as f32 / 7.0, (i % 11) as f32 / 11.0, (i % 13) as f32 / 13.0]);
        let (z, s) = (-(i as f32) * 0.001, 1.2 + (i % 5) as f32 * 0.05);
        let base = mesh.positions.len() as u32;
        for (x, y) in [(-s, -s), (s, -s), (s, s), (-s, s)] {
            mesh.positions.push(Vec3::new(x + (i % 3) as f32 * 0.01, y, z));
            mesh.normals.push(Vec3::Z);
        }
        mesh.indices.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        mesh.tri_material.extend([m, m]);
    }
    scene.objects.push(Object { mesh, model: Mat4::IDENTITY, cull_back_faces: false });
    scene
}

/// A frame that queues more tile-path work than the buffers hold is detected on the GPU,
/// the buffers grow, and the frame is rendered again: nothing is dropped.
#[test]
fn the_tile_path_grows_and_the_frame_is_rendered_again() {
    let _serial = one_at_a_time();
    // 400 overlapping quads that each cover most of a 512x512 image: 800 large triangles
    // of some 500 tiles each: more primitives and jobs than a new renderer holds (256 and
    // 1024).
    let scene = overlapping_quads(512, 400);
    let view = View::of(&scene);
    let mut renderer = validated(Backend::Compute);
    let gpu_scene = renderer.upload(&scene).unwrap();
    let first = renderer.render(&gpu_scene, &view).unwrap();
    assert_eq!(first.stats.submissions, 2, "the first frame overflowed and was rendered again");
    assert_eq!(first.stats.tile_prims, 800, "every triangle is large: {:?}", first.stats);
    assert!(first.stats.tile_jobs >= 1600, "two jobs or more each: {:?}", first.stats);
    let second = renderer.render(&gpu_scene, &view).unwrap();
    assert_eq!(second.stats.submissions, 1, "the grown buffers are kept");
    assert_eq!(second.stats, first.stats.with_submissions(1));
    let cpu = tilelight::cpu::render(&scene);
    assert_eq!(first.triangle, cpu.triangle);
    assert_eq!(first.rgb, cpu.rgb);
    assert_eq!(second.triangle, cpu.triangle);
    assert_no_messages(&renderer);
}

#[test]
fn a_scene_renders_only_with_the_renderer_that_uploaded_it() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let renderers =
        Renderer::for_backends(&[Backend::Compute, Backend::Compute], &ContextDesc { validation: true, device: None });
    let mut renderers = renderers.unwrap();
    let gpu_scene = renderers[0].upload(&scene).unwrap();
    let err = renderers[1].render(&gpu_scene, &View::of(&scene)).expect_err("another renderer's scene");
    assert!(err.to_string().contains("uploaded by another renderer"), "{err}");
    assert_no_messages(&renderers[0]);
}

#[test]
fn bad_views_are_clear_errors() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let mut renderer = Renderer::new(&RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap();
    let gpu_scene = renderer.upload(&scene).unwrap();
    let good = View::of(&scene);
    let cases: [(View, &str); 6] = [
        (View { width: 0, ..good }, "pixels"),
        (View { height: 20000, ..good }, "pixels"),
        (View { camera: tilelight::scene::Camera { target: good.camera.eye, ..good.camera }, ..good }, "differ"),
        (View { camera: tilelight::scene::Camera { fov_y_deg: 180.0, ..good.camera }, ..good }, "fov_y"),
        (
            View {
                camera: tilelight::scene::Camera {
                    projection: tilelight::scene::Projection::Orthographic { height: -1.0 },
                    ..good.camera
                },
                ..good
            },
            "orthographic height -1",
        ),
        (View { camera: tilelight::scene::Camera { near: 0.0, ..good.camera }, ..good }, "near"),
    ];
    for (view, expect) in cases {
        let err = renderer.render(&gpu_scene, &view).expect_err("an invalid view");
        assert!(err.to_string().contains(expect), "{err}");
    }
}

/// A scene with no objects renders its background on every GPU backend, validation on.
#[test]
fn an_empty_scene_renders_its_background() {
    let _serial = one_at_a_time();
    let mut scene = ambient_scene(40, 30);
    scene.background = Vec3::new(0.2, 0.4, 0.6);
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        let gpu_scene = renderer.upload(&scene).unwrap();
        let frame = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        assert!(frame.rgb.chunks(3).all(|p| p == [51, 102, 153]), "{backend}");
        assert!(frame.triangle.iter().all(|&t| t == tilelight::constants::NO_TRIANGLE));
        assert_no_messages(&renderer);
    }
}

/// More lights than the uniform block holds, each with a range: the compute path culls
/// them per tile, and must light every pixel as the cpu backend does, light by light.
#[test]
fn culled_ranged_lights_match_the_cpu_backend() {
    let _serial = one_at_a_time();
    // 96 pixels wide, and 101: a width that no shading segment (8 pixels) divides, whose
    // rows end inside a segment.
    for width in [96, 101] {
        culled_ranged_lights_at(width, 300);
    }
    // Fewer than the light block holds, but lamps of small range: culled all the same.
    culled_ranged_lights_at(96, 40);
}

/// The shading pass's two variants, the subgroup one (each light, and each shadowed
/// light's first map, read once a subgroup and shuffled round, where the device's
/// subgroups serve it, as lavapipe's do) and the plain one, make byte-identical frames:
/// with the lights from the uniform block (the lecture), from the tiles' lists (lamps of
/// small range, culled per tile), and with shadows (the lecture file's point light, a
/// cube, and its spot; `tests/shadows.rs` has the same for detail maps), at a width that
/// no shading segment divides.
#[test]
fn both_shading_variants_make_the_same_frame() {
    let _serial = one_at_a_time();
    let mut lecture = tilelight::bench::suite::lecture().unwrap();
    (lecture.width, lecture.height) = (203, 150);
    let lamps = ranged_lights_scene(101, 300);
    let path = format!("{}/examples/lecture.toml", env!("CARGO_MANIFEST_DIR"));
    let mut shadowed = tilelight::scene::load(path.as_ref()).unwrap();
    (shadowed.width, shadowed.height) = (203, 150);
    assert!(shadowed.lights.iter().filter(|l| l.shadows.is_some()).count() >= 2, "the lecture's lights cast shadows");
    let info = validated(Backend::Compute).context().unwrap().info().clone();
    // Shuffles, full subgroups, the seven texels of a shadow map's view, and a subgroup
    // within one segment of a tile (SEGMENT_PIXELS).
    let serves = info.subgroup_shuffle && info.full_subgroups && (7..=8).contains(&info.subgroup_size);
    for (name, scene) in [("lecture", &lecture), ("lamps", &lamps), ("lecture with shadows", &shadowed)] {
        let (shuffled, with_subgroups) = render_with_subgroup_shading(scene, true);
        let (plain, without) = render_with_subgroup_shading(scene, false);
        assert_eq!((with_subgroups, without), (serves, false), "{name}");
        assert!(shuffled.triangle.iter().any(|&t| t != tilelight::constants::NO_TRIANGLE), "{name}: nothing drawn");
        assert!(shuffled.rgb == plain.rgb, "{name}: the variants differ");
    }
}

/// The tile path's two variants, an invocation per pixel of a tile and per column of it,
/// make byte-identical frames where it draws the shadow maps too (the lecture's lights cast
/// shadows: cube maps of a point light and a spot light's map, rendered by the same
/// rasterizer at upload), with 2×2 samples a pixel, at a size no tile divides, and the
/// same ids, depths, normals and coverage counts.
#[test]
fn both_tile_path_variants_make_the_same_frame_and_shadow_maps() {
    let _serial = one_at_a_time();
    let path = format!("{}/examples/lecture.toml", env!("CARGO_MANIFEST_DIR"));
    let mut lecture = tilelight::scene::load(path.as_ref()).unwrap();
    (lecture.width, lecture.height) = (203, 150);
    assert!(lecture.lights.iter().any(|l| l.shadows.is_some()), "the lecture's lights cast shadows");
    let outputs = tilelight::FrameOutputs { surface: true, ..Default::default() };
    let frames: Vec<(Frame, tilelight::FrameStats)> = [true, false]
        .into_iter()
        .map(|columns| {
            let mut renderer = validated(Backend::Compute);
            renderer.set_tile_columns(columns);
            assert_eq!(renderer.tile_columns(), columns);
            renderer.set_outputs(outputs).unwrap();
            renderer.set_ssaa(2).unwrap();
            renderer.set_count_coverage(true);
            let uploaded = renderer.upload(&lecture).unwrap();
            let frame = renderer.render(&uploaded, &View::of(&lecture)).unwrap();
            assert_no_messages(&renderer);
            let stats = frame.stats;
            (frame, stats)
        })
        .collect();
    let ((columns, stats), (pixels, _)) = (&frames[0], &frames[1]);
    assert!(stats.tile_prims > 0, "the lecture's large triangles take the tile path");
    // Some primitive spans more than one job, so that jobs begin inside a row of its tile
    // rectangle: the edge functions are carried from the job's first tile on.
    assert!(stats.tile_jobs > stats.tile_prims, "no primitive spans two jobs: {stats:?}");
    assert!(columns.triangle.iter().any(|&t| t != tilelight::constants::NO_TRIANGLE), "nothing drawn");
    assert!(columns.rgb == pixels.rgb, "the variants' colors differ");
    assert!(columns.triangle == pixels.triangle, "the variants' triangle ids differ");
    assert!(columns.depth == pixels.depth, "the variants' depths differ");
    assert!(columns.eye_depth == pixels.eye_depth && columns.normals == pixels.normals, "the surfaces differ");
    assert!(columns.coverage == pixels.coverage, "the variants' coverage counts differ");
    assert!(columns.coverage.iter().any(|&c| c > 1), "no pixel covered twice: the counts were not made");
}

/// `small_scene` at `width` × 72 with `lights` point and spot lights of small range.
fn ranged_lights_scene(width: u32, lights: u32) -> Scene {
    let mut scene = small_scene();
    scene.width = width;
    scene.height = 72;
    let mut seed = 7u32;
    let mut rand = || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f32 / (1u32 << 24) as f32
    };
    for i in 0..lights {
        let position = Vec3::new(6.0 * rand() - 3.0, 0.2 + 1.5 * rand(), 6.0 * rand() - 3.0);
        let intensity = Vec3::new(rand(), rand(), rand()) * 0.3;
        let kind = if i % 2 == 0 {
            tilelight::scene::LightKind::Point { position }
        } else {
            tilelight::scene::LightKind::Spot {
                position,
                direction: Vec3::NEG_Y,
                cutoff_deg: 60.0,
                exponent: 2.0,
                inner_cutoff_deg: None,
            }
        };
        scene.lights.push(tilelight::scene::Light {
            kind,
            ambient: Vec3::ZERO,
            diffuse: intensity,
            specular: intensity,
            range: Some(0.3 + 1.2 * rand()),
            shadows: None,
        });
    }
    // Lights without a range among them, and of the kinds culling never lists, out of
    // kind order: the shader reads them grouped by kind.
    let at = |share: f32| (share * lights as f32) as usize;
    scene.lights.insert(at(0.33), directional([0.3, -1.0, -0.2], 0.2));
    scene.lights.insert(at(0.66), tilelight::scene::Light { range: None, ..scene.lights[at(0.66) + 1] });
    scene
}

fn culled_ranged_lights_at(width: u32, lights: u32) {
    let scene = ranged_lights_scene(width, lights);
    let mut renderer = validated(Backend::Compute);
    let gpu_scene = renderer.upload(&scene).unwrap();
    let got = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
    assert!(got.timings.iter().any(|(pass, _)| *pass == "cull"), "the culling pass ran: {:?}", got.timings);
    let want = tilelight::cpu::render(&scene);
    assert_eq!(got.triangle, want.triangle);
    let over: Vec<usize> = (0..got.rgb.len()).filter(|&i| got.rgb[i].abs_diff(want.rgb[i]) > 1).collect();
    // A pixel within rounding of a range's boundary may keep or lose that one light.
    assert!(over.len() * 1000 < got.rgb.len(), "width {width}: {} channels differ by more than 1/255", over.len());
    assert_no_messages(&renderer);
}

fn directional(direction: [f32; 3], level: f32) -> tilelight::scene::Light {
    tilelight::scene::Light {
        kind: tilelight::scene::LightKind::Directional { direction: Vec3::from(direction).normalize() },
        ambient: Vec3::splat(0.05),
        diffuse: Vec3::splat(level),
        specular: Vec3::splat(level),
        range: None,
        shadows: None,
    }
}

/// The compute path compiles its shading for the kinds of light a scene has (each kind
/// its own loop, an absent kind none): every combination of kinds, given in an order that
/// mixes them, lights every pixel as the cpu backend does, on both GPU backends.
#[test]
fn every_combination_of_light_kinds_matches_the_cpu_backend() {
    use tilelight::scene::{Light, LightKind};
    let _serial = one_at_a_time();
    let point = Light {
        kind: LightKind::Point { position: Vec3::new(2.0, 3.0, 2.0) },
        ambient: Vec3::splat(0.02),
        diffuse: Vec3::splat(6.0),
        specular: Vec3::splat(6.0),
        range: None,
        shadows: None,
    };
    let spot = Light {
        kind: LightKind::Spot {
            position: Vec3::new(-1.0, 3.0, 1.0),
            direction: Vec3::new(0.3, -1.0, -0.3).normalize(),
            cutoff_deg: 35.0,
            exponent: 4.0,
            inner_cutoff_deg: None,
        },
        ambient: Vec3::splat(0.02),
        diffuse: Vec3::splat(9.0),
        specular: Vec3::splat(9.0),
        range: None,
        shadows: None,
    };
    let ambient = Light { kind: LightKind::Ambient, ambient: Vec3::new(0.1, 0.05, 0.0), ..point };
    let mut renderers = [validated(Backend::Compute), validated(Backend::Pipeline)];
    for kinds in 0..16u32 {
        let mut scene = small_scene();
        scene.lights.clear();
        // Spot before point before directional before ambient: the reverse of the grouping.
        for (bit, light) in [(4, spot), (2, point), (1, directional([-0.5, -1.0, -0.3], 0.3)), (8, ambient)] {
            if kinds & bit != 0 {
                scene.lights.push(light);
                scene.lights.push(Light { diffuse: light.diffuse * 0.5, ..light });
            }
        }
        let want = tilelight::cpu::render(&scene);
        for renderer in &mut renderers {
            let gpu_scene = renderer.upload(&scene).unwrap();
            let got = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
            assert_eq!(got.triangle, want.triangle);
            let worst = (0..got.rgb.len()).map(|i| got.rgb[i].abs_diff(want.rgb[i])).max().unwrap();
            assert!(worst <= 1, "kinds {kinds:04b} on {}: off by {worst}/255", renderer.backend());
        }
    }
    for renderer in &renderers {
        assert_no_messages(renderer);
    }
}

/// A 64×48 plane under `n` dim ranged point lights, as scene text (the file format, so
/// that loading is tested at that size too).
fn many_lights_text(n: usize) -> String {
    let mut text = String::from(
        "[output]\nwidth = 48\nheight = 32\n[camera]\neye = [0.0, 3.0, 3.0]\n[[object]]\nshape = \"plane\"\nscale = 3.0\n",
    );
    let mut seed = 11u32;
    let mut rand = || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f32 / (1u32 << 24) as f32
    };
    // About a tenth of the lights reach any point of the plane, adding up to ~0.5.
    let intensity = 0.5 / (0.1 * n as f32) * 1.6;
    for _ in 0..n {
        let (x, z) = (6.0 * rand() - 3.0, 6.0 * rand() - 3.0);
        text.push_str(&format!(
            "[[light]]\ntype = \"point\"\nposition = [{x}, 1.0, {z}]\ndiffuse = [{intensity}, {intensity}, {intensity}]\n\
             range = 1.5\n"
        ));
    }
    text
}

/// Scene loading is linear in the lights (it was quadratic): 100 000 load at once.
#[test]
fn a_hundred_thousand_lights_load() {
    let _serial = one_at_a_time();
    let scene = tilelight::scene::parse(&many_lights_text(100_000), std::path::Path::new("many.toml")).unwrap();
    assert_eq!(scene.lights.len(), 100_000);
}

/// More lights than the culling pass looks at: every pixel shades with every light, and
/// must sum them all (llvmpipe stops loops after 65 535 iterations per invocation); more
/// than that limit allows are refused on such a device, and the cpu backend renders them.
#[test]
fn lights_beyond_culling_sum_fully_and_beyond_the_loop_limit_are_refused() {
    let _serial = one_at_a_time();
    let path = std::path::Path::new("many.toml");
    let scene = tilelight::scene::parse(&many_lights_text(20_000), path).unwrap();
    assert!(scene.lights.len() > tilelight::constants::CULL_MAX_LIGHTS as usize);
    let want = tilelight::cpu::render(&scene);
    assert!(want.rgb.iter().any(|&c| c > 60), "the lights add up to something visible");
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        let gpu_scene = renderer.upload(&scene).unwrap();
        let got = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        assert_eq!(got.triangle, want.triangle);
        let over = (0..got.rgb.len()).filter(|&i| got.rgb[i].abs_diff(want.rgb[i]) > 1).count();
        assert!(over * 1000 < got.rgb.len(), "{backend}: {over} channels differ by more than 1/255");
        assert_no_messages(&renderer);
    }
    let limited = tilelight::constants::LOOP_LIMITED_MAX_LIGHTS as usize;
    let too_many = tilelight::scene::parse(&many_lights_text(limited + 1), path).unwrap();
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        if renderer.context().unwrap().info().loop_iteration_limit.is_none() {
            continue; // a device without the limiter renders them
        }
        let e = renderer.upload(&too_many).err().expect("refused").to_string();
        assert!(e.contains(&format!("{} lights", limited + 1)) && e.contains("`Backend::Cpu`"), "{backend}: {e}");
        assert_no_messages(&renderer);
    }
}

/// A timeout while the compute backend renders a scene's shadow maps, at upload, says
/// that it was the upload, not a frame.
#[test]
fn a_timeout_during_the_upload_names_the_upload() {
    let _serial = one_at_a_time();
    let scene = tilelight::scene::parse(
        "[[light]]\ntype = \"point\"\nposition = [0.0, 3.0, 1.0]\nshadows = true\n[[object]]\nshape = \"plane\"\n\
         [[object]]\nshape = \"sphere\"\ntranslate = [0.0, 0.8, 0.0]\nscale = 0.5\n",
        std::path::Path::new("s.toml"),
    )
    .unwrap();
    let mut renderer =
        Renderer::new(&RendererOptions { backend: Backend::Compute, validation: true, device: None }).unwrap();
    renderer.set_frame_timeout(std::time::Duration::from_nanos(1));
    let Err(e) = renderer.upload(&scene) else { panic!("no timeout") };
    let e = e.to_string();
    assert!(e.contains("did not finish the upload (its copies and shadow maps) within"), "{e}");
    assert!(!e.contains("the frame within"), "{e}");
}

/// A frame that does not finish within the frame timeout is an error that says so, not a
/// hang. The device may still be busy with it: the next frame waits for that work first,
/// and, the device being fine, renders correctly.
#[test]
fn a_frame_past_its_timeout_is_a_clear_error() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let want = tilelight::cpu::render(&scene);
    for backend in [Backend::Compute, Backend::Pipeline] {
        let renderer_options = RendererOptions { backend, validation: true, device: None };
        let mut renderer = Renderer::new(&renderer_options).unwrap();
        let gpu_scene = renderer.upload(&scene).unwrap();
        renderer.set_frame_timeout(std::time::Duration::from_nanos(1));
        let Err(e) = renderer.render(&gpu_scene, &View::of(&scene)) else { panic!("{backend}: no timeout") };
        let e = e.to_string();
        assert!(
            e.contains("did not finish the frame within") && e.contains("`Renderer::set_frame_timeout`"),
            "{backend}: {e}"
        );
        renderer.set_frame_timeout(std::time::Duration::from_secs(60));
        let got = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        assert_eq!(got.triangle, want.triangle, "{backend}: the next frame is right");
        let messages = renderer.take_messages();
        assert!(messages.is_empty(), "{messages:#?}");
    }
}

/// A lost device (`VK_ERROR_DEVICE_LOST` from a frame's fence wait; lavapipe never loses
/// its device, so the loss is injected into the wait): that frame is an error that says so,
/// every later frame too, and dropping the renderer and its scene afterwards neither
/// destroys objects the device may still use nor crashes. Nothing is reported.
#[test]
fn a_lost_device_is_a_clear_error_for_every_later_frame() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        let gpu_scene = renderer.upload(&scene).unwrap();
        renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        renderer.context().unwrap().inject_device_lost();
        let Err(e) = renderer.render(&gpu_scene, &View::of(&scene)) else { panic!("{backend}: no error") };
        let e = e.to_string();
        assert!(
            e.contains("device was lost (vkWaitForFences)") && e.contains("can no longer be used"),
            "{backend}: {e}"
        );
        assert!(renderer.context().unwrap().is_lost());
        for _ in 0..2 {
            let Err(e) = renderer.render(&gpu_scene, &View::of(&scene)) else { panic!("{backend}: rendered after") };
            assert!(e.to_string().contains("lost, or hung, at an earlier frame"), "{backend}: {e}");
        }
        let Err(e) = renderer.upload(&scene) else { panic!("{backend}: uploaded after the loss") };
        assert!(e.to_string().contains("device was lost"), "{backend}: {e}");
        let messages = renderer.take_messages();
        assert!(messages.is_empty(), "{messages:#?}");
        drop(gpu_scene);
        drop(renderer);
    }
}

/// Everything a renderer made is destroyed with it: after a few frames on each backend,
/// dropping the scene and the renderer leaves the validation layer's object tracker
/// nothing to report when the device and instance are destroyed.
#[test]
fn nothing_is_left_alive_at_exit() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        let log = renderer.context().unwrap().message_log();
        let gpu_scene = renderer.upload(&scene).unwrap();
        for _ in 0..3 {
            renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        }
        drop(gpu_scene);
        drop(renderer);
        let messages = log.messages();
        assert!(messages.is_empty(), "{backend}: reported at teardown:\n{}", messages.join("\n"));
    }
}

/// Moving an object of an uploaded scene (`Renderer::set_transform`) renders what a fresh
/// upload of the scene with the object there renders, bit for bit, on every backend; the
/// cpu backend moves shadow-casting scenes too, the compute backend refuses them; bad
/// indices and transforms are errors.
#[test]
fn moving_an_object_renders_as_uploading_it_there() {
    let _one = one_at_a_time();
    let moved =
        Mat4::from_scale_rotation_translation(Vec3::splat(0.6), Quat::from_rotation_y(0.7), Vec3::new(0.8, 0.2, -0.5));
    for (backend, shadows) in
        [(Backend::Compute, false), (Backend::Pipeline, false), (Backend::Cpu, false), (Backend::Cpu, true)]
    {
        let mut scene = small_scene();
        if shadows {
            scene.lights[1].shadows = Some(Default::default());
        }
        let mut renderer = validated(backend);
        let mut gpu_scene = renderer.upload(&scene).unwrap();
        let before = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        renderer.set_transform(&mut gpu_scene, 0, moved).unwrap();
        let after = renderer.render(&gpu_scene, &View::of(&scene)).unwrap();
        let mut there = scene.clone();
        there.objects[0].model = moved;
        let fresh = renderer.upload(&there).unwrap();
        let expected = renderer.render(&fresh, &View::of(&there)).unwrap();
        assert!(after.rgb != before.rgb, "{backend}: the object moved");
        assert!(after.rgb == expected.rgb && after.triangle == expected.triangle, "{backend} (shadows {shadows})");
        let bad = renderer.set_transform(&mut gpu_scene, 2, moved).unwrap_err().to_string();
        assert!(bad.contains("object 2") && bad.contains("0 to 1"), "{bad}");
        let singular = renderer.set_transform(&mut gpu_scene, 0, Mat4::ZERO).unwrap_err().to_string();
        assert!(singular.contains("not invertible"), "{singular}");
        assert_no_messages(&renderer);
    }
    let mut scene = small_scene();
    scene.lights[1].shadows = Some(Default::default());
    let mut renderer = validated(Backend::Compute);
    let mut gpu_scene = renderer.upload(&scene).unwrap();
    let refused = renderer.set_transform(&mut gpu_scene, 0, moved).unwrap_err().to_string();
    assert!(refused.contains("cast shadows") && refused.contains("upload the scene again"), "{refused}");
}

/// Everything a frame holds besides its timings, for frames that must be the same.
fn same_frame(got: &Frame, want: &Frame, what: &str) {
    assert_eq!((got.width, got.height, got.ssaa), (want.width, want.height, want.ssaa), "{what}: size");
    assert_eq!(got.triangle, want.triangle, "{what}: triangles");
    assert_eq!(got.rgb, want.rgb, "{what}: color");
    assert_eq!(got.depth, want.depth, "{what}: depth");
    assert_eq!(got.coverage, want.coverage, "{what}: coverage");
    assert_eq!(got.eye_depth, want.eye_depth, "{what}: eye depth");
    assert_eq!(got.normals, want.normals, "{what}: normals");
    assert_eq!(got.planes, want.planes, "{what}: planes");
    assert_eq!(got.stats, want.stats, "{what}: stats");
}

/// Frames begun ahead of their finish (`begin_frame`, `finish_frame`), overlapping one
/// frame's readback with the next one's rendering, finished out of order, cancelled, with
/// `render_into` in between, each with its own size, outputs and SSAA: every frame is the
/// frame a renderer that renders one at a time makes of its view. On compute a scene with
/// shadows too, whose detail maps follow each view.
fn frames_begun_ahead(backend: Backend) {
    let _serial = one_at_a_time();
    let mut scenes = vec![small_scene()];
    if backend != Backend::Pipeline {
        // A sun that casts shadows: its detail maps are fitted to each view.
        let mut shadowed = small_scene();
        let mut sun = directional([-0.3, -1.0, -0.4], 0.6);
        sun.shadows = Some(tilelight::scene::Shadows { map_size: 256, ..Default::default() });
        shadowed.lights.push(sun);
        scenes.push(shadowed);
    }
    let surface = tilelight::FrameOutputs { surface: true, ..Default::default() };
    // The pipeline backend makes no output planes and no SSAA.
    let pipeline = backend == Backend::Pipeline;
    let planes = if pipeline { surface } else { surface.with(tilelight::planes::HDR) };
    let ssaa = if pipeline { 1 } else { 2 };
    // (size, outputs, ssaa) per view.
    let settings = [
        ((64, 48), tilelight::FrameOutputs::default(), 1),
        ((33, 17), surface, 1),
        ((64, 48), planes, ssaa),
        ((40, 40), surface, 1),
        ((64, 48), tilelight::FrameOutputs::default(), 1),
        ((48, 64), planes, 1),
    ];
    for scene in &scenes {
        let views: Vec<View> = settings
            .iter()
            .enumerate()
            .map(|(i, &((width, height), _, _))| View { width, height, ..orbit(scene, 50.0 * i as f32) })
            .collect();
        let mut one_at_a_time = validated(backend);
        let reference_scene = one_at_a_time.upload(scene).unwrap();
        let want: Vec<Frame> = settings
            .iter()
            .zip(&views)
            .map(|(&(_, outputs, ssaa), view)| {
                one_at_a_time.set_outputs(outputs).unwrap();
                one_at_a_time.set_ssaa(ssaa).unwrap();
                one_at_a_time.render(&reference_scene, view).unwrap()
            })
            .collect();
        let mut renderer = validated(backend);
        let gpu_scene = renderer.upload(scene).unwrap();
        let begin = |renderer: &mut Renderer, i: usize| {
            let (_, outputs, ssaa) = settings[i];
            renderer.set_outputs(outputs).unwrap();
            renderer.set_ssaa(ssaa).unwrap();
            renderer.begin_frame(&gpu_scene, &views[i]).unwrap()
        };
        let mut frame = Frame::default();
        let finish = |renderer: &mut Renderer, ticket, i: usize, frame: &mut Frame| {
            renderer.finish_frame(&gpu_scene, ticket, frame).unwrap();
            same_frame(frame, &want[i], &format!("{backend} view {i}"));
        };
        let t0 = begin(&mut renderer, 0);
        let t1 = begin(&mut renderer, 1);
        assert_eq!(renderer.frames_begun(&gpu_scene), 2);
        finish(&mut renderer, t0, 0, &mut frame);
        let t2 = begin(&mut renderer, 2);
        let t3 = begin(&mut renderer, 3);
        finish(&mut renderer, t3, 3, &mut frame); // the newest first
        finish(&mut renderer, t1, 1, &mut frame);
        let cancelled = begin(&mut renderer, 4);
        renderer.cancel_frame(cancelled).unwrap();
        let t4 = begin(&mut renderer, 4);
        // A frame rendered at once while two are begun.
        let (_, outputs, ssaa) = settings[5];
        renderer.set_outputs(outputs).unwrap();
        renderer.set_ssaa(ssaa).unwrap();
        renderer.render_into(&gpu_scene, &views[5], &mut frame).unwrap();
        same_frame(&frame, &want[5], &format!("{backend} view 5, rendered between"));
        finish(&mut renderer, t2, 2, &mut frame);
        finish(&mut renderer, t4, 4, &mut frame);
        assert_eq!(renderer.frames_begun(&gpu_scene), 0);
        assert_no_messages(&renderer);
        assert_no_messages(&one_at_a_time);
    }
}

/// A begun frame whose tile path overflows renders again at its finish, after the frame
/// begun behind it (which the grown buffers already fit); both match the cpu backend.
#[test]
fn a_begun_frame_that_overflows_renders_again_at_its_finish() {
    let _serial = one_at_a_time();
    let scene = overlapping_quads(256, 300);
    let first_view = View::of(&scene);
    let second_view = View { width: 200, height: 180, ..first_view };
    let mut renderer = validated(Backend::Compute);
    let gpu_scene = renderer.upload(&scene).unwrap();
    let first = renderer.begin_frame(&gpu_scene, &first_view).unwrap();
    let second = renderer.begin_frame(&gpu_scene, &second_view).unwrap();
    let mut frame = Frame::default();
    renderer.finish_frame(&gpu_scene, first, &mut frame).unwrap();
    assert_eq!(frame.stats.submissions, 2, "the first frame overflowed and rendered again");
    let cpu = tilelight::cpu::render(&scene);
    assert_eq!(frame.triangle, cpu.triangle);
    assert_eq!(frame.rgb, cpu.rgb);
    renderer.finish_frame(&gpu_scene, second, &mut frame).unwrap();
    assert_eq!(frame.stats.submissions, 1, "begun after the buffers grew");
    let mut cpu_renderer = Renderer::new(&RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap();
    let cpu_scene = cpu_renderer.upload(&scene).unwrap();
    let want = cpu_renderer.render(&cpu_scene, &second_view).unwrap();
    assert_eq!(frame.triangle, want.triangle);
    assert_eq!(frame.rgb, want.rgb);
    assert_no_messages(&renderer);
}

/// Begun frames misused: too many at once, finished with another scene or by another
/// renderer, an object moved under them; each a clear error, and the renderer renders
/// correctly after. A renderer and a scene dropped with a frame still rendering leave
/// nothing for the validation layers to report.
#[test]
fn begun_frames_misused_are_clear_errors() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let view = View::of(&scene);
    for backend in Backend::ALL {
        let mut renderer = validated(backend);
        let mut gpu_scene = renderer.upload(&scene).unwrap();
        let other_scene = renderer.upload(&scene).unwrap();
        let mut tickets: Vec<_> =
            (0..tilelight::MAX_FRAMES_BEGUN).map(|_| renderer.begin_frame(&gpu_scene, &view).unwrap()).collect();
        let Err(e) = renderer.begin_frame(&gpu_scene, &view) else { panic!("{backend}: a fifth frame begun") };
        assert!(e.to_string().contains("4 frames are begun and not finished"), "{backend}: {e}");
        let Err(e) = renderer.set_transform(&mut gpu_scene, 0, Mat4::from_translation(Vec3::X)) else {
            panic!("{backend}: moved an object under begun frames")
        };
        assert!(e.to_string().contains("frames of this scene are begun and not finished"), "{backend}: {e}");
        let mut frame = Frame::default();
        let Err(e) = renderer.finish_frame(&other_scene, tickets.pop().unwrap(), &mut frame) else {
            panic!("{backend}: finished with another scene")
        };
        assert!(e.to_string().contains("begun with another scene"), "{backend}: {e}");
        assert_eq!(renderer.frames_begun(&gpu_scene), 3, "{backend}: that frame is dropped");
        let mut stranger = validated(backend);
        let stranger_scene = stranger.upload(&scene).unwrap();
        let Err(e) = stranger.finish_frame(&stranger_scene, tickets.pop().unwrap(), &mut frame) else {
            panic!("{backend}: another renderer finished the frame")
        };
        assert!(e.to_string().contains("begun by another renderer"), "{backend}: {e}");
        for ticket in tickets.drain(..) {
            renderer.cancel_frame(ticket).unwrap();
        }
        // The ticket given to the stranger is lost: its frame stays begun until
        // `cancel_frames`.
        assert_eq!(renderer.frames_begun(&gpu_scene), 1, "{backend}: the lost ticket's frame");
        renderer.cancel_frames().unwrap();
        renderer.set_transform(&mut gpu_scene, 0, Mat4::IDENTITY).unwrap();
        let want = tilelight::cpu::render(&scene);
        let got = renderer.render(&other_scene, &view).unwrap();
        assert_eq!(got.triangle, want.triangle, "{backend}: renders after");
        // Dropped while a frame renders.
        if backend != Backend::Cpu {
            let log = renderer.context().unwrap().message_log();
            let _unfinished = renderer.begin_frame(&other_scene, &view).unwrap();
            drop(other_scene);
            drop(gpu_scene);
            drop(renderer);
            let messages = log.messages();
            assert!(messages.is_empty(), "{backend}: reported:\n{}", messages.join("\n"));
        }
        assert_no_messages(&stranger);
    }
}

/// `begin_frame` submits and returns without waiting for the device: with a frame
/// timeout of a nanosecond the begin succeeds and the finish, which waits, times out;
/// the next frame renders right.
#[test]
fn beginning_a_frame_does_not_wait_for_it() {
    let _serial = one_at_a_time();
    let scene = small_scene();
    let want = tilelight::cpu::render(&scene);
    for backend in [Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated(backend);
        let gpu_scene = renderer.upload(&scene).unwrap();
        renderer.set_frame_timeout(std::time::Duration::from_nanos(1));
        let ticket = renderer.begin_frame(&gpu_scene, &View::of(&scene)).unwrap();
        let mut frame = Frame::default();
        let Err(e) = renderer.finish_frame(&gpu_scene, ticket, &mut frame) else { panic!("{backend}: no timeout") };
        assert!(e.to_string().contains("did not finish the frame within"), "{backend}: {e}");
        renderer.set_frame_timeout(std::time::Duration::from_secs(60));
        renderer.render_into(&gpu_scene, &View::of(&scene), &mut frame).unwrap();
        assert_eq!(frame.triangle, want.triangle, "{backend}: the next frame is right");
        // A frame begun behind one that times out: its begin waits for that one again (and
        // times out too) before it writes anything the first may still use; the first's
        // finish reports its own timeout.
        renderer.set_frame_timeout(std::time::Duration::from_nanos(1));
        let first = renderer.begin_frame(&gpu_scene, &View::of(&scene)).unwrap();
        let Err(e) = renderer.begin_frame(&gpu_scene, &orbit(&scene, 30.0)) else {
            panic!("{backend}: began behind a frame that timed out")
        };
        assert!(e.to_string().contains("an earlier frame"), "{backend}: {e}");
        renderer.set_frame_timeout(std::time::Duration::from_secs(60));
        let Err(e) = renderer.finish_frame(&gpu_scene, first, &mut frame) else { panic!("{backend}: no timeout") };
        assert!(e.to_string().contains("did not finish the frame within"), "{backend}: {e}");
        renderer.render_into(&gpu_scene, &View::of(&scene), &mut frame).unwrap();
        assert_eq!(frame.triangle, want.triangle, "{backend}: the frame after is right");
        assert_no_messages(&renderer);
    }
}
