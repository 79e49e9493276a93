//! Many views in one run: `[[camera]]` tables, `--turntable`, output path patterns,
//! `--shard`, `--keep-going`, and a 200-view turntable that creates nothing after its
//! first view.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::*;
use tilelight::Backend;
use tilelight::{Frame, FrameOutputs, Renderer, RendererOptions};

// The tests of this file run one at a time (`one_at_a_time`): one checks the process's
// resident memory, which any test running beside it would change.

fn tilelight() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
}

/// A sphere on a plane (no spot light, so no cone edge), seen by the cameras given.
fn scene_text(cameras: &str) -> String {
    format!(
        r#"
        [output]
        width = 48
        height = 36
        background = [0.1, 0.1, 0.2]
        {cameras}
        [[light]]
        type = "ambient"
        ambient = [0.2, 0.2, 0.2]
        [[light]]
        type = "point"
        position = [2.0, 3.0, 2.0]
        diffuse = [8.0, 8.0, 8.0]
        [[object]]
        shape = "sphere"
        segments = 24
        [[object]]
        shape = "plane"
        translate = [0.0, -1.0, 0.0]
        scale = 4.0
        "#
    )
}

const THREE: &str = r#"
    [[camera]]
    name = "front"
    eye = [0.0, 1.0, 4.0]
    [[camera]]
    name = "side"
    eye = [4.0, 1.0, 0.5]
    [[camera]]
    name = "top"
    eye = [0.3, 5.0, 0.3]
"#;

fn write_scene(dir: &Path, cameras: &str) -> PathBuf {
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene_text(cameras)).unwrap();
    path
}

fn render(scene: &Path, args: &[&str]) -> Output {
    tilelight().arg("render").arg(scene).args(args).output().unwrap()
}

fn files(dir: &Path, ext: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(ext))
        .collect();
    names.sort();
    names
}

