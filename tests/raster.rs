//! Coverage, clipping, orientation, depth and determinism. Every test runs on the compute
//! and CPU backends, and all but the coverage count (which the graphics pipeline does not
//! report) on the pipeline backend too.

mod common;

use common::*;
use glam::{DVec3, Mat4, Vec3};
use tilelight::scene::{Mesh, Object};
use tilelight::Backend;

fn shared_edges_cover_every_pixel_exactly_once(backend: Backend) {
    // A grid whose vertices sit on pixel centres and whose edges (diagonals included) run
    // through pixel centres, where the fill rule decides; then a jittered one (arbitrary
    // slopes). Both fill the screen: every pixel centre must be covered exactly once.
    for jitter in [false, true] {
        let scene = pixel_grid_scene(96, 64, jitter);
        let out = render_with(backend, &scene);
        for y in 0..out.height {
            for x in 0..out.width {
                let n = out.coverage[out.index(x, y)];
                assert_eq!(n, 1, "jitter={jitter}: pixel ({x}, {y}) covered {n} times");
            }
        }
    }
}

fn ground_plane_through_the_camera_is_clipped_at_the_near_plane(backend: Backend) {
    // Two huge triangles under the camera, with vertices far behind it.
    let (w, h) = (64u32, 48u32);
    let out = render_toml_with(
        backend,
        &format!(
            r#"
        [output]
        width = {w}
        height = {h}
        background = [0.0, 0.0, 1.0]
        [camera]
        eye = [0.0, 0.0, 0.0]
        target = [0.0, -0.2, -1.0]
        fov_y = 60.0
        near = 0.1
        far = 1000.0
        [[light]]
        type = "directional"
        direction = [0.3, -1.0, -0.5]
        diffuse = [0.8, 0.8, 0.8]
        [[object]]
        shape = "plane"
        translate = [0.0, -1.0, 0.0]
        scale = 100.0
        [object.material]
        ambient = [0.0, 0.0, 0.0]
        diffuse = [1.0, 0.5, 0.25]
        "#
        ),
    );
    let cam = TestCamera::new([0.0; 3], [0.0, -0.2, -1.0], [0.0, 1.0, 0.0], 60.0, w, h);
    let m = TestMaterial { ka: DVec3::ZERO, kd: DVec3::new(1.0, 0.5, 0.25), ks: DVec3::ZERO, alpha: 0.0 };
    let lights = [TestLight::Directional {
        dir: DVec3::new(0.3, -1.0, -0.5),
        ia: DVec3::ZERO,
        id: DVec3::splat(0.8),
        is: DVec3::ZERO,
    }];
    let (mut ground, mut sky) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            match cam.hit_plane(x, y, DVec3::Y, -1.0) {
                Some(p) if (p - cam.eye).length() < 50.0 => {
                    assert!(out.triangle_at(x, y).is_some(), "pixel ({x}, {y}) should see the ground");
                    assert_close(
                        out.pixel(x, y),
                        phong(p, DVec3::Y, cam.eye, m, &lights),
                        &format!("ground ({x}, {y})"),
                    );
                    ground += 1;
                }
                None => {
                    assert_eq!(out.pixel(x, y), [0, 0, 255], "pixel ({x}, {y}) should be sky");
                    sky += 1;
                }
                _ => {}
            }
        }
    }
    assert!(ground > 1000 && sky > 100, "ground {ground}, sky {sky}");
}

/// Renders one red triangle on the plane y = -1 and checks that the pixels whose ray
/// clearly hits it are red and those clearly off it are black. Returns the hits.
fn check_clipped_triangle(backend: Backend, tri: [Vec3; 3], near: f32, min_depth: f64) -> usize {
    let scene = clipped_triangle_scene(tri, near);
    let (w, h) = (scene.width, scene.height);
    let out = render_with(backend, &scene);
    let cam = TestCamera::new([0.0; 3], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], 90.0, w, h);
    let t: Vec<DVec3> = tri.iter().map(|v| v.as_dvec3()).collect();
    let mut hits = 0;
    for y in 0..h {
        for x in 0..w {
            let Some(p) = cam.hit_plane(x, y, DVec3::Y, -1.0) else {
                assert!(out.triangle_at(x, y).is_none());
                continue;
            };
            // Inside test in the XZ plane, with a margin to stay off the edges.
            let e = |a: DVec3, b: DVec3| (b.x - a.x) * (p.z - a.z) - (b.z - a.z) * (p.x - a.x);
            let s = [e(t[0], t[1]), e(t[1], t[2]), e(t[2], t[0])];
            let depth = -p.z; // distance along the view axis
            let margin = 0.05 * depth.max(1.0);
            let inside = s.iter().all(|&v| v < -margin) || s.iter().all(|&v| v > margin);
            // Clearly outside: clearly on the inner side of one edge and the outer side of another.
            let outside = s.iter().any(|&v| v > margin) && s.iter().any(|&v| v < -margin);
            if inside && depth > min_depth {
                assert_eq!(out.pixel(x, y), [255, 0, 0], "pixel ({x}, {y}) is on the triangle");
                hits += 1;
            } else if outside {
                assert_eq!(out.pixel(x, y), [0, 0, 0], "pixel ({x}, {y}) is off the triangle");
            }
        }
    }
    hits
}

