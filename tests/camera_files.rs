//! Camera files (README, "Camera files"): a batch written as `transforms.json`, a JSON of
//! views or CSV and read back renders the same bytes; a NeRF-style file means what
//! nerfstudio's rays mean, checked against a sphere ray-cast here; malformed files name
//! the frame and key; the depth output along the rays against the exact distance.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use glam::{DMat3, DVec3};
use tilelight::scene::camera_file::{self, CameraFormat};
use tilelight::scene::{Camera, Intrinsics, Mesh, Object, Projection, Scene};
use tilelight::{Backend, FrameOutputs};

fn tilelight() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed:\n{stderr}");
    stderr
}

/// A small scene with a look-at camera, a K camera off-centre and, where `orthographic`,
/// an orthographic K camera with skew.
fn scene_file(dir: &Path, orthographic: bool) -> std::path::PathBuf {
    let ortho = match orthographic {
        true => {
            "[[camera]]\nname = \"top\"\neye = [0.3, 4.0, 0.5]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\n\
             near = 0.5\nfar = 30.0\nprojection = \"orthographic\"\nintrinsics = { fx = 20.0, fy = 22.0, cx = 40.0, cy = 25.0, skew = 3.0 }\n"
        }
        false => "",
    };
    let text = format!(
        r#"
[output]
width = 80
height = 60
[[camera]]
name = "front"
eye = [2.5, 1.5, 4.0]
target = [0.2, -0.1, 0.0]
fov_y = 50.0
near = 0.5
far = 30.0
[[camera]]
name = "side"
eye = [-3.0, 1.0, 2.0]
target = [0.0, 0.0, 0.0]
near = 0.5
far = 30.0
intrinsics = {{ fx = 90.0, fy = 70.0, cx = 24.0, cy = 41.0 }}
{ortho}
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
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Every file of `a` has a file of the same name and bytes in `b`.
fn same_files(a: &Path, b: &Path, ext: &str) -> usize {
    let mut n = 0;
    for entry in std::fs::read_dir(a).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == ext) {
            let other = b.join(path.file_name().unwrap());
            let (x, y) = (std::fs::read(&path).unwrap(), std::fs::read(&other).unwrap_or_default());
            assert!(x == y, "{} and {} differ", path.display(), other.display());
            n += 1;
        }
    }
    n
}

/// A batch (the scene's cameras and a turntable) written as a camera file in each
/// layout, read back and rendered again: byte-identical color PNGs and depth EXRs, on
/// every backend; the file names each image relative to its own folder.
#[test]
fn written_camera_files_read_back_to_the_same_images() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (file, orthographic) in [("transforms.json", false), ("views.json", true), ("cameras.csv", true)] {
        let scene = scene_file(d, orthographic);
        for backend in ["compute", "cpu", "pipeline"] {
            let (first, second, files) = (d.join("first"), d.join("second"), d.join("files"));
            for dir in [&first, &second, &files] {
                let _ = std::fs::remove_dir_all(dir);
                std::fs::create_dir(dir).unwrap();
            }
            let cameras = files.join(file);
            let mut render = tilelight();
            render.arg("render").arg(&scene).args(["--backend", backend, "--validation", "--turntable", "3"]);
            render.arg("-o").arg(first.join("{name}.png"));
            if backend != "pipeline" {
                render.arg("--depth").arg(first.join("{name}.exr"));
            }
            run(render.arg("--write-cameras").arg(&cameras));
            let text = std::fs::read_to_string(&cameras).unwrap();
            // Each image path, relative to the camera file's folder, names the image.
            let images: Vec<String> = match file.ends_with(".csv") {
                true => text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().to_string()).collect(),
                false => {
                    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
                    let (list, key) =
                        if file.starts_with("transforms") { ("frames", "file_path") } else { ("views", "image") };
                    json[list].as_array().unwrap().iter().map(|v| v[key].as_str().unwrap().to_string()).collect()
                }
            };
            // The scene's named cameras and three turntable views.
            let count = if orthographic { 6 } else { 5 };
            assert_eq!(images.len(), count, "{file}: every view of the batch");
            for image in &images {
                assert!(image.starts_with("../first/"), "{file}: {image} is relative to the file's folder");
                assert!(files.join(image).is_file(), "{file}: {image} names the image");
            }
            let mut again = tilelight();
            again.arg("render").arg(&scene).args(["--backend", backend, "--validation", "--cameras"]).arg(&cameras);
            again.arg("-o").arg(second.join("{name}.png"));
            if backend != "pipeline" {
                again.arg("--depth").arg(second.join("{name}.exr"));
            }
            run(&mut again);
            assert_eq!(same_files(&first, &second, "png"), count, "{file} on {backend}");
            if backend != "pipeline" {
                assert_eq!(same_files(&first, &second, "exr"), count, "{file} on {backend}");
            }
        }
    }
}