/// Each `[[camera]]` is a view named by its `name`; the batch renders each one as the
/// cpu backend renders that camera on its own (compute against cpu, within 1/255).
#[test]
fn every_named_camera_is_a_view_that_renders_right() {
    let _serial = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), THREE);
    let pattern = dir.path().join("{name}.png");
    let run = render(&scene, &["--validation", "-o", pattern.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(files(dir.path(), ".png"), ["front.png", "side.png", "top.png"]);
    let parsed = parse(&scene_text(THREE));
    let mut cpu = Renderer::new(&RendererOptions { backend: Backend::Cpu, ..Default::default() }).unwrap();
    let uploaded = cpu.upload(&parsed).unwrap();
    let mut images = Vec::new();
    for named in &parsed.views {
        let got = image::open(dir.path().join(format!("{}.png", named.name))).unwrap().into_rgb8();
        let view = tilelight::scene::View { camera: named.camera, width: 48, height: 36 };
        let want = cpu.render(&uploaded, &view).unwrap();
        let over = got.as_raw().iter().zip(&want.rgb).filter(|(a, b)| a.abs_diff(**b) > 1).count();
        assert!(over * 1000 <= want.rgb.len(), "{}: {over} channels differ by more than 1/255", named.name);
        images.push(got);
    }
    assert!(images[0] != images[1] && images[1] != images[2], "the views differ");
}

#[test]
fn camera_names_must_be_there_unique_and_fit_a_file_name() {
    let _serial = one_at_a_time();
    let cases = [
        ("[[camera]]\nname = \"a\"\n[[camera]]\neye = [1.0, 1.0, 4.0]\n", "camera[1].name: missing"),
        (
            "[[camera]]\nname = \"a\"\n[[camera]]\nname = \"a\"\neye = [1.0, 1.0, 4.0]\n",
            "already the name of camera[0]",
        ),
        ("[[camera]]\nname = \"a/b\"\n", "cannot be part of a file name"),
    ];
    for (cameras, message) in cases {
        let e = tilelight::scene::parse(&scene_text(cameras), Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains(message) && e.starts_with("s.toml:"), "{e}");
    }
    // One camera needs no name.
    let one = parse(&scene_text("[camera]\neye = [0.0, 1.0, 4.0]\n"));
    assert_eq!(one.views.len(), 1);
    assert_eq!(one.views[0].name, "camera");
}

/// Several views and a path without a placeholder would overwrite one file: refused
/// before anything renders. A bad placeholder is refused too.
#[test]
fn a_batch_needs_a_pattern_in_every_output_path() {
    let _serial = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), THREE);
    let out = dir.path().join("{name}.png");
    let depth = dir.path().join("depth.exr");
    let run = render(&scene, &["-o", out.to_str().unwrap(), "--depth", depth.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("--depth") && err.contains("3 views") && err.contains("{name}"), "{err}");
    let run = render(&scene, &["-o", dir.path().join("{nme}.png").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&run.stderr).contains("`{nme}` is not a placeholder"));
    // Two views naming one file: a camera named like a turntable view.
    let clash = write_scene(
        dir.path(),
        "[[camera]]\nname = \"turntable-0\"\n[[camera]]\nname = \"b\"\neye = [1.0, 1.0, 4.0]\n",
    );
    let run = render(&clash, &["--turntable", "3", "-o", out.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("of view `turntable-0`") && err.contains("both name"), "{err}");
    assert!(files(dir.path(), ".png").is_empty() && files(dir.path(), ".exr").is_empty());
}

/// `--turntable N` adds N views after the file's cameras; `--shard K/N` renders the views
/// with index ≡ K (mod N), so N shards together write every file exactly once.
#[test]
fn shards_of_a_turntable_write_every_view_once() {
    let _serial = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "[camera]\neye = [0.0, 1.0, 4.0]\n");
    let all = tempfile::tempdir().unwrap();
    let pattern = |d: &Path| d.join("{index:03}-{name}.png").to_str().unwrap().to_string();
    let run = render(&scene, &["--turntable", "7", "-o", &pattern(all.path())]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let every = files(all.path(), ".png");
    assert_eq!(every.len(), 8);
    assert_eq!((every[0].as_str(), every[7].as_str()), ("000-camera.png", "007-turntable-6.png"));
    let shards = tempfile::tempdir().unwrap();
    let mut written = Vec::new();
    for k in 0..3 {
        let sub = shards.path().join(k.to_string());
        std::fs::create_dir(&sub).unwrap();
        let run = render(&scene, &["--turntable", "7", "--shard", &format!("{k}/3"), "-o", &pattern(&sub)]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        for name in files(&sub, ".png") {
            let index: usize = name[..3].parse().unwrap();
            assert_eq!(index % 3, k, "{name} in shard {k}");
            // The same view renders the same, whichever process renders it.
            assert_eq!(std::fs::read(sub.join(&name)).unwrap(), std::fs::read(all.path().join(&name)).unwrap());
            written.push(name);
        }
    }
    written.sort();
    assert_eq!(written, every);
    let run = render(&scene, &["--shard", "3/3", "-o", &pattern(all.path())]);
    assert_eq!(run.status.code(), Some(2), "a shard out of range is a usage error");
}

/// A view that fails is reported by name. Without `--keep-going` the batch stops there;
/// with it the other views are written and the exit status is the number that failed.
/// No progress bar is drawn when stderr is not a terminal.
#[test]
fn a_failed_view_is_named_and_keep_going_counts_failures() {
    let _serial = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), THREE);
    let out = tempfile::tempdir().unwrap();
    // The view `side` cannot be written, and only writing it tells: its file is a link to
    // a full device. (A destination that is wrong before anything renders, a directory,
    // say, stops the run before the first view: tests/outputs.rs.)
    std::os::unix::fs::symlink("/dev/full", out.path().join("side.png")).unwrap();
    let pattern = out.path().join("{name}.png");
    let run = render(&scene, &["-o", pattern.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("view `side` (index 1)") && err.contains("No space left on device"), "{err}");
    assert!(err.contains("stopped at view `side`"), "{err}");
    assert!(out.path().join("front.png").is_file() && !out.path().join("top.png").exists());

    let run = render(&scene, &["--keep-going", "-o", pattern.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1), "one view failed");
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("1 of 3 views failed: side"), "{err}");
    assert!(out.path().join("top.png").is_file());
    assert!(!err.contains("views ["), "no progress bar off a terminal: {err}");

    std::fs::remove_file(out.path().join("top.png")).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.path().join("top.png")).unwrap();
    let run = render(&scene, &["--keep-going", "-o", pattern.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2), "two views failed: {}", String::from_utf8_lossy(&run.stderr));
}

