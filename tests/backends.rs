//! The three backends against each other, and closed meshes on every backend.
//!
//! - compute vs cpu: the same algorithm written twice (GLSL and Rust), so the visible
//!   triangle must match at every pixel, and colors within 1/255 (the CPU shades in f64).
//! - compute vs pipeline: the driver's rasterizer (llvmpipe, on lavapipe) is the oracle for
//!   coverage. On fill-rule scenes the triangle ids must be identical. On real-looking
//!   scenes a pixel may differ only where Vulkan lets implementations differ: a centre
//!   within rounding distance of an edge (sub-pixel snapping), or two surfaces tied in
//!   depth to within interpolation precision; and colors within 2/255 on 99.9 % of pixels.

mod common;

use common::*;
use glam::{DVec3, Mat4, Vec3};
use tilelight::compare::compare;
use tilelight::scene::{LightKind, Mesh, Object, Scene};
use tilelight::Backend;
use tilelight::Frame;

fn example(name: &str, width: u32, height: u32) -> Scene {
    let path = format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"));
    let mut scene = tilelight::scene::load(path.as_ref()).unwrap();
    (scene.width, scene.height) = (width, height);
    scene
}

/// An example with its lights' shadows off: the lecture's model, which every backend draws
/// (the pipeline backend has no shadows; with them compute and cpu differ at outlines).
fn example_without_shadows(name: &str, width: u32, height: u32) -> Scene {
    let mut scene = example(name, width, height);
    scene.remove_shadows();
    scene
}

/// Pixels where the two renders show different triangles (or one shows background).
fn coverage_differences(a: &Frame, b: &Frame) -> Vec<(u32, u32)> {
    (0..a.height)
        .flat_map(|y| (0..a.width).map(move |x| (x, y)))
        .filter(|&(x, y)| a.triangle_at(x, y) != b.triangle_at(x, y))
        .collect()
}

/// A closed, bumpy sphere of `segments` × `segments / 2` quads, written as an OBJ with
/// shared vertices and no normals (so they are generated, area-weighted), like a scan.
fn bumpy_obj(segments: u32) -> String {
    let rings = segments / 2;
    let bump = |theta: f64, phi: f64| {
        1.0 + 0.08 * (5.0 * phi).sin() * (4.0 * theta).sin() + 0.04 * (11.0 * phi + 3.0 * theta).cos()
    };
    let mut obj = String::from("# a bumpy closed sphere\n");
    obj.push_str(&format!("v 0 {} 0\n", bump(0.0, 0.0)));
    for r in 1..rings {
        let theta = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..segments {
            let phi = std::f64::consts::TAU * s as f64 / segments as f64;
            let k = bump(theta, phi);
            obj.push_str(&format!(
                "v {} {} {}\n",
                k * theta.sin() * phi.cos(),
                k * theta.cos(),
                -k * theta.sin() * phi.sin()
            ));
        }
    }
    obj.push_str(&format!("v 0 {} 0\n", -bump(std::f64::consts::PI, 0.0)));
    let bottom = 2 + (rings - 1) * segments;
    let v = |r: u32, s: u32| 2 + (r - 1) * segments + s % segments; // 1-based OBJ index
    for s in 0..segments {
        obj.push_str(&format!("f 1 {} {}\n", v(1, s), v(1, s + 1)));
        obj.push_str(&format!("f {} {} {}\n", v(rings - 1, s), bottom, v(rings - 1, s + 1)));
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            obj.push_str(&format!("f {} {} {} {}\n", v(r, s), v(r + 1, s), v(r + 1, s + 1), v(r, s + 1)));
        }
    }
    obj
}

/// The bumpy sphere as a scene: 2 000+ triangles, lit by every kind of light.
fn bumpy_scene(dir: &std::path::Path, width: u32, height: u32) -> Scene {
    std::fs::write(dir.join("bumpy.obj"), bumpy_obj(48)).unwrap();
    let scene = format!(
        r#"
        [output]
        width = {width}
        height = {height}
        background = [0.1, 0.3, 0.1]
        [camera]
        eye = [0.5, 0.8, 3.2]
        fov_y = 45.0
        [[light]]
        type = "ambient"
        ambient = [0.15, 0.15, 0.15]
        [[light]]
        type = "point"
        position = [2.0, 2.0, 2.0]
        diffuse = [8.0, 8.0, 8.0]
        specular = [8.0, 8.0, 8.0]
        [[light]]
        type = "directional"
        direction = [-1.0, -0.3, -0.5]
        diffuse = [0.4, 0.3, 0.3]
        [[light]]
        type = "spot"
        position = [0.0, 3.0, 0.0]
        direction = [0.0, -1.0, 0.0]
        cutoff = 180.0
        exponent = 3.0
        diffuse = [2.0, 2.0, 3.0]
        [[object]]
        mesh = "bumpy.obj"
        [object.material]
        ambient = [0.8, 0.5, 0.3]
        diffuse = [0.8, 0.5, 0.3]
        specular = [0.5, 0.5, 0.5]
        shininess = 24.0
        "#
    );
    std::fs::write(dir.join("bumpy.toml"), scene).unwrap();
    tilelight::scene::load(&dir.join("bumpy.toml")).unwrap()
}

/// A fan of long, thin slivers from one apex: many shared edges a fraction of a pixel apart.
fn sliver_scene(width: u32, height: u32) -> Scene {
    let mut scene = ambient_scene(width, height);
    let material = flat_color(&mut scene, [0.9, 0.6, 0.3]);
    let n = 400;
    let mut positions = vec![Vec3::new(-2.6, -1.9, 0.0)];
    for k in 0..=n {
        let a = k as f32 / n as f32 * std::f32::consts::FRAC_PI_2;
        positions.push(Vec3::new(-2.6 + 5.5 * a.cos(), -1.9 + 4.0 * a.sin(), 0.0));
    }
    let indices = (0..n).map(|k| [0, k + 1, k + 2]).collect();
    scene.objects.push(Object {
        cull_back_faces: false,
        mesh: mesh(positions, indices, material),
        model: Mat4::IDENTITY,
    });
    scene
}

