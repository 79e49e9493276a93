//! The command line: exit status, messages, and no output file on failure.

use std::process::Command;

fn tilelight() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
}

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");

#[test]
fn renders_an_example_to_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("box.png");
    let status = tilelight()
        .args(["render", &format!("{EXAMPLES}/cornell-box.toml"), "-o"])
        .arg(&out)
        .args(["--width", "96", "--height", "64", "--validation"])
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (96, 64), "flags override the scene's size");
}

#[test]
fn bad_scene_fails_with_file_and_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, "[camera]\neye = [0, 0, 5]\n\n[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 270\n").unwrap();
    let out = dir.path().join("out.png");
    let result = tilelight().arg("render").arg(&scene).arg("-o").arg(&out).output().unwrap();
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("bad.toml:8:") && stderr.contains("cutoff") && stderr.contains("0 < cutoff <= 180"),
        "{stderr}"
    );
    assert!(!out.exists(), "no output file on error");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left behind");
}

#[test]
fn unknown_field_is_reported_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("typo.toml");
    std::fs::write(&scene, "[output]\nwidth = 64\nhieght = 48\n").unwrap();
    let result = tilelight().arg("render").arg(&scene).arg("-o").arg(dir.path().join("o.png")).output().unwrap();
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("typo.toml:3:") && stderr.contains("hieght") && stderr.contains("height"), "{stderr}");
}

#[test]
fn info_lists_devices_and_the_pick() {
    let result = tilelight().arg("info").output().unwrap();
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.lines().any(|l| l.starts_with("0: ")), "{stdout}");
    assert!(stdout.contains("picked: "), "{stdout}");
}

#[test]
fn unknown_device_is_a_clear_error() {
    let result = tilelight().args(["info", "--device", "no-such-gpu"]).output().unwrap();
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("no-such-gpu") && stderr.contains("the devices are"), "{stderr}");
    // The command line names its flag, not the library's setting.
    assert!(stderr.contains("`--device`") && !stderr.contains("ContextDesc"), "{stderr}");
}

#[test]
fn compare_reports_each_pair_and_writes_heat_maps() {
    let dir = tempfile::tempdir().unwrap();
    let result = tilelight()
        .args(["compare", &format!("{EXAMPLES}/cornell-box.toml"), "--width", "64", "--height", "64", "--validation"])
        .args(["--max-share-over-one", "0.001", "--diff-out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "{stdout}{}", String::from_utf8_lossy(&result.stderr));
    for pair in ["compute vs pipeline", "compute vs cpu", "pipeline vs cpu"] {
        assert!(stdout.contains(pair), "{stdout}");
    }
    for file in [
        "compute.png",
        "pipeline.png",
        "cpu.png",
        "diff-compute-pipeline.png",
        "diff-compute-cpu.png",
        "diff-pipeline-cpu.png",
    ] {
        let image = image::open(dir.path().join(file)).unwrap();
        assert_eq!((image.width(), image.height()), (64, 64), "{file}");
    }
}

#[test]
fn compare_fails_when_a_tolerance_is_exceeded() {
    // The compute pass shades in f32 from reconstructed positions, the CPU in f64: on this
    // scene they differ by 1/255 at some pixels (as any two such backends do somewhere on
    // 30 000 lit pixels), so a zero tolerance fails. (What each tolerance checks is
    // unit-tested in src/compare.rs.)
    let result = tilelight()
        .args(["compare", &format!("{EXAMPLES}/lecture.toml"), "--width", "200", "--height", "150"])
        .args(["--backends", "compute,cpu", "--max-color-diff", "0"])
        .output()
        .unwrap();
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("tolerance exceeded") && stderr.contains("compute vs cpu"), "{stderr}");
}

#[test]
fn cpu_backend_needs_no_vulkan() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cpu.png");
    let result = tilelight()
        .args([
            "render",
            &format!("{EXAMPLES}/cornell-box.toml"),
            "--backend",
            "cpu",
            "--width",
            "32",
            "--height",
            "32",
            "-o",
        ])
        .arg(&out)
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    assert!(out.exists());
}

#[test]
fn without_a_driver_the_error_suggests_the_cpu_backend() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gpu.png");
    let result = tilelight()
        .args(["render", &format!("{EXAMPLES}/cornell-box.toml"), "-o"])
        .arg(&out)
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("mesa-vulkan-drivers") && stderr.contains("--backend cpu"), "{stderr}");
    assert!(!stderr.contains("Backend::Cpu"), "{stderr}");
    assert!(!out.exists());
}

