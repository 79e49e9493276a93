//! The orthographic camera (docs/lighting-model.md, "Cameras") against parallel rays cast
//! here: which surface each pixel shows, its eye depth and its depth-buffer value, the
//! view vector in the specular term, and the shadow of a sphere, on every backend that
//! draws each.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use tilelight::scene::{Camera, Light, LightKind, Material, Mesh, Object, Projection, Scene, Shadows};
use tilelight::{Backend, FrameOutputs};

/// An orthographic camera for tests: the view window's axes and size, in f64.
struct OrthoCamera {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    half: (f64, f64),
    width: u32,
    height: u32,
}

impl OrthoCamera {
    fn of(c: &Camera, width: u32, height: u32) -> OrthoCamera {
        let Projection::Orthographic { height: h } = c.projection else { panic!("an orthographic camera") };
        let eye = c.eye.as_dvec3();
        let forward = (c.target.as_dvec3() - eye).normalize();
        let right = forward.cross(c.up.as_dvec3()).normalize();
        let half = (h as f64 * width as f64 / height as f64 / 2.0, h as f64 / 2.0);
        OrthoCamera { eye, forward, right, up: right.cross(forward), half, width, height }
    }

    /// The origin of pixel (x, y)'s ray, in the eye's plane; every ray runs along `forward`.
    fn origin(&self, x: u32, y: u32) -> DVec3 {
        let sx = (x as f64 + 0.5) / self.width as f64 * 2.0 - 1.0;
        let sy = 1.0 - (y as f64 + 0.5) / self.height as f64 * 2.0;
        self.eye + self.right * (sx * self.half.0) + self.up * (sy * self.half.1)
    }
}

/// A parallelogram: corner `c`, sides `a` and `b`.
#[derive(Clone, Copy)]
struct Quad {
    c: DVec3,
    a: DVec3,
    b: DVec3,
}

impl Quad {
    fn mesh(&self, material: u32) -> Mesh {
        let v = [self.c, self.c + self.a, self.c + self.a + self.b, self.c + self.b].map(|p| p.as_vec3());
        let n = self.a.cross(self.b).normalize().as_vec3();
        Mesh { normals: vec![n; 4], ..mesh(v.to_vec(), vec![[0, 1, 2], [0, 2, 3]], material) }
    }

    /// Where the ray from `o` along `d` meets it, with its parameters (s along a, t along b).
    fn hit(&self, o: DVec3, d: DVec3) -> Option<(DVec3, f64, f64)> {
        let n = self.a.cross(self.b);
        let denom = n.dot(d);
        if denom.abs() < 1e-12 {
            return None;
        }
        let p = o + d * (n.dot(self.c - o) / denom);
        let q = p - self.c;
        // Solve q = s a + t b in the plane.
        let (aa, ab, bb) = (self.a.dot(self.a), self.a.dot(self.b), self.b.dot(self.b));
        let (qa, qb) = (q.dot(self.a), q.dot(self.b));
        let det = aa * bb - ab * ab;
        Some((p, (qa * bb - qb * ab) / det, (qb * aa - qa * ab) / det))
    }
}

fn orthographic_scene(width: u32, height: u32, camera: Camera) -> Scene {
    Scene { camera, ..ambient_scene(width, height) }
}

