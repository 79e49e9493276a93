//! `bench --check`: a correctness gate on the frames measured.
//!
//! Each backend's last timed frame of a scene is compared with a reference image of the
//! same scene from the cpu backend, with [`crate::tools::compare`] (the comparison
//! `tilelight compare` prints):
//!
//! - `--check`: the reference is the cpu backend's own last frame when cpu is measured,
//!   else one frame of a cpu renderer made for it (untimed, after the scene's
//!   measurement, whether or not cpu's frames were skipped);
//! - `--check DIR`: the reference is `DIR/<scene>.png`, written before by
//!   `--save-references DIR` (the cpu backend's 8-bit RGB image, as `render` writes it).
//!   The cpu backend's own frame is then checked too. Every reference must exist before
//!   anything is measured.
//!
//! **Tolerance** ([`tolerances`]): a frame passes when at most [`MAX_SHARE_OVER_ONE`]
//! (1 %) of its pixels differ from the reference by more than 1/255 in some channel.
//! This is the bound the project's own tests hold compute against cpu to
//! (`tests/backends.rs`: colors within 1/255 but where Vulkan's arithmetic lets them
//! part, a handful of pixels), and it holds compute and pipeline too (within 2/255 on
//! 99.9 % of the pixels, the visible triangle differing only where Vulkan allows it).
//!
//! **With shadows** (a scene with a shadow-casting light), the compute backend's
//! filtered shadow lookups draw soft edges where the cpu backend's shadow rays cut hard
//! ones: on `medium-shadows`, 12 % of the pixels differ by more than 1/255, nearly all of
//! them values between the colors the cpu image has within 4 pixels. So a pixel counts
//! only where it also lies outside that range (widened by 1/255), the rule
//! `tests/backends.rs` holds the lecture's shadows to
//! ([`crate::tools::compare::outside_neighbourhood`] with a
//! radius of [`SHADOW_EDGE_RADIUS`]), and at most 1 % of the pixels may.
//!
//! Pixels whose visible triangle differs are counted (`coverage_differs`, against the
//! cpu frame only: a PNG holds no triangle ids) but not gated on, since Vulkan lets
//! implementations differ there and a difference that matters shows in the colors.
//! The largest difference (`max_diff`) is reported, not gated on: a shadow edge may
//! differ by dozens of steps.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::gpu::frame::Frame;
use crate::tools::compare::{compare, outside_neighbourhood, Comparison, Tolerances};

/// The share of pixels that may differ from the reference by more than 1/255 (with
/// shadows: and lie outside the reference's colors within [`SHADOW_EDGE_RADIUS`] pixels).
pub const MAX_SHARE_OVER_ONE: f64 = 0.01;

/// With shadows, a differing pixel whose color lies between the reference's colors this
/// many pixels around it is a soft shadow edge, not a failure.
pub const SHADOW_EDGE_RADIUS: u32 = 4;

/// The gate's tolerance, as `tilelight compare --max-share-over-one` takes it.
pub fn tolerances() -> Tolerances {
    Tolerances { max_share_over_one: Some(MAX_SHARE_OVER_ONE), ..Tolerances::default() }
}

/// What the frames are checked against.
#[derive(Clone, Debug, PartialEq)]
pub enum Against {
    /// The cpu backend's frame of the same scene, rendered in the same run.
    Cpu,
    /// `DIR/<scene>.png`, saved by `--save-references DIR`.
    Saved(PathBuf),
}

/// The gate's settings: what to check against, and where to save references.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckOptions {
    /// `None`: no check.
    pub against: Option<Against>,
    /// Write each scene's cpu image as `DIR/<scene>.png`.
    pub save: Option<PathBuf>,
}

impl CheckOptions {
    /// Whether a cpu image of every scene is needed (to check against, or to save).
    pub fn needs_cpu(&self) -> bool {
        self.against == Some(Against::Cpu) || self.save.is_some()
    }

    pub fn is_empty(&self) -> bool {
        self.against.is_none() && self.save.is_none()
    }
}

