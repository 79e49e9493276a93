//! Shared test helpers: a validated Vulkan context, and an independent f64 model of the
//! camera and of the lighting spec, so expected values come from the formulas, never from
//! the renderer.
#![allow(dead_code)]

use std::path::Path;
use std::sync::{Mutex, OnceLock};

use glam::{DVec3, Mat4, Vec3};
use tilelight::scene::{Camera, Light, LightKind, Material, Mesh, Object, Scene, View};
use tilelight::vulkan::ContextDesc;
use tilelight::Backend;
use tilelight::{Frame, Renderer};

/// One validated context with a renderer per backend per test binary; renders are
/// serialized so that each test can check that *its* render produced no validation message.
fn renderers() -> &'static Mutex<Vec<Renderer>> {
    static RENDERERS: OnceLock<Mutex<Vec<Renderer>>> = OnceLock::new();
    RENDERERS.get_or_init(|| {
        let _ = env_logger::builder().is_test(true).try_init();
        let desc = ContextDesc { validation: true, device: None };
        let mut renderers =
            Renderer::for_backends(&Backend::ALL, &desc).expect("Vulkan context with validation, and all backends");
        // The raster tests check the coverage counts too.
        renderers.iter_mut().for_each(|r| r.set_count_coverage(true));
        Mutex::new(renderers)
    })
}

/// Validation messages recorded on the shared context since the last call.
fn take_messages(renderers: &[Renderer]) -> Vec<String> {
    renderers.iter().find(|r| r.context().is_some()).map(|r| r.take_messages()).unwrap_or_default()
}

/// A lock for the tests of one test file that must run one at a time (each test binary has
/// its own): those that measure the process's resident memory, and every test beside them.
pub fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|p| p.into_inner())
}

/// Resident memory of this process in bytes, from /proc (Linux).
pub fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm.split_whitespace().nth(1).and_then(|s| s.parse().ok()).expect("resident pages");
    pages * 4096
}

/// The Vulkan objects and memory allocations a GPU renderer's context has made so far
/// (`None` for the cpu backend).
pub fn device_counts(renderer: &Renderer) -> Option<(u64, u64)> {
    renderer.context().map(|c| (c.objects_created(), c.memory_allocations()))
}

/// A renderer of its own for `backend`, validation layers on.
pub fn validated(backend: Backend) -> tilelight::Renderer {
    let options = tilelight::RendererOptions { backend, validation: true, device: None };
    tilelight::Renderer::new(&options).expect("renderer with validation")
}

/// One compute frame of `scene` from its own view on a new validated renderer whose
/// shading may use the subgroup variant or not (`subgroups`), and whether it did; any
/// validation message fails the test.
pub fn render_with_subgroup_shading(scene: &Scene, subgroups: bool) -> (Frame, bool) {
    let mut renderer = validated(Backend::Compute);
    renderer.set_subgroup_shading(subgroups);
    let uploaded = renderer.upload(scene).expect("upload");
    let used = renderer.shades_with_subgroups(&uploaded);
    let frame = renderer.render(&uploaded, &View::of(scene)).expect("render");
    let messages = renderer.take_messages();
    assert!(messages.is_empty(), "validation messages: {messages:?}");
    (frame, used)
}

/// Renders with `backend` through the library API (upload, then one frame from the
/// scene's own view), validation layers on; any validation message fails the test.
pub fn render_with(backend: Backend, scene: &Scene) -> Frame {
    let mut renderers = renderers().lock().unwrap_or_else(|p| p.into_inner());
    take_messages(&renderers);
    let renderer = renderers.iter_mut().find(|r| r.backend() == backend).expect("a renderer per backend");
    let gpu_scene = renderer.upload(scene).expect("upload");
    let out = renderer.render(&gpu_scene, &View::of(scene)).expect("render");
    drop(gpu_scene);
    let messages = take_messages(&renderers);
    assert!(messages.is_empty(), "{backend}: validation messages:\n{}", messages.join("\n"));
    out
}

/// [`render_with`], with the renderer asked for `outputs` for this one frame.
pub fn render_outputs(backend: Backend, scene: &Scene, outputs: tilelight::FrameOutputs) -> Frame {
    render_adjusted(
        backend,
        scene,
        |r| r.set_outputs(outputs).expect("outputs this backend makes"),
        |r| r.set_outputs(tilelight::FrameOutputs::default()).unwrap(),
    )
}

