//! Alpha cutout (docs/lighting-model.md, "Alpha cutout") against its definition: a sample
//! of a cut-out material is hit only where alpha = factor × the map's level-0 alpha (with
//! the magnification filter) × the vertex alpha reaches the cutoff. Checked on the ids,
//! the depth and the coverage of every backend, and on the shadows of the compute and
//! cpu backends; every expected value comes from the camera's rays, the texels and the
//! light's direction, here.

mod common;

use common::*;
use glam::{DVec2, DVec3, Vec2, Vec3, Vec4};
use tilelight::scene::texture::{Filter, Sampler, Wrap};
use tilelight::scene::DEFAULT_MATERIAL;
use tilelight::scene::{Cutout, Light, LightKind, Material, Object, Scene, Shadows, Texture, TextureMap};
use tilelight::{Backend, Frame, FrameOutputs};

const NEAREST: Sampler =
    Sampler { wrap_u: Wrap::Repeat, wrap_v: Wrap::Repeat, mag: Filter::Nearest, min: Filter::Nearest, mip: None };

/// A white texture of `w` × `h` whose alpha is `alpha(x, y)`.
fn alpha_texture(w: u32, h: u32, sampler: Sampler, alpha: impl Fn(u32, u32) -> u8) -> Texture {
    let texels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| [255, 255, 255, alpha(x, y)]).collect();
    let mut t = Texture::from_texels("alpha", w, h, texels).unwrap();
    t.sampler = sampler;
    t
}

/// Deterministic alpha values of every byte.
fn noise(x: u32, y: u32) -> u8 {
    ((x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663) ^ 0x5bd1_e995) >> 9) as u8
}

/// Level 0 of `t`'s alpha at `uv`, bilinear on the texel grid (wrapping by repeat) or the
/// nearest texel, from the sampler's definition.
fn alpha_at(t: &Texture, uv: DVec2) -> f64 {
    let (w, h) = (t.width as i64, t.height as i64);
    let at = |i: i64, j: i64| t.texels[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize][3] as f64 / 255.0;
    let (fu, fv) = (uv.x * w as f64, uv.y * h as f64);
    if t.sampler.mag == Filter::Nearest {
        return at(fu.floor() as i64, fv.floor() as i64);
    }
    let (fu, fv) = (fu - 0.5, fv - 0.5);
    let (i, j) = (fu.floor() as i64, fv.floor() as i64);
    let (a, b) = (fu - fu.floor(), fv - fv.floor());
    (1.0 - a) * (1.0 - b) * at(i, j)
        + a * (1.0 - b) * at(i + 1, j)
        + (1.0 - a) * b * at(i, j + 1)
        + a * b * at(i + 1, j + 1)
}

/// The cut-out square [-1, 1]² at z = 0 (texture coordinates u = (x + 1) / 2, v = (1 − y) / 2,
/// vertex colour alpha `vertex_alpha`, triangles 0 and 1) over an opaque floor [-3, 3]² at
/// z = −1 (triangles 2 and 3), both white and lit by ambient light 1 and `lights`.
fn square_over_floor(size: u32, t: Texture, cutout: Cutout, vertex_alpha: f32, lights: Vec<Light>) -> Scene {
    let mut scene = ambient_scene(size, size);
    scene.lights.extend(lights);
    let texture = scene.add_texture(t);
    let cutout = Cutout { map: Some(TextureMap::new(texture)), ..cutout };
    let square = scene.add_material(Material {
        ambient: Vec3::splat(0.6),
        diffuse: Vec3::splat(0.3),
        cutout: Some(cutout),
        ..DEFAULT_MATERIAL
    });
    let floor =
        scene.add_material(Material { ambient: Vec3::splat(0.25), diffuse: Vec3::splat(0.7), ..DEFAULT_MATERIAL });
    let quad = |half: f32, z: f32| {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vec3::new(x * half, y * half, z))
    };
    let mut m = mesh(quad(1.0, 0.0).to_vec(), vec![[0, 1, 2], [0, 2, 3]], square);
    m.uvs = vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
    m.colors = vec![Vec4::new(1.0, 1.0, 1.0, vertex_alpha); 4];
    scene.objects.push(Object { mesh: m, model: glam::Mat4::IDENTITY, cull_back_faces: false });
    let f = mesh(quad(3.0, -1.0).to_vec(), vec![[0, 1, 2], [0, 2, 3]], floor);
    scene.objects.push(Object { mesh: f, model: glam::Mat4::IDENTITY, cull_back_faces: false });
    scene
}

