//! PNG plots of benchmark results: median frame time against triangles, pixels and
//! lights, one line per backend, on log–log axes.
//!
//! Drawn with `plotters`' bitmap backend into a buffer that the `image` crate encodes.
//! Text uses the DejaVu Sans font embedded from `assets/` (`tools::font`), so plots
//! come out the same on a bare machine with no system fonts or fontconfig.

use std::path::{Path, PathBuf};

use plotters::backend::BitMapBackend;
use plotters::prelude::*;

use super::result::BenchResult;
use crate::{Error, Result};

/// Size of every plot, in pixels.
pub const PLOT_SIZE: (u32, u32) = (1200, 800);

/// One plot: which group it shows, and what its x axis is.
struct PlotSpec {
    file: &'static str,
    group: &'static str,
    title: &'static str,
    x_desc: &'static str,
    x: fn(&BenchResult) -> f64,
}

const PLOTS: [PlotSpec; 3] = [
    PlotSpec {
        file: "time-vs-triangles.png",
        group: "scaling-triangles",
        title: "Frame time vs. triangles",
        x_desc: "triangles in the scene",
        x: |r| r.triangles as f64,
    },
    PlotSpec {
        file: "time-vs-pixels.png",
        group: "scaling-pixels",
        title: "Frame time vs. image size",
        x_desc: "pixels (width × height)",
        x: |r| r.width as f64 * r.height as f64,
    },
    PlotSpec {
        file: "time-vs-lights.png",
        group: "many-lights",
        title: "Frame time vs. lights",
        x_desc: "lights in the scene",
        x: |r| r.lights as f64,
    },
];

/// Line colours, one per backend in the order they first appear.
const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Writes `time-vs-triangles.png` (group `scaling-triangles`), `time-vs-pixels.png`
/// (`scaling-pixels`) and `time-vs-lights.png` (`many-lights`) into `dir`, creating it:
/// each only when its group has a result without an error. `title_suffix` (the device
/// and the date, say) is appended to every title. Returns the paths written.
pub fn write_plots(dir: &Path, results: &[BenchResult], title_suffix: &str) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for spec in &PLOTS {
        let group: Vec<&BenchResult> = results.iter().filter(|r| r.group == spec.group).collect();
        let points: Vec<&BenchResult> = group
            .iter()
            .copied()
            .filter(|r| r.error.is_none())
            .filter(|r| r.median_ms.is_some_and(|m| m.is_finite() && m > 0.0) && (spec.x)(r) > 0.0)
            .collect();
        if points.is_empty() {
            continue;
        }
        // A result that failed or was skipped has no point, but its backend's legend
        // entry says where.
        let failed: Vec<&BenchResult> =
            group.iter().copied().filter(|r| r.error.is_some() || r.skipped.is_some()).collect();
        std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
        let path = dir.join(spec.file);
        draw(&path, spec, &points, &failed, title_suffix)?;
        written.push(path);
    }
    Ok(written)
}

fn plot_error(path: &Path, what: impl std::fmt::Display) -> Error {
    Error::Io { path: path.to_path_buf(), source: std::io::Error::other(format!("drawing the plot: {what}")) }
}

/// A log axis range around `values` (all > 0), padded by a fifth of a decade each side.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let pad = 10f64.powf(0.2);
    (lo / pad)..(hi * pad)
}

/// 1500 → "1.5k", 2_073_600 → "2.1M", 0.25 → "0.25".
fn short_number(v: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let a = v.abs();
    if a >= 1e9 {
        trim(format!("{:.1}", v / 1e9)) + "G"
    } else if a >= 1e6 {
        trim(format!("{:.1}", v / 1e6)) + "M"
    } else if a >= 1e3 {
        trim(format!("{:.1}", v / 1e3)) + "k"
    } else if a >= 1.0 || a == 0.0 {
        trim(format!("{v:.1}"))
    } else {
        // Two significant digits.
        let decimals = (1.0 - a.log10().floor()) as usize;
        trim(format!("{v:.decimals$}"))
    }
}

/// Milliseconds as plain numbers: 1000 → "1000", 0.25 → "0.25".
fn plain_number(v: f64) -> String {
    if v.abs() >= 1.0 || v == 0.0 {
        format!("{v:.0}")
    } else {
        short_number(v)
    }
}

