//! Anti-aliasing (`--ssaa N`): N×N samples a pixel, box-filtered in linear color, on the
//! compute and cpu backends, checked against the coverage a known straight edge gives.

mod common;

use common::*;
use glam::{Mat4, Vec3};
use tilelight::scene::{Object, Scene};
use tilelight::Backend;
use tilelight::{Frame, FrameOutputs, Renderer, RendererOptions};

const W: u32 = 32;
const H: u32 = 24;
/// The column the edge crosses.
const COLUMN: u32 = 13;

/// A white quad (k_a = I_a = 1, so R = 1 exactly) on black, covering everything right
/// of the vertical line through `x_px` pixels from the image's left edge, at depth 3.
fn edge_scene(x_px: f64) -> Scene {
    let mut scene = ambient_scene(W, H);
    scene.background = Vec3::ZERO;
    scene.camera.eye = Vec3::new(0.0, 0.0, 3.0);
    scene.camera.target = Vec3::ZERO;
    scene.camera.fov_y_deg = 45.0;
    // On the plane z = 0, seen from z = 3 with a 45° vertical field of view.
    let half_width = 3.0 * (22.5f64).to_radians().tan() * W as f64 / H as f64;
    let x = (2.0 * x_px / W as f64 - 1.0) * half_width;
    let m = flat_color(&mut scene, [1.0, 1.0, 1.0]);
    let quad = [
        Vec3::new(x as f32, -10.0, 0.0),
        Vec3::new(10.0, -10.0, 0.0),
        Vec3::new(10.0, 10.0, 0.0),
        Vec3::new(x as f32, 10.0, 0.0),
    ];
    scene.objects.push(Object {
        mesh: mesh(quad.to_vec(), vec![[0, 1, 2], [0, 2, 3]], m),
        model: Mat4::IDENTITY,
        cull_back_faces: false,
    });
    scene
}

fn render_ssaa(backend: Backend, scene: &Scene, n: u32, outputs: FrameOutputs) -> Frame {
    let mut r = Renderer::new(&RendererOptions { backend, validation: backend != Backend::Cpu, device: None }).unwrap();
    r.set_ssaa(n).unwrap();
    r.set_outputs(outputs).unwrap();
    let uploaded = r.upload(scene).unwrap();
    let frame = r.render(&uploaded, &tilelight::scene::View::of(scene)).unwrap();
    let messages = r.take_messages();
    assert!(messages.is_empty(), "{backend}: {messages:#?}");
    frame
}

/// The edge through a pixel's middle covers half of it: with N = 2 and 4 half of its
/// samples, so it comes out at 50 % (128 of 255), within 1/N² of the true coverage. With
/// N = 3 the edge a third into the pixel covers 2/3 of it and of its samples. The pixels
/// either side are 0 and 255, and without SSAA the edge pixel is all or nothing.
#[test]
fn a_pixel_cut_by_a_straight_edge_is_its_covered_share() {
    for backend in [Backend::Compute, Backend::Cpu] {
        for (n, offset, share) in [(2u32, 0.5, 0.5), (3, 1.0 / 3.0, 2.0 / 3.0), (4, 0.5, 0.5)] {
            let scene = edge_scene(COLUMN as f64 + offset);
            let out = render_ssaa(backend, &scene, n, FrameOutputs { surface: true, ..FrameOutputs::default() });
            assert_eq!((out.width, out.height), (W, H));
            for y in 0..H {
                let got = out.pixel(COLUMN, y);
                let value = got[0] as f64 / 255.0;
                assert!(got.iter().all(|&c| c == got[0]), "{backend} N={n} ({COLUMN}, {y}): {got:?}");
                assert!(
                    (value - share).abs() <= 1.0 / (n * n) as f64 && (value - share).abs() <= 0.5 / 255.0 + 1e-9,
                    "{backend} N={n} ({COLUMN}, {y}): {value}, covered share {share}"
                );
                assert_eq!(out.pixel(COLUMN - 1, y), [0; 3], "{backend} N={n}: left of the edge");
                assert_eq!(out.pixel(COLUMN + 1, y), [255; 3], "{backend} N={n}: right of the edge");
                // Ids and depth are the centre sample's, (N/2, N/2) of the block, which
                // lies right of the edge here: the quad, at its own depth (3), not a mean
                // with the background's.
                assert!(out.triangle_at(COLUMN, y).is_some(), "{backend} N={n}: the centre sample's id");
                let depth = out.eye_depth[out.index(COLUMN, y)];
                assert!((depth - 3.0).abs() < 1e-5, "{backend} N={n}: depth {depth}, not averaged");
            }
        }
        // One sample a pixel: the pixel centre decides, all or nothing.
        let out = render_ssaa(backend, &edge_scene(COLUMN as f64 + 0.25), 1, FrameOutputs::default());
        assert_eq!(out.pixel(COLUMN, H / 2), [255; 3], "{backend}: centre inside");
    }
}