/// 25 overlapping quads at different depths and angles, each its own color.
fn layers_scene(width: u32, height: u32) -> Scene {
    let mut scene = ambient_scene(width, height);
    for k in 0..25 {
        let f = k as f32 / 25.0;
        let material = flat_color(&mut scene, [f, 1.0 - f, 0.5 + 0.5 * (7.0 * f).sin()]);
        let model = Mat4::from_translation(Vec3::new(0.3 * (5.0 * f).sin(), 0.2 * (3.0 * f).cos(), -1.0 + 2.0 * f))
            * Mat4::from_rotation_z(f * 3.0)
            * Mat4::from_rotation_x(0.3 * (f - 0.5))
            * Mat4::from_scale(Vec3::new(1.2, 0.5, 1.0))
            * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
        scene.objects.push(Object { cull_back_faces: false, mesh: Mesh::plane(material), model });
    }
    scene
}

fn near_plane_scene(width: u32, height: u32) -> Scene {
    parse(&format!(
        r#"
        [output]
        width = {width}
        height = {height}
        background = [0.0, 0.0, 1.0]
        [camera]
        eye = [0.0, 0.0, 0.0]
        target = [0.0, -0.2, -1.0]
        fov_y = 60.0
        [[light]]
        type = "point"
        position = [1.0, 1.0, -3.0]
        diffuse = [4.0, 4.0, 4.0]
        specular = [4.0, 4.0, 4.0]
        [[object]]
        shape = "plane"
        translate = [0.0, -1.0, 0.0]
        scale = 50.0
        [object.material]
        specular = [0.5, 0.5, 0.5]
        shininess = 8.0
        [[object]]
        shape = "cube"
        translate = [0.6, -0.6, -0.2]
        rotate = [10.0, 30.0, 0.0]
        scale = 0.5
        "#
    ))
}

/// World-space corners of triangle `t` (f64, from the scene's own data).
fn triangle_world(scene: &Scene, t: u32) -> [DVec3; 3] {
    let mut base = 0;
    for object in &scene.objects {
        let count = object.mesh.indices.len() as u32;
        if t < base + count {
            let tri = object.mesh.indices[(t - base) as usize];
            return tri.map(|i| object.model.as_dmat4().transform_point3(object.mesh.positions[i as usize].as_dvec3()));
        }
        base += count;
    }
    panic!("no triangle {t}");
}

/// True when pixel (x, y) shows triangle `t` at a point within 0.01° of a spot light's
/// cutoff: there the spec is discontinuous, and backends that round cos θ differently
/// may legitimately fall on different sides.
fn on_a_cone_edge(scene: &Scene, t: u32, x: u32, y: u32) -> bool {
    let c = scene.camera;
    let cam = TestCamera::new(
        c.eye.as_dvec3().to_array(),
        c.target.as_dvec3().to_array(),
        c.up.as_dvec3().to_array(),
        c.fov_y_deg as f64,
        scene.width,
        scene.height,
    );
    let [a, b, cc] = triangle_world(scene, t);
    let n = (b - a).cross(cc - a);
    let Some(p) = cam.hit_plane(x, y, n, n.dot(a)) else { return false };
    scene.lights.iter().any(|l| match l.kind {
        LightKind::Spot { position, direction, cutoff_deg, .. } => {
            let theta = direction.as_dvec3().dot((p - position.as_dvec3()).normalize()).clamp(-1.0, 1.0).acos();
            (theta.to_degrees() - cutoff_deg as f64).abs() < 0.01
        }
        _ => false,
    })
}

fn assert_compute_matches_cpu(name: &str, scene: &Scene) {
    let cpu = render_with(Backend::Cpu, scene);
    let gpu = render_with(Backend::Compute, scene);
    assert_frame_matches_cpu(name, scene, &gpu, &cpu);
    // The tile path's other variant (per pixel of a tile where the device's default is per
    // column, or the reverse) is held to the same reference, and to the very same frame.
    let other = render_other_tile_path(scene);
    assert_frame_matches_cpu(&format!("{name}, the other tile path"), scene, &other, &cpu);
    assert!(
        other.rgb == gpu.rgb && other.triangle == gpu.triangle && other.depth == gpu.depth,
        "{name}: the tile path's variants differ"
    );
}

fn assert_frame_matches_cpu(name: &str, scene: &Scene, gpu: &Frame, cpu: &Frame) {
    let differ = coverage_differences(gpu, cpu);
    if exact_device() {
        assert!(
            differ.is_empty(),
            "{name}: {} pixels differ in coverage, first {:?}",
            differ.len(),
            &differ[..differ.len().min(5)]
        );
    }
    for &(x, y) in &differ {
        let (a, b) = (gpu.triangle_at(x, y), cpu.triangle_at(x, y));
        assert!(explained(scene, x, y, a, b), "{name}: pixel ({x}, {y}) compute {a:?}, cpu {b:?}");
    }
    for y in 0..gpu.height {
        for x in 0..gpu.width {
            let (g, c) = (gpu.pixel(x, y), cpu.pixel(x, y));
            let diff = g.iter().zip(c).map(|(&a, b)| a.abs_diff(b)).max().unwrap();
            if diff > 1 && gpu.triangle_at(x, y) == cpu.triangle_at(x, y) {
                let t = gpu.triangle_at(x, y).expect("the background differs by at most 1/255");
                assert!(on_a_cone_edge(scene, t, x, y), "{name}: pixel ({x}, {y}): compute {g:?}, cpu {c:?}");
            }
        }
    }
    assert!(gpu.triangle.iter().any(|&t| t != tilelight::constants::NO_TRIANGLE), "{name}: nothing drawn");
}