/// [`render_with`] on the compute backend with its tile path in the variant it does not
/// take by default on this device (per pixel of a tile on a CPU, per column on a GPU).
pub fn render_other_tile_path(scene: &Scene) -> Frame {
    render_adjusted(
        Backend::Compute,
        scene,
        |r| r.set_tile_columns(!r.tile_columns()),
        |r| r.set_tile_columns(!r.tile_columns()),
    )
}

/// [`render_with`], with the shared renderer changed by `set` for this one frame and
/// changed back by `reset` after it.
pub fn render_adjusted(
    backend: Backend,
    scene: &Scene,
    set: impl FnOnce(&mut Renderer),
    reset: impl FnOnce(&mut Renderer),
) -> Frame {
    let mut renderers = renderers().lock().unwrap_or_else(|p| p.into_inner());
    take_messages(&renderers);
    let renderer = renderers.iter_mut().find(|r| r.backend() == backend).expect("a renderer per backend");
    set(renderer);
    let gpu_scene = renderer.upload(scene).expect("upload");
    let out = renderer.render(&gpu_scene, &View::of(scene));
    reset(renderer);
    drop(gpu_scene);
    let out = out.expect("render");
    let messages = take_messages(&renderers);
    assert!(messages.is_empty(), "{backend}: validation messages:\n{}", messages.join("\n"));
    out
}

/// The device the tests run on: its name and driver.
pub fn device_driver() -> String {
    let renderers = renderers().lock().unwrap_or_else(|p| p.into_inner());
    renderers
        .iter()
        .find_map(|r| r.context())
        .map(|c| format!("{} {}", c.info().name, c.info().driver))
        .unwrap_or_default()
}

/// Renders with the compute backend (the product).
pub fn render(scene: &Scene) -> Frame {
    render_with(Backend::Compute, scene)
}

pub fn parse(text: &str) -> Scene {
    tilelight::scene::parse(text, Path::new("test.toml")).expect("test scene parses")
}

pub fn render_toml(text: &str) -> Frame {
    render(&parse(text))
}

pub fn render_toml_with(backend: Backend, text: &str) -> Frame {
    render_with(backend, &parse(text))
}

/// Turns each listed `fn name(backend: Backend)` into one test per backend:
/// `compute::name`, `pipeline::name` and `cpu::name`.
#[macro_export]
macro_rules! on_every_backend {
    ($($test:ident),* $(,)?) => {
        $crate::on_backends!(compute: Compute, pipeline: Pipeline, cpu: Cpu; [$($test),*]);
    };
}

/// Like `on_every_backend!`, for the listed backends only.
#[macro_export]
macro_rules! on_backends {
    ($($module:ident: $backend:ident),*; $tests:tt) => {
        $( $crate::on_backends!(@one $module, $backend, $tests); )*
    };
    (@one $module:ident, $backend:ident, [$($test:ident),* $(,)?]) => {
        mod $module {
            $(
                #[test]
                fn $test() {
                    super::$test(tilelight::Backend::$backend)
                }
            )*
        }
    };
}

/// The sRGB standard's (IEC 61966-2-1) decoding of an 8-bit channel, written out again.
pub fn srgb_decode(b: u8) -> f64 {
    let c = b as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The spec's pixel value: round(255 · clamp(R, 0, 1)).
pub fn quantize(r: DVec3) -> [u8; 3] {
    let q = |c: f64| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(r.x), q(r.y), q(r.z)]
}

/// Asserts every channel is within 1/255 of the expectation.
#[track_caller]
pub fn assert_close(got: [u8; 3], expected: DVec3, what: &str) {
    let want = quantize(expected);
    let ok = got.iter().zip(want).all(|(&g, w)| (g as i32 - w as i32).abs() <= 1);
    assert!(ok, "{what}: got {got:?}, expected {want:?} (R = {expected:?})");
}

/// A pinhole camera written from the definition, not from the renderer's matrices.
pub struct TestCamera {
    pub eye: DVec3,
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub tan_half_fov: f64,
    pub width: u32,
    pub height: u32,
}