fn square_uv(p: DVec3) -> DVec2 {
    DVec2::new((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0)
}

/// What a pixel must show: the square (its point on z = 0) where its ray meets it at an
/// alpha at or over the cutoff, else the floor; `None` where the answer is too close to
/// call (`uncertain` at the square's point, or within 0.01 of the square's edges).
fn expected_hit(
    cam: &TestCamera,
    x: u32,
    y: u32,
    uncertain: impl Fn(DVec3) -> bool,
    kept: impl Fn(DVec3) -> bool,
) -> Option<(bool, DVec3)> {
    let p = cam.hit_plane(x, y, DVec3::Z, 0.0)?;
    let floor = cam.hit_plane(x, y, DVec3::Z, -1.0)?;
    if floor.x.abs() > 2.99 || floor.y.abs() > 2.99 {
        return None;
    }
    let inside = p.x.abs() < 1.0 && p.y.abs() < 1.0;
    if (p.x.abs() - 1.0).abs() < 0.01 || (p.y.abs() - 1.0).abs() < 0.01 || (inside && uncertain(p)) {
        return None;
    }
    match inside && kept(p) {
        true => Some((true, p)),
        false => Some((false, floor)),
    }
}

/// Every checkable pixel of `out` against `expected_hit`: the triangle (the square's 0 or
/// 1, the floor's 2 or 3), the eye depth along the view axis, and with `coverage` the
/// number of surfaces hit at the centre (2 where the square is kept over the floor, 1
/// where it is cut out or absent). Returns how many pixels showed the square and the floor.
fn check_hits(
    what: &str,
    out: &Frame,
    cam: &TestCamera,
    coverage: bool,
    uncertain: impl Fn(DVec3) -> bool,
    kept: impl Fn(DVec3) -> bool,
) -> (usize, usize) {
    let (mut square_pixels, mut floor_pixels) = (0, 0);
    for y in 0..out.height {
        for x in 0..out.width {
            let Some((square, p)) = expected_hit(cam, x, y, &uncertain, &kept) else { continue };
            let i = (y * out.width + x) as usize;
            let t = out.triangle_at(x, y);
            let want = if square { "the square" } else { "the floor" };
            assert!(
                matches!((square, t), (true, Some(0 | 1)) | (false, Some(2 | 3))),
                "{what}: pixel ({x}, {y}) shows triangle {t:?}, expected {want} (at {p:.4})"
            );
            let depth = (p - cam.eye).dot(cam.forward);
            let got = out.eye_depth[i] as f64;
            assert!((got - depth).abs() < 1e-4 * depth, "{what}: pixel ({x}, {y}) eye depth {got}, expected {depth}");
            if coverage {
                let surfaces = if square { 2 } else { 1 };
                assert_eq!(out.coverage[i], surfaces, "{what}: pixel ({x}, {y}) coverage");
            }
            *(if square { &mut square_pixels } else { &mut floor_pixels }) += 1;
        }
    }
    (square_pixels, floor_pixels)
}

/// A frame with the eye depth, and on the compute and cpu backends the coverage counted.
fn render_cutout(backend: Backend, scene: &Scene) -> Frame {
    let outputs = FrameOutputs { surface: true, ..FrameOutputs::default() };
    let count = backend != Backend::Pipeline;
    render_adjusted(
        backend,
        scene,
        |r| {
            r.set_outputs(outputs).unwrap();
            r.set_count_coverage(count);
        },
        |r| {
            r.set_outputs(FrameOutputs::default()).unwrap();
            r.set_count_coverage(false);
        },
    )
}

const BACKENDS: [Backend; 3] = [Backend::Compute, Backend::Cpu, Backend::Pipeline];

/// A 4×4 checker of alpha 0 and 1 under the nearest filter, seen at an angle: the floor
/// shows through every other texel, on every backend, in the ids, the depth and the
/// coverage.
#[test]
fn a_checker_cutout_shows_the_floor_through_its_holes() {
    let t = alpha_texture(4, 4, NEAREST, |x, y| if (x + y) % 2 == 0 { 255 } else { 0 });
    let cutout = Cutout { cutoff: 0.5, alpha: 1.0, map: None };
    let mut scene = square_over_floor(128, t.clone(), cutout, 1.0, Vec::new());
    scene.camera.eye = Vec3::new(0.5, -1.6, 2.2);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Z;
    let cam = TestCamera::new([0.5, -1.6, 2.2], [0.0; 3], [0.0, 0.0, 1.0], 45.0, 128, 128);
    let near_border = |p: DVec3| {
        let uv = square_uv(p) * 4.0;
        (uv.x - uv.x.round()).abs() < 0.02 || (uv.y - uv.y.round()).abs() < 0.02
    };
    let kept = |p: DVec3| alpha_at(&t, square_uv(p)) >= 0.5;
    for backend in BACKENDS {
        let out = render_cutout(backend, &scene);
        let (square, floor) =
            check_hits(&backend.to_string(), &out, &cam, backend != Backend::Pipeline, near_border, kept);
        assert!(square > 2_000 && floor > 2_000, "{backend}: {square} square and {floor} floor pixels checked");
    }
}

/// Alpha from every factor: a 64² map of every alpha value under the bilinear filter
/// (minified here, with mipmaps, which the cutout does not use: it reads level 0), times
/// the factor 0.9, times the vertex alpha 0.8, against the cutoff 0.45.
#[test]
fn cutout_alpha_is_the_factor_times_level_0_times_the_vertex_alpha() {
    let t = alpha_texture(64, 64, Sampler::default(), noise);
    let cutout = Cutout { cutoff: 0.45, alpha: 0.9, map: None };
    let mut scene = square_over_floor(96, t.clone(), cutout, 0.8, Vec::new());
    scene.camera.eye = Vec3::new(-0.3, -1.2, 2.6);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Z;
    let cam = TestCamera::new([-0.3, -1.2, 2.6], [0.0; 3], [0.0, 0.0, 1.0], 45.0, 96, 96);
    let alpha = |p: DVec3| 0.9 * 0.8 * alpha_at(&t, square_uv(p));
    for backend in BACKENDS {
        let out = render_cutout(backend, &scene);
        let (square, floor) = check_hits(
            &backend.to_string(),
            &out,
            &cam,
            backend != Backend::Pipeline,
            |p| (alpha(p) - 0.45).abs() < 0.01,
            |p| alpha(p) >= 0.45,
        );
        assert!(square > 1_000 && floor > 1_000, "{backend}: {square} square and {floor} floor pixels checked");
    }
}

/// Shadows through the holes: a directional light slanting down through the checker
/// square lights the floor where its ray toward the light passes a cut-out texel or
/// misses the square, and nowhere else, on the compute backend's shadow maps and the cpu
/// backend's shadow rays.
#[test]
fn cut_out_texels_cast_no_shadow() {
    let t = alpha_texture(4, 4, NEAREST, |x, y| if (x + y) % 2 == 0 { 255 } else { 0 });
    let direction = Vec3::new(0.8, 0.45, -1.0).normalize();
    let sun = Light {
        kind: LightKind::Directional { direction },
        ambient: Vec3::ZERO,
        diffuse: Vec3::ONE,
        specular: Vec3::ZERO,
        range: None,
        shadows: Some(Shadows::default()),
    };
    let cutout = Cutout { cutoff: 0.5, alpha: 1.0, map: None };
    let mut scene = square_over_floor(128, t.clone(), cutout, 1.0, vec![sun]);
    scene.camera.eye = Vec3::new(0.0, 0.0, 4.0);
    scene.camera.target = Vec3::ZERO;
    scene.camera.fov_y_deg = 70.0;
    let cam = TestCamera::new([0.0, 0.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 70.0, 128, 128);
    let to_light = -direction.as_dvec3();
    // Where a point of the floor looks up at the square along the light, and whether the
    // light gets through there; `None` within 0.03 of the square's edges or a texel border.
    let lit = |r: DVec3| -> Option<bool> {
        let s = r + to_light * (1.0 / to_light.z);
        let uv = square_uv(s);
        let near = |v: f64| (v * 4.0 - (v * 4.0).round()).abs() < 0.06;
        if (s.x.abs() - 1.0).abs() < 0.03 || (s.y.abs() - 1.0).abs() < 0.03 {
            return None;
        }
        if s.x.abs() > 1.0 || s.y.abs() > 1.0 {
            return Some(true);
        }
        (!near(uv.x) && !near(uv.y)).then(|| alpha_at(&t, uv) < 0.5)
    };
    // The floor's lit and shadowed colours: k_a I_a, plus k_d (n · l) where lit.
    let shadowed = quantize(DVec3::splat(0.25))[0] as i32;
    let bright = quantize(DVec3::splat(0.25 + 0.7 * to_light.z))[0] as i32;
    for backend in [Backend::Compute, Backend::Cpu] {
        let out = render_with(backend, &scene);
        let (mut lit_pixels, mut dark_pixels) = (0, 0);
        for y in 0..128 {
            for x in 0..128 {
                if !matches!(out.triangle_at(x, y), Some(2 | 3)) {
                    continue;
                }
                let Some(r) = cam.hit_plane(x, y, DVec3::Z, -1.0) else { continue };
                let Some(want_lit) = lit(r) else { continue };
                let want = if want_lit { bright } else { shadowed };
                let got = out.pixel(x, y)[0] as i32;
                assert!((got - want).abs() <= 1, "{backend}: floor pixel ({x}, {y}) at {r:.3}: {got}, expected {want}");
                *(if want_lit { &mut lit_pixels } else { &mut dark_pixels }) += 1;
            }
        }
        assert!(lit_pixels > 1_000 && dark_pixels > 300, "{backend}: {lit_pixels} lit and {dark_pixels} dark pixels");
    }
}