/// An orthographic view has no place in a transforms.json: the batch is refused before it
/// renders, naming the view and the layouts that hold it.
#[test]
fn a_transforms_json_refuses_what_it_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path(), true);
    let out = tilelight()
        .arg("render")
        .arg(&scene)
        .args(["--backend", "cpu", "-o"])
        .arg(dir.path().join("{name}.png"))
        .arg("--write-cameras")
        .arg(dir.path().join("transforms.json"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("view `top` is orthographic") && stderr.contains(".csv"),
        "{stderr}"
    );
    assert!(!dir.path().join("front.png").exists(), "nothing rendered");
}

/// nerfstudio's ray of pixel (i, j): camera-space ((i + 0.5 − cx) / fx, −(j + 0.5 − cy) / fy,
/// −1), OpenGL's axes, turned by the camera-to-world matrix.
fn nerfstudio_ray(c2w: [[f64; 4]; 4], fx: f64, fy: f64, cx: f64, cy: f64, i: u32, j: u32) -> (DVec3, DVec3) {
    let r = DMat3::from_cols_array_2d(&[0, 1, 2].map(|c| [c2w[0][c], c2w[1][c], c2w[2][c]]));
    let d = DVec3::new((i as f64 + 0.5 - cx) / fx, -((j as f64 + 0.5 - cy) / fy), -1.0);
    (DVec3::new(c2w[0][3], c2w[1][3], c2w[2][3]), (r * d).normalize())
}

/// A rigid camera-to-world matrix looking from `eye` at the origin, OpenGL's axes.
fn look_at_origin(eye: DVec3) -> [[f64; 4]; 4] {
    let back = eye.normalize();
    let right = DVec3::Y.cross(back).normalize();
    let up = back.cross(right);
    [
        [right.x, up.x, back.x, eye.x],
        [right.y, up.y, back.y, eye.y],
        [right.z, up.z, back.z, eye.z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// A transforms.json as NeRF's synthetic scenes have it (only `camera_angle_x`, paths
/// without extension) and one as nerfstudio writes it (shared `fl_x` … `h`, a frame with
/// intrinsics of its own, off-centre): each pixel shows the unit sphere where nerfstudio's
/// ray of that pixel meets it, at that distance along the ray (`--depth-along ray`).
#[test]
fn a_transforms_json_means_what_nerfstudio_means() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (64u32, 48u32);
    let poses = [look_at_origin(DVec3::new(0.4, 0.9, 3.2)), look_at_origin(DVec3::new(-2.6, -0.8, 1.9))];
    let json = |m: [[f64; 4]; 4]| serde_json::to_string(&m).unwrap();
    let angle = 0.69f64;
    let synthetic = format!(
        r#"{{"camera_angle_x": {angle}, "frames": [
            {{"file_path": "./train/r_0", "rotation": 0.012, "transform_matrix": {}}},
            {{"file_path": "./train/r_1", "rotation": 0.012, "transform_matrix": {}}}]}}"#,
        json(poses[0]),
        json(poses[1])
    );
    let studio = format!(
        r#"{{"camera_model": "OPENCV", "fl_x": 70.5, "fl_y": 66.0, "cx": 20.25, "cy": 30.5, "w": {w}, "h": {h},
            "k1": 0, "k2": 0, "p1": 0, "p2": 0,
            "frames": [
              {{"file_path": "images/frame_00001.png", "transform_matrix": {}}},
              {{"file_path": "images/frame_00002.png", "transform_matrix": {}, "fl_x": 55.0, "cx": 40.0}}]}}"#,
        json(poses[0]),
        json(poses[1])
    );
    let focal = 0.5 * w as f64 / (angle / 2.0).tan();
    let cases = [
        (synthetic, [(focal, focal, w as f64 / 2.0, h as f64 / 2.0); 2], ["r_0", "r_1"]),
        (studio, [(70.5, 66.0, 20.25, 30.5), (55.0, 66.0, 40.0, 30.5)], ["frame_00001", "frame_00002"]),
    ];
    let base = Camera { near: 0.3, far: 20.0, ..Camera::default() };
    let outputs = FrameOutputs { surface: true, ..FrameOutputs::default() };
    for (n, (text, intrinsics, names)) in cases.into_iter().enumerate() {
        let path = dir.path().join(format!("transforms-{n}.json"));
        std::fs::write(&path, text).unwrap();
        let views = camera_file::read(&path, &base, (w, h)).unwrap().views;
        assert_eq!(views.iter().map(|v| v.name.as_str()).collect::<Vec<_>>(), names);
        for ((view, (fx, fy, cx, cy)), c2w) in views.iter().zip(intrinsics).zip(poses) {
            assert_eq!((view.width, view.height), (w, h));
            let mut scene = Scene { camera: view.camera, ..ambient_scene(w, h) };
            let m = flat_color(&mut scene, [0.8, 0.6, 0.4]);
            scene.objects.push(Object {
                mesh: Mesh::sphere(192, m),
                model: glam::Mat4::IDENTITY,
                cull_back_faces: false,
            });
            for backend in [Backend::Compute, Backend::Cpu] {
                let frame = render_outputs(backend, &scene, outputs);
                let distance = frame.ray_distance(&view.camera);
                let (mut inside, mut outside) = (0, 0);
                for j in 0..h {
                    for i in 0..w {
                        let (o, d) = nerfstudio_ray(c2w, fx, fy, cx, cy, i, j);
                        let b = o.dot(d);
                        let closest = (o - d * b).length();
                        if (closest - 1.0).abs() < 0.01 {
                            continue;
                        }
                        let what = format!("{} on {backend}: pixel ({i}, {j})", view.name);
                        let t = frame.triangle_at(i, j);
                        if closest > 1.0 {
                            assert_eq!(t, None, "{what} shows the sphere, which nerfstudio's ray misses");
                            outside += 1;
                            continue;
                        }
                        assert!(t.is_some(), "{what} misses the sphere");
                        let expected = -b - (b * b - (o.length_squared() - 1.0)).sqrt();
                        let got = distance[(j * w + i) as usize] as f64;
                        let p = o + d * expected;
                        let tolerance = 6e-4 / p.dot(-d).abs().max(0.05) * 1.2;
                        assert!((got - expected).abs() < tolerance, "{what}: distance {got}, expected {expected}");
                        inside += 1;
                    }
                }
                assert!(inside > 200 && outside > 200, "{}: {inside} on the sphere, {outside} off it", view.name);
            }
        }
    }
}