impl TestCamera {
    pub fn new(eye: [f64; 3], target: [f64; 3], up: [f64; 3], fov_y_deg: f64, width: u32, height: u32) -> Self {
        let eye = DVec3::from(eye);
        let forward = (DVec3::from(target) - eye).normalize();
        let right = forward.cross(DVec3::from(up)).normalize();
        TestCamera {
            eye,
            forward,
            right,
            up: right.cross(forward),
            tan_half_fov: (fov_y_deg.to_radians() / 2.0).tan(),
            width,
            height,
        }
    }

    /// Unit ray direction through the centre of pixel (x, y); row 0 is the top.
    pub fn ray(&self, x: u32, y: u32) -> DVec3 {
        let aspect = self.width as f64 / self.height as f64;
        let sx = ((x as f64 + 0.5) / self.width as f64 * 2.0 - 1.0) * self.tan_half_fov * aspect;
        let sy = (1.0 - (y as f64 + 0.5) / self.height as f64 * 2.0) * self.tan_half_fov;
        (self.forward + sx * self.right + sy * self.up).normalize()
    }

    /// Where the pixel's ray meets the plane dot(n, p) = d, if in front of the camera.
    pub fn hit_plane(&self, x: u32, y: u32, n: DVec3, d: f64) -> Option<DVec3> {
        let dir = self.ray(x, y);
        let denom = n.dot(dir);
        if denom.abs() < 1e-12 {
            return None;
        }
        let t = (d - n.dot(self.eye)) / denom;
        (t > 0.0).then(|| self.eye + t * dir)
    }

    /// Where the pixel's ray first meets a sphere.
    pub fn hit_sphere(&self, x: u32, y: u32, centre: DVec3, radius: f64) -> Option<DVec3> {
        let dir = self.ray(x, y);
        let oc = self.eye - centre;
        let b = oc.dot(dir);
        let c = oc.length_squared() - radius * radius;
        let disc = b * b - c;
        (disc >= 0.0).then(|| self.eye + (-b - disc.sqrt()) * dir)
    }

    /// The pixel whose area contains the projection of world point p.
    pub fn project(&self, p: DVec3) -> (f64, f64) {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        let aspect = self.width as f64 / self.height as f64;
        let sx = d.dot(self.right) / z / (self.tan_half_fov * aspect);
        let sy = d.dot(self.up) / z / self.tan_half_fov;
        ((sx + 1.0) / 2.0 * self.width as f64, (1.0 - sy) / 2.0 * self.height as f64)
    }
}

#[derive(Clone, Copy)]
pub struct TestMaterial {
    pub ka: DVec3,
    pub kd: DVec3,
    pub ks: DVec3,
    pub alpha: f64,
}

#[derive(Clone, Copy)]
pub enum TestLight {
    Ambient { ia: DVec3 },
    Point { pos: DVec3, ia: DVec3, id: DVec3, is: DVec3 },
    Spot { pos: DVec3, dir: DVec3, cutoff_deg: f64, e: f64, ia: DVec3, id: DVec3, is: DVec3 },
    Directional { dir: DVec3, ia: DVec3, id: DVec3, is: DVec3 },
}

/// docs/lighting-model.md, written out again in f64: the sum over lights of R_a + R_d + R_s
/// at point p of a surface whose own normal is n, flipped toward the eye (lighting is
/// two-sided, and the lit side is the one the eye sees).
pub fn phong(p: DVec3, n: DVec3, eye: DVec3, m: TestMaterial, lights: &[TestLight]) -> DVec3 {
    let n = if n.dot(eye - p) < 0.0 { -n } else { n };
    phong_lit_side(p, n, eye, m, lights)
}

/// The same sum with the shading normal n taken as it is (already on the lit side).
pub fn phong_lit_side(p: DVec3, n: DVec3, eye: DVec3, m: TestMaterial, lights: &[TestLight]) -> DVec3 {
    reflected(p, n, eye, m, lights, false)
}

/// [`phong`] with the Blinn–Phong specular term: `max(n · h, 0)^α`, `h` the unit halfway
/// vector of the light direction and the view vector.
pub fn blinn_phong(p: DVec3, n: DVec3, eye: DVec3, m: TestMaterial, lights: &[TestLight]) -> DVec3 {
    let n = if n.dot(eye - p) < 0.0 { -n } else { n };
    reflected(p, n, eye, m, lights, true)
}

