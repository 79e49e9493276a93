//! Limits from the arithmetic (src/scene/limits.rs): a scene or view on the far side of one
//! is refused before rendering, naming the limit; on the near side it renders right, with
//! compute and cpu agreeing.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use tilelight::scene::limits::{MAX_COORDINATE, MAX_DEPTH_RATIO};
use tilelight::scene::{Scene, View};
use tilelight::Backend;

fn sphere_scene(camera: &str, object: &str) -> String {
    format!(
        "[output]\nwidth = 64\nheight = 48\n[camera]\n{camera}\n[[object]]\nshape = \"sphere\"\n{object}\n\
         [[light]]\ntype = \"ambient\"\nambient = [0.2, 0.2, 0.2]\n[[light]]\ntype = \"directional\"\n\
         direction = [-0.3, -0.5, -1.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [0.5, 0.5, 0.5]\n"
    )
}

fn load(text: &str) -> Result<Scene, String> {
    tilelight::scene::parse(text, std::path::Path::new("limit.toml")).map_err(|e| e.to_string())
}

/// Renders on compute and cpu: the sphere is there and the two agree within 1/255.
fn renders_right(scene: &Scene) {
    let cpu = render_with(Backend::Cpu, scene);
    let compute = render_with(Backend::Compute, scene);
    let hit = cpu.triangle.iter().filter(|&&t| t != u32::MAX).count();
    assert!(hit > 200, "the sphere is in view: {hit} pixels");
    assert_eq!(compute.triangle, cpu.triangle);
    let worst = (0..cpu.rgb.len()).map(|i| cpu.rgb[i].abs_diff(compute.rgb[i])).max().unwrap();
    assert!(worst <= 1, "compute and cpu differ by {worst}/255");
    let lit = cpu.rgb.chunks(3).zip(&cpu.triangle).filter(|(c, &t)| t != u32::MAX && c.iter().any(|&v| v > 40)).count();
    assert!(2 * lit > hit, "lit, not black: {lit} of {hit}");
}

fn validated_renderer(backend: Backend) -> tilelight::Renderer {
    tilelight::Renderer::new(&tilelight::RendererOptions { backend, validation: backend != Backend::Cpu, device: None })
        .unwrap()
}

#[test]
fn far_over_near_up_to_2_to_the_20() {
    let at_limit = format!("eye = [0.0, 0.0, 4.0]\nnear = 0.001\nfar = {}", 0.001 * MAX_DEPTH_RATIO);
    renders_right(&load(&sphere_scene(&at_limit, "")).unwrap());
    let beyond = "eye = [0.0, 0.0, 4.0]\nnear = 1e-7\nfar = 100.0";
    let e = load(&sphere_scene(beyond, "")).unwrap_err();
    assert!(e.contains("limit.toml:7:") && e.contains("far / near") && e.contains("2^20"), "{e}");
}

#[test]
fn world_coordinates_up_to_2_to_the_30() {
    // A sphere of radius 2^27 seen from 4 radii: every coordinate within the limit.
    let r = (1u64 << 27) as f32;
    let near_side = sphere_scene(
        &format!("eye = [0.0, 0.0, {}]\nnear = {}\nfar = {}", 4.0 * r, 0.5 * r, 8.0 * r),
        &format!("scale = {r}"),
    );
    renders_right(&load(&near_side).unwrap());
    for (object, what) in
        [("translate = [0.0, 0.0, 2e10]", "object coordinates of 1e10 and more"), ("scale = 1e38", "a scale of 1e38")]
    {
        let e = load(&sphere_scene("eye = [0.0, 0.0, 4.0]", object)).unwrap_err();
        assert!(
            e.contains("object[0]") && e.contains("2^30") && e.contains(&MAX_COORDINATE.to_string()),
            "{what}: {e}"
        );
    }
    let e = load(&sphere_scene("eye = [0.0, 0.0, 4e9]\nfar = 1e10\nnear = 1e5", "")).unwrap_err();
    assert!(e.contains("camera.eye") && e.contains("2^30"), "{e}");
    // Scenes made in code meet the same check at upload, on every backend.
    let mut scene = load(&sphere_scene("eye = [0.0, 0.0, 4.0]", "")).unwrap();
    scene.objects[0].model = glam::Mat4::from_scale(Vec3::splat(1e38));
    for backend in [Backend::Cpu, Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated_renderer(backend);
        let e = renderer.upload(&scene).err().expect("refused").to_string();
        assert!(e.contains("object 0") && e.contains("2^30"), "{backend}: {e}");
        assert!(renderer.take_messages().is_empty());
    }
}