/// Two equal squares three units apart in depth, and a parallelogram tilted in depth, seen
/// by an orthographic camera: each pixel shows what its parallel ray meets first, at the
/// eye depth of that point along the view and the depth-buffer value linear between near
/// (0) and far (1); the two squares cover the same number of pixels, as parallel rays
/// make them.
#[test]
fn parallel_rays_give_each_pixel_its_surface_and_a_linear_depth() {
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 6.0),
        target: Vec3::ZERO,
        near: 1.0,
        far: 11.0,
        projection: Projection::Orthographic { height: 3.0 },
        ..Camera::default()
    };
    let (width, height) = (96, 72);
    let mut scene = orthographic_scene(width, height, camera);
    let quads = [
        Quad { c: DVec3::new(-1.6, -0.3, 0.0), a: DVec3::X, b: DVec3::Y },
        Quad { c: DVec3::new(0.4, -0.6, -3.0), a: DVec3::X, b: DVec3::Y },
        Quad { c: DVec3::new(-1.8, -1.4, 0.5), a: DVec3::new(3.6, 0.0, -2.0), b: DVec3::new(0.0, 0.6, 0.3) },
    ];
    for (i, q) in quads.iter().enumerate() {
        let material = flat_color(&mut scene, [0.3 * i as f32 + 0.2, 0.5, 0.5]);
        scene.objects.push(Object { mesh: q.mesh(material), model: glam::Mat4::IDENTITY, cull_back_faces: false });
    }
    let cam = OrthoCamera::of(&scene.camera, width, height);
    let outputs = FrameOutputs { surface: true, ..FrameOutputs::default() };
    for backend in [Backend::Compute, Backend::Cpu, Backend::Pipeline] {
        let out = render_outputs(backend, &scene, outputs);
        let mut covered = [0usize; 3];
        for y in 0..height {
            for x in 0..width {
                let o = cam.origin(x, y);
                // The nearest quad the ray meets, or none; unsure within 0.01 of an edge.
                let mut nearest: Option<(usize, DVec3)> = None;
                let mut unsure = false;
                for (k, q) in quads.iter().enumerate() {
                    let Some((p, s, t)) = q.hit(o, cam.forward) else { continue };
                    let margin = |v: f64, side: DVec3| (v * side.length()).min((1.0 - v) * side.length());
                    let (ms, mt) = (margin(s, q.a), margin(t, q.b));
                    unsure |= ms.abs() < 0.01 || mt.abs() < 0.01;
                    let depth = (p - cam.eye).dot(cam.forward);
                    if ms > 0.0 && mt > 0.0 && nearest.is_none_or(|(_, n)| depth < (n - cam.eye).dot(cam.forward)) {
                        nearest = Some((k, p));
                    }
                }
                let t = out.triangle_at(x, y);
                if let Some((k, _)) = nearest {
                    covered[k] += 1;
                }
                if unsure {
                    continue;
                }
                let i = (y * width + x) as usize;
                match nearest {
                    None => assert_eq!(t, None, "{backend}: pixel ({x}, {y}) shows triangle {t:?}, expected nothing"),
                    Some((k, p)) => {
                        let want = [2 * k as u32, 2 * k as u32 + 1];
                        assert!(t.is_some_and(|t| want.contains(&t)), "{backend}: pixel ({x}, {y}): {t:?}, quad {k}");
                        let eye_depth = (p - cam.eye).dot(cam.forward);
                        let got = out.eye_depth[i] as f64;
                        assert!((got - eye_depth).abs() < 1e-5 * eye_depth, "{backend}: ({x}, {y}) eye depth {got}");
                        // The depth buffer's plane runs through the vertices snapped to
                        // the sub-pixel grid: within 2e-5 on the tilted quad's slope.
                        let ndc = (eye_depth - 1.0) / (11.0 - 1.0);
                        let got = out.depth[i] as f64;
                        assert!((got - ndc).abs() < 2e-5, "{backend}: ({x}, {y}) depth {got}, expected {ndc}");
                    }
                }
            }
        }
        // 1 / (3 / 72) = 24 pixels to a unit: each unit square covers 24 × 24 of them.
        assert_eq!(covered[0], 576, "{backend}: the near square");
        assert_eq!(covered[1], 576, "{backend}: the far square, as large as the near one");
        assert!(covered[2] > 1_000, "{backend}: the tilted quad");
    }
}

/// The view vector of an orthographic camera is the same at every point (against the
/// view direction): a tilted plane under a point light, with a sharp highlight, against
/// the formula with that view vector.
#[test]
fn the_specular_term_sees_along_the_view_direction() {
    let camera = Camera {
        eye: Vec3::new(0.3, -2.0, 5.0),
        target: Vec3::new(0.0, 0.0, -1.0),
        near: 0.5,
        far: 20.0,
        projection: Projection::Orthographic { height: 4.0 },
        ..Camera::default()
    };
    let (width, height) = (80, 60);
    let mut scene = orthographic_scene(width, height, camera);
    let m = TestMaterial { ka: DVec3::splat(0.1), kd: DVec3::new(0.5, 0.4, 0.3), ks: DVec3::splat(0.6), alpha: 24.0 };
    let material = scene.add_material(Material::phong(m.ka.as_vec3(), m.kd.as_vec3(), m.ks.as_vec3(), m.alpha as f32));
    let quad = Quad { c: DVec3::new(-4.0, -4.0, -2.0), a: DVec3::new(8.0, 0.0, 0.0), b: DVec3::new(0.0, 8.0, 2.0) };
    scene.objects.push(Object { mesh: quad.mesh(material), model: glam::Mat4::IDENTITY, cull_back_faces: false });
    let light = DVec3::new(0.4, 0.6, 1.5);
    scene.lights = vec![
        Light {
            kind: LightKind::Ambient,
            ambient: Vec3::splat(0.5),
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            range: None,
            shadows: None,
        },
        Light {
            kind: LightKind::Point { position: light.as_vec3() },
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(4.0),
            specular: Vec3::splat(4.0),
            range: None,
            shadows: None,
        },
    ];
    let lights = [
        TestLight::Ambient { ia: DVec3::splat(0.5) },
        TestLight::Point { pos: light, ia: DVec3::ZERO, id: DVec3::splat(4.0), is: DVec3::splat(4.0) },
    ];
    let cam = OrthoCamera::of(&scene.camera, width, height);
    let n = quad.a.cross(quad.b).normalize();
    for backend in [Backend::Compute, Backend::Cpu, Backend::Pipeline] {
        let out = render_with(backend, &scene);
        let mut brightest = 0;
        for y in 0..height {
            for x in 0..width {
                let Some((p, ..)) = quad.hit(cam.origin(x, y), cam.forward) else { continue };
                // The formula's eye one unit back along the view: v = −forward exactly.
                let expected = phong(p, n, p - cam.forward, m, &lights);
                assert_close(out.pixel(x, y), expected, &format!("{backend}: pixel ({x}, {y}) at {p:.3}"));
                brightest = brightest.max(out.pixel(x, y)[0]);
            }
        }
        assert!(brightest > 200, "{backend}: the highlight is in view ({brightest})");
    }
}