/// What the library names as a setting (`Renderer::set_ssaa`), the command line names as
/// its flag.
#[test]
fn library_errors_name_the_flag_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ssaa.png");
    let result = tilelight()
        .args(["render", &format!("{EXAMPLES}/cornell-box.toml"), "--backend", "pipeline", "--ssaa", "2", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("does not do SSAA (`--ssaa`)") && !stderr.contains("Renderer::"), "{stderr}");
    assert!(!out.exists());
}

/// A tiny scene for the output tests, rendered by the cpu backend (no Vulkan needed).
fn tiny_scene(dir: &std::path::Path) -> std::path::PathBuf {
    let scene = dir.join("tiny.toml");
    std::fs::write(
        &scene,
        "[output]\nwidth = 24\nheight = 16\n[[object]]\nshape = \"sphere\"\n[[light]]\ntype = \"ambient\"\nambient = [1, 1, 1]\n",
    )
    .unwrap();
    scene
}

fn render_tiny_to(scene: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    tilelight().arg("render").arg(scene).args(["--backend", "cpu", "-o"]).arg(out).output().unwrap()
}

fn is_png(bytes: &[u8]) -> bool {
    image::load_from_memory_with_format(bytes, image::ImageFormat::Png).is_ok_and(|i| i.width() == 24)
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_written_into_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    // A full device: a clear error and a failing exit status.
    let full = render_tiny_to(&scene, std::path::Path::new("/dev/full"));
    let stderr = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("/dev/full") && stderr.contains("No space left"), "{stderr}");
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
    // The null device takes the image and stays a device.
    let null = render_tiny_to(&scene, std::path::Path::new("/dev/null"));
    assert!(null.status.success(), "{}", String::from_utf8_lossy(&null.stderr));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    // A FIFO: a reader gets the whole PNG, and the FIFO stays a FIFO.
    let fifo = dir.path().join("pipe.png");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let piped = render_tiny_to(&scene, &fifo);
    assert!(piped.status.success(), "{}", String::from_utf8_lossy(&piped.stderr));
    assert!(is_png(&reader.join().unwrap()));
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    // `-` is standard output.
    let stdout = render_tiny_to(&scene, std::path::Path::new("-"));
    assert!(stdout.status.success() && is_png(&stdout.stdout));
}

#[cfg(unix)]
#[test]
fn links_are_followed_and_files_keep_their_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let scene = tiny_scene(dir.path());
    let target = dir.path().join("target.png");
    std::fs::write(&target, b"old").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
    let link = dir.path().join("link.png");
    std::os::unix::fs::symlink("target.png", &link).unwrap();
    let out = render_tiny_to(&scene, &link);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    assert!(is_png(&std::fs::read(&target).unwrap()), "the file it points to has the image");
    assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o640, "the file keeps its mode");
    // A link to a file that does not exist yet: the file is made.
    let dangling = dir.path().join("dangling.png");
    std::os::unix::fs::symlink("made.png", &dangling).unwrap();
    assert!(render_tiny_to(&scene, &dangling).status.success());
    assert!(is_png(&std::fs::read(dir.path().join("made.png")).unwrap()));
    // A directory is refused, and left alone.
    let refused = render_tiny_to(&scene, dir.path());
    assert_eq!(refused.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("is a directory"));
}

#[test]
fn usage_errors_exit_with_2_and_other_errors_with_1() {
    let usage = tilelight().args(["render", "--no-such-flag"]).output().unwrap();
    assert_eq!(usage.status.code(), Some(2), "{}", String::from_utf8_lossy(&usage.stderr));
    let missing =
        tilelight().args(["render", "no-such-scene.toml", "--backend", "cpu", "-o", "x.png"]).output().unwrap();
    assert_eq!(missing.status.code(), Some(1));
}

