//! Textures and vertex colours against their formulas (docs/lighting-model.md, "Textures
//! and vertex colours"): every expected value is computed here, from the texels, the
//! camera's rays and the sampler's definition, never from a renderer.

mod common;

use common::*;
use glam::{DVec2, DVec3, DVec4, Vec2, Vec3, Vec4};
use tilelight::scene::texture::{Filter, Sampler, Wrap};
use tilelight::scene::{Material, Object, Scene, Texture, TextureMap, DEFAULT_MATERIAL};
use tilelight::{Backend, Frame, FrameOutputs};

fn encode(c: f64) -> f64 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A texture of `w` × `h` made by `f(x, y)`, with `sampler`.
fn texture(w: u32, h: u32, sampler: Sampler, f: impl Fn(u32, u32) -> [u8; 4]) -> Texture {
    let texels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
    let mut t = Texture::from_texels("test texture", w, h, texels).unwrap();
    t.sampler = sampler;
    t
}

/// Deterministic texels of every byte value, so that the formulas see all of them.
fn noise(x: u32, y: u32) -> [u8; 4] {
    let h =
        |k: u32| ((x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663) ^ k.wrapping_mul(83_492_791)) >> 7) as u8;
    [h(1), h(2), h(3), 255]
}

const NEAREST: Sampler =
    Sampler { wrap_u: Wrap::Repeat, wrap_v: Wrap::Repeat, mag: Filter::Nearest, min: Filter::Nearest, mip: None };

/// The square [-1, 1]² at z = 0 facing +Z, its texture coordinates running over
/// [u0, u1] × [v0, v1] (v down the image: v0 at y = +1), lit by ambient light 1 only, with
/// k_a = 1 and the texture as k_d's map (which k_a takes too): each pixel shows the
/// texture's linear colour itself. The camera looks down −Z from `eye_z` with `fov` degrees.
fn textured_square(size: u32, t: Texture, uv0: [f32; 2], uv1: [f32; 2], eye_z: f32, fov: f32) -> Scene {
    let mut scene = ambient_scene(size, size);
    let texture = scene.add_texture(t);
    let material = scene.add_material(Material {
        ambient: Vec3::ONE,
        diffuse: Vec3::ZERO,
        diffuse_map: Some(TextureMap::new(texture)),
        ..DEFAULT_MATERIAL
    });
    let corners =
        [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)];
    let mut m = mesh(corners.to_vec(), vec![[0, 1, 2], [0, 2, 3]], material);
    let ([u0, v0], [u1, v1]) = (uv0, uv1);
    m.uvs = vec![Vec2::new(u0, v1), Vec2::new(u1, v1), Vec2::new(u1, v0), Vec2::new(u0, v0)];
    scene.objects.push(Object { mesh: m, model: glam::Mat4::IDENTITY, cull_back_faces: false });
    scene.camera.eye = Vec3::new(0.0, 0.0, eye_z);
    scene.camera.target = Vec3::ZERO;
    scene.camera.fov_y_deg = fov;
    scene
}

/// The texture coordinates (u, v) of the square's point (x, y) for `textured_square`.
fn square_uv(p: DVec3, uv0: [f32; 2], uv1: [f32; 2]) -> DVec2 {
    let s = (p.x + 1.0) / 2.0;
    let t = (1.0 - p.y) / 2.0;
    DVec2::new(uv0[0] as f64 + s * (uv1[0] - uv0[0]) as f64, uv0[1] as f64 + t * (uv1[1] - uv0[1]) as f64)
}

/// Vulkan's wrap of texel coordinate i into [0, n), written from the spec's table.
fn wrap(i: i64, n: i64, mode: Wrap) -> usize {
    let r = match mode {
        Wrap::Repeat => ((i % n) + n) % n,
        Wrap::ClampToEdge => i.max(0).min(n - 1),
        Wrap::MirroredRepeat => {
            let m = ((i % (2 * n)) + 2 * n) % (2 * n);
            (n - 1) - ((m - n).max(-(m - n) - 1))
        }
    };
    r as usize
}

fn linear_texel(t: &Texture, x: usize, y: usize) -> DVec4 {
    let c = t.texels[y * t.width as usize + x];
    DVec4::new(srgb_decode(c[0]), srgb_decode(c[1]), srgb_decode(c[2]), c[3] as f64 / 255.0)
}

