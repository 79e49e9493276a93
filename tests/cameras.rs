//! Cameras as datasets define them (docs/lighting-model.md, "Cameras"): an intrinsic
//! matrix K in OpenCV's meaning (pixel (x, y) samples the point K maps to u = x, v = y),
//! off-centre, anisotropic and skewed, perspective and orthographic, against rays cast
//! here; poses as matrices in the OpenCV, OpenGL and Blender conventions against the
//! look-at pose they describe; and the errors of malformed ones.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use tilelight::scene::{Camera, Intrinsics, Mesh, Object, Projection, Scene};
use tilelight::{Backend, FrameOutputs};

const W: u32 = 120;
const H: u32 = 90;

/// The camera's axes in f64, as look_at makes them: forward, right, up.
fn axes(eye: DVec3, target: DVec3, up: DVec3) -> (DVec3, DVec3, DVec3) {
    let f = (target - eye).normalize();
    let r = f.cross(up).normalize();
    (f, r, r.cross(f))
}

/// The ray of pixel (x, y) for K, by OpenCV's definition: camera-space (X, Y, 1) with
/// Y = (y − cy) / fy and X = (x − cx − skew Y) / fx (x right, y down, z forward); for an
/// orthographic K, the origin moves by (X, Y) in world units instead.
fn k_ray(
    k: &Intrinsics,
    orthographic: bool,
    eye: DVec3,
    axes: (DVec3, DVec3, DVec3),
    x: u32,
    y: u32,
) -> (DVec3, DVec3) {
    let (f, r, u) = axes;
    let yy = (y as f64 - k.cy as f64) / k.fy as f64;
    let xx = (x as f64 - k.cx as f64 - k.skew as f64 * yy) / k.fx as f64;
    let across = r * xx - u * yy;
    match orthographic {
        true => (eye + across, f),
        false => (eye, (f + across).normalize()),
    }
}

/// Where the ray meets the unit sphere at the origin, and how far the ray passes from
/// its silhouette (the distance of the ray's line from the centre, less 1).
fn hit_sphere(o: DVec3, d: DVec3) -> (Option<DVec3>, f64) {
    let b = o.dot(d);
    let closest = (o - d * b).length();
    let disc = b * b - (o.length_squared() - 1.0);
    let hit = (disc >= 0.0).then(|| o + d * (-b - disc.sqrt()));
    (hit, closest - 1.0)
}

fn sphere_scene(camera: Camera) -> Scene {
    let mut scene = Scene { camera, ..ambient_scene(W, H) };
    let m = flat_color(&mut scene, [0.8, 0.6, 0.4]);
    scene.objects.push(Object { mesh: Mesh::sphere(192, m), model: glam::Mat4::IDENTITY, cull_back_faces: false });
    scene
}

/// An off-centre principal point (cx = 0.3 W, cy = 0.7 H) with fx ≠ fy, a skewed K, and
/// an orthographic K off-centre too: each pixel shows the sphere where its ray, by
/// OpenCV's definition of K, meets it, at that point's eye depth; on every backend.
#[test]
fn intrinsics_place_each_pixel_as_opencv_defines_k() {
    let (eye, target, up) = (DVec3::new(0.8, 0.5, 4.0), DVec3::new(0.1, -0.2, 0.0), DVec3::Y);
    let off_centre =
        Intrinsics { fx: 150.0, fy: 110.0, cx: 0.3 * W as f32, cy: 0.7 * H as f32, skew: 0.0, width: W, height: H };
    let skewed = Intrinsics { fx: 120.0, fy: 125.0, cx: 70.0, cy: 40.0, skew: 35.0, width: W, height: H };
    let orthographic = Intrinsics { fx: 40.0, fy: 36.0, cx: 50.0, cy: 52.0, skew: 6.0, width: W, height: H };
    let cases = [
        (Projection::Intrinsics(off_centre), off_centre, false),
        (Projection::Intrinsics(skewed), skewed, false),
        (Projection::OrthographicIntrinsics(orthographic), orthographic, true),
    ];
    let outputs = FrameOutputs { surface: true, ..FrameOutputs::default() };
    for (projection, k, ortho) in cases {
        let camera = Camera {
            eye: eye.as_vec3(),
            target: target.as_vec3(),
            up: up.as_vec3(),
            near: 0.5,
            far: 20.0,
            projection,
            ..Camera::default()
        };
        let scene = sphere_scene(camera);
        let basis = axes(eye, target, up);
        for backend in [Backend::Compute, Backend::Cpu, Backend::Pipeline] {
            let out = render_outputs(backend, &scene, outputs);
            let (mut inside, mut outside) = (0, 0);
            for y in 0..H {
                for x in 0..W {
                    let (o, d) = k_ray(&k, ortho, eye, basis, x, y);
                    let (hit, margin) = hit_sphere(o, d);
                    // Near the silhouette the tessellated sphere and the exact one part.
                    if margin.abs() < 0.01 {
                        continue;
                    }
                    let t = out.triangle_at(x, y);
                    let what = format!("{projection:?} on {backend}: pixel ({x}, {y})");
                    match hit {
                        None => {
                            assert_eq!(t, None, "{what} shows the sphere, whose ray misses it");
                            outside += 1;
                        }
                        Some(p) => {
                            assert!(t.is_some(), "{what} misses the sphere");
                            let depth = (p - eye).dot(basis.0);
                            let got = out.eye_depth[(y * W + x) as usize] as f64;
                            // 192 segments: the facets lie within 1 − cos(π/96) ≈ 5.4e-4 of the
                            // sphere, along its normal; along the ray, that over the cosine.
                            let tolerance = 6e-4 / p.dot(-d).abs().max(0.05) * 1.2;
                            assert!((got - depth).abs() < tolerance, "{what}: eye depth {got}, expected {depth}");
                            inside += 1;
                        }
                    }
                }
            }
            assert!(
                inside > 500 && outside > 500,
                "{projection:?} on {backend}: {inside} on the sphere, {outside} off it"
            );
        }
    }
}