/// A lit scene with curved edges, shading and a spot cone: SSAA 2×2 on compute matches
/// the cpu backend's (ids exactly, colors within 1/255 but for the rare cone-edge or
/// silhouette sample), and its linear color output is the mean the 8-bit image rounds.
#[test]
fn ssaa_on_compute_matches_the_cpu_backend() {
    let scene = {
        let mut s =
            parse(&std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/lecture.toml")).unwrap());
        (s.width, s.height) = (120, 90);
        // Shadows off: with them the two differ along every outline (the compute backend's
        // filtered map against the cpu's rays; tests/shadows.rs), which is not what this checks.
        s.remove_shadows();
        s
    };
    let outputs = FrameOutputs::default().with(tilelight::planes::HDR);
    let compute = render_ssaa(Backend::Compute, &scene, 2, outputs);
    let cpu = render_ssaa(Backend::Cpu, &scene, 2, outputs);
    assert_eq!(compute.triangle, cpu.triangle);
    let over = compute.rgb.iter().zip(&cpu.rgb).filter(|(a, b)| a.abs_diff(**b) > 1).count();
    assert!(over * 1000 <= compute.rgb.len(), "{over} channels differ by more than 1/255");
    for (i, (&c, &h)) in compute.rgb.iter().zip(compute.plane(tilelight::planes::HDR)).enumerate() {
        let want = (h.clamp(0.0, 1.0) as f64 * 255.0).round_ties_even();
        assert!((c as f64 - want).abs() <= 1.0, "channel {i}: {c} from linear {h}");
    }
    // And it is not the one-sample image: edges changed.
    let single = render_ssaa(Backend::Compute, &scene, 1, FrameOutputs::default());
    let changed = single.rgb.iter().zip(&compute.rgb).filter(|(a, b)| a.abs_diff(**b) > 8).count();
    assert!(changed > 100, "SSAA changed only {changed} channels");
}

/// Every output plane (`tilelight::planes`), by its own resolve rule: the compute
/// backend's agrees with the cpu backend's at one sample a pixel and at 2×2, pixel by
/// pixel where both see the same triangle.
#[test]
fn every_plane_agrees_between_compute_and_cpu_with_and_without_ssaa() {
    use tilelight::planes::{PlaneId, PlaneSet};
    let mut scene =
        parse(&std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/lecture.toml")).unwrap());
    (scene.width, scene.height) = (96, 72);
    scene.remove_shadows();
    // Texture coordinates on every object, so that the `uv` plane has values to compare.
    for object in &mut scene.objects {
        object.mesh.uvs = object.mesh.positions.iter().map(|p| glam::Vec2::new(p.x + p.z, p.y) * 0.5 + 1.0).collect();
    }
    let all = FrameOutputs { planes: PlaneSet::of(&PlaneId::all().collect::<Vec<_>>()), ..FrameOutputs::default() };
    for n in [1, 2] {
        let compute = render_ssaa(Backend::Compute, &scene, n, all);
        let cpu = render_ssaa(Backend::Cpu, &scene, n, all);
        assert_eq!(compute.triangle, cpu.triangle, "ssaa {n}");
        for id in PlaneId::all() {
            let (name, c) = (id.plane().name, id.plane().channels as usize);
            let (a, b) = (compute.plane(id), cpu.plane(id));
            assert_eq!((a.len(), b.len()), (c * compute.triangle.len(), c * cpu.triangle.len()), "{name}");
            let worst = a.iter().zip(b).map(|(&a, &b)| (a - b).abs() / b.abs().max(1.0)).fold(0.0f32, f32::max);
            assert!(worst <= 1e-3, "{name} at ssaa {n}: compute and cpu differ by {worst} (relative)");
            assert!(b.iter().any(|&v| v > 0.0), "{name}: all zero, nothing compared");
        }
    }
}

#[test]
fn ssaa_is_refused_where_it_cannot_be_done() {
    let mut pipeline =
        Renderer::new(&RendererOptions { backend: Backend::Pipeline, validation: true, device: None }).unwrap();
    let e = pipeline.set_ssaa(2).unwrap_err().to_string();
    assert!(e.contains("`Renderer::set_ssaa`") && e.contains("compute or cpu"), "{e}");
    pipeline.set_ssaa(1).unwrap();
    let mut compute =
        Renderer::new(&RendererOptions { backend: Backend::Compute, validation: true, device: None }).unwrap();
    for n in [0, 5] {
        assert!(compute.set_ssaa(n).unwrap_err().to_string().contains("allowed 1 to 4"));
    }
    // On every backend the sample grid has at most 16 384 samples a side.
    let mut cpu = Renderer::new(&RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap();
    cpu.set_ssaa(2).unwrap();
    let mut big = edge_scene(10.0);
    (big.width, big.height) = (16384, 64);
    let uploaded = cpu.upload(&big).unwrap();
    let e = cpu.render(&uploaded, &tilelight::scene::View::of(&big)).expect_err("refused").to_string();
    assert!(e.contains("32768x128 samples") && e.contains("at most 16384 samples a side"), "{e}");
    // On lavapipe a binding holds 11 184 810 samples of linear color (12 bytes each):
    // 2048² at 4×4 is 8192² samples, far beyond it.
    compute.set_ssaa(4).unwrap();
    let mut scene = edge_scene(10.0);
    (scene.width, scene.height) = (2048, 2048);
    let max = compute.context().unwrap().info().max_storage_buffer_range as u64;
    if 8 * 8192 * 8192 > max {
        let uploaded = compute.upload(&scene).unwrap();
        let e = compute.render(&uploaded, &tilelight::scene::View::of(&scene)).expect_err("too large").to_string();
        assert!(e.contains("SSAA of 4 (`Renderer::set_ssaa`)") && e.contains("8192x8192"), "{e}");
    }
}