/// The distance along the ray with SSAA comes from the sample the depth came from, and an
/// orthographic camera's is its eye depth.
#[test]
fn ray_distance_follows_the_depth_sample() {
    let (w, h) = (40u32, 30u32);
    let k = Intrinsics { fx: 45.0, fy: 40.0, cx: 12.0, cy: 20.0, skew: 5.0, width: w, height: h };
    let camera = Camera {
        eye: glam::Vec3::new(0.5, 0.4, 3.0),
        target: glam::Vec3::ZERO,
        near: 0.5,
        far: 20.0,
        projection: Projection::Intrinsics(k),
        ..Camera::default()
    };
    let mut scene = Scene { camera, ..ambient_scene(w, h) };
    let m = flat_color(&mut scene, [0.8, 0.6, 0.4]);
    scene.objects.push(Object { mesh: Mesh::sphere(192, m), model: glam::Mat4::IDENTITY, cull_back_faces: false });
    let outputs = FrameOutputs { surface: true, ..FrameOutputs::default() };
    let eye = camera.eye.as_dvec3();
    for backend in [Backend::Compute, Backend::Cpu] {
        let frame = render_adjusted(
            backend,
            &scene,
            |r| {
                r.set_outputs(outputs).unwrap();
                r.set_ssaa(2).unwrap();
            },
            |r| {
                r.set_outputs(FrameOutputs::default()).unwrap();
                r.set_ssaa(1).unwrap();
            },
        );
        assert_eq!(frame.ssaa, 2);
        let distance = frame.ray_distance(&camera);
        let mut checked = 0;
        for y in 0..h {
            for x in 0..w {
                // Sample (1, 1) of the pixel's 2×2: OpenCV's ray through it, cast here.
                let (u, v) = (x as f64 + 0.75 - 0.5, y as f64 + 0.75 - 0.5);
                let yy = (v - k.cy as f64) / k.fy as f64;
                let xx = (u - k.cx as f64 - k.skew as f64 * yy) / k.fx as f64;
                let (f, r, up) = camera.axes();
                let d = (f + r * xx - up * yy).normalize();
                let b = eye.dot(d);
                let disc = b * b - (eye.length_squared() - 1.0);
                let closest = (eye - d * b).length();
                if (closest - 1.0).abs() < 0.02 || frame.triangle_at(x, y).is_none() {
                    continue;
                }
                assert!(disc > 0.0, "{backend}: pixel ({x}, {y}) shows the sphere its ray misses");
                let expected = -b - disc.sqrt();
                let got = distance[(y * w + x) as usize] as f64;
                assert!((got - expected).abs() < 2e-3, "{backend}: pixel ({x}, {y}): {got}, expected {expected}");
                checked += 1;
            }
        }
        assert!(checked > 200, "{backend}: {checked} pixels on the sphere");
    }
    let ortho = Camera { projection: Projection::OrthographicIntrinsics(k), ..camera };
    let frame = render_outputs(Backend::Cpu, &Scene { camera: ortho, ..scene.clone() }, outputs);
    assert_eq!(frame.ray_distance(&ortho), frame.eye_depth, "orthographic: the distance from the image plane");
}