#[test]
fn compute_and_cpu_agree_on_every_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = [
        ("lecture, shadows off", example_without_shadows("lecture.toml", 400, 300)),
        ("cornell box", example("cornell-box.toml", 256, 256)),
        ("scanned bunny", example("bunny.toml", 320, 240)),
        ("pixel grid", pixel_grid_scene(96, 64, false)),
        ("jittered grid", pixel_grid_scene(96, 64, true)),
        ("slivers", sliver_scene(160, 120)),
        ("layers", layers_scene(160, 120)),
        ("near plane", near_plane_scene(160, 120)),
        ("vertex on the near plane", near_vertex_scene()),
        ("guard band", guard_band_scene()),
        ("bumpy OBJ", bumpy_scene(dir.path(), 160, 120)),
        // A dataset frame, most of it background, at a size that is no multiple of the
        // shading segments (8 pixels): rows end inside segments.
        ("one sphere on a background", {
            let mut scene = tilelight::bench::suite::coverage(0.05);
            (scene.width, scene.height) = (203, 157);
            scene
        }),
        ("bumpy OBJ, back faces culled", {
            let mut scene = bumpy_scene(dir.path(), 160, 120);
            scene.objects[0].cull_back_faces = true;
            scene
        }),
    ];
    for (name, scene) in &scenes {
        assert_compute_matches_cpu(name, scene);
    }
}

/// Setup rasterizes the small triangles that need no clipping itself and lists the others
/// (to clip, or large) for the large setup: a frame with all of them (a bumpy mesh of
/// small triangles, some culled as back faces, on a floor that reaches behind the eye, and
/// a wall larger than the small path takes) takes both passes and matches the cpu
/// backend, whose setup is one loop over every triangle.
#[test]
fn setups_two_passes_split_the_triangles_and_match_the_cpu_backend() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bumpy.obj"), bumpy_obj(48)).unwrap();
    let text = r#"
        [output]
        width = 160
        height = 120
        [camera]
        eye = [0.5, 0.8, 3.2]
        fov_y = 45.0
        [[light]]
        type = "point"
        position = [2.0, 2.0, 2.0]
        diffuse = [8.0, 8.0, 8.0]
        [[object]]
        mesh = "bumpy.obj"
        cull_back_faces = true
        [[object]]
        shape = "plane"
        translate = [0.0, -1.0, 0.0]
        scale = 50.0
        [[object]]
        shape = "cube"
        translate = [-1.5, 0.0, -3.0]
        scale = 3.0
        "#;
    std::fs::write(dir.path().join("split.toml"), text).unwrap();
    let scene = tilelight::scene::load(&dir.path().join("split.toml")).unwrap();
    assert_compute_matches_cpu("setup's two passes", &scene);
    // The same hits, depths and coverage counts (the shared renderers count them) as the
    // cpu backend's, bit for bit where the device rounds as the cpu does.
    let frame = render_with(Backend::Compute, &scene);
    let cpu = render_with(Backend::Cpu, &scene);
    if exact_device() {
        assert!(frame.triangle == cpu.triangle, "the visible triangles differ");
        assert!(frame.depth == cpu.depth, "the depths differ");
        assert!(frame.coverage == cpu.coverage, "the coverage counts differ");
    }
    assert!(frame.coverage.iter().any(|&c| c > 1), "no pixel covered twice: the counts were not made");
    let triangles = scene.triangle_count() as u64;
    let stats = frame.stats;
    assert!(stats.large_setup > 0 && stats.large_setup < triangles / 2, "{stats:?} of {triangles}");
    // Every primitive of the tile path came from the large setup's list (some listed ones
    // are small once clipped, or off screen), and more of them than the floor's two
    // triangles make: the box's faces, unclipped but large, took that route too.
    assert!(stats.tile_prims > 2 && stats.tile_prims <= stats.large_setup, "{stats:?}");
}

#[test]
fn compute_and_pipeline_coverage_is_identical_on_fill_rule_scenes() {
    // Shared edges, pixel centres exactly on edges and vertices exactly on pixel centres:
    // the fill rule alone decides, and the triangle ids must be identical.
    for (name, scene) in
        [("pixel grid", pixel_grid_scene(96, 64, false)), ("jittered grid", pixel_grid_scene(96, 64, true))]
    {
        let compute = render_with(Backend::Compute, &scene);
        let pipeline = render_with(Backend::Pipeline, &scene);
        let differ = coverage_differences(&compute, &pipeline);
        if exact_device() {
            assert!(
                differ.is_empty(),
                "{name}: {} pixels differ, first {:?}",
                differ.len(),
                &differ[..differ.len().min(5)]
            );
        }
        // On any device: a difference must be one Vulkan allows.
        for &(x, y) in &differ {
            let (a, b) = (compute.triangle_at(x, y), pipeline.triangle_at(x, y));
            assert!(explained(&scene, x, y, a, b), "{name}: pixel ({x}, {y}) compute {a:?}, pipeline {b:?}");
        }
    }
}

#[test]
fn compute_and_pipeline_differ_on_slivers_only_by_vertex_snapping() {
    // Vertices off the pixel grid: Vulkan fixes the sub-pixel precision but leaves the
    // rounding of a vertex to it to the implementation, so an edge may sit one sub-pixel
    // step (1/256 px) apart. A pixel may then go to the other of the two triangles that
    // share the edge, and only if its centre is that close to it; never to background.
    let scene = sliver_scene(160, 120);
    let compute = render_with(Backend::Compute, &scene);
    let pipeline = render_with(Backend::Pipeline, &scene);
    let differ = coverage_differences(&compute, &pipeline);
    for &(x, y) in &differ {
        let (a, b) = (compute.triangle_at(x, y), pipeline.triangle_at(x, y));
        let (Some(a), Some(b)) = (a, b) else { panic!("pixel ({x}, {y}): {a:?} vs {b:?}, a hole in one backend") };
        let probes = tilelight::cpu::probe(&scene, x, y);
        for t in [a, b] {
            let p = probes.iter().find(|p| p.triangle == t).expect("both triangles are near the pixel");
            assert!(
                p.edge_distance <= 1.0 / 256.0,
                "pixel ({x}, {y}): {:.5} px from triangle {t}'s edge",
                p.edge_distance
            );
        }
    }
    assert!(differ.len() * 100 < (scene.width * scene.height) as usize, "{} pixels differ", differ.len());
}