fn draw(
    path: &Path,
    spec: &PlotSpec,
    points: &[&BenchResult],
    failed: &[&BenchResult],
    title_suffix: &str,
) -> Result<()> {
    crate::tools::font::register().map_err(|e| plot_error(path, e))?;
    let (width, height) = PLOT_SIZE;
    let mut buffer = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;

        let mut backends: Vec<&str> = Vec::new();
        for r in points.iter().chain(failed) {
            if !backends.contains(&r.backend.as_str()) {
                backends.push(&r.backend);
            }
        }
        let title =
            if title_suffix.is_empty() { spec.title.to_string() } else { format!("{} — {title_suffix}", spec.title) };
        let x_range = log_range(points.iter().map(|r| (spec.x)(r)));
        let y_range = log_range(points.iter().filter_map(|r| r.median_ms));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 26))
            .margin(24)
            .x_label_area_size(64)
            .y_label_area_size(88)
            .build_cartesian_2d(x_range.log_scale(), y_range.log_scale())
            .map_err(|e| plot_error(path, e))?;
        chart
            .configure_mesh()
            .x_desc(spec.x_desc)
            .y_desc("median frame time (ms)")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .x_label_formatter(&|v| short_number(*v))
            .y_label_formatter(&|v| plain_number(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| plot_error(path, e))?;

        let mut any_over_budget = false;
        for (i, backend) in backends.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let mut series: Vec<(f64, f64, bool)> = points
                .iter()
                .filter(|r| r.backend == *backend)
                .filter_map(|r| Some(((spec.x)(r), r.median_ms?, r.over_budget)))
                .collect();
            series.sort_by(|a, b| a.0.total_cmp(&b.0));
            any_over_budget |= series.iter().any(|p| p.2);

            let at = |skipped: bool| -> Vec<String> {
                failed
                    .iter()
                    .filter(|r| r.backend == *backend && r.skipped.is_some() == skipped)
                    .map(|r| short_number((spec.x)(r)))
                    .collect()
            };
            let (failures, skips) = (at(false), at(true));
            let mut notes = Vec::new();
            if !failures.is_empty() {
                notes.push(format!("failed at {}", failures.join(", ")));
            }
            if !skips.is_empty() {
                notes.push(format!("skipped at {}", skips.join(", ")));
            }
            let label =
                if notes.is_empty() { backend.to_string() } else { format!("{backend} ({})", notes.join("; ")) };
            chart
                .draw_series(LineSeries::new(series.iter().map(|p| (p.0, p.1)), color.stroke_width(2)))
                .map_err(|e| plot_error(path, e))?
                .label(label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-12, 0), (12, 0)], color.stroke_width(2))
                        + Circle::new((0, 0), 4, color.filled())
                });
            // Measured points filled; over-budget ones (a single warm-up frame) hollow
            // and larger.
            chart
                .draw_series(series.iter().filter(|p| !p.2).map(|p| Circle::new((p.0, p.1), 5, color.filled())))
                .map_err(|e| plot_error(path, e))?;
            chart
                .draw_series(series.iter().filter(|p| p.2).map(|p| Circle::new((p.0, p.1), 8, color.stroke_width(2))))
                .map_err(|e| plot_error(path, e))?;
        }
        if any_over_budget {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(|e| plot_error(path, e))?
                .label("hollow: over budget (one frame)")
                .legend(|(x, y)| Circle::new((x, y), 7, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    let image = image::RgbImage::from_raw(width, height, buffer)
        .ok_or_else(|| plot_error(path, "the plot buffer has the wrong size"))?;
    image
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|source| Error::Encode { path: path.to_path_buf(), source })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::bench::result::{BenchError, Stage};

    fn result(group: &str, backend: &str, triangles: u64, lights: u32, (w, h): (u32, u32), ms: f64) -> BenchResult {
        BenchResult {
            scene: format!("{group}-{triangles}-{lights}-{w}x{h}"),
            group: group.into(),
            backend: backend.into(),
            width: w,
            height: h,
            triangles,
            lights,
            frames: 10,
            median_ms: Some(ms),
            min_ms: Some(ms * 0.9),
            max_ms: Some(ms * 1.2),
            triangles_per_s: Some(triangles as f64 / (ms / 1e3)),
            pixels_per_s: Some((w * h) as f64 / (ms / 1e3)),
            ..BenchResult::default()
        }
    }

    fn synthetic() -> Vec<BenchResult> {
        let mut results = Vec::new();
        for (backend, scale) in [("compute", 1.0), ("pipeline", 0.6), ("cpu", 40.0)] {
            for n in [10_000u64, 100_000, 1_000_000, 3_000_000, 10_000_000] {
                let mut r = result("scaling-triangles", backend, n, 3, (1920, 1080), scale * (0.5 + n as f64 / 2e5));
                if backend == "cpu" && n >= 3_000_000 {
                    r.over_budget = true;
                    r.frames = 1;
                }
                results.push(r);
            }
            for (w, h) in [(256, 256), (512, 512), (1024, 768), (1920, 1080), (3840, 2160)] {
                results.push(result(
                    "scaling-pixels",
                    backend,
                    100_000,
                    8,
                    (w, h),
                    scale * (0.3 + (w * h) as f64 / 1e6),
                ));
            }
        }
        // An error is skipped, not plotted at 0.
        results.push(BenchResult {
            error: Some(BenchError::new(Stage::Frame, "device lost")),
            ..result("scaling-triangles", "pipeline", 20_000_000, 3, (1920, 1080), 0.0)
        });
        // `many-lights` only has failures: no plot.
        results.push(BenchResult {
            error: Some(BenchError::new(Stage::Upload, "too many lights")),
            ..result("many-lights", "compute", 500_000, 1024, (1920, 1080), 0.0)
        });
        results.push(result("medium", "compute", 500_000, 8, (1920, 1080), 4.0));
        results
    }

    #[test]
    fn writes_decodable_non_trivial_plots_for_groups_with_results() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("plots");
        let written = write_plots(&out, &synthetic(), "Test GPU, 2025-01-01").unwrap();
        let names: Vec<String> =
            written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(names, ["time-vs-triangles.png", "time-vs-pixels.png"]);
        assert!(!out.join("time-vs-lights.png").exists());
        for path in &written {
            assert!(path.exists());
            let image = image::open(path).unwrap().to_rgb8();
            assert_eq!(image.dimensions(), PLOT_SIZE);
            let first = *image.get_pixel(0, 0);
            let differing = image.pixels().filter(|p| **p != first).count();
            assert!(differing > 5_000, "{}: only {differing} pixels differ from the background", path.display());
            let mut colors: Vec<[u8; 3]> = image.pixels().map(|p| p.0).collect();
            colors.sort_unstable();
            colors.dedup();
            assert!(colors.len() > 16, "{}: {} colours", path.display(), colors.len());
        }
    }

    #[test]
    fn text_is_drawn_with_the_embedded_font() {
        // The title is the only text in the top 40 rows; with no font it would stay blank.
        let dir = tempfile::tempdir().unwrap();
        let results: Vec<BenchResult> = synthetic().into_iter().filter(|r| r.group == "scaling-pixels").collect();
        let written = write_plots(dir.path(), &results, "suffix").unwrap();
        let image = image::open(&written[0]).unwrap().to_rgb8();
        let dark = (0..40)
            .flat_map(|y| (0..PLOT_SIZE.0).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0.iter().all(|&c| c < 128))
            .count();
        assert!(dark > 200, "only {dark} dark pixels where the title should be");
    }

    #[test]
    fn no_results_no_plots() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("none");
        assert!(write_plots(&out, &[], "").unwrap().is_empty());
        assert!(!out.exists());
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short_number(1500.0), "1.5k");
        assert_eq!(short_number(2_073_600.0), "2.1M");
        assert_eq!(short_number(10_000_000.0), "10M");
        assert_eq!(short_number(100.0), "100");
        assert_eq!(short_number(0.25), "0.25");
        assert_eq!(short_number(0.05), "0.05");
        assert_eq!(plain_number(1000.0), "1000");
        assert_eq!(plain_number(0.3), "0.3");
    }
}