fn reflected(p: DVec3, n: DVec3, eye: DVec3, m: TestMaterial, lights: &[TestLight], blinn: bool) -> DVec3 {
    let v = (eye - p).normalize();
    let n = n.normalize();
    let mut total = DVec3::ZERO;
    for light in lights {
        let (i, scale, ia, id, is) = match *light {
            TestLight::Ambient { ia } => {
                total += m.ka * ia;
                continue;
            }
            TestLight::Directional { dir, ia, id, is } => (-dir.normalize(), 1.0, ia, id, is),
            TestLight::Point { pos, ia, id, is } => {
                let d2 = (pos - p).length_squared();
                ((pos - p).normalize(), 1.0 / d2, ia, id, is)
            }
            TestLight::Spot { pos, dir, cutoff_deg, e, ia, id, is } => {
                let d2 = (pos - p).length_squared();
                let cos_theta = dir.normalize().dot((p - pos).normalize());
                let theta = cos_theta.clamp(-1.0, 1.0).acos().to_degrees();
                let factor = if theta > cutoff_deg {
                    0.0
                } else if e == 0.0 {
                    1.0
                } else {
                    cos_theta.max(0.0).powf(e)
                };
                ((pos - p).normalize(), factor / d2, ia, id, is)
            }
        };
        let i_dot_n = i.dot(n);
        total += m.ka * ia * scale;
        total += m.kd * id * scale * i_dot_n.max(0.0);
        if i_dot_n > 0.0 {
            let cosine = if blinn { n.dot((i + v).normalize()) } else { (2.0 * i_dot_n * n - i).dot(v) };
            let f = if m.alpha == 0.0 { 1.0 } else { cosine.max(0.0).powf(m.alpha) };
            total += m.ks * is * scale * f;
        }
    }
    total
}

/// True when the pixel and its 3×3 neighbourhood are all covered (by any triangles),
/// i.e. the pixel is away from silhouettes.
pub fn interior(out: &Frame, x: u32, y: u32) -> bool {
    let Some(_) = out.triangle_at(x, y) else {
        return false;
    };
    (x.saturating_sub(1)..=(x + 1).min(out.width - 1))
        .all(|xx| (y.saturating_sub(1)..=(y + 1).min(out.height - 1)).all(|yy| out.triangle_at(xx, yy).is_some()))
}

pub fn ambient_scene(width: u32, height: u32) -> Scene {
    Scene {
        width,
        height,
        lights: vec![Light {
            kind: LightKind::Ambient,
            ambient: Vec3::ONE,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            range: None,
            shadows: None,
        }],
        ..Scene::default()
    }
}

pub fn flat_color(scene: &mut Scene, rgb: [f32; 3]) -> u32 {
    scene.add_material(Material {
        ambient: Vec3::from(rgb),
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        shininess: 0.0,
        ..tilelight::scene::DEFAULT_MATERIAL
    })
}

/// A triangle mesh from corner lists, with a +Z normal (only ambient light is used).
pub fn mesh(positions: Vec<Vec3>, indices: Vec<[u32; 3]>, material: u32) -> Mesh {
    Mesh {
        normals: vec![Vec3::Z; positions.len()],
        tri_material: vec![material; indices.len()],
        positions,
        indices,
        ..Default::default()
    }
}

/// The world x (or y) on the plane z = 0 that projects to screen coordinate `s` for the
/// default camera (eye at z = 5, fov 45°), `extent` pixels across `half` world units.
pub fn world_at(s: f64, extent: u32, half: f64) -> f32 {
    ((s / extent as f64 * 2.0 - 1.0) * half) as f32
}