#[test]
fn a_value_missing_at_the_end_of_the_file_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("cut.toml");
    std::fs::write(&scene, "[camera]\nfov_y = ").unwrap();
    let out = render_tiny_to(&scene, &dir.path().join("out.png"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cut.toml:2:") && stderr.contains("a value is expected"), "{stderr}");
}

/// The lecture scene casts shadows: the pipeline backend refuses it with the reason and
/// writes nothing; `--no-shadows` renders it there, and with the shadows on the compute
/// backend draws a darker floor under the ball than without.
#[test]
fn no_shadows_turns_every_light_s_shadows_off() {
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let result = tilelight()
            .args(["render", &format!("{EXAMPLES}/lecture.toml"), "--width", "80", "--height", "60", "-o"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        (result, out)
    };
    let (refused, out) = render("pipeline.png", &["--backend", "pipeline"]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("casts shadows") && stderr.contains("--no-shadows"), "{stderr}");
    assert!(!stderr.contains("Scene::remove_shadows"), "{stderr}");
    assert!(!out.exists());
    let (ok, _) = render("pipeline.png", &["--backend", "pipeline", "--no-shadows"]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let (with, with_png) = render("with.png", &[]);
    let (without, without_png) = render("without.png", &["--no-shadows"]);
    assert!(with.status.success() && without.status.success());
    let sum = |p: &std::path::Path| image::open(p).unwrap().to_rgb8().pixels().map(|p| p.0[0] as u64).sum::<u64>();
    assert!(sum(&with_png) < sum(&without_png), "shadows take light away");
}

/// `bench --no-shadows`: the pipeline backend measures the lecture scene, which it reports
/// as an error with the scene's shadows on.
#[test]
fn bench_no_shadows_lets_the_pipeline_measure_the_lecture() {
    let run = |extra: &[&str]| {
        let out = tilelight()
            .args(["bench", &format!("{EXAMPLES}/lecture.toml"), "--backends", "pipeline", "--frames", "1"])
            .args(["--warmup", "0", "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let error = &report["results"][0]["error"];
        (!error.is_null()).then(|| (error["stage"].clone(), error["message"].as_str().unwrap_or("").to_string()))
    };
    let (stage, refused) = run(&[]).expect("an error with shadows on");
    assert!(refused.contains("casts shadows") && refused.contains("`--no-shadows`"), "{refused}");
    assert_eq!(stage, "upload");
    assert_eq!(run(&["--no-shadows"]), None);
}

/// A reader that closes standard output early (`tilelight info | true`) ends the run
/// quietly: exit status 0 and no panic, for every subcommand that prints.
#[test]
fn a_closed_stdout_ends_the_run_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, "[output]\nwidth = 16\nheight = 12\n[[object]]\nshape = \"cube\"\n").unwrap();
    let scene = scene.to_str().unwrap();
    let report = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/bench/lavapipe-2026-12-13.json");
    let runs: [&[&str]; 7] = [
        &["info"],
        &["compare", scene],
        &["bench", scene, "--backends", "cpu", "--frames", "1", "--json"],
        &["bench", scene, "--backends", "cpu", "--frames", "1"],
        &["bench", scene, "--backends", "cpu", "--frames", "1", "--baseline", report],
        &["bench-compare", report, report],
        &["render", scene, "-o", "-"],
    ];
    for args in runs {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tilelight"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away before anything is printed
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
    }
}

/// A cube seen by two cameras, `first` and `top`, written to `dir/s.toml`.
fn two_camera_scene(dir: &std::path::Path, first: &str) -> std::path::PathBuf {
    let scene = dir.join("s.toml");
    let cameras = format!(
        "[[camera]]\nname = \"{first}\"\neye = [0.0, 0.0, 5.0]\n[[camera]]\nname = \"top\"\neye = [0.0, 5.0, 0.1]\n"
    );
    let text = format!("[output]\nwidth = 16\nheight = 12\n[[object]]\nshape = \"cube\"\n{cameras}");
    std::fs::write(&scene, text).unwrap();
    scene
}

/// `compare` on a file of several cameras renders the one named by `--camera`, and
/// refuses to pick one silently; it names each backend once, as `bench` does.
#[test]
fn compare_picks_a_camera_by_name_and_each_backend_once() {
    let dir = tempfile::tempdir().unwrap();
    let scene = two_camera_scene(dir.path(), "front");
    let run = |args: &[&str]| tilelight().arg("compare").arg(&scene).args(args).output().unwrap();
    let out = run(&["--backends", "compute,cpu"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(err.contains("2 cameras (`front`, `top`); pick one with --camera NAME"), "{err}");
    let out = run(&["--backends", "compute,cpu", "--camera", "side"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no camera of that name; its cameras: `front`, `top`"));
    let out = run(&["--backends", "compute,cpu", "--camera", "top"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = run(&["--backends", "compute,compute", "--camera", "top"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--backends lists `compute` twice"));
}

/// A view named `-` does not send its image to standard output through `-o '{name}'`.
#[test]
fn a_view_named_dash_is_not_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let scene = two_camera_scene(dir.path(), "-");
    let out = tilelight().current_dir(dir.path()).arg("render").arg(&scene).args(["-o", "{name}"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("for view `-` the path is `-`, which is standard output"), "{err}");
    assert!(out.stdout.is_empty());
}