/// The loop `render` runs for a batch, through the library: 200 turntable views with
/// every output asked for, one uploaded scene and one reused frame. After the first view
/// no Vulkan object and no device memory is created, and resident memory stays flat.
#[test]
fn two_hundred_turntable_views_create_nothing_after_the_first() {
    let _serial = one_at_a_time();
    let scene = parse(&scene_text("[camera]\neye = [0.0, 1.0, 4.0]\n"));
    let views = tilelight::batch::views(&scene, 200);
    assert_eq!(views.len(), 201);
    let mut renderer = validated(Backend::Compute);
    renderer
        .set_outputs(
            FrameOutputs { surface: true, srgb: false, ..FrameOutputs::default() }.with(tilelight::planes::HDR),
        )
        .unwrap();
    let gpu_scene = renderer.upload(&scene).unwrap();
    let (objects, materials) = (scene.triangle_objects(), scene.triangle_materials());
    let mut frame = Frame::default();
    let counts = |r: &Renderer| device_counts(r).expect("a GPU renderer");
    let resident = resident_bytes;
    let (mut after_first, mut resident_early, mut bytes) = ((0, 0), 0, 0);
    for view in &views {
        renderer.render_into(&gpu_scene, &view.view, &mut frame).unwrap();
        let path = Path::new("view");
        bytes += tilelight::output::encode_png(&frame, path).unwrap().len()
            + tilelight::output::encode_depth_exr(path, &frame).unwrap().len()
            + tilelight::output::encode_normals_png(path, &frame).unwrap().len()
            + tilelight::output::encode_plane(path, &frame, tilelight::planes::HDR).unwrap().len()
            + tilelight::output::encode_id_png(path, &frame, &objects, "object").unwrap().len()
            + tilelight::output::encode_id_png(path, &frame, &materials, "material").unwrap().len()
            + tilelight::output::encode_mask_png(path, &frame).unwrap().len();
        match view.index {
            0 => after_first = counts(&renderer),
            20 => resident_early = resident(),
            _ => {}
        }
    }
    assert_eq!(counts(&renderer), after_first, "objects or allocations were created after the first view");
    let resident_late = resident();
    assert!(
        resident_late as f64 <= resident_early as f64 * 1.05,
        "resident memory grew from {resident_early} to {resident_late} bytes over 180 views"
    );
    assert!(bytes > 0);
    let messages = renderer.take_messages();
    assert!(messages.is_empty(), "{messages:#?}");
}

/// What cannot be written stops a batch before its first frame, with `--keep-going` too:
/// a missing directory in every view's path, or one view's name too long for a file.
#[test]
fn a_batch_whose_files_cannot_be_written_stops_before_rendering() {
    let _serial = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), THREE);
    let missing = dir.path().join("nodir/{index}.png");
    let start = std::time::Instant::now();
    let run = render(&scene, &["--turntable", "50", "--keep-going", "-o", missing.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(err.contains("does not exist; nothing was written") && !err.contains("views failed"), "{err}");
    assert!(start.elapsed() < std::time::Duration::from_secs(20), "it rendered first: {:?}", start.elapsed());

    let long = format!(
        "{THREE}\n[[camera]]\nname = \"{}\"\neye = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n",
        "a".repeat(300)
    );
    let scene = write_scene(dir.path(), &long);
    let out = tempfile::tempdir().unwrap();
    let run = render(&scene, &["--keep-going", "-o", out.path().join("{name}.png").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(err.contains("File name too long") && err.contains("nothing was written"), "{err}");
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0, "no view was written");
}

/// `--turntable N` is bounded, with the bound in the message; a shard makes only its own
/// views; turntable view 0 is the first camera exactly, so it renders the same image.
#[test]
fn turntables_are_bounded_made_per_shard_and_start_at_the_camera() {
    let _serial = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let scene_path = write_scene(dir.path(), "[camera]\neye = [0.3, 1.0, 4.0]\ntarget = [0.0, 0.2, 0.0]\n");
    let out = tempfile::tempdir().unwrap();
    let pattern = out.path().join("{index:06}.png");
    let run = render(&scene_path, &["--turntable", "100001", "-o", pattern.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("100001 is not in 0..=100000"));

    // The library: a batch of 100 001 views, of which a shard makes one.
    let scene = tilelight::scene::load(&scene_path).unwrap();
    let batch = tilelight::batch::Batch::new(&scene, 100_000).unwrap();
    assert_eq!(batch.len(), 100_001);
    let shard: Vec<_> = batch.shard(tilelight::batch::Shard { k: 77_777, n: 100_001 }).collect();
    assert_eq!((shard.len(), shard[0].index, shard[0].name.as_str()), (1, 77_777, "turntable-77776"));
    assert!(tilelight::batch::Batch::new(&scene, 100_001).is_err());
    let (camera, first) = (batch.view(0), batch.view(1));
    assert_eq!(first.name, "turntable-00000");
    assert_eq!(first.view.camera, camera.view.camera, "turntable view 0 is the camera itself");

    // The command line: one view of the largest turntable, planned in seconds.
    let start = std::time::Instant::now();
    let run = render(&scene_path, &["--turntable", "100000", "--shard", "1/100001", "-o", pattern.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(start.elapsed() < std::time::Duration::from_secs(30), "{:?}", start.elapsed());
    let written: Vec<_> = std::fs::read_dir(out.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(written, ["000001.png"]);
    // View 0 (the camera) and view 1 (turntable view 0) are the same image.
    let run = render(&scene_path, &["--turntable", "4", "-o", pattern.to_str().unwrap()]);
    assert!(run.status.success());
    let read = |i: usize| std::fs::read(out.path().join(format!("{i:06}.png"))).unwrap();
    assert_eq!(read(0), read(1));
}
