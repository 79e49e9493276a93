//! `tilelight bench` runs and writes well-formed results (no test asserts a time), and
//! the turntable example renders through the library API.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tilelight() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
}

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");

fn small_scene(dir: &Path, name: &str, width: u32, lights: u32) -> PathBuf {
    let mut text = format!(
        "[output]\nwidth = {width}\nheight = 48\n[camera]\neye = [0.0, 0.5, 4.0]\n\
         [[light]]\ntype = \"ambient\"\nambient = [0.2, 0.2, 0.2]\n\
         [[object]]\nshape = \"sphere\"\nsegments = 32\n"
    );
    for i in 0..lights {
        text += &format!("[[light]]\ntype = \"point\"\nposition = [{i}.0, 2.0, 2.0]\ndiffuse = [3.0, 3.0, 3.0]\n");
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn bench_prints_json_of_the_documented_shape() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_scene(dir.path(), "small", 64, 1);
    let b = small_scene(dir.path(), "wide", 96, 3);
    let csv = dir.path().join("results.csv");
    let out = tilelight()
        .arg("bench")
        .args([&a, &b])
        .args(["--backends", "compute,pipeline,cpu", "--frames", "3", "--warmup", "1", "--json", "--validation"])
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert!(json["device"].as_str().is_some_and(|d| !d.is_empty()), "{json}");
    assert!(json["driver"].is_string());
    let results = json["results"].as_array().expect("results array");
    assert_eq!(results.len(), 6, "two scenes times three backends");
    for r in results {
        for key in ["scene", "backend"] {
            assert!(r[key].is_string(), "{key} in {r}");
        }
        for key in ["width", "height", "triangles", "lights", "frames"] {
            assert!(r[key].is_u64(), "{key} in {r}");
        }
        for key in ["median_ms", "min_ms", "max_ms", "triangles_per_s", "pixels_per_s"] {
            assert!(r[key].as_f64().is_some_and(|v| v > 0.0), "{key} in {r}");
        }
        assert!(r["min_ms"].as_f64() <= r["median_ms"].as_f64() && r["median_ms"].as_f64() <= r["max_ms"].as_f64());
        assert_eq!(r["frames"], 3, "{r}");
        assert_eq!(r["over_budget"], false);
        assert!(r["error"].is_null(), "{r}");
        let passes = r["passes_ms"].as_object().expect("passes_ms object");
        let expected: &[&str] = match r["backend"].as_str().unwrap() {
            "compute" => &["transform", "setup", "tiles", "shade"],
            "pipeline" => &["draw"],
            _ => &["transform", "setup", "raster", "shade"],
        };
        for pass in expected {
            assert!(passes.get(*pass).and_then(|v| v.as_f64()).is_some(), "{pass} in {r}");
        }
        let ratio = r["ratio_to_compute"].as_f64().expect("ratio to compute");
        if r["backend"] == "compute" {
            assert_eq!(ratio, 1.0);
        }
    }
    let scene_of = |r: &serde_json::Value| r["scene"].as_str().unwrap().to_string();
    assert_eq!(scene_of(&results[0]), "small");
    assert_eq!(scene_of(&results[3]), "wide");
    assert_eq!(results[3]["width"], 96);
    assert_eq!(results[3]["lights"], 4);

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let header = rows.headers().unwrap().clone();
    for column in ["scene", "backend", "median_ms", "over_budget", "tiles_ms", "draw_ms"] {
        assert!(header.iter().any(|h| h == column), "{column} in {header:?}");
    }
    assert_eq!(rows.records().count(), 6);
}

#[test]
fn a_backend_over_its_budget_is_measured_on_one_frame_and_marked() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_scene(dir.path(), "small", 64, 1);
    let out = tilelight()
        .arg("bench")
        .arg(&a)
        .args(["--backends", "compute,cpu", "--frames", "5", "--max-seconds", "0.000001", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for r in json["results"].as_array().unwrap() {
        assert_eq!(r["over_budget"], true, "{r}");
        assert_eq!(r["frames"], 1, "{r}");
        assert!(r["median_ms"].as_f64().unwrap() > 0.0);
    }
    // And the table says so.
    let out = tilelight()
        .arg("bench")
        .arg(&a)
        .args(["--backends", "cpu", "--frames", "2", "--max-seconds", "0.000001"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("over budget"), "{}", String::from_utf8_lossy(&out.stdout));
}

#[test]
fn bench_refuses_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_scene(dir.path(), "small", 64, 1);
    for (args, message) in [
        (vec!["--frames", "0"], "--frames"),
        (vec!["--backends", "cpu,cpu"], "twice"),
        (vec!["--max-seconds=-1"], "--max-seconds"),
        (vec!["--max-seconds", "0"], "--max-seconds"),
    ] {
        let out = tilelight().arg("bench").arg(&a).args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    // Range errors are usage errors, status 2, like every other bad value.
    for args in [vec!["--frames", "0"], vec!["--max-seconds", "0"], vec!["--max-seconds", "1e30"]] {
        let out = tilelight().arg("bench").arg(&a).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let out = tilelight().arg("bench").arg(&a).args(["--max-seconds", "1e30"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("too long"));
    // Files that cannot be written fail before anything is measured.
    let out =
        tilelight().arg("bench").arg(&a).args(["--backends", "cpu", "--csv", "/nonexistent/x.csv"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--csv") && stderr.contains("`/nonexistent` does not exist"), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing measured");
    let file = dir.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    let out = tilelight()
        .args(["bench", "--suite", "standard", "--only", "lecture", "--backends", "cpu", "--plot"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a directory") && out.stdout.is_empty());
    // Plots are of the suite's series: with scene files `--plot` is a usage error.
    let out = tilelight().arg("bench").arg(&a).args(["--backends", "cpu", "--plot"]).arg(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--suite standard"));
    let out = tilelight().arg("bench").arg(&a).args(["--backends", "cpu", "--only", "lecture"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--only applies to the built-in suite only"));
    let out = tilelight().arg("bench").output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--suite standard"));
    let out =
        tilelight().args(["bench", "--suite", "standard", "--only", "nope", "--backends", "cpu"]).output().unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--only nope") && stderr.contains("no scene `nope`"), "{stderr}");
    let out = tilelight().args(["bench", "missing.toml", "--backends", "cpu", "--json"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml"));
    // A result with no frame measured has no times: null, not 0.
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &json["results"][0];
    assert!(r["error"].is_object(), "{r}");
    for key in ["median_ms", "min_ms", "max_ms", "triangles_per_s", "pixels_per_s", "ratio_to_compute"] {
        assert!(r[key].is_null(), "{key} in {r}");
    }
}

#[test]
fn bench_writes_plots_for_a_series() {
    // The plots are of the suite's series; the library writes them from any results.
    let dir = tempfile::tempdir().unwrap();
    let results: Vec<tilelight::bench::BenchResult> = [10_000u64, 100_000, 1_000_000]
        .iter()
        .flat_map(|&n| {
            ["compute", "cpu"].map(move |backend| tilelight::bench::BenchResult {
                scene: format!("scaling-tris-{n}"),
                group: "scaling-triangles".into(),
                backend: backend.into(),
                width: 640,
                height: 480,
                triangles: n,
                frames: 3,
                median_ms: Some(n as f64 / 1000.0),
                min_ms: Some(1.0),
                max_ms: Some(2.0),
                ..Default::default()
            })
        })
        .collect();
    let written = tilelight::bench::plot::write_plots(dir.path(), &results, "test").unwrap();
    assert_eq!(written.len(), 1, "{written:?}");
    assert!(image::open(&written[0]).is_ok());
}

#[test]
fn the_turntable_example_renders_frames_without_new_objects() {
    // Built by `cargo test` beside the test binaries.
    let exe = std::env::current_exe().unwrap();
    let example = exe.parent().unwrap().parent().unwrap().join("examples").join("turntable");
    assert!(example.exists(), "{} is built", example.display());
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(&example)
        .arg(format!("{EXAMPLES}/cornell-box.toml"))
        .arg(dir.path())
        .args(["4", "compute"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let counts: Vec<&str> = stdout.lines().map(|l| l.split_once('(').map(|(_, c)| c).unwrap_or("")).collect();
    assert_eq!(counts.len(), 4, "{stdout}");
    assert!(counts.iter().all(|c| c == &counts[0] && c.contains("Vulkan objects")), "{stdout}");
    for i in 0..4 {
        let png = image::open(dir.path().join(format!("frame-{i:04}.png"))).unwrap();
        assert_eq!((png.width(), png.height()), (512, 512));
    }
}