/// A rigid pose's matrices, row-major: camera-to-world in OpenCV's axes (x right, y
/// down, looking along +z) and in OpenGL's (y up, looking along −z), from a look-at pose.
fn pose_matrices(eye: DVec3, f: DVec3, r: DVec3, u: DVec3) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let matrix = |x: DVec3, y: DVec3, z: DVec3| {
        [[x.x, y.x, z.x, eye.x], [x.y, y.y, z.y, eye.y], [x.z, y.z, z.z, eye.z], [0.0, 0.0, 0.0, 1.0]]
    };
    (matrix(r, -u, f), matrix(r, u, -f))
}

/// The inverse of a rigid row-major pose.
fn inverse(m: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let r = |i: usize, j: usize| m[j][i];
    let t = DVec3::new(m[0][3], m[1][3], m[2][3]);
    let row = |i: usize| {
        let ri = DVec3::new(r(i, 0), r(i, 1), r(i, 2));
        [ri.x, ri.y, ri.z, -ri.dot(t)]
    };
    [row(0), row(1), row(2), [0.0, 0.0, 0.0, 1.0]]
}

fn toml_matrix(m: [[f64; 4]; 4]) -> String {
    let rows: Vec<String> = m.iter().map(|r| format!("[{:?}, {:?}, {:?}, {:?}]", r[0], r[1], r[2], r[3])).collect();
    format!("[{}]", rows.join(", "))
}

fn posed_scene(camera: &str) -> String {
    format!(
        r#"
        [output]
        width = 96
        height = 72
        {camera}
        fov_y = 50.0
        [[light]]
        type = "ambient"
        ambient = [0.3, 0.3, 0.3]
        [[light]]
        type = "point"
        position = [2.0, 3.0, 4.0]
        diffuse = [9.0, 9.0, 9.0]
        specular = [9.0, 9.0, 9.0]
        [[object]]
        shape = "sphere"
        [object.material]
        diffuse = [0.7, 0.5, 0.3]
        specular = [0.5, 0.5, 0.5]
        shininess = 20.0
        [[object]]
        shape = "cube"
        translate = [1.5, -0.5, -1.0]
        "#
    )
}

/// The same pose as look-at, as camera-to-world in OpenCV's, OpenGL's and Blender's axes,
/// and as world-to-camera in OpenCV's and OpenGL's: byte-identical images on every backend.
#[test]
fn every_convention_of_one_pose_renders_the_same_bytes() {
    let eye = DVec3::new(2.5, 1.5, 4.0);
    let (f, _, u) = axes(eye, DVec3::new(0.2, -0.1, 0.0), DVec3::Y);
    // A look-at pose in f32 (the target one unit along the view), and its axes by the
    // look-at's definition in f64 for the matrices.
    let (target, up) = ((eye + f).as_vec3(), u.as_vec3());
    let look_at = format!(
        "[camera]\neye = [{:?}, {:?}, {:?}]\ntarget = [{:?}, {:?}, {:?}]\nup = [{:?}, {:?}, {:?}]",
        eye.x as f32, eye.y as f32, eye.z as f32, target.x, target.y, target.z, up.x, up.y, up.z
    );
    let (f, r, u) = axes(eye, target.as_dvec3(), up.as_dvec3());
    let (cv, gl) = pose_matrices(eye, f, r, u);
    let cameras = [
        look_at,
        format!("[camera]\ncamera_to_world = {}\nconvention = \"opencv\"", toml_matrix(cv)),
        format!("[camera]\ncamera_to_world = {}\nconvention = \"opengl\"", toml_matrix(gl)),
        format!("[camera]\ncamera_to_world = {}\nconvention = \"blender\"", toml_matrix(gl)),
        format!("[camera]\nworld_to_camera = {}\nconvention = \"opencv\"", toml_matrix(inverse(cv))),
        format!("[camera]\nworld_to_camera = {}\nconvention = \"opengl\"", toml_matrix(inverse(gl))),
    ];
    for backend in [Backend::Compute, Backend::Cpu, Backend::Pipeline] {
        let frames: Vec<_> = cameras.iter().map(|c| render_toml_with(backend, &posed_scene(c))).collect();
        assert!(frames[0].rgb.iter().filter(|&&c| c > 0).count() > 3_000, "{backend}: the scene is in view");
        for (camera, frame) in cameras.iter().zip(&frames).skip(1) {
            assert!(frame.rgb == frames[0].rgb, "{backend}: {camera}\nrenders other bytes than the look-at pose");
        }
    }
}