/// A sphere's shadow on a floor under a directional light, seen by an orthographic camera
/// (whose view the detail shadow maps are fitted to): a floor point is dark where its ray
/// toward the light passes within the sphere's radius of its centre.
#[test]
fn a_sphere_shadow_follows_its_analytic_outline() {
    let camera = Camera {
        eye: Vec3::new(1.0, -5.0, 6.0),
        target: Vec3::new(0.0, 0.0, -1.5),
        up: Vec3::Z,
        near: 0.5,
        far: 30.0,
        projection: Projection::Orthographic { height: 6.0 },
        ..Camera::default()
    };
    let (width, height) = (128, 96);
    let mut scene = orthographic_scene(width, height, camera);
    let sphere = scene.add_material(Material { ambient: Vec3::splat(0.6), ..tilelight::scene::DEFAULT_MATERIAL });
    let floor = scene.add_material(Material {
        ambient: Vec3::splat(0.25),
        diffuse: Vec3::splat(0.7),
        ..tilelight::scene::DEFAULT_MATERIAL
    });
    scene.objects.push(Object { mesh: Mesh::sphere(64, sphere), model: glam::Mat4::IDENTITY, cull_back_faces: false });
    let ground = Quad { c: DVec3::new(-6.0, -6.0, -1.5), a: DVec3::new(12.0, 0.0, 0.0), b: DVec3::new(0.0, 12.0, 0.0) };
    scene.objects.push(Object { mesh: ground.mesh(floor), model: glam::Mat4::IDENTITY, cull_back_faces: false });
    let direction = Vec3::new(0.5, 0.3, -1.0).normalize();
    scene.lights.push(Light {
        kind: LightKind::Directional { direction },
        ambient: Vec3::ZERO,
        diffuse: Vec3::ONE,
        specular: Vec3::ZERO,
        range: None,
        shadows: Some(Shadows::default()),
    });
    let cam = OrthoCamera::of(&scene.camera, width, height);
    let to_light = -direction.as_dvec3();
    let floor_triangles = {
        let first = scene.objects[0].mesh.indices.len() as u32;
        [first, first + 1]
    };
    let shadowed = quantize(DVec3::splat(0.25))[0] as i32;
    let bright = quantize(DVec3::splat(0.25 + 0.7 * to_light.z))[0] as i32;
    for backend in [Backend::Compute, Backend::Cpu] {
        let out = render_with(backend, &scene);
        let (mut lit, mut dark) = (0, 0);
        for y in 0..height {
            for x in 0..width {
                if !out.triangle_at(x, y).is_some_and(|t| floor_triangles.contains(&t)) {
                    continue;
                }
                let Some((r, ..)) = ground.hit(cam.origin(x, y), cam.forward) else { continue };
                // The distance from the sphere's centre to the floor point's ray toward the light.
                let along = (-r).dot(to_light);
                let miss = (-r - to_light * along).length();
                if (miss - 1.0).abs() < 0.06 {
                    continue;
                }
                let in_shadow = miss < 1.0 && along > 0.0;
                let want = if in_shadow { shadowed } else { bright };
                let got = out.pixel(x, y)[0] as i32;
                assert!((got - want).abs() <= 1, "{backend}: floor ({x}, {y}) at {r:.3}: {got}, expected {want}");
                *(if in_shadow { &mut dark } else { &mut lit }) += 1;
            }
        }
        assert!(lit > 2_000 && dark > 300, "{backend}: {lit} lit and {dark} shadowed floor pixels");
    }
}
