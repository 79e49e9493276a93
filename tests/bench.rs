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
    // What the run ran on and with (docs/bench-schema.md).
    assert_eq!(json["schema_version"], 2);
    assert_eq!(json["tilelight_version"], env!("CARGO_PKG_VERSION"));
    assert!(json["git_commit"].as_str().is_some_and(|c| !c.is_empty()), "{json}");
    let started = json["started_utc"].as_str().expect("started_utc");
    assert!(started.len() == 20 && started.ends_with('Z') && started.as_bytes()[10] == b'T', "{started}");
    assert_eq!(&started[..10], json["date"].as_str().unwrap());
    for key in ["vendor_id", "device_id", "driver_version_raw"] {
        assert!(json[key].is_u64(), "{key} in {json}");
    }
    for key in ["device_type", "driver_name", "driver_info", "driver_version", "driver_version_scheme"] {
        assert!(json[key].is_string(), "{key} in {json}");
    }
    let vulkan = json["vulkan_version"].as_str().expect("vulkan_version");
    assert!(vulkan.split('.').count() == 3 && vulkan.starts_with("1."), "{vulkan}");
    // The cpu backend runs on the host CPU: its model is named.
    assert!(json["cpu_model"].is_string() || !std::path::Path::new("/proc/cpuinfo").exists(), "{json}");
    if json["driver_info"].as_str().unwrap().starts_with("Mesa ") {
        let version = json["driver_version"].as_str().unwrap();
        assert!(json["driver_info"].as_str().unwrap().contains(version), "{json}");
        assert_eq!(json["driver_version_scheme"], "mesa");
    }
    assert_eq!((json["frames"].as_u64(), json["duration_s"].is_null()), (Some(3), true));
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
        // Every frame's time, and the statistics of exactly those frames.
        let frames: Vec<f64> =
            r["frames_ms"].as_array().expect("frames_ms").iter().map(|t| t.as_f64().unwrap()).collect();
        assert_eq!(frames.len(), 3, "{r}");
        let mut sorted = frames.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(r["median_ms"].as_f64(), Some(sorted[1]));
        assert_eq!((r["min_ms"].as_f64(), r["max_ms"].as_f64()), (Some(sorted[0]), Some(sorted[2])));
        // Nearest rank: p90 and p99 of three frames are the third.
        assert_eq!((r["p90_ms"].as_f64(), r["p99_ms"].as_f64()), (Some(sorted[2]), Some(sorted[2])));
        let mean = frames.iter().sum::<f64>() / 3.0;
        let sd = (frames.iter().map(|t| (t - mean) * (t - mean)).sum::<f64>() / 2.0).sqrt();
        assert!((r["sd_ms"].as_f64().unwrap() - sd).abs() <= 1e-9 * sd.max(1.0), "{r}");
        assert!(r["skipped"].is_null() && r["check"].is_null(), "{r}");
        assert_eq!(r["over_budget"], false);
        assert!(r["error"].is_null(), "{r}");
        let passes = r["passes_ms"].as_object().expect("passes_ms object");
        let expected: &[&str] = match r["backend"].as_str().unwrap() {
            "compute" => &["transform", "setup", "tiles", "shade"],
            "pipeline" => &["draw"],
            _ => &["transform", "setup", "raster", "shade"],
        };
        for pass in expected {
            let median = passes.get(*pass).and_then(|v| v.as_f64());
            assert!(median.is_some(), "{pass} in {r}");
            // Per pass, every frame's time and the same statistics.
            let p = &r["passes"][*pass];
            assert_eq!(p["frames_ms"].as_array().map(Vec::len), Some(3), "{pass} in {r}");
            assert_eq!(p["median_ms"].as_f64(), median, "{pass} in {r}");
            for key in ["p90_ms", "p99_ms", "min_ms", "max_ms", "sd_ms"] {
                assert!(p[key].is_f64(), "{pass}.{key} in {r}");
            }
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
    for column in [
        "scene",
        "backend",
        "median_ms",
        "p90_ms",
        "p99_ms",
        "sd_ms",
        "over_budget",
        "skipped",
        "check",
        "tiles_ms",
        "tiles_p90_ms",
        "draw_ms",
        "device",
        "vendor_id",
        "driver_version",
        "vulkan_version",
        "tilelight_version",
        "git_commit",
        "started_utc",
    ] {
        assert!(header.iter().any(|h| h == column), "{column} in {header:?}");
    }
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let records: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 6);
    for row in &records {
        assert_eq!(&row[column("git_commit")], json["git_commit"].as_str().unwrap());
        assert_eq!(&row[column("started_utc")], started);
    }
}