/// The bilinear filter on level 0's texel grid, texels decoded first.
fn bilinear(t: &Texture, uv: DVec2) -> DVec4 {
    let (w, h) = (t.width as i64, t.height as i64);
    let fu = uv.x * w as f64 - 0.5;
    let fv = uv.y * h as f64 - 0.5;
    let (i0, j0) = (fu.floor() as i64, fv.floor() as i64);
    let (a, b) = (fu - fu.floor(), fv - fv.floor());
    let at = |i: i64, j: i64| linear_texel(t, wrap(i, w, t.sampler.wrap_u), wrap(j, h, t.sampler.wrap_v));
    (1.0 - a) * (1.0 - b) * at(i0, j0)
        + a * (1.0 - b) * at(i0 + 1, j0)
        + (1.0 - a) * b * at(i0, j0 + 1)
        + a * b * at(i0 + 1, j0 + 1)
}

fn render_srgb(backend: Backend, scene: &Scene, srgb: bool) -> Frame {
    render_outputs(backend, scene, FrameOutputs { srgb, ..FrameOutputs::default() })
}

/// Every covered pixel against `expected(p)` (the linear colour at the square's point p),
/// within `tolerance` 8-bit steps; returns how many pixels were checked.
fn check_square(
    out: &Frame,
    cam: &TestCamera,
    srgb: bool,
    tolerance: i32,
    expected: impl Fn(DVec3) -> Option<DVec3>,
) -> usize {
    let mut checked = 0;
    for y in 0..out.height {
        for x in 0..out.width {
            let Some(p) = cam.hit_plane(x, y, DVec3::Z, 0.0) else { continue };
            if p.x.abs() > 0.999 || p.y.abs() > 0.999 {
                continue; // the square's edge: coverage decides, not the texture
            }
            let Some(want) = expected(p) else { continue };
            let q = |c: f64| {
                let c = c.clamp(0.0, 1.0);
                ((if srgb { encode(c) } else { c }) * 255.0).round() as i32
            };
            let want = [q(want.x), q(want.y), q(want.z)];
            let got = out.pixel(x, y).map(|c| c as i32);
            let ok = got.iter().zip(want).all(|(g, w)| (g - w).abs() <= tolerance);
            assert!(ok, "pixel ({x}, {y}), point {p:.5}: got {got:?}, expected {want:?}");
            checked += 1;
        }
    }
    checked
}

/// A 4×4 texture over the square seen from 2.4 away at 48°: 80 pixels a texel or so, the
/// magnification filter; bilinear on the texel grid, clamped to the edges.
fn magnified_texture_is_bilinear_on_the_texel_grid(backend: Backend) {
    let sampler = Sampler { wrap_u: Wrap::ClampToEdge, wrap_v: Wrap::ClampToEdge, ..Sampler::default() };
    let t = texture(4, 4, sampler, |x, y| if (x + y) % 2 == 0 { [250, 240, 230, 255] } else { [30, 60, 200, 255] });
    let scene = textured_square(160, t.clone(), [0.0, 0.0], [1.0, 1.0], 2.4, 48.0);
    let cam = TestCamera::new([0.0, 0.0, 2.4], [0.0; 3], [0.0, 1.0, 0.0], 48.0, 160, 160);
    let out = render_srgb(backend, &scene, false);
    let checked =
        check_square(&out, &cam, false, 1, |p| Some(bilinear(&t, square_uv(p, [0.0; 2], [1.0; 2])).truncate()));
    assert!(checked > 10_000, "{checked} pixels checked");
}

/// A texel lit at exactly 1, written with the sRGB curve, comes back as itself: nearest
/// filtering of a texture of every kind of byte, each pixel the texel its point falls in.
fn srgb_output_gives_back_each_texel(backend: Backend) {
    let t = texture(8, 8, NEAREST, noise);
    let scene = textured_square(128, t.clone(), [0.0, 0.0], [1.0, 1.0], 2.4, 48.0);
    let cam = TestCamera::new([0.0, 0.0, 2.4], [0.0; 3], [0.0, 1.0, 0.0], 48.0, 128, 128);
    let out = render_srgb(backend, &scene, true);
    let mut exact = 0;
    for y in 0..128 {
        for x in 0..128 {
            let Some(p) = cam.hit_plane(x, y, DVec3::Z, 0.0) else { continue };
            let uv = square_uv(p, [0.0; 2], [1.0; 2]) * 8.0;
            // Away from texel borders, where f32 and f64 may pick different texels.
            if p.x.abs() > 0.99
                || p.y.abs() > 0.99
                || (uv.x - uv.x.round()).abs() < 0.02
                || (uv.y - uv.y.round()).abs() < 0.02
            {
                continue;
            }
            let texel = t.texels[uv.y.floor() as usize * 8 + uv.x.floor() as usize];
            let got = out.pixel(x, y);
            assert_eq!(got, [texel[0], texel[1], texel[2]], "pixel ({x}, {y})");
            exact += 1;
        }
    }
    assert!(exact > 8_000, "{exact} pixels checked");
}

