use super::*;
use glam::Vec3;

/// Cameras of every kind: look-at with a field of view, an orthographic window, K off
/// centre with skew, an orthographic K, and a pose matrix's axes.
fn cameras() -> Vec<Camera> {
    let base = Camera {
        eye: Vec3::new(2.5, 1.5, 4.0),
        target: Vec3::new(0.2, -0.1, 0.0),
        near: 0.25,
        far: 40.0,
        ..Camera::default()
    };
    let k = Intrinsics { fx: 91.3, fy: 70.1, cx: 24.7, cy: 41.2, skew: 2.5, width: 80, height: 60 };
    let (eye, orientation) = Convention::OpenCv
        .pose([[0.0, 0.6, 0.8, 1.0], [-1.0, 0.0, 0.0, 2.0], [0.0, -0.8, 0.6, -3.0], [0.0, 0.0, 0.0, 1.0]], true)
        .unwrap();
    vec![
        Camera { fov_y_deg: 37.0, ..base },
        Camera { projection: Projection::Orthographic { height: 3.3 }, ..base },
        Camera { projection: Projection::Intrinsics(k), ..base },
        Camera { projection: Projection::OrthographicIntrinsics(k), ..base },
        Camera { near: base.near, far: base.far, ..Camera::posed(eye, orientation) },
    ]
}

fn round_trip(format: CameraFormat, name: &str, cameras: &[Camera]) {
    let dir = tempfile::tempdir().unwrap();
    let names: Vec<String> = (0..cameras.len()).map(|i| format!("view-{i}")).collect();
    let images: Vec<String> = names.iter().map(|n| format!("images/{n}.png")).collect();
    let written: Vec<WrittenView> = cameras
        .iter()
        .enumerate()
        .map(|(i, c)| WrittenView { name: &names[i], image: Some(&images[i]), camera: c, width: 80, height: 60 })
        .collect();
    let path = dir.path().join(name);
    std::fs::write(&path, encode(format, &written).unwrap()).unwrap();
    let base = Camera { near: 0.25, far: 40.0, ..Camera::default() };
    let read = read(&path, &base, (1, 1)).unwrap().views;
    assert_eq!(read.len(), cameras.len());
    for (i, (view, camera)) in read.iter().zip(cameras).enumerate() {
        assert_eq!((view.name.as_str(), view.image.as_deref()), (names[i].as_str(), Some(images[i].as_str())));
        assert_eq!((view.width, view.height), (80, 60));
        let c = view.camera;
        // What rendering uses, bit for bit: K, the axes, the eye, the planes.
        assert_eq!(c.intrinsics(80, 60), camera.intrinsics(80, 60), "{name}: view {i}");
        assert_eq!(c.orientation(), camera.orientation(), "{name}: view {i}");
        assert_eq!((c.eye, c.near, c.far), (camera.eye, camera.near, camera.far), "{name}: view {i}");
        assert_eq!(c.is_orthographic(), camera.is_orthographic(), "{name}: view {i}");
        assert_eq!(c.view_proj(80, 60), camera.view_proj(80, 60), "{name}: view {i}");
    }
}

#[test]
fn every_layout_reads_back_the_cameras_it_wrote() {
    let all = cameras();
    round_trip(CameraFormat::Json, "views.json", &all);
    round_trip(CameraFormat::Csv, "cameras.csv", &all);
    // A transforms.json holds pinhole cameras without skew.
    let pinhole: Vec<Camera> = all
        .iter()
        .filter(|c| !c.is_orthographic())
        .map(|c| match c.projection {
            Projection::Intrinsics(k) => {
                Camera { projection: Projection::Intrinsics(Intrinsics { skew: 0.0, ..k }), ..*c }
            }
            _ => *c,
        })
        .collect();
    round_trip(CameraFormat::Transforms, "transforms.json", &pinhole);
}

/// Views sharing their intrinsics write them once, at the top of a transforms.json; views
/// that differ write their own per frame.
#[test]
fn a_transforms_json_shares_intrinsics_where_it_can() {
    let c = cameras()[0];
    let other = Camera { fov_y_deg: 20.0, ..c };
    let view = |camera| WrittenView { name: "v", image: None, camera, width: 80, height: 60 };
    let shared: serde_json::Value =
        serde_json::from_str(&encode(CameraFormat::Transforms, &[view(&c), view(&c)]).unwrap()).unwrap();
    assert!(shared.get("fl_x").is_some() && shared["frames"][0].get("fl_x").is_none());
    assert_eq!(shared["w"], 80);
    // A centred camera's principal point is the image's centre, in transforms.json's terms.
    assert_eq!((shared["cx"].as_f64(), shared["cy"].as_f64()), (Some(40.0), Some(30.0)));
    let apart: serde_json::Value =
        serde_json::from_str(&encode(CameraFormat::Transforms, &[view(&c), view(&other)]).unwrap()).unwrap();
    assert!(apart.get("fl_x").is_none() && apart["frames"][1].get("fl_x").is_some());
}