/// A coverage difference Vulkan allows: the centre lies within one sub-pixel step of an
/// edge of one of the two triangles (vertex snapping is the implementation's), or both
/// triangles cover it at depths a few ULPs apart (depth interpolation is too).
fn explained(scene: &Scene, x: u32, y: u32, a: Option<u32>, b: Option<u32>) -> bool {
    let probes = tilelight::cpu::probe(scene, x, y);
    let of = |t: Option<u32>| t.and_then(|t| probes.iter().find(|p| p.triangle == t));
    let near_edge = [a, b].iter().any(|&t| of(t).is_some_and(|p| p.edge_distance <= 1.0 / 256.0));
    let depth_tie = match (of(a), of(b)) {
        (Some(p), Some(q)) => p.covered && q.covered && p.depth.to_bits().abs_diff(q.depth.to_bits()) <= 8,
        _ => false,
    };
    near_edge || depth_tie
}

/// The lecture scene with its shadows: the same triangle at every pixel, and where a color
/// differs by more than 1/255 it is a penumbra, a value between the colors the cpu backend's
/// hard shadow puts within four pixels of it (the compute backend's 3 × 3 filter blends
/// lit and shadowed texels there).
#[test]
fn compute_and_cpu_agree_on_the_lecture_with_shadows_but_at_outlines() {
    let scene = example("lecture.toml", 400, 300);
    assert!(scene.has_shadows());
    let (gpu, cpu) = (render_with(Backend::Compute, &scene), render_with(Backend::Cpu, &scene));
    assert!(coverage_differences(&gpu, &cpu).is_empty() || !exact_device());
    // Every pixel over 1/255 lies between the cpu image's colors within 4 pixels of it
    // (a soft shadow edge against a hard one), the rule `bench --check` applies too.
    let outside = tilelight::compare::outside_neighbourhood(&gpu, &cpu, 4);
    assert_eq!(outside, 0, "{outside} pixels differ by more than the cpu's colors around them");
    // The outlines are thin: a few pixels wide along each shadow's edge.
    let outline =
        (0..gpu.rgb.len() / 3).filter(|&i| (0..3).any(|k| gpu.rgb[3 * i + k].abs_diff(cpu.rgb[3 * i + k]) > 1)).count();
    assert!(outline < gpu.rgb.len() / 3 / 100, "{outline} pixels differ");
}

/// True on lavapipe, whose float division is correctly rounded: there the compute and CPU
/// backends must agree bit for bit, and the driver's snapping matches on the grids. On
/// other devices (Vulkan allows 2.5 ULP division) a vertex may land one sub-pixel step
/// apart, and such differences must instead be explained.
fn exact_device() -> bool {
    device_driver().contains("llvmpipe")
}

#[test]
fn compute_and_pipeline_agree_on_real_looking_scenes() {
    let dir = tempfile::tempdir().unwrap();
    for (name, scene) in [
        ("lecture, shadows off", example_without_shadows("lecture.toml", 400, 300)),
        ("cornell box", example("cornell-box.toml", 256, 256)),
        ("scanned bunny", example("bunny.toml", 320, 240)),
        ("bumpy OBJ", bumpy_scene(dir.path(), 200, 150)),
        ("layers", layers_scene(160, 120)),
        ("near plane", near_plane_scene(160, 120)),
    ] {
        let compute = render_with(Backend::Compute, &scene);
        let pipeline = render_with(Backend::Pipeline, &scene);
        let differ = coverage_differences(&compute, &pipeline);
        for &(x, y) in &differ {
            let (a, b) = (compute.triangle_at(x, y), pipeline.triangle_at(x, y));
            assert!(explained(&scene, x, y, a, b), "{name}: pixel ({x}, {y}) compute {a:?}, pipeline {b:?}");
        }
        let c = compare(&compute, &pipeline);
        let within_two = c.pixels
            - (0..c.pixels)
                .filter(|&i| (0..3).any(|k| compute.rgb[3 * i + k].abs_diff(pipeline.rgb[3 * i + k]) > 2))
                .count();
        let share = within_two as f64 / c.pixels as f64;
        assert!(share >= 0.999, "{name}: only {:.4} % of pixels within 2/255 ({c:?})", 100.0 * share);
    }
}