/// Malformed poses and intrinsics are errors naming the field and what is allowed.
#[test]
fn malformed_poses_and_intrinsics_name_the_field() {
    let eye = DVec3::new(0.0, 0.0, 5.0);
    let (cv, _) = pose_matrices(eye, DVec3::NEG_Z, DVec3::X, DVec3::Y);
    let with = |edit: &dyn Fn(&mut [[f64; 4]; 4])| {
        let mut m = cv;
        edit(&mut m);
        format!("[camera]\ncamera_to_world = {}\nconvention = \"opencv\"", toml_matrix(m))
    };
    let cases = [
        (with(&|m| m[0][0] = 2.0), "camera.camera_to_world: is not a rigid motion"),
        (with(&|m| m[0][1] = 0.3), "scales or shears"),
        (with(&|m| m[0][0] = -1.0), "a reflection"),
        (with(&|m| m[3] = [0.0, 0.0, 1.0, 1.0]), "bottom row"),
        (with(&|m| m[1][3] = f64::NAN).replace("NaN", "nan"), "not finite"),
        (format!("[camera]\ncamera_to_world = {}", toml_matrix(cv)), "camera.convention: is required"),
        (
            format!("[camera]\ncamera_to_world = {}\nconvention = \"colmap\"", toml_matrix(cv)),
            "\"opencv\", \"opengl\", \"blender\"",
        ),
        (
            format!("[camera]\ncamera_to_world = {}\nconvention = \"opencv\"\neye = [0, 0, 1]", toml_matrix(cv)),
            "camera.eye: is not for a camera posed",
        ),
        (
            format!(
                "[camera]\ncamera_to_world = {m}\nworld_to_camera = {m}\nconvention = \"opencv\"",
                m = toml_matrix(cv)
            ),
            "give one of them",
        ),
        ("[camera]\nconvention = \"opengl\"".to_string(), "there is none"),
        ("[camera]\nintrinsics = { fx = 0, fy = 100, cx = 40, cy = 30 }".to_string(), "camera.intrinsics: fx 0"),
        ("[camera]\nintrinsics = { fx = 100, fy = 100, cx = 40 }".to_string(), "cy"),
        (
            "[camera]\nintrinsics = { fx = 100, fy = 100, cx = 40, cy = 30 }\nfov_y = 30".to_string(),
            "camera.fov_y: is not for a camera with `intrinsics`",
        ),
    ];
    for (text, want) in cases {
        let e = tilelight::scene::parse(&text, std::path::Path::new("scene.toml")).unwrap_err().to_string();
        assert!(e.contains(want), "{text}\n→ {e}\n(expected it to say {want:?})");
    }
}

/// K is given for `[output]`'s size; a view of another size (SSAA's samples, or a
/// `--width` that overrides it) scales it, keeping pixel centres on pixel centres.
#[test]
fn intrinsics_scale_with_the_view() {
    let k = Intrinsics { fx: 100.0, fy: 80.0, cx: 39.5, cy: 20.0, skew: 3.0, width: 80, height: 60 };
    let s = k.scaled(160, 120);
    assert_eq!((s.fx, s.fy, s.skew), (200.0, 160.0, 6.0));
    // The centre of pixel (39.5 → the boundary between pixels 39 and 40) stays that boundary.
    assert_eq!((s.cx, s.cy), (79.5, 40.5));
    let camera = Camera { projection: Projection::Intrinsics(k), ..Camera::default() };
    let (small, large) = (camera.view_proj(80, 60), camera.view_proj(160, 120));
    let p = Vec3::new(0.3, -0.2, 1.0);
    let (a, b) = (small.project_point3(p), large.project_point3(p));
    assert!((a - b).abs().max_element() < 1e-6, "the same point in NDC: {a} and {b}");
}