fn triangle_with_a_vertex_behind_the_camera(backend: Backend) {
    // From in front of the camera to behind it: clipping must keep the visible part.
    let tri = [Vec3::new(-3.0, -1.0, -4.0), Vec3::new(3.0, -1.0, -4.0), Vec3::new(0.0, -1.0, 6.0)];
    let hits = check_clipped_triangle(backend, tri, 0.5, 0.6);
    assert!(hits > 200, "{hits}");
}

fn triangle_with_a_vertex_exactly_on_the_near_plane(backend: Backend) {
    // With near = 1 and the camera at the origin, z = -1 maps to clip z = 0 exactly. The
    // clipper keeps that vertex and also emits the same point as an intersection: the
    // repeat must be dropped, or its zero-length edge would reject every pixel.
    let hits = check_clipped_triangle(backend, NEAR_VERTEX_TRIANGLE, 1.0, 1.1);
    assert!(hits > 100, "{hits}");
}

fn image_orientation_plus_y_up_plus_x_right(backend: Backend) {
    let (w, h) = (64u32, 64u32);
    let mut scene = ambient_scene(w, h);
    let red = flat_color(&mut scene, [1.0, 0.0, 0.0]);
    let green = flat_color(&mut scene, [0.0, 1.0, 0.0]);
    for (material, at) in [(red, Vec3::new(1.2, 0.0, 0.0)), (green, Vec3::new(0.0, 1.2, 0.0))] {
        scene.objects.push(Object {
            cull_back_faces: false,
            mesh: Mesh::cube(material),
            model: Mat4::from_scale_rotation_translation(Vec3::splat(0.3), Default::default(), at),
        });
    }
    let out = render_with(backend, &scene);
    let cam = TestCamera::new([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, w, h);
    let (rx, ry) = cam.project(DVec3::new(1.2, 0.0, 0.3));
    let (gx, gy) = cam.project(DVec3::new(0.0, 1.2, 0.3));
    assert!(rx > w as f64 * 0.75 && (ry - h as f64 / 2.0).abs() < 1.0);
    assert!(gy < h as f64 * 0.25 && (gx - w as f64 / 2.0).abs() < 1.0);
    assert_eq!(out.pixel(rx as u32, ry as u32), [255, 0, 0], "+X is to the right");
    assert_eq!(out.pixel(gx as u32, gy as u32), [0, 255, 0], "+Y is up");
    assert_eq!(out.pixel(w - 1 - rx as u32, ry as u32), [0, 0, 0], "nothing mirrored to the left");
    assert_eq!(out.pixel(gx as u32, h - 1 - gy as u32), [0, 0, 0], "nothing mirrored to the bottom");
}

fn nearer_triangle_wins_and_ties_go_to_the_lower_index(backend: Backend) {
    let (w, h) = (32u32, 32u32);
    let mut scene = ambient_scene(w, h);
    let colors = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let materials: Vec<u32> = colors.iter().map(|&c| flat_color(&mut scene, c)).collect();
    let quad = |z: f32| {
        vec![Vec3::new(-3.0, -3.0, z), Vec3::new(3.0, -3.0, z), Vec3::new(3.0, 3.0, z), Vec3::new(-3.0, 3.0, z)]
    };
    // Object 0: green at z = 0 (triangles 0, 1); object 1: blue at z = 0, coplanar (2, 3);
    // object 2: red behind at z = -1 (4, 5). Green must win everywhere: same depth as
    // blue but lower index, nearer than red.
    for (material, z) in [(materials[1], 0.0), (materials[2], 0.0), (materials[0], -1.0)] {
        scene.objects.push(Object {
            cull_back_faces: false,
            mesh: mesh(quad(z), vec![[0, 1, 2], [0, 2, 3]], material),
            model: Mat4::IDENTITY,
        });
    }
    let out = render_with(backend, &scene);
    for y in 0..h {
        for x in 0..w {
            assert_eq!(out.pixel(x, y), [0, 255, 0], "pixel ({x}, {y})");
            assert!(out.triangle_at(x, y).unwrap() < 2);
            if backend != Backend::Pipeline {
                assert_eq!(out.coverage[out.index(x, y)], 3);
            }
        }
    }
}

fn same_png_bytes_on_every_run(backend: Backend) {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/lecture.toml")).unwrap();
    let mut scene =
        tilelight::scene::parse(&text, concat!(env!("CARGO_MANIFEST_DIR"), "/examples/lecture.toml").as_ref()).unwrap();
    scene.width = 160;
    scene.height = 120;
    if backend == Backend::Pipeline {
        scene.remove_shadows(); // it draws none; the other two draw the example as it is
    }
    let a = render_with(backend, &scene);
    let b = render_with(backend, &scene);
    let png = |o| tilelight::output::encode_png(o, "x.png".as_ref()).unwrap();
    assert_eq!(a.triangle, b.triangle);
    assert_eq!(png(&a), png(&b));
    assert!(a.triangle.iter().any(|&t| t != tilelight::constants::NO_TRIANGLE));
}

fn many_triangles_in_one_tile(backend: Backend) {
    // 3000 tiny overlapping triangles in one 16×16 tile: nothing overflows or drops; the
    // nearest (the last, at the front) is visible where they all overlap.
    let (w, h) = (32u32, 32u32);
    let mut scene = ambient_scene(w, h);
    let back = flat_color(&mut scene, [0.0, 0.0, 1.0]);
    let front = flat_color(&mut scene, [1.0, 1.0, 0.0]);
    let n = 3000u32;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let mut tri_material = Vec::new();
    for k in 0..n {
        let z = -2.0 + k as f32 / n as f32; // later triangles are nearer
        positions.extend([Vec3::new(-1.9, -0.1, z), Vec3::new(-0.1, -0.1, z), Vec3::new(-1.0, 1.9, z)]);
        indices.push([3 * k, 3 * k + 1, 3 * k + 2]);
        tri_material.push(if k == n - 1 { front } else { back });
    }
    let normals = vec![Vec3::Z; positions.len()];
    scene.objects.push(Object {
        cull_back_faces: false,
        mesh: Mesh { positions, normals, indices, tri_material, ..Default::default() },
        model: Mat4::IDENTITY,
    });
    let out = render_with(backend, &scene);
    let cam = TestCamera::new([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, w, h);
    let (x, y) = cam.project(DVec3::new(-1.0, 0.5, -1.0));
    assert_eq!(out.triangle_at(x as u32, y as u32), Some(n - 1));
    assert_eq!(out.pixel(x as u32, y as u32), [255, 255, 0]);
    if backend != Backend::Pipeline {
        assert_eq!(out.coverage[out.index(x as u32, y as u32)], n);
    }
}

fn geometry_far_beyond_the_guard_band_is_clipped_not_lost(backend: Backend) {
    // A ground plane 20 000 units wide seen from just above it, with a tiny near plane: the
    // vertices that near-plane clipping makes project some 10^8 pixels off screen, far
    // outside the 2^20-pixel guard band, and must be clipped again in clip space (without
    // that, fixed-point coordinates would overflow and the shared diagonal would move).
    // Its two triangles have different colours, so the diagonal x = -z must land where the
    // camera model puts it. Pixels nearer than the far plane show the ground, the rest the sky.
    let scene = guard_band_scene();
    let (w, h) = (scene.width, scene.height);
    let out = render_with(backend, &scene);
    let cam = TestCamera::new([0.0, 0.01, 0.0], [0.3, -0.1, -1.0], [0.0, 1.0, 0.0], 60.0, w, h);
    let (mut ground, mut sky) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let hit = cam.hit_plane(x, y, DVec3::Y, 0.0);
            let depth = hit.map(|p| (p - cam.eye).dot(cam.forward)).unwrap_or(f64::INFINITY);
            if depth > 19.0 && depth < 21.0 {
                continue; // at the far plane
            }
            let Some(p) = hit.filter(|_| depth < 19.0) else {
                assert_eq!(out.pixel(x, y), [0, 0, 255], "pixel ({x}, {y}) is sky or beyond the far plane");
                sky += 1;
                continue;
            };
            // Triangle 0 holds the corner (1, 0, 1): the side x + z > 0 of the diagonal.
            let side = (p.x + p.z) / (p - cam.eye).length();
            if side.abs() < 0.02 {
                continue; // on the diagonal
            }
            let want = if side > 0.0 { [255, 0, 0] } else { [0, 255, 0] };
            assert_eq!(out.pixel(x, y), want, "pixel ({x}, {y}) at {p:?}");
            ground += 1;
        }
    }
    assert!(ground > 500 && sky > 300, "ground {ground}, sky {sky}");
}