#[test]
fn closed_meshes_show_no_background_inside_their_silhouette() {
    // Every backend: closed meshes in front of a green background. A pixel whose ray
    // passes well inside the mesh must show the mesh, never the background.
    let dir = tempfile::tempdir().unwrap();
    let bumpy = bumpy_scene(dir.path(), 160, 120);
    let mut sphere = ambient_scene(160, 120);
    sphere.background = Vec3::new(0.0, 1.0, 0.0);
    let red = flat_color(&mut sphere, [1.0, 0.0, 0.0]);
    sphere.objects.push(Object {
        cull_back_faces: false,
        mesh: Mesh::sphere(96, red),
        model: Mat4::from_scale(Vec3::splat(1.5)),
    });
    let cam = TestCamera::new([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, 160, 120);
    let bumpy_cam = TestCamera::new([0.5, 0.8, 3.2], [0.0; 3], [0.0, 1.0, 0.0], 45.0, 160, 120);
    for backend in Backend::ALL {
        for (scene, camera, inner_radius, background) in [
            // Inscribed polygons of 96 segments reach at least cos(π/48) of the radius.
            (&sphere, &cam, 1.5 * 0.99, [0u8, 255, 0]),
            // The bumps never go below 1 - 0.12.
            (&bumpy, &bumpy_cam, 0.86, [26, 77, 26]),
        ] {
            let out = render_with(backend, scene);
            let mut inside = 0;
            for y in 0..out.height {
                for x in 0..out.width {
                    if camera.hit_sphere(x, y, DVec3::ZERO, inner_radius).is_some() {
                        inside += 1;
                        assert!(out.triangle_at(x, y).is_some(), "{backend}: hole at ({x}, {y})");
                        assert_ne!(out.pixel(x, y), background, "{backend}: background at ({x}, {y})");
                    }
                }
            }
            assert!(inside > 1000, "{backend}: {inside}");
        }
    }
}

/// 200 000 tiny triangles (a few pixels each, some steep slivers) all inside one 16×16
/// tile, at scattered depths: every one must reach the raster. No shader loop's trip count
/// grows with the triangles per tile (llvmpipe cuts any loop off after 65 535 iterations),
/// so compute and cpu agree exactly, ids and coverage counts.
#[test]
fn two_hundred_thousand_triangles_in_one_tile_match_the_cpu_backend() {
    let (w, h) = (64u32, 64u32);
    let mut scene = ambient_scene(w, h);
    let materials: Vec<u32> =
        (0..8).map(|i| flat_color(&mut scene, [(i % 2) as f32, ((i / 2) % 2) as f32, (i / 4) as f32])).collect();
    let tan = (22.5f64).to_radians().tan();
    let (half_y, half_x) = (5.0 * tan, 5.0 * tan);
    let mut seed = 2024u32;
    let mut rand = || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f64 / (1u32 << 24) as f64
    };
    let mut mesh = Mesh::default();
    let n = 200_000u32;
    for k in 0..n {
        // A corner inside the tile of pixels 16..32, the other two within a few pixels.
        let (x, y) = (16.0 + 16.0 * rand(), 16.0 + 16.0 * rand());
        let steep = k % 5 == 0;
        let (dx, dy) = if steep { (0.3 * rand(), 4.0 * rand()) } else { (3.0 * rand(), 3.0 * rand()) };
        let z = -(rand() as f32);
        let corner = |sx: f64, sy: f64| {
            let (sx, sy) = (sx.clamp(16.0, 31.99), sy.clamp(16.0, 31.99));
            Vec3::new(world_at(sx, w, half_x), -world_at(sy, h, half_y), z)
        };
        let base = mesh.positions.len() as u32;
        mesh.positions.extend([corner(x, y), corner(x + dx, y), corner(x, y + dy)]);
        mesh.normals.extend([Vec3::Z; 3]);
        mesh.indices.push([base, base + 1, base + 2]);
        mesh.tri_material.push(materials[k as usize % materials.len()]);
    }
    scene.objects.push(Object { cull_back_faces: false, mesh, model: Mat4::IDENTITY });
    let gpu = render_with(Backend::Compute, &scene);
    let cpu = render_with(Backend::Cpu, &scene);
    let covered: u64 = cpu.coverage.iter().map(|&c| c as u64).sum();
    assert!(covered > 100_000, "the triangles cover pixel centres: {covered}");
    assert_eq!(gpu.coverage, cpu.coverage, "every triangle reached the raster");
    assert_eq!(gpu.triangle, cpu.triangle);
    assert_eq!(gpu.rgb, cpu.rgb);
}

/// A lit scene for the degenerate-triangle tests: default camera (eye at z = 5, fov 45°),
/// a directional and a point light, one shiny material.
fn lit_scene(width: u32, height: u32) -> Scene {
    let mut scene = Scene { width, height, background: Vec3::new(0.1, 0.1, 0.15), ..Scene::default() };
    scene.add_material(tilelight::scene::Material {
        ambient: Vec3::new(0.2, 0.2, 0.2),
        diffuse: Vec3::new(0.7, 0.5, 0.3),
        specular: Vec3::new(0.4, 0.4, 0.4),
        shininess: 16.0,
        ..tilelight::scene::DEFAULT_MATERIAL
    });
    let light = |kind, level: f32| tilelight::scene::Light {
        kind,
        ambient: Vec3::splat(0.1),
        diffuse: Vec3::splat(level),
        specular: Vec3::splat(level),
        range: None,
        shadows: None,
    };
    scene.lights = vec![
        light(LightKind::Directional { direction: Vec3::new(-0.3, -0.4, -1.0).normalize() }, 0.6),
        light(LightKind::Point { position: Vec3::new(1.0, 1.5, 3.0) }, 6.0),
    ];
    scene
}

/// `lit_scene`'s material and lights, written again for the formula.
fn lit_scene_model() -> (TestMaterial, [TestLight; 2]) {
    let m = TestMaterial { ka: DVec3::splat(0.2), kd: DVec3::new(0.7, 0.5, 0.3), ks: DVec3::splat(0.4), alpha: 16.0 };
    let light = |level: f64| (DVec3::splat(0.1), DVec3::splat(level), DVec3::splat(level));
    let ((ia, id, is), (pa, pd, ps)) = (light(0.6), light(6.0));
    let lights = [
        TestLight::Directional { dir: DVec3::new(-0.3, -0.4, -1.0), ia, id, is },
        TestLight::Point { pos: DVec3::new(1.0, 1.5, 3.0), ia: pa, id: pd, is: ps },
    ];
    (m, lights)
}

/// The rule of docs/lighting-model.md, in f64, on the scene's own coordinates.
fn is_degenerate([a, b, c]: [DVec3; 3]) -> bool {
    let n = (b - a).cross(c - a);
    let mut len2 = [(b - a).length_squared(), (c - b).length_squared(), (a - c).length_squared()];
    len2.sort_by(f64::total_cmp);
    n.length_squared() <= 1e-6 * len2[0] * len2[1]
}