#[test]
fn pixel_rays_must_be_resolvable_in_f32() {
    // The camera backs off as the field of view narrows, so the sphere fills the view.
    let camera = |fov: f64| {
        let d = 1.5 / (fov.to_radians() / 2.0).tan();
        format!("eye = [0.3, 0.2, {d}]\nfov_y = {fov}\nnear = {}\nfar = {}", d * 0.5, d * 2.0)
    };
    renders_right(&load(&sphere_scene(&camera(0.01), "")).unwrap());
    for fov in [0.001, 1e-6] {
        let scene = load(&sphere_scene(&camera(fov), "")).unwrap();
        let e = View::of(&scene).check().unwrap_err().to_string();
        assert!(e.contains("2^-20") && e.contains("fov_y"), "fov {fov}: {e}");
        for backend in [Backend::Cpu, Backend::Compute] {
            let mut renderer = validated_renderer(backend);
            let gpu_scene = renderer.upload(&scene).unwrap();
            assert!(renderer.render(&gpu_scene, &View::of(&scene)).is_err(), "{backend}: fov {fov} refused");
            assert!(renderer.take_messages().is_empty());
        }
    }
    // The fov_y of 1e-20 of the reliability report: refused as well.
    let mut view = View::of(&load(&sphere_scene("eye = [0.0, 0.0, 4.0]", "")).unwrap());
    view.camera.fov_y_deg = 1e-20;
    assert!(view.check().unwrap_err().to_string().contains("2^-20"));
}

/// The device's buffer limits, checked before any GPU work: a scene whose arrays exceed
/// what the device binds as one storage buffer, and an image whose per-pixel buffers or
/// attachments exceed what it binds or allocates at once, are refused with the limit.
#[test]
fn device_buffer_limits_are_checked_up_front() {
    let mut compute = validated_renderer(Backend::Compute);
    let info = compute.context().unwrap().info().clone();
    // A sphere of 4096 segments: 16.8 M triangles.
    let scene = load(&sphere_scene("eye = [0.0, 0.0, 4.0]", "segments = 4096")).unwrap();
    let max_triangles = (info.max_storage_buffer_range as u64 / 12).min(info.max_texel_buffer_elements as u64 / 3);
    if (scene.triangle_count() as u64) > max_triangles {
        let e = compute.upload(&scene).err().expect("refused").to_string();
        assert!(e.contains(&format!("at most {max_triangles} triangles")) && e.contains("`Backend::Cpu`"), "{e}");
    }
    // The largest image side every backend accepts, 16384²: per-pixel buffers of 8 bytes
    // (2 GiB) beyond a 128 MiB binding, or attachments beyond one allocation.
    let small = load(&sphere_scene("eye = [0.0, 0.0, 4.0]", "")).unwrap();
    let view = View { width: 16384, height: 16384, ..View::of(&small) };
    if 8 * view.pixels() > info.max_storage_buffer_range as u64 {
        let gpu_scene = compute.upload(&small).unwrap();
        let Err(e) = compute.render(&gpu_scene, &view) else { panic!("compute rendered 16384²") };
        let e = e.to_string();
        assert!(e.contains("visibility") && e.contains(&info.max_storage_buffer_range.to_string()), "{e}");
    }
    let mut pipeline = validated_renderer(Backend::Pipeline);
    if 16 * view.pixels() > info.max_allocation_size {
        let gpu_scene = pipeline.upload(&small).unwrap();
        let Err(e) = pipeline.render(&gpu_scene, &view) else { panic!("pipeline rendered 16384²") };
        let e = e.to_string();
        assert!(e.contains("16384x16384") && e.contains("render a smaller image"), "{e}");
    }
    let messages = [compute.take_messages(), pipeline.take_messages()].concat();
    assert!(messages.is_empty(), "{messages:#?}");
}