/// What the report says of the check, once: what was compared with what, and the tolerance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CheckInfo {
    /// `cpu` (the cpu backend's frame in the same run) or the reference directory.
    pub against: String,
    /// The tolerance: the largest share of pixels over 1/255.
    pub max_share_over_one: f64,
    /// With shadows, a pixel within the reference's colors this many pixels around it is
    /// a shadow edge, not counted.
    pub shadow_edge_radius: u32,
    /// Where references were written (`--save-references`), if anywhere.
    pub saved_to: Option<String>,
}

/// One frame checked against its reference.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CheckOutcome {
    /// `cpu`, or the reference file.
    pub reference: String,
    /// Within the tolerance. `false` too when there was no reference to compare with
    /// (`message` says why).
    pub passed: bool,
    /// Pixels compared (0 when nothing was).
    pub pixels: usize,
    /// Share of the pixels over 1/255 in some channel (the quantity gated on without
    /// shadows).
    pub share_over_one: Option<f64>,
    /// With shadows: the share of the pixels over 1/255 that also lie outside the
    /// reference's colors within 4 pixels (the quantity gated on); `None` without.
    pub share_outside_edges: Option<f64>,
    /// The largest channel difference, in 1/255 steps.
    pub max_diff: Option<u8>,
    /// Mean over pixels of the largest channel difference, in 1/255 steps.
    pub mean_diff: Option<f64>,
    /// Pixels whose visible triangle differs from the cpu frame's; `None` against a PNG.
    pub coverage_differs: Option<usize>,
    /// Why the frame failed, or could not be compared.
    pub message: Option<String>,
}

impl CheckOutcome {
    /// A frame that could not be compared (no reference): failed, with the reason.
    pub fn unchecked(reference: impl Into<String>, why: impl Into<String>) -> CheckOutcome {
        CheckOutcome { reference: reference.into(), passed: false, message: Some(why.into()), ..Default::default() }
    }

    /// The table's and the CSV's short form: `ok` or `FAILED` with the share.
    pub fn summary(&self) -> String {
        match (self.passed, self.share_over_one, self.share_outside_edges) {
            (true, Some(s), Some(e)) => {
                format!("ok ({:.3} % over 1/255, {:.3} % outside shadow edges)", 100.0 * s, 100.0 * e)
            }
            (true, Some(s), None) => format!("ok ({:.3} % over 1/255)", 100.0 * s),
            (true, None, _) => "ok".into(),
            (false, ..) => format!("FAILED: {}", self.message.as_deref().unwrap_or("outside the tolerance")),
        }
    }
}

/// Compares `frame` with `reference` (named `name` in the outcome); `shadows`: the scene
/// has shadow-casting lights, so soft shadow edges are allowed (the module's rule).
/// Coverage differences are counted where the reference has triangle ids (a frame, not
/// a PNG).
pub fn check_frame(frame: &Frame, reference: &Frame, name: &str, shadows: bool) -> CheckOutcome {
    if (frame.width, frame.height) != (reference.width, reference.height) {
        return CheckOutcome::unchecked(
            name,
            format!(
                "the reference is {}x{}, the frame {}x{}",
                reference.width, reference.height, frame.width, frame.height
            ),
        );
    }
    let ids = !reference.triangle.is_empty() && reference.triangle.len() == frame.triangle.len();
    let c: Comparison = compare(frame, reference);
    let allowed = 100.0 * MAX_SHARE_OVER_ONE;
    let (share_outside_edges, message) = if shadows {
        let share = outside_neighbourhood(frame, reference, SHADOW_EDGE_RADIUS) as f64 / c.pixels.max(1) as f64;
        let message = (share > MAX_SHARE_OVER_ONE).then(|| {
            format!(
                "against {name}: {:.4}% of pixels differ by more than 1/255 outside the reference's colors within \
                 {SHADOW_EDGE_RADIUS} pixels (at most {allowed} % allowed; {:.4}% differ in all, shadow edges \
                 included)",
                100.0 * share,
                100.0 * c.share_over_one()
            )
        });
        (Some(share), message)
    } else {
        let violations = tolerances().violations(&format!("against {name}"), &c);
        (None, (!violations.is_empty()).then(|| format!("{} (at most {allowed} % allowed)", violations.join("; "))))
    };
    CheckOutcome {
        reference: name.into(),
        passed: message.is_none(),
        pixels: c.pixels,
        share_over_one: Some(c.share_over_one()),
        share_outside_edges,
        max_diff: Some(c.max_diff),
        mean_diff: Some(c.mean_diff),
        coverage_differs: ids.then_some(c.coverage_differs),
        message,
    }
}