/// A screen-filling grid of 8×8-pixel cells, each split along a diagonal (alternating),
/// seen by the default camera (eye at z = 5, fov 45°). Unjittered, every vertex is on a
/// pixel centre and every edge, diagonals included, runs through pixel centres. With
/// `jitter`, inner vertices move by up to ±1.5 px (arbitrary slopes).
pub fn pixel_grid_scene(w: u32, h: u32, jitter: bool) -> Scene {
    let tan = (22.5f64).to_radians().tan();
    let half_y = 5.0 * tan;
    let half_x = half_y * w as f64 / h as f64;
    let mut scene = ambient_scene(w, h);
    let material = flat_color(&mut scene, [1.0, 1.0, 1.0]);
    let (cols, rows) = ((w + 16).div_ceil(8), (h + 16).div_ceil(8));
    let mut positions = Vec::new();
    let mut seed = 12345u32;
    let mut rand = || {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        (seed >> 8) as f64 / (1u32 << 24) as f64 - 0.5
    };
    for j in 0..=rows {
        for i in 0..=cols {
            let (mut sx, mut sy) = (-8.0 + 8.0 * i as f64 + 0.5, -8.0 + 8.0 * j as f64 + 0.5);
            if jitter && i > 0 && j > 0 && i < cols && j < rows {
                sx += 3.0 * rand();
                sy += 3.0 * rand();
            }
            positions.push(Vec3::new(world_at(sx, w, half_x), -world_at(sy, h, half_y), 0.0));
        }
    }
    let mut indices = Vec::new();
    for j in 0..rows {
        for i in 0..cols {
            let a = j * (cols + 1) + i;
            let (b, c, d) = (a + 1, a + cols + 1, a + cols + 2);
            if (i + j) % 2 == 0 {
                indices.extend([[a, b, d], [a, d, c]]);
            } else {
                indices.extend([[a, b, c], [b, d, c]]);
            }
        }
    }
    scene.objects.push(Object {
        cull_back_faces: false,
        mesh: mesh(positions, indices, material),
        model: Mat4::IDENTITY,
    });
    scene
}

/// One red triangle on the plane y = -1, under a camera at the origin looking down -z
/// with a 90° field of view and the given near plane, 48×48 pixels.
pub fn clipped_triangle_scene(tri: [Vec3; 3], near: f32) -> Scene {
    let mut scene = ambient_scene(48, 48);
    scene.camera = Camera {
        eye: Vec3::ZERO,
        target: Vec3::NEG_Z,
        up: Vec3::Y,
        fov_y_deg: 90.0,
        near,
        far: 100.0,
        ..Camera::default()
    };
    let material = flat_color(&mut scene, [1.0, 0.0, 0.0]);
    scene.objects.push(Object {
        cull_back_faces: false,
        mesh: mesh(tri.to_vec(), vec![[0, 1, 2]], material),
        model: Mat4::IDENTITY,
    });
    scene
}

/// With near = 1 and the camera at the origin, z = -1 maps to clip z = 0 exactly: the
/// first corner lies on the near plane, the last behind the camera.
pub const NEAR_VERTEX_TRIANGLE: [Vec3; 3] =
    [Vec3::new(0.0, -1.0, -1.0), Vec3::new(-4.0, -1.0, -6.0), Vec3::new(4.0, -1.0, 2.0)];

pub fn near_vertex_scene() -> Scene {
    clipped_triangle_scene(NEAR_VERTEX_TRIANGLE, 1.0)
}

/// A ground plane 20 000 units wide seen from just above it with a tiny near plane, so
/// near-plane clipping makes vertices some 10^8 pixels off screen and the guard band must
/// clip again. Its two triangles are red (the side x + z > 0) and green; the sky is blue.
pub fn guard_band_scene() -> Scene {
    let mut scene = ambient_scene(64, 48);
    scene.background = Vec3::new(0.0, 0.0, 1.0);
    scene.camera = Camera {
        eye: Vec3::new(0.0, 0.01, 0.0),
        target: Vec3::new(0.3, -0.1, -1.0),
        up: Vec3::Y,
        fov_y_deg: 60.0,
        near: 0.001,
        far: 20.0,
        ..Camera::default()
    };
    let red = flat_color(&mut scene, [1.0, 0.0, 0.0]);
    let green = flat_color(&mut scene, [0.0, 1.0, 0.0]);
    let mut plane = Mesh::plane(red);
    plane.tri_material = vec![red, green];
    scene.objects.push(Object { cull_back_faces: false, mesh: plane, model: Mat4::from_scale(Vec3::splat(10000.0)) });
    scene
}