/// The largest image, 16384², renders on the cpu backend (the GPU backends refuse it on
/// lavapipe, above): a plane filling the view under a point light, every pixel covered
/// and a grid of pixels, corners included, as the formula says at the ray's hit point.
#[test]
fn the_largest_image_renders_on_the_cpu_backend() {
    let side = tilelight::scene::MAX_EXTENT;
    let mut scene = parse(
        "[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45.0\n\
         [[object]]\nshape = \"plane\"\nrotate = [90.0, 0.0, 0.0]\nscale = 2.0\n\
         [object.material]\nambient = [0.1, 0.1, 0.1]\ndiffuse = [0.8, 0.6, 0.4]\nspecular = [0.5, 0.5, 0.5]\nshininess = 8.0\n\
         [[light]]\ntype = \"point\"\nposition = [0.5, 0.25, 1.5]\nambient = [0.5, 0.5, 0.5]\n\
         diffuse = [2.0, 2.0, 2.0]\nspecular = [1.0, 1.0, 1.0]\n",
    );
    (scene.width, scene.height) = (side, side);
    let start = std::time::Instant::now();
    let out = render_with(Backend::Cpu, &scene);
    eprintln!("16384² on cpu: {:.1} s", start.elapsed().as_secs_f64());
    assert_eq!((out.width, out.height, out.rgb.len()), (side, side, 3 * side as usize * side as usize));
    assert!(out.triangle.iter().all(|&t| t != u32::MAX), "a pixel missed the plane");
    let cam = TestCamera::new([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, side, side);
    let m = TestMaterial { ka: DVec3::splat(0.1), kd: DVec3::new(0.8, 0.6, 0.4), ks: DVec3::splat(0.5), alpha: 8.0 };
    let lights = [TestLight::Point {
        pos: DVec3::new(0.5, 0.25, 1.5),
        ia: DVec3::splat(0.5),
        id: DVec3::splat(2.0),
        is: DVec3::splat(1.0),
    }];
    let samples: Vec<u32> = (0..side).step_by(127).chain([side - 1]).collect();
    for &y in &samples {
        for &x in &samples {
            let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
            assert_close(out.pixel(x, y), phong(p, DVec3::Z, cam.eye, m, &lights), &format!("pixel ({x}, {y})"));
        }
    }
}

/// The base scene of the reliability report with a ground plane of `scale` and the
/// camera's `near`.
fn ground_scene(scale: f64, near: f64) -> String {
    format!(
        "[output]\nwidth = 128\nheight = 96\n[camera]\neye = [2.4, 1.9, 4.2]\ntarget = [0.0, 0.5, 0.0]\nnear = {near}\n\
         [[light]]\ntype = \"ambient\"\nambient = [0.2, 0.2, 0.2]\n[[light]]\ntype = \"point\"\n\
         position = [0.0, 3.0, 1.0]\ndiffuse = [6.0, 6.0, 6.0]\n[[object]]\nshape = \"plane\"\nscale = {scale}\n\
         [[object]]\nshape = \"sphere\"\ntranslate = [0.0, 0.8, 0.0]\nscale = 0.5\n"
    )
}

/// Within the reach limit a huge ground plane is drawn where the geometry puts it: every
/// pixel whose ray meets the plane (well inside its edges, before the far plane) shows the
/// plane or the sphere,
/// and compute and cpu agree.
fn the_ground_is_everywhere_below_the_horizon(scale: f64, near: f64) {
    let scene = load(&ground_scene(scale, near)).unwrap();
    let cpu = render_with(Backend::Cpu, &scene);
    let compute = render_with(Backend::Compute, &scene);
    assert_eq!(compute.triangle, cpu.triangle, "scale {scale}, near {near}");
    let cam = TestCamera::new([2.4, 1.9, 4.2], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], 45.0, 128, 96);
    let mut ground = 0;
    for y in 0..96 {
        for x in 0..128 {
            // Well inside the plane's edges, and nearer than the far plane (100).
            let on_plane = cam
                .hit_plane(x, y, DVec3::Y, 0.0)
                .filter(|p| p.x.abs().max(p.z.abs()) < 0.5 * scale && (*p - cam.eye).dot(cam.forward) < 99.0);
            if on_plane.is_some() {
                assert!(cpu.triangle_at(x, y).is_some(), "scale {scale}, near {near}: ({x}, {y}) shows nothing");
                ground += 1;
            }
        }
    }
    assert!(ground > 3000, "{ground} pixels see the plane");
}

/// A ground plane far larger than the view: drawn right up to 2^24 · near along the view
/// (scale 1.2 · 10⁶ with near 0.1; scale 3 · 10⁶ with near 1), refused beyond it with the
/// object, the limit and the near value to use, at the camera's line; a view made in code
/// meets the same check on every backend. (Scale 3 · 10⁶ with near 0.1 drew no plane on
/// compute and cpu, and 10⁹ drew plane behind the camera on cpu.)
#[test]
fn objects_reach_at_most_2_to_the_24_near_along_the_view() {
    the_ground_is_everywhere_below_the_horizon(1.2e6, 0.1);
    the_ground_is_everywhere_below_the_horizon(3e6, 1.0);
    for scale in [3e6, 1e9] {
        let e = load(&ground_scene(scale, 0.1)).unwrap_err();
        assert!(
            e.starts_with("limit.toml:7: camera.near: object 0 reaches")
                && e.contains("more than 2^24 · near")
                && e.contains("raise near to at least"),
            "{scale}: {e}"
        );
    }
    let mut scene = load(&ground_scene(3e5, 0.1)).unwrap();
    scene.objects[0].model = glam::Mat4::from_scale(Vec3::splat(3e6));
    for backend in [Backend::Cpu, Backend::Compute, Backend::Pipeline] {
        let mut renderer = validated_renderer(backend);
        let gpu_scene = renderer.upload(&scene).unwrap();
        let e = renderer.render(&gpu_scene, &View::of(&scene)).unwrap_err().to_string();
        assert!(e.contains("object 0 reaches") && e.contains("2^24 · near"), "{backend}: {e}");
        assert!(renderer.take_messages().is_empty());
    }
}