fn back_faces_are_culled_only_when_asked(backend: Backend) {
    // Two planes (front side +Y), the left one with cull_back_faces. From above both show
    // their fronts; from below both show their backs, and only the right one is drawn.
    let scene = |eye_y: f64| {
        parse(&format!(
            r#"
            [output]
            width = 64
            height = 48
            background = [0.0, 0.0, 1.0]
            [camera]
            eye = [0.0, {eye_y}, 0.0]
            target = [0.0, 0.0, 0.0]
            up = [0.0, 0.0, -1.0]
            [[light]]
            type = "ambient"
            ambient = [1.0, 1.0, 1.0]
            [[object]]
            shape = "plane"
            translate = [-1.2, 0.0, 0.0]
            cull_back_faces = true
            [object.material]
            ambient = [1.0, 0.0, 0.0]
            [[object]]
            shape = "plane"
            translate = [1.2, 0.0, 0.0]
            [object.material]
            ambient = [0.0, 1.0, 0.0]
            "#
        ))
    };
    for (eye_y, left) in [(4.0, [255, 0, 0]), (-4.0, [0, 0, 255])] {
        let out = render_with(backend, &scene(eye_y));
        let cam = TestCamera::new([0.0, eye_y, 0.0], [0.0; 3], [0.0, 0.0, -1.0], 45.0, 64, 48);
        let (lx, ly) = cam.project(DVec3::new(-1.2, 0.0, 0.0));
        let (rx, ry) = cam.project(DVec3::new(1.2, 0.0, 0.0));
        assert_eq!(out.pixel(lx as u32, ly as u32), left, "left plane seen from y = {eye_y}");
        assert_eq!(out.pixel(rx as u32, ry as u32), [0, 255, 0], "right plane seen from y = {eye_y}");
    }

    // A closed cube seen from outside: culling its back faces must leave exactly the
    // triangles that were visible anyway (were the facing test inverted, the inside would show).
    let mut cube = parse("[[light]]\ntype = \"ambient\"\nambient = [1.0, 1.0, 1.0]\n[[object]]\nshape = \"cube\"\nrotate = [20.0, 30.0, 0.0]\n");
    let plain = render_with(backend, &cube);
    cube.objects[0].cull_back_faces = true;
    let culled = render_with(backend, &cube);
    assert_eq!(plain.triangle, culled.triangle);
    assert!(plain.triangle.iter().any(|&t| t != tilelight::constants::NO_TRIANGLE));
}

on_backends!(compute: Compute, cpu: Cpu; [
    shared_edges_cover_every_pixel_exactly_once,
    ground_plane_through_the_camera_is_clipped_at_the_near_plane,
    triangle_with_a_vertex_behind_the_camera,
    triangle_with_a_vertex_exactly_on_the_near_plane,
    image_orientation_plus_y_up_plus_x_right,
    nearer_triangle_wins_and_ties_go_to_the_lower_index,
    same_png_bytes_on_every_run,
    many_triangles_in_one_tile,
    geometry_far_beyond_the_guard_band_is_clipped_not_lost,
    back_faces_are_culled_only_when_asked,
]);
on_backends!(pipeline: Pipeline; [
    ground_plane_through_the_camera_is_clipped_at_the_near_plane,
    triangle_with_a_vertex_behind_the_camera,
    triangle_with_a_vertex_exactly_on_the_near_plane,
    image_orientation_plus_y_up_plus_x_right,
    nearer_triangle_wins_and_ties_go_to_the_lower_index,
    same_png_bytes_on_every_run,
    many_triangles_in_one_tile,
    geometry_far_beyond_the_guard_band_is_clipped_not_lost,
    back_faces_are_culled_only_when_asked,
]);