/// Texture coordinates over [-1.25, 2.25]: each wrap mode maps the texel of each point
/// (nearest filter) as Vulkan's table says.
fn wrap_modes_follow_their_definitions(backend: Backend) {
    let (uv0, uv1) = ([-1.25, -1.25], [2.25, 2.25]);
    for mode in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
        let sampler = Sampler { wrap_u: mode, wrap_v: mode, ..NEAREST };
        let t = texture(4, 4, sampler, noise);
        let scene = textured_square(140, t.clone(), uv0, uv1, 2.4, 48.0);
        let cam = TestCamera::new([0.0, 0.0, 2.4], [0.0; 3], [0.0, 1.0, 0.0], 48.0, 140, 140);
        let out = render_srgb(backend, &scene, true);
        let checked = check_square(&out, &cam, true, 0, |p| {
            let uv = square_uv(p, uv0, uv1) * 4.0;
            let near_border = (uv.x - uv.x.round()).abs() < 0.03 || (uv.y - uv.y.round()).abs() < 0.03;
            (!near_border).then(|| {
                linear_texel(&t, wrap(uv.x.floor() as i64, 4, mode), wrap(uv.y.floor() as i64, 4, mode)).truncate()
            })
        });
        assert!(checked > 8_000, "{mode:?}: {checked} pixels checked");
    }
}

/// The square faces the camera and fills a 64² image at 90°: a pixel is 2/64 of the
/// square, 4 texels of a 256² texture, so λ = 2 everywhere and each pixel centre falls on
/// a texel centre of level 2, whose texel is the linear mean of a 4×4 block of level 0.
/// Tolerance 2/255: the level is stored in 8 bits (sRGB), then the pixel is rounded again.
fn minified_texture_is_the_box_mean_of_its_level(backend: Backend) {
    let t = texture(256, 256, Sampler::default(), noise);
    let scene = textured_square(64, t.clone(), [0.0, 0.0], [1.0, 1.0], 1.0, 90.0);
    let out = render_srgb(backend, &scene, false);
    let tolerance = 2;
    for y in 0..64u32 {
        for x in 0..64u32 {
            let mean: DVec4 =
                (0..16).map(|k| linear_texel(&t, (4 * x + k % 4) as usize, (4 * y + k / 4) as usize)).sum::<DVec4>()
                    / 16.0;
            let want = quantize(mean.truncate());
            let got = out.pixel(x, y);
            let ok = got.iter().zip(want).all(|(&g, w)| (g as i32 - w as i32).abs() <= tolerance);
            assert!(ok, "pixel ({x}, {y}): got {got:?}, expected the 4×4 mean {want:?}");
        }
    }
}

/// Vertex colours multiply k_a (and k_d), interpolated perspective-correctly: a square
/// whose corners are red, green, blue and white, seen at an angle, against the bilinear
/// blend of its corners at each pixel's point.
fn vertex_colours_are_interpolated_on_the_surface(backend: Backend) {
    let mut scene = ambient_scene(120, 120);
    let material = scene.add_material(Material { ambient: Vec3::splat(0.8), diffuse: Vec3::ZERO, ..DEFAULT_MATERIAL });
    let corners =
        [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)];
    let colors =
        [Vec4::new(1.0, 0.0, 0.0, 1.0), Vec4::new(0.0, 1.0, 0.0, 1.0), Vec4::new(0.0, 0.0, 1.0, 1.0), Vec4::ONE];
    // One triangle, so the colour is the plain barycentric blend of three corners.
    let mut m = mesh(corners[..3].to_vec(), vec![[0, 1, 2]], material);
    m.colors = colors[..3].to_vec();
    scene.objects.push(Object { mesh: m, model: glam::Mat4::IDENTITY, cull_back_faces: false });
    scene.camera.eye = Vec3::new(0.4, -2.0, 1.6);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Z;
    let cam = TestCamera::new([0.4, -2.0, 1.6], [0.0; 3], [0.0, 0.0, 1.0], 45.0, 120, 120);
    let out = render_with(backend, &scene);
    let (a, b, c) = (corners[0].as_dvec3(), corners[1].as_dvec3(), corners[2].as_dvec3());
    let mut checked = 0;
    for y in 0..120 {
        for x in 0..120 {
            let Some(p) = cam.hit_plane(x, y, DVec3::Z, 0.0) else { continue };
            let area = |u: DVec3, v: DVec3, w: DVec3| (v - u).cross(w - u).z;
            let whole = area(a, b, c);
            let w = DVec3::new(area(p, b, c), area(a, p, c), area(a, b, p)) / whole;
            if w.min_element() < 0.01 || !interior(&out, x, y) {
                continue;
            }
            let colour = w.x * colors[0].truncate().as_dvec3()
                + w.y * colors[1].truncate().as_dvec3()
                + w.z * colors[2].truncate().as_dvec3();
            assert_close(out.pixel(x, y), 0.8 * colour, &format!("pixel ({x}, {y})"));
            checked += 1;
        }
    }
    assert!(checked > 1_000, "{checked} pixels checked");
}