/// `count` triangles of 40 to 160 pixels along, scattered over `lit_scene`'s view at
/// depths 0 to −1 in random directions, each with random unit vertex normals (mostly
/// toward the camera): `corners(k, rand, centre, along, across, length)` places the
/// corners of triangle `k` from its centre, its unit direction along and across, and its
/// length.
fn scattered_triangles(
    w: u32,
    h: u32,
    count: usize,
    seed: u32,
    corners: impl Fn(usize, &mut dyn FnMut() -> f64, DVec3, DVec3, DVec3, f64) -> [DVec3; 3],
) -> Mesh {
    let half_y = 5.0 * (22.5f64).to_radians().tan();
    let px = 2.0 * half_y / h as f64; // world units per pixel at z = 0
    let mut seed = seed;
    let mut rand = move || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f64 / (1u32 << 24) as f64
    };
    let mut mesh = Mesh::default();
    for k in 0..count {
        let centre =
            DVec3::new((rand() - 0.5) * 2.2 * half_y * w as f64 / h as f64, (rand() - 0.5) * 2.2 * half_y, -rand());
        let angle = rand() * std::f64::consts::TAU;
        let along = DVec3::new(angle.cos(), angle.sin(), 0.3 * (rand() - 0.5)).normalize();
        let across = DVec3::new(-angle.sin(), angle.cos(), 0.0);
        let length = (40.0 + 120.0 * rand()) * px;
        let c = corners(k, &mut rand, centre, along, across, length);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(c.map(|c| c.as_vec3()));
        for _ in 0..3 {
            mesh.normals.push(DVec3::new(rand() - 0.5, rand() - 0.5, rand() + 0.2).normalize().as_vec3());
        }
        mesh.indices.push([base, base + 1, base + 2]);
        mesh.tri_material.push(0);
    }
    mesh
}

/// Thin triangles that are not degenerate (the largest sine 10⁻³ to 10⁻²) and thinner
/// ones that are by the rule (10⁻⁴ to 10⁻³), their corners' normals far apart, in every
/// direction: compute (f32) and cpu (f64) shade them alike. A thin triangle's plane, and so
/// the point where the camera ray meets it, is ill-conditioned: f32 errors in it grow as
/// 1 / sine, and across a triangle a fraction of a pixel wide the corner weights swing from
/// 0 to 1. Before the degenerate rule reached 10⁻³, and before the camera ray came from
/// the camera's axes rather than the inverse view-projection, 51 of these pixels differed
/// by more than 1/255 (at most 49/255) on lavapipe; now none does. The bound below leaves
/// room for devices that round f32 otherwise.
#[test]
fn thin_triangles_with_diverging_normals_shade_alike_on_compute_and_cpu() {
    let (w, h) = (256u32, 192u32);
    let mut scene = lit_scene(w, h);
    let mesh = scattered_triangles(w, h, 3000, 7, |k, rand, centre, along, across, length| {
        let s = if k % 2 == 0 { 10f64.powf(-3.0 + rand()) } else { 10f64.powf(-4.0 + rand()) };
        [centre, centre + along * length, centre + along * (0.3 + 0.4 * rand()) * length + across * (s * length / 4.0)]
    });
    scene.objects.push(Object { cull_back_faces: false, mesh, model: Mat4::IDENTITY });
    let cpu = render_with(Backend::Cpu, &scene);
    let compute = render_with(Backend::Compute, &scene);
    assert_eq!(compute.triangle, cpu.triangle);
    let covered: Vec<usize> = (0..cpu.triangle.len()).filter(|&i| cpu.triangle[i] != u32::MAX).collect();
    let regular = covered.iter().filter(|&&i| !is_degenerate(triangle_world(&scene, cpu.triangle[i]))).count();
    assert!(
        covered.len() >= 1000 && regular >= 300,
        "{} pixels covered, {regular} by regular triangles",
        covered.len()
    );
    let worst = |i: usize| (0..3).map(|k| compute.rgb[3 * i + k].abs_diff(cpu.rgb[3 * i + k])).max().unwrap();
    let over_one = covered.iter().filter(|&&i| worst(i) > 1).count();
    let max = covered.iter().map(|&i| worst(i)).max().unwrap();
    assert!(
        max <= 3 && over_one * 200 <= covered.len(),
        "{over_one} of {} pixels over 1/255, at most {max}",
        covered.len()
    );
}

/// Slivers within 1e-4 of a line, thick enough after snapping to cover a pixel centre now
/// and then, plus triangles with two and three coincident corners, all with random unit
/// vertex normals: every backend shades each covered pixel by the degenerate-triangle rule
/// (as its longest edge), so they agree, and no pixel is NaN-black.
#[test]
fn degenerate_triangles_shade_alike_on_every_backend() {
    let (w, h) = (256u32, 192u32);
    let mut scene = lit_scene(w, h);
    let mesh = scattered_triangles(w, h, 4000, 99, |k, rand, centre, along, across, length| {
        // The third corner off the line by s · length / 4: the largest sine, at that
        // corner, is then about s (1e-5 .. 8e-5).
        let s = 1e-5 + 7e-5 * rand();
        match k % 10 {
            0 => [centre, centre + along * length, centre + along * length], // two coincident
            1 => [centre, centre, centre],                                   // three coincident
            _ => [centre, centre + along * length, centre + along * (0.5 * length) + across * (s * length / 4.0)],
        }
    });
    scene.objects.push(Object { cull_back_faces: false, mesh, model: Mat4::IDENTITY });
    let cpu = render_with(Backend::Cpu, &scene);
    let compute = render_with(Backend::Compute, &scene);
    let pipeline = render_with(Backend::Pipeline, &scene);
    let covered: Vec<usize> = (0..cpu.triangle.len()).filter(|&i| cpu.triangle[i] != u32::MAX).collect();
    assert!(
        covered.iter().all(|&i| is_degenerate(triangle_world(&scene, cpu.triangle[i]))),
        "every covering triangle is degenerate by the rule"
    );
    assert!(covered.len() >= 50, "the slivers cover pixel centres: {}", covered.len());
    assert_eq!(compute.triangle, cpu.triangle);
    let worst =
        |a: &Frame, b: &Frame, i: usize| (0..3).map(|k| a.rgb[3 * i + k].abs_diff(b.rgb[3 * i + k])).max().unwrap();
    for &i in &covered {
        assert!(
            worst(&compute, &cpu, i) <= 1,
            "pixel {i}: compute {:?} cpu {:?}",
            compute.pixel(i as u32 % w, i as u32 / w),
            cpu.pixel(i as u32 % w, i as u32 / w)
        );
        if pipeline.triangle[i] == cpu.triangle[i] {
            assert!(
                worst(&pipeline, &cpu, i) <= 1,
                "pixel {i}: pipeline {:?} cpu {:?}",
                pipeline.pixel(i as u32 % w, i as u32 / w),
                cpu.pixel(i as u32 % w, i as u32 / w)
            );
        }
    }
    // Lit, not NaN-black: the ambient term alone is 0.2 · 0.1 + 0.2 · 0.1.
    assert!(covered.iter().all(|&i| cpu.rgb[3 * i..3 * i + 3].iter().all(|&c| c >= 9)));
}