/// Malformed camera files: each error names the file, the frame or view (or CSV line)
/// and the key, and says what is allowed.
#[test]
fn malformed_camera_files_name_the_frame_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let good = serde_json::to_string(&look_at_origin(DVec3::new(0.0, 0.0, 4.0))).unwrap();
    let scaled = "[[2,0,0,0],[0,2,0,0],[0,0,2,4],[0,0,0,1]]";
    let frame = |extra: &str| format!(r#"{{"file_path": "a.png", "transform_matrix": {good}{extra}}}"#);
    let k = "[[50, 0, 32], [0, 50, 24], [0, 0, 1]]";
    let view = |extra: &str| format!(r#"{{"width": 64, "height": 48, "K": {k}, "camera_to_world": {good}{extra}}}"#);
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("transforms.json", format!(r#"{{"camera_angle_x": 0.7, "frames": [{}, {{"file_path": "b.png"}}]}}"#, frame("")), &["frames[1].transform_matrix: is missing"]),
        ("transforms.json", format!(r#"{{"camera_angle_x": 0.7, "frames": [{{"transform_matrix": {scaled}}}]}}"#), &["frames[0].transform_matrix", "not a rigid motion"]),
        ("transforms.json", r#"{"camera_angle_x": 0.7, "frames": [{"transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,4]]}]}"#.into(), &["frames[0].transform_matrix", "4 rows of 4 numbers"]),
        ("transforms.json", format!(r#"{{"fl_x": 50, "frames": [{}]}}"#, frame("")), &["fl_x", "no `w` and `h`"]),
        ("transforms.json", format!(r#"{{"fl_x": 50, "w": 64, "frames": [{}]}}"#, frame("")), &["w: is given without the other"]),
        ("transforms.json", format!(r#"{{"frames": [{}]}}"#, frame("")), &["frames[0].fl_x: has no focal length", "camera_angle_x"]),
        ("transforms.json", format!(r#"{{"camera_angle_x": 0.7, "camera_model": "OPENCV_FISHEYE", "frames": [{}]}}"#, frame("")), &["camera_model", "OPENCV_FISHEYE", "allowed"]),
        ("transforms.json", format!(r#"{{"camera_angle_x": 4.0, "frames": [{}]}}"#, frame("")), &["camera_angle_x", "0 < angle < π"]),
        ("transforms.json", format!(r#"{{"camera_angle_x": 0.7, "w": 0, "h": 48, "frames": [{}]}}"#, frame("")), &["w: 0 is not an image size"]),
        ("transforms.json", "{\"frames\": [\n{\"file_path\": \"a.png\",\n}]}".into(), &["transforms.json:3:", "not JSON"]),
        ("transforms.json", r#"{"camera_angle_x": 0.7, "frames": []}"#.into(), &["has no views"]),
        ("views.json", format!(r#"{{"convention": "opencv", "views": [{}, {{"width": 64, "height": 48, "camera_to_world": {good}}}]}}"#, view("")), &["views[1].K: is missing"]),
        ("views.json", format!(r#"{{"convention": "opencv", "views": [{{"width": 64, "height": 48, "K": [[50,0,32],[0,50,24],[0,1,1]], "camera_to_world": {good}}}]}}"#), &["views[0].K", "[0, 0, 1]"]),
        ("views.json", format!(r#"{{"convention": "opencv", "views": [{}]}}"#, view(r#", "fov": 3"#)), &["views[0].fov: is not a key", "allowed"]),
        ("views.json", format!(r#"{{"views": [{}]}}"#, view("")), &["views[0].convention: is missing"]),
        ("views.json", format!(r#"{{"convention": "colmap", "views": [{}]}}"#, view("")), &["convention: \"colmap\"", "\"opencv\""]),
        ("views.json", format!(r#"{{"convention": "opencv", "views": [{}]}}"#, view(r#", "projection": "fisheye""#)), &["views[0].projection", "\"orthographic\""]),
        ("views.json", format!(r#"{{"convention": "opencv", "views": [{}]}}"#, view(r#", "world_to_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"#)), &["views[0].world_to_camera", "give one"]),
        ("views.json", r#"{"cameras": []}"#.into(), &["neither `frames`", "nor `views`"]),
        ("cameras.csv", "width,height,fx,fy,cx,cy,convention,focal\n".into(), &["cameras.csv:1:", "column `focal` is not one"]),
        ("cameras.csv", "width,height,fy,cx,cy,convention,c2w00\n".into(), &["has no column `fx`"]),
        ("cameras.csv", "width,height,fx,fy,cx,cy,convention\n64,48,50,50,32,24,opencv\n".into(), &["has no pose"]),
        ("cameras.csv", format!("width,height,fx,fy,cx,cy,convention,{}\n64,48,50,50,32,24,opencv,1,0,0,0,0,1,0,0,0,0,1,4\n64,48,50,abc,32,24,opencv,1,0,0,0,0,1,0,0,0,0,1,4\n", pose_columns(12)), &["cameras.csv:3:", "column fy: `abc` is not a finite number"]),
        ("cameras.csv", format!("width,height,fx,fy,cx,cy,convention,{}\n64,48,50,50,32,24,opencv,2,0,0,0,0,2,0,0,0,0,2,4\n", pose_columns(12)), &["cameras.csv:2:", "not a rigid motion"]),
        ("cameras.csv", format!("width,height,fx,fy,cx,cy,convention,{}\n64,48,50,50,32,24,opencv,1,0,0,0,0,1,0,0,0,0,1,4,0,0,0\n", pose_columns(15)), &["bottom row"]),
        ("cameras.csv", format!("width,height,fx,fy,cx,cy,convention,{}\n64.5,48,50,50,32,24,opencv,1,0,0,0,0,1,0,0,0,0,1,4\n", pose_columns(12)), &["cameras.csv:2:", "column width: 64.5 is not an image size"]),
        ("cameras.csv", format!("width,height,fx,fy,cx,cy,convention,{}\n64,48,-50,50,32,24,opencv,1,0,0,0,0,1,0,0,0,0,1,4\n", pose_columns(12)), &["cameras.csv:2:", "fx -50"]),
    ];
    let base = Camera::default();
    for (name, text, expected) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, &text).unwrap();
        let error = camera_file::read(&path, &base, (64, 48)).expect_err(&text).to_string();
        assert!(error.contains(name), "{error}: names the file");
        for e in expected {
            assert!(error.contains(e), "{text}\ngave: {error}\nexpected it to say: {e}");
        }
    }
}

/// A transforms.json as instant-ngp's colmap2nerf writes it: sizes as floats (`1080.0`), a
/// lens distortion, keys of its own (`aabb_scale`, `sharpness`). It reads, with one
/// warning naming the distortion, and its K is its `fl_x`, `fl_y` and its principal point
/// less a half pixel.
#[test]
fn a_colmap2nerf_file_reads_with_a_warning_for_its_distortion() {
    let dir = tempfile::tempdir().unwrap();
    let pose = serde_json::to_string(&look_at_origin(DVec3::new(3.2, -5.5, -1.0))).unwrap();
    let text = format!(
        r#"{{"camera_angle_x": 0.748, "camera_angle_y": 1.219, "fl_x": 1375.52, "fl_y": 1374.49,
            "k1": 0.0578421, "k2": -0.0805099, "p1": -0.000980296, "p2": 0.00015575,
            "cx": 554.558, "cy": 965.268, "w": 1080.0, "h": 1920.0, "aabb_scale": 4,
            "frames": [{{"file_path": "images/0001.jpg", "sharpness": 31.75, "transform_matrix": {pose}}},
                       {{"file_path": "images/0002.jpg", "sharpness": 34.47, "transform_matrix": {pose}}}]}}"#
    );
    let path = dir.path().join("transforms.json");
    std::fs::write(&path, text).unwrap();
    let file = camera_file::read(&path, &Camera::default(), (64, 48)).unwrap();
    assert_eq!(file.views.len(), 2);
    assert_eq!(file.warnings.len(), 1, "the distortion is told once: {:?}", file.warnings);
    let warning = file.warnings[0].to_string();
    assert!(warning.contains("transforms.json") && warning.contains("k1 = 0.0578421"), "{warning}");
    let view = &file.views[0];
    assert_eq!((view.name.as_str(), view.width, view.height), ("0001", 1080, 1920));
    let k = view.camera.intrinsics(1080, 1920);
    assert_eq!((k.fx, k.fy, k.cx, k.cy), (1375.52, 1374.49, (554.558f64 - 0.5) as f32, (965.268f64 - 0.5) as f32));
    // The command line renders it, saying so.
    let scene = scene_file(dir.path(), false);
    let out = tilelight()
        .arg("render")
        .arg(&scene)
        .args(["--backend", "cpu", "--width", "54", "--height", "96", "--cameras"])
        .arg(&path)
        .arg("-o")
        .arg(dir.path().join("{name}.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && stderr.contains("warning:") && stderr.contains("undistorted"), "{stderr}");
    assert!(dir.path().join("0001.png").is_file() && dir.path().join("0002.png").is_file());
}

/// The first `n` of c2w00 … c2w33, as CSV columns.
fn pose_columns(n: usize) -> String {
    (0..n).map(|k| format!("c2w{}{}", k / 4, k % 4)).collect::<Vec<_>>().join(",")
}

/// Each view of a camera file renders at the file's size for it, unless `--width` or
/// `--height` says otherwise (then K scales with the image).
#[test]
fn each_view_renders_at_its_file_s_size() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path(), false);
    let pose = serde_json::to_string(&look_at_origin(DVec3::new(0.5, 0.5, 4.0))).unwrap();
    let views = format!(
        r#"{{"convention": "opengl", "views": [
            {{"name": "wide", "width": 64, "height": 32, "K": [[60, 0, 31.5], [0, 60, 15.5], [0, 0, 1]], "camera_to_world": {pose}}},
            {{"name": "tall", "width": 24, "height": 40, "K": [[30, 0, 11.5], [0, 30, 19.5], [0, 0, 1]], "camera_to_world": {pose}}}]}}"#
    );
    let file = dir.path().join("views.json");
    std::fs::write(&file, views).unwrap();
    let size = |name: &str| {
        let image = image::open(dir.path().join(name)).unwrap();
        (image.width(), image.height())
    };
    run(tilelight()
        .arg("render")
        .arg(&scene)
        .args(["--backend", "cpu", "--cameras"])
        .arg(&file)
        .arg("-o")
        .arg(dir.path().join("{name}.png")));
    assert_eq!((size("wide.png"), size("tall.png")), ((64, 32), (24, 40)));
    run(tilelight()
        .arg("render")
        .arg(&scene)
        .args(["--backend", "cpu", "--width", "48", "--cameras"])
        .arg(&file)
        .arg("-o")
        .arg(dir.path().join("w-{name}.png")));
    assert_eq!((size("w-wide.png"), size("w-tall.png")), ((48, 32), (48, 40)));
}

/// Camera files choose their layout by name, and the CLI checks `--depth-along`'s values
/// and that it goes with `--depth`.
#[test]
fn layouts_by_name_and_the_depth_flag() {
    assert_eq!(CameraFormat::of(Path::new("out/transforms.json")), Ok(CameraFormat::Transforms));
    assert_eq!(CameraFormat::of(Path::new("transforms_train.json")), Ok(CameraFormat::Transforms));
    assert_eq!(CameraFormat::of(Path::new("views.json")), Ok(CameraFormat::Json));
    assert_eq!(CameraFormat::of(Path::new("a.CSV")), Ok(CameraFormat::Csv));
    assert!(CameraFormat::of(Path::new("a.txt")).unwrap_err().contains(".csv"));
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path(), false);
    let out = tilelight().arg("render").arg(&scene).args(["-o", "x.png", "--depth-along", "ray"]).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--depth"));
    let out = tilelight()
        .arg("render")
        .arg(&scene)
        .args(["-o", "x.png", "--depth", "x.exr", "--depth-along", "eye"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("allowed: axis, ray"), "{stderr}");
}