fn bench_json(args: &[&str]) -> (std::process::Output, serde_json::Value) {
    let out = tilelight().arg("bench").args(args).arg("--json").output().unwrap();
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out, json)
}

#[test]
fn a_duration_renders_timed_frames_until_it_is_spent() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_scene(dir.path(), "small", 64, 1);
    let a = a.to_str().unwrap();
    let (out, json) = bench_json(&[a, "--backends", "compute,cpu", "--duration", "0.2", "--warmup", "1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!((json["frames"].is_null(), json["duration_s"].as_f64()), (true, Some(0.2)), "{json}");
    // The budget defaults to the duration and 3 s more.
    assert_eq!(json["max_seconds"].as_f64(), Some(3.2));
    for r in json["results"].as_array().unwrap() {
        let frames: Vec<f64> = r["frames_ms"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
        assert_eq!(r["frames"].as_u64(), Some(frames.len() as u64));
        let total: f64 = frames.iter().sum();
        let before_last: f64 = frames[..frames.len() - 1].iter().sum();
        assert!(total >= 200.0 - 1e-6 && before_last < 200.0, "{frames:?}");
    }
    // Bad values and a budget shorter than the duration are usage errors.
    for (args, message) in [
        (vec!["--duration", "0"], "--duration"),
        (vec!["--duration=-1"], "--duration"),
        (vec!["--duration", "nan"], "--duration"),
        (vec!["--duration", "inf"], "--duration"),
        (vec!["--duration", "1", "--frames", "3"], "cannot be used with"),
        (vec!["--duration", "5", "--max-seconds", "1"], "longer than --max-seconds 1"),
        (vec!["--skip-factor", "0.5"], "--skip-factor"),
        (vec!["--skip-factor", "nan"], "--skip-factor"),
    ] {
        let out = tilelight().arg("bench").arg(a).args(["--backends", "cpu"]).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}: nothing measured");
    }
}

/// Inverts a square of `side` pixels in the top-left corner of a PNG.
fn alter(path: &Path, side: u32) {
    let mut image = image::open(path).unwrap().into_rgb8();
    for y in 0..side.min(image.height()) {
        for x in 0..side.min(image.width()) {
            let p = image.get_pixel_mut(x, y);
            p.0 = p.0.map(|c| 255 - c);
        }
    }
    image.save(path).unwrap();
}

#[test]
fn the_check_passes_on_agreeing_frames_and_fails_on_an_altered_reference() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_scene(dir.path(), "small", 64, 1);
    let a = a.to_str().unwrap();
    let refs = dir.path().join("refs");
    let refs_arg = refs.to_str().unwrap();
    // Against the cpu backend, which is not measured: rendered for the check.
    let (out, json) = bench_json(&[a, "--backends", "compute,pipeline", "--frames", "1", "--check", "--validation"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(json["check"]["against"], "cpu");
    assert_eq!(json["check"]["max_share_over_one"].as_f64(), Some(0.01));
    for r in json["results"].as_array().unwrap() {
        let c = &r["check"];
        assert_eq!((c["passed"].as_bool(), c["reference"].as_str()), (Some(true), Some("cpu")), "{r}");
        assert_eq!(c["pixels"], 64 * 48);
        assert!(c["share_over_one"].as_f64().unwrap() <= 0.01 && c["coverage_differs"].is_u64(), "{r}");
        assert!(c["share_outside_edges"].is_null(), "no shadows, no shadow edges: {r}");
    }
    // With shadows, soft shadow edges are measured apart, and the frames pass.
    let shadows = dir.path().join("shadows.toml");
    std::fs::write(
        &shadows,
        "[output]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 2.0, 4.0]\n\
         [[light]]\ntype = \"ambient\"\nambient = [0.2, 0.2, 0.2]\n\
         [[light]]\ntype = \"point\"\nposition = [1.0, 3.0, 1.0]\ndiffuse = [9.0, 9.0, 9.0]\nshadows = true\n\
         [[object]]\nshape = \"sphere\"\ntranslate = [0.0, 0.8, 0.0]\nscale = 0.5\n\
         [[object]]\nshape = \"plane\"\nscale = 3.0\n",
    )
    .unwrap();
    let (out, json) = bench_json(&[shadows.to_str().unwrap(), "--backends", "compute,cpu", "--frames", "1", "--check"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for r in json["results"].as_array().unwrap() {
        assert!(r["error"].is_null(), "{r}");
        assert_eq!(r["check"]["passed"], true, "{r}");
        assert!(r["check"]["share_outside_edges"].as_f64().is_some_and(|s| s <= 0.01), "{r}");
    }
    // References saved from the cpu backend, then checked against: every backend passes.
    let (out, _) = bench_json(&[a, "--backends", "cpu", "--frames", "1", "--save-references", refs_arg]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reference = refs.join("small.png");
    let png = image::open(&reference).expect("the reference PNG").into_rgb8();
    assert_eq!(png.dimensions(), (64, 48));
    let check_dir = format!("--check={refs_arg}");
    let (out, json) = bench_json(&[a, "--backends", "compute,cpu", "--frames", "1", &check_dir]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for r in json["results"].as_array().unwrap() {
        assert_eq!(r["check"]["passed"], true, "{r}");
        assert!(r["check"]["reference"].as_str().unwrap().ends_with("small.png"), "{r}");
        assert!(r["check"]["coverage_differs"].is_null(), "a PNG has no triangle ids: {r}");
    }
    // 8 × 8 of 64 × 48 pixels inverted: 2.1 % of the pixels, over the 1 % allowed.
    alter(&reference, 8);
    let (out, json) = bench_json(&[a, "--backends", "compute,cpu", "--frames", "1", &check_dir]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--check: 2 result(s) failed") && stderr.contains("small compute"), "{stderr}");
    for r in json["results"].as_array().unwrap() {
        let c = &r["check"];
        assert_eq!(c["passed"], false, "{r}");
        let share = c["share_over_one"].as_f64().unwrap();
        assert!((share - 64.0 / (64.0 * 48.0)).abs() < 0.002, "about the square's share: {share}");
    }
    // The table marks them.
    let out = tilelight().args(["bench", a, "--backends", "cpu", "--frames", "1", &check_dir]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("[check FAILED: "),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    // A missing reference is an error naming the scene and the file, before anything is measured.
    let b = small_scene(dir.path(), "other", 32, 1);
    let out = tilelight().arg("bench").arg(&b).args(["--backends", "cpu", &check_dir]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("scene `other`") && stderr.contains("other.png") && stderr.contains("missing"), "{stderr}");
    assert!(out.stdout.is_empty());
    // Saving and checking against saved references at once is refused.
    let out = tilelight()
        .args(["bench", a, "--backends", "cpu", &check_dir, "--save-references", refs_arg])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

/// A report of one result (`s`, `compute`) with these frame times and a `shade` pass of
/// half of each.
fn report(frames: &[f64]) -> serde_json::Value {
    let mut sorted = frames.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median =
        |v: &[f64]| if v.len() % 2 == 1 { v[v.len() / 2] } else { 0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2]) };
    let halves: Vec<f64> = frames.iter().map(|t| t / 2.0).collect();
    serde_json::json!({
        "schema_version": 2,
        "device": "test device",
        "driver": "test driver",
        "date": "2026-01-01",
        "results": [{
            "scene": "s",
            "group": "file",
            "backend": "compute",
            "frames": frames.len(),
            "median_ms": median(&sorted),
            "frames_ms": frames,
            "passes_ms": {"shade": median(&sorted) / 2.0},
            "passes": {"shade": {"median_ms": median(&sorted) / 2.0, "frames_ms": halves}},
        }]
    })
}

/// 30 frame times around 20 ms, ±2 ms, scrambled.
fn frames(scale: f64) -> Vec<f64> {
    (0..30).map(|i| scale * (18.0 + ((i * 7) % 31) as f64 * 4.0 / 30.0)).collect()
}

fn write_json(dir: &Path, name: &str, value: &serde_json::Value) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string(value).unwrap()).unwrap();
    path
}

fn compare(old: &Path, new: &Path, extra: &[&str]) -> (std::process::Output, serde_json::Value) {
    let out = tilelight().arg("bench-compare").arg(old).arg(new).arg("--json").args(extra).output().unwrap();
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out, json)
}

#[test]
fn bench_compare_finds_known_changes_and_fails_if_slower() {
    let dir = tempfile::tempdir().unwrap();
    let base = frames(1.0);
    let mut sorted = base.clone();
    sorted.sort_by(f64::total_cmp);
    let old_median = 0.5 * (sorted[14] + sorted[15]);
    let old = write_json(dir.path(), "old.json", &report(&base));
    for (scale, verdict) in [(1.0, "no_significant_change"), (1.5, "slower"), (0.5, "faster")] {
        let new = write_json(dir.path(), &format!("new-{scale}.json"), &report(&frames(scale)));
        let (out, json) = compare(&old, &new, &[]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let changes = json["changes"].as_array().unwrap();
        assert_eq!(changes.len(), 2, "the frame and the shade pass: {json}");
        for (c, pass, median) in [(&changes[0], "frame", old_median), (&changes[1], "shade", old_median / 2.0)] {
            assert_eq!(c["pass"], pass);
            assert_eq!(c["verdict"], verdict, "×{scale}: {c}");
            let ratio = c["ratio"].as_f64().unwrap();
            assert!((ratio - scale).abs() < 1e-9, "×{scale}: {c}");
            assert!((c["old_median_ms"].as_f64().unwrap() - median).abs() < 1e-9, "{c}");
            let [lo, hi] = [c["interval"][0].as_f64().unwrap(), c["interval"][1].as_f64().unwrap()];
            assert!(lo <= scale && scale <= hi, "×{scale}: [{lo}, {hi}]");
            assert!(hi - lo < 0.25 * scale, "×{scale}: a narrow interval, [{lo}, {hi}]");
        }
        assert!(json["unmatched"].as_array().unwrap().is_empty());
        assert_eq!((json["resamples"].as_u64(), json["confidence"].as_f64()), (Some(2000), Some(0.95)));
        // Reproducible: the same files, the same intervals.
        assert_eq!(compare(&old, &new, &[]).1, json);
    }
    // --fail-if-slower: 1.5× is significantly slower by more than 10 %, not by more than 60 %.
    let slower = dir.path().join("new-1.5.json");
    let (out, _) = compare(&old, &slower, &["--fail-if-slower", "10"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("significantly slower") && stderr.contains("s compute frame"), "{stderr}");
    assert_eq!(compare(&old, &slower, &["--fail-if-slower", "60"]).0.status.code(), Some(0));
    for same in ["new-1.json", "new-0.5.json"] {
        assert_eq!(
            compare(&old, &dir.path().join(same), &["--fail-if-slower", "0"]).0.status.code(),
            Some(0),
            "{same}"
        );
    }
    let out =
        tilelight().arg("bench-compare").arg(&old).arg(&slower).args(["--fail-if-slower", "-5"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // The table says it too.
    let out = tilelight().arg("bench-compare").arg(&old).arg(&slower).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("95 % interval from 2000 bootstrap resamples") && stdout.contains("slower"), "{stdout}");
}

#[test]
fn bench_compare_lists_what_one_file_lacks_and_reads_old_reports() {
    let dir = tempfile::tempdir().unwrap();
    let mut one = report(&frames(1.0));
    let mut other = report(&frames(1.0));
    one["results"][0]["scene"] = "only-old".into();
    other["results"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"scene": "t", "backend": "cpu", "median_ms": 1.0}));
    let (a, b) = (write_json(dir.path(), "a.json", &one), write_json(dir.path(), "b.json", &other));
    let (out, json) = compare(&a, &b, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let unmatched: Vec<String> = json["unmatched"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| {
            format!(
                "{} {} {}",
                u["scene"].as_str().unwrap(),
                u["backend"].as_str().unwrap(),
                u["why"].as_str().unwrap()
            )
        })
        .collect();
    assert_eq!(
        unmatched,
        ["s compute only in the new file", "t cpu only in the new file", "only-old compute only in the old file"]
    );
    // A report from before per-frame times: medians compared, no interval, and it says so.
    let old = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bench/lavapipe-2026-12-13.json");
    let (out, json) = compare(&old, &old, &["--fail-if-slower", "0"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let changes = json["changes"].as_array().unwrap();
    assert!(changes.len() > 57, "every result and pass: {}", changes.len());
    for c in changes {
        assert_eq!((c["verdict"].as_str(), c["ratio"].as_f64()), (Some("not_tested"), Some(1.0)), "{c}");
        assert!(c["interval"].is_null() && c["note"].as_str().unwrap().contains("no per-frame times"), "{c}");
    }
    let out = tilelight().arg("bench-compare").arg(&old).arg(&old).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("not tested: no per-frame times in either file"));
    // A bad file names itself and the field.
    let bad = write_json(dir.path(), "bad.json", &serde_json::json!({"results": [{"scene": "s", "backend": 3}]}));
    let out = tilelight().arg("bench-compare").arg(&old).arg(&bad).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("bad.json") && stderr.contains("results[0].backend"), "{stderr}");
}

#[test]
fn bench_with_a_baseline_compares_and_fails_if_slower() {
    let dir = tempfile::tempdir().unwrap();
    let a = small_scene(dir.path(), "small", 64, 1);
    // A baseline where the cpu frame took a microsecond: this run is far slower.
    let mut fast = report(&[0.001; 5]);
    fast["results"][0]["scene"] = "small".into();
    fast["results"][0]["backend"] = "cpu".into();
    let baseline = write_json(dir.path(), "fast.json", &fast);
    let out = tilelight()
        .arg("bench")
        .arg(&a)
        .args(["--backends", "cpu", "--frames", "3", "--baseline"])
        .arg(&baseline)
        .args(["--fail-if-slower", "5"])
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stdout.contains("small") && stdout.contains("slower"), "{stdout}");
    assert!(stderr.contains("--fail-if-slower") && stderr.contains("small cpu frame"), "{stderr}");
    // Without --fail-if-slower the comparison is shown and the run succeeds; a bad
    // baseline fails before anything is measured.
    let out = tilelight()
        .arg("bench")
        .arg(&a)
        .args(["--backends", "cpu", "--frames", "2", "--baseline"])
        .arg(&baseline)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let missing = dir.path().join("missing.json");
    let out =
        tilelight().arg("bench").arg(&a).args(["--backends", "cpu", "--baseline"]).arg(&missing).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.json") && out.stdout.is_empty());
    let out = tilelight().arg("bench").arg(&a).args(["--backends", "cpu", "--fail-if-slower", "5"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "--fail-if-slower needs --baseline");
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