/// Vertex normals of zero length: the interpolated normal has no direction, so the
/// triangle's own normal shades it, on every backend, as the formula says.
#[test]
fn zero_length_vertex_normals_shade_with_the_triangle_normal() {
    let (w, h) = (64u32, 48u32);
    let mut scene = lit_scene(w, h);
    // A quad facing the camera, tilted about y; every vertex normal zero.
    let corners =
        [Vec3::new(-1.5, -1.0, 0.3), Vec3::new(1.5, -1.0, -0.3), Vec3::new(1.5, 1.0, -0.3), Vec3::new(-1.5, 1.0, 0.3)];
    let mesh = Mesh {
        positions: corners.to_vec(),
        normals: vec![Vec3::ZERO; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        tri_material: vec![0, 0],
        ..Default::default()
    };
    scene.objects.push(Object { cull_back_faces: false, mesh, model: Mat4::IDENTITY });
    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize().as_dvec3();
    let cam = TestCamera::new([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, w, h);
    let (m, lights) = lit_scene_model();
    for backend in [Backend::Compute, Backend::Pipeline, Backend::Cpu] {
        let out = render_with(backend, &scene);
        let mut checked = 0;
        for y in 0..h {
            for x in 0..w {
                if !interior(&out, x, y) {
                    continue;
                }
                let p = cam.hit_plane(x, y, n, n.dot(corners[0].as_dvec3())).unwrap();
                assert_close(out.pixel(x, y), phong(p, n, cam.eye, m, &lights), &format!("{backend} ({x}, {y})"));
                checked += 1;
            }
        }
        assert!(checked > 500, "{backend}: {checked} pixels");
    }
}

/// Two-sided lighting lights the side of the triangle the eye sees: the shading normal is
/// flipped onto it by the triangle's own normal, not by its own sign against the view
/// vector (which is ill-conditioned along every silhouette). A quad facing the camera has
/// vertex normals that lean so far that they face away from the eye over its lower part.
/// Wound either way, or with the normals reversed, it shades the same, by the formula with
/// the leaning normal turned to the camera's side.
#[test]
fn two_sided_lighting_lights_the_side_the_eye_sees() {
    let (w, h) = (64u32, 48u32);
    let lean = Vec3::new(0.0, -0.99, 0.14).normalize();
    let corners =
        [Vec3::new(-1.5, -1.8, 0.0), Vec3::new(1.5, -1.8, 0.0), Vec3::new(1.5, 1.8, 0.0), Vec3::new(-1.5, 1.8, 0.0)];
    let cam = TestCamera::new([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, w, h);
    let (m, lights) = lit_scene_model();
    let cases = [
        ("wound toward the eye", [[0, 1, 2], [0, 2, 3]], lean),
        ("wound away from the eye", [[0, 2, 1], [0, 3, 2]], lean),
        ("normals reversed", [[0, 1, 2], [0, 2, 3]], -lean),
    ];
    for (case, indices, normal) in cases {
        let mut scene = lit_scene(w, h);
        let mesh = Mesh {
            positions: corners.to_vec(),
            normals: vec![normal; 4],
            indices: indices.to_vec(),
            tri_material: vec![0, 0],
            ..Default::default()
        };
        scene.objects.push(Object { cull_back_faces: false, mesh, model: Mat4::IDENTITY });
        for backend in [Backend::Compute, Backend::Pipeline, Backend::Cpu] {
            let out = render_with(backend, &scene);
            let (mut checked, mut old_rule_differs) = (0, 0);
            for y in 0..h {
                for x in 0..w {
                    if !interior(&out, x, y) {
                        continue;
                    }
                    let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
                    // The eye is on the +z side, where `lean` points.
                    let expected = phong_lit_side(p, lean.as_dvec3(), cam.eye, m, &lights);
                    assert_close(out.pixel(x, y), expected, &format!("{case}, {backend} ({x}, {y})"));
                    // What flipping by the normal's own sign against the view vector gives.
                    let by_view = phong(p, lean.as_dvec3(), cam.eye, m, &lights);
                    if quantize(by_view).iter().zip(quantize(expected)).any(|(&a, b)| a.abs_diff(b) > 2) {
                        old_rule_differs += 1;
                    }
                    checked += 1;
                }
            }
            assert!(checked > 1000, "{case}, {backend}: {checked} pixels");
            assert!(old_rule_differs > 200, "{case}, {backend}: the rules differ on only {old_rule_differs} pixels");
        }
    }
}

/// Ten million triangles (the benchmark's largest scaling scene, a grid of spheres at
/// 1920×1080): the compute path keeps every array within the device's binding limits and
/// draws exactly what the cpu backend draws.
#[test]
fn ten_million_triangles_render_as_on_the_cpu() {
    let scene = tilelight::bench::suite::scaling_triangles(10_000_000);
    assert!(scene.triangle_count() >= 9_900_000, "{}", scene.triangle_count());
    let cpu = render_with(Backend::Cpu, &scene);
    let compute = render_with(Backend::Compute, &scene);
    let covered = cpu.triangle.iter().filter(|&&t| t != u32::MAX).count();
    assert!(covered * 2 > cpu.triangle.len(), "the spheres fill the image: {covered}");
    let differ: Vec<usize> = (0..cpu.triangle.len()).filter(|&i| compute.triangle[i] != cpu.triangle[i]).collect();
    let first: Vec<(usize, u32, u32)> =
        differ.iter().take(5).map(|&i| (i, compute.triangle[i], cpu.triangle[i])).collect();
    assert!(differ.is_empty(), "{} pixels differ in triangle id, e.g. (pixel, compute, cpu) {first:?}", differ.len());
    // Colors: within 1/255 but for a handful of pixels (6 of 2 073 600 when this was
    // written), where a triangle a fraction of a pixel across near a sphere's pole leaves
    // f32 barycentrics less precise than the cpu backend's f64.
    let off =
        (0..cpu.triangle.len()).filter(|&i| (0..3).any(|k| cpu.rgb[3 * i + k].abs_diff(compute.rgb[3 * i + k]) > 1));
    let off = off.count();
    assert!(off * 100_000 < cpu.triangle.len(), "{off} pixels differ by more than 1/255");
}

/// The suite's coverage scenes cover the share of the image their formula says (within
/// 1 % of the image: the UV sphere's outline lies a little inside the sphere's), on the
/// cpu backend at 256² (the share does not depend on the size), and `empty` shows nothing.
#[test]
fn the_coverage_scenes_cover_their_share_of_the_image() {
    for share in [0.0, 0.05, 0.25, 0.6] {
        let mut scene = tilelight::bench::suite::coverage(share);
        assert_eq!((scene.width, scene.height), (1024, 1024));
        (scene.width, scene.height) = (256, 256);
        let frame = render_with(Backend::Cpu, &scene);
        let hit = frame.triangle.iter().filter(|&&t| t != tilelight::constants::NO_TRIANGLE).count();
        let covered = hit as f64 / frame.triangle.len() as f64;
        assert!((covered - share as f64).abs() <= 0.01, "share {share}: covered {covered}");
    }
}

/// Shading follows coverage: the compute backend shades only the segments (8 pixels) that
/// show a triangle, and stores what a miss gets everywhere else. Every output of a frame
/// that is mostly background, at an odd size, with and without 2 × 2 samples, equals the
/// cpu backend's at the background pixels (those with no triangle in their 3 × 3
/// neighbourhood): the color, depth, normals, the linear color and the albedo.
#[test]
fn the_background_around_a_shaded_object_is_the_cpu_backends() {
    let mut scene = tilelight::bench::suite::coverage(0.05);
    (scene.width, scene.height) = (61, 45);
    let outputs = tilelight::FrameOutputs {
        surface: true,
        planes: tilelight::planes::PlaneSet::of(&tilelight::planes::PlaneId::all().collect::<Vec<_>>()),
        ..Default::default()
    };
    for ssaa in [1, 2] {
        let frames: Vec<Frame> = [Backend::Compute, Backend::Cpu]
            .into_iter()
            .map(|backend| {
                let options = tilelight::RendererOptions { backend, validation: backend != Backend::Cpu, device: None };
                let mut renderer = tilelight::Renderer::new(&options).unwrap();
                renderer.set_ssaa(ssaa).unwrap();
                renderer.set_outputs(outputs).unwrap();
                let uploaded = renderer.upload(&scene).unwrap();
                let frame = renderer.render(&uploaded, &tilelight::View::of(&scene)).unwrap();
                assert!(renderer.take_messages().is_empty(), "{backend}: validation messages");
                frame
            })
            .collect();
        let (gpu, cpu) = (&frames[0], &frames[1]);
        let mut background = 0;
        for y in 0..gpu.height {
            for x in 0..gpu.width {
                // With samples, a pixel next to the object may hold some of its samples:
                // only pixels whose neighbours show nothing either are all background.
                let near = |f: &Frame| {
                    (y.saturating_sub(1)..(y + 2).min(f.height))
                        .any(|v| (x.saturating_sub(1)..(x + 2).min(f.width)).any(|u| f.triangle_at(u, v).is_some()))
                };
                if near(gpu) || near(cpu) {
                    continue;
                }
                background += 1;
                let i = (y * gpu.width + x) as usize;
                assert_eq!(gpu.pixel(x, y), cpu.pixel(x, y), "ssaa {ssaa}: color at ({x}, {y})");
                assert_eq!(gpu.eye_depth[i], cpu.eye_depth[i], "ssaa {ssaa}: eye depth at ({x}, {y})");
                assert_eq!(
                    gpu.normals[3 * i..3 * i + 3],
                    cpu.normals[3 * i..3 * i + 3],
                    "ssaa {ssaa}: normal at ({x}, {y})"
                );
                for id in tilelight::planes::PlaneId::all() {
                    let n = id.plane().channels as usize;
                    let (g, c) = (gpu.plane(id), cpu.plane(id));
                    assert_eq!(
                        g[n * i..n * i + n],
                        c[n * i..n * i + n],
                        "ssaa {ssaa}: {} at ({x}, {y})",
                        id.plane().name
                    );
                }
            }
        }
        assert!(background > gpu.triangle.len() / 2, "ssaa {ssaa}: mostly background");
    }
}

/// The compute backend shades only the segments (8 pixels of a row) that show a
/// triangle, give or take a triangle's bounding box: every segment with a hit, few more,
/// and none at all for a frame with nothing in view.
#[test]
fn shading_covers_the_segments_that_show_a_triangle_and_few_more() {
    const SEGMENT: usize = tilelight::constants::SEGMENT_PIXELS as usize;
    for share in [0.0, 0.05, 0.6] {
        let mut scene = tilelight::bench::suite::coverage(share);
        (scene.width, scene.height) = (203, 157);
        let frame = render_with(Backend::Compute, &scene);
        // Segments are SEGMENT pixels of a row, the last of a row cut off at its end.
        let hit = frame
            .triangle
            .chunks(frame.width as usize)
            .flat_map(|row| row.chunks(SEGMENT))
            .filter(|s| s.iter().any(|&t| t != tilelight::constants::NO_TRIANGLE))
            .count() as u64;
        let shaded = frame.stats.shaded_segments;
        assert!(shaded >= hit && shaded as f64 <= 1.1 * hit as f64 + 40.0, "share {share}: {shaded} shaded, {hit} hit");
        if share == 0.0 {
            assert_eq!(shaded, 0);
        }
    }
}