/// The reference file of `scene` in `dir`.
pub fn reference_path(dir: &Path, scene: &str) -> PathBuf {
    dir.join(format!("{scene}.png"))
}

/// Before anything is measured: every scene's reference exists in `dir` (for `--check
/// DIR`), or `dir` can take them (`--save-references DIR`, made if missing); and no two
/// scenes share a name, which would make them one file.
pub fn check_references(dir: &Path, scenes: &[String], saving: bool) -> Result<()> {
    for (i, name) in scenes.iter().enumerate() {
        if scenes[..i].contains(name) {
            return Err(Error::Usage(format!(
                "two scenes are named `{name}`, so their references would be one file ({}); rename one file",
                reference_path(dir, name).display()
            )));
        }
    }
    if saving {
        return match std::fs::metadata(dir) {
            Ok(meta) if meta.is_dir() => crate::api::output::check_destination(&dir.join("reference.png")),
            Ok(_) => Err(Error::Usage(format!("--save-references `{}`: not a directory", dir.display()))),
            Err(_) => crate::api::output::check_destination(dir),
        };
    }
    if !dir.is_dir() {
        return Err(Error::Usage(format!(
            "--check `{}`: no such directory of references; write one with --save-references {0}",
            dir.display()
        )));
    }
    for name in scenes {
        let path = reference_path(dir, name);
        if !path.is_file() {
            return Err(Error::Usage(format!(
                "scene `{name}`: its reference {} is missing; write it with --save-references {}",
                path.display(),
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Reads a reference PNG as an RGB frame (no triangle ids); the error names the file.
pub fn load_reference(path: &Path) -> Result<Frame> {
    let image = image::open(path)
        .map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(format!("not a readable PNG: {e}")),
        })?
        .into_rgb8();
    Ok(Frame { width: image.width(), height: image.height(), rgb: image.into_raw(), ..Frame::default() })
}

/// Writes `frame` (the cpu backend's) as `scene`'s reference in `dir`, making `dir`.
pub fn save_reference(dir: &Path, scene: &str, frame: &Frame) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_path_buf(), source })?;
    let path = reference_path(dir, scene);
    crate::api::output::write_png(&path, frame)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(w: u32, h: u32, rgb: impl Fn(usize) -> [u8; 3]) -> Frame {
        let n = (w * h) as usize;
        Frame { width: w, height: h, rgb: (0..n).flat_map(&rgb).collect(), triangle: vec![0; n], ..Frame::default() }
    }

    #[test]
    fn one_percent_of_pixels_over_one_step_passes_and_more_fails() {
        let reference = frame(10, 10, |_| [100, 100, 100]);
        // Off by one everywhere: within the tolerance (nothing over 1/255).
        let by_one = frame(10, 10, |_| [101, 99, 100]);
        let c = check_frame(&by_one, &reference, "cpu", false);
        assert!(c.passed, "{c:?}");
        assert_eq!((c.share_over_one, c.max_diff, c.coverage_differs), (Some(0.0), Some(1), Some(0)));
        // One pixel of 100 off by 40: 1 %, at the limit, passes.
        let one = frame(10, 10, |i| if i == 7 { [140, 100, 100] } else { [100, 100, 100] });
        let c = check_frame(&one, &reference, "cpu", false);
        assert!(c.passed && c.share_over_one == Some(0.01) && c.max_diff == Some(40), "{c:?}");
        // Two pixels off by 2: 2 %, fails, and says so.
        let two = frame(10, 10, |i| if i < 2 { [102, 100, 100] } else { [100, 100, 100] });
        let c = check_frame(&two, &reference, "cpu", false);
        assert!(!c.passed, "{c:?}");
        assert!(c.message.as_deref().unwrap().contains("2.0000% of pixels"), "{c:?}");
        assert!(c.summary().starts_with("FAILED"));
    }

    /// With shadows, a soft edge where the reference's is hard passes, however many
    /// pixels it covers; a wrong color in a flat region fails as without shadows.
    #[test]
    fn with_shadows_soft_edges_pass_and_wrong_colors_fail() {
        // The reference: a hard vertical shadow edge at x = 10 of a 20 × 10 image; the
        // frame: a ramp from 0 to 200 over x = 8..=11 (within 4 pixels of the edge).
        let hard = frame(20, 10, |i| if i % 20 < 10 { [0; 3] } else { [200; 3] });
        let ramp = |x: usize| match x {
            0..=7 => 0,
            8..=11 => (50 * (x - 7)) as u8,
            _ => 200,
        };
        let soft = frame(20, 10, |i| [ramp(i % 20); 3]);
        let plain = check_frame(&soft, &hard, "cpu", false);
        assert!(!plain.passed && plain.share_over_one == Some(0.15), "3 columns of 20: {plain:?}");
        let with = check_frame(&soft, &hard, "cpu", true);
        assert!(with.passed, "{with:?}");
        assert_eq!((with.share_outside_edges, with.share_over_one), (Some(0.0), Some(0.15)));
        // A 2 × 2 square of a color the reference has nowhere near: 4 of 200 pixels, 2 %.
        let wrong = frame(20, 10, |i| if (2..4).contains(&(i % 20)) && i / 20 < 2 { [90; 3] } else { [0; 3] });
        let c = check_frame(&wrong, &frame(20, 10, |_| [0; 3]), "cpu", true);
        assert!(!c.passed && c.share_outside_edges == Some(0.02), "{c:?}");
        assert!(c.message.as_deref().unwrap().contains("outside the reference's colors within 4 pixels"), "{c:?}");
    }

    #[test]
    fn a_reference_of_another_size_fails_clearly() {
        let c = check_frame(&frame(4, 4, |_| [0; 3]), &frame(4, 3, |_| [0; 3]), "refs/x.png", false);
        assert!(!c.passed);
        assert_eq!(c.message.as_deref(), Some("the reference is 4x3, the frame 4x4"));
    }

    #[test]
    fn references_round_trip_through_png_without_ids() {
        let dir = tempfile::tempdir().unwrap();
        let f = frame(3, 2, |i| [i as u8 * 40, 7, 200]);
        let path = save_reference(&dir.path().join("refs"), "scene", &f).unwrap();
        assert_eq!(path, dir.path().join("refs").join("scene.png"));
        let back = load_reference(&path).unwrap();
        assert_eq!((back.width, back.height, &back.rgb), (3, 2, &f.rgb));
        let c = check_frame(&f, &back, "scene.png", false);
        assert!(c.passed && c.coverage_differs.is_none(), "{c:?}");
        // A file that is not a PNG is an error naming it.
        std::fs::write(dir.path().join("bad.png"), b"not a png").unwrap();
        let e = load_reference(&dir.path().join("bad.png")).unwrap_err().to_string();
        assert!(e.contains("bad.png") && e.contains("not a readable PNG"), "{e}");
    }

    #[test]
    fn missing_references_and_shared_names_are_refused_before_measuring() {
        let dir = tempfile::tempdir().unwrap();
        let names = ["a".to_string(), "b".to_string()];
        save_reference(dir.path(), "a", &frame(1, 1, |_| [0; 3])).unwrap();
        let e = check_references(dir.path(), &names, false).unwrap_err().to_string();
        assert!(e.contains("scene `b`") && e.contains("b.png") && e.contains("is missing"), "{e}");
        save_reference(dir.path(), "b", &frame(1, 1, |_| [0; 3])).unwrap();
        check_references(dir.path(), &names, false).unwrap();
        let twice = ["a".to_string(), "a".to_string()];
        let e = check_references(dir.path(), &twice, true).unwrap_err().to_string();
        assert!(e.contains("two scenes are named `a`"), "{e}");
        let e = check_references(&dir.path().join("none"), &names, false).unwrap_err().to_string();
        assert!(e.contains("no such directory"), "{e}");
        check_references(&dir.path().join("new"), &names, true).unwrap();
    }
}