/// Emission is added unlit: with no light at all, a surface shows k_e.
fn emission_shows_without_light(backend: Backend) {
    let mut scene = ambient_scene(48, 48);
    scene.lights.clear();
    let material = scene.add_material(Material { emission: Vec3::new(0.2, 0.5, 0.9), ..DEFAULT_MATERIAL });
    let mut m = tilelight::scene::Mesh::sphere(32, material);
    m.tri_material.iter_mut().for_each(|t| *t = material);
    scene.objects.push(Object { mesh: m, model: glam::Mat4::IDENTITY, cull_back_faces: false });
    let out = render_with(backend, &scene);
    assert_close(out.pixel(24, 24), DVec3::new(0.2, 0.5, 0.9), "the sphere's centre");
    assert_eq!(out.pixel(0, 0), [0, 0, 0]);
}

/// A tilted plane under trilinear filtering, where the footprint changes across the
/// image and every level is used: the compute backend's f32 level of detail against the
/// cpu backend's f64 one, pixel by pixel, within 1/255; the pipeline backend, whose
/// derivatives come from pixel quads, within 2/255 (docs/lighting-model.md).
#[test]
fn an_oblique_trilinear_plane_agrees_across_backends() {
    let t = texture(256, 256, Sampler::default(), noise);
    let mut scene = textured_square(160, t, [0.0, 0.0], [6.0, 6.0], 2.4, 48.0);
    scene.camera.eye = Vec3::new(0.0, -2.6, 0.9);
    scene.camera.up = Vec3::Z;
    let cpu = render_with(Backend::Cpu, &scene);
    for (backend, tolerance) in [(Backend::Compute, 1), (Backend::Pipeline, 2)] {
        let out = render_with(backend, &scene);
        let mut worst = 0;
        for (i, (a, b)) in out.rgb.iter().zip(&cpu.rgb).enumerate() {
            let d = (*a as i32 - *b as i32).abs();
            worst = worst.max(d);
            assert!(d <= tolerance, "{backend}: pixel {} differs from cpu by {d}", i / 3);
        }
        assert!(out.rgb.iter().filter(|&&c| c > 0).count() > 20_000, "{backend}: the plane is in view");
        eprintln!("{backend} vs cpu: largest difference {worst}/255");
    }
}

/// The `uv` output: each pixel's texture coordinates, the square's mapping at the point
/// its ray meets, within 1e-4 (f32); 0 for the background. Compute and cpu backends.
#[test]
fn uv_output_holds_the_texture_coordinates() {
    for backend in [Backend::Compute, Backend::Cpu] {
        check_uv_output(backend);
    }
}

fn check_uv_output(backend: Backend) {
    let (uv0, uv1) = ([-0.5, 0.25], [1.5, 2.0]);
    let scene = textured_square(96, texture(4, 4, NEAREST, noise), uv0, uv1, 3.0, 45.0);
    let outputs = FrameOutputs::default().with(tilelight::planes::UV);
    let out = render_outputs(backend, &scene, outputs);
    let uv = out.plane(tilelight::planes::UV);
    let cam = TestCamera::new([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, 96, 96);
    let mut checked = 0;
    for y in 0..96 {
        for x in 0..96 {
            let i = 2 * (y * 96 + x) as usize;
            let got = DVec2::new(uv[i] as f64, uv[i + 1] as f64);
            match cam.hit_plane(x, y, DVec3::Z, 0.0) {
                Some(p) if p.x.abs() < 0.99 && p.y.abs() < 0.99 => {
                    let want = square_uv(p, uv0, uv1);
                    assert!((got - want).length() < 1e-4, "pixel ({x}, {y}): uv {got}, expected {want}");
                    checked += 1;
                }
                Some(p) if p.x.abs() > 1.01 || p.y.abs() > 1.01 => {
                    assert_eq!(got, DVec2::ZERO, "background ({x}, {y})")
                }
                _ => {}
            }
        }
    }
    assert!(checked > 3_000, "{checked} pixels checked");
}

on_every_backend!(
    magnified_texture_is_bilinear_on_the_texel_grid,
    srgb_output_gives_back_each_texel,
    wrap_modes_follow_their_definitions,
    minified_texture_is_the_box_mean_of_its_level,
    vertex_colours_are_interpolated_on_the_surface,
    emission_shows_without_light,
);
