//! Pixel-by-pixel comparison of two renders, and a heat map of where they differ.

use crate::gpu::frame::Frame;

/// How two renders of the same scene differ.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub pixels: usize,
    /// Pixels whose visible triangle differs (another id, or hit versus background).
    pub coverage_differs: usize,
    /// Largest per-channel color difference, in 1/255 units.
    pub max_diff: u8,
    /// Mean over pixels of the largest per-channel difference, in 1/255 units.
    pub mean_diff: f64,
    /// Pixels whose color differs by more than 1/255 in some channel.
    pub over_one: usize,
}

impl Comparison {
    pub fn share_over_one(&self) -> f64 {
        self.over_one as f64 / self.pixels.max(1) as f64
    }
}

/// Limits a comparison may not exceed (`tilelight compare --max-*`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tolerances {
    pub max_coverage_diff: Option<usize>,
    pub max_color_diff: Option<u8>,
    pub max_share_over_one: Option<f64>,
}

impl Tolerances {
    /// One line per tolerance that `c` (the comparison of `pair`) exceeds.
    pub fn violations(&self, pair: &str, c: &Comparison) -> Vec<String> {
        let mut out = Vec::new();
        if self.max_coverage_diff.is_some_and(|m| c.coverage_differs > m) {
            out.push(format!("{pair}: {} pixels differ in coverage", c.coverage_differs));
        }
        if self.max_color_diff.is_some_and(|m| c.max_diff > m) {
            out.push(format!("{pair}: a channel differs by {}/255", c.max_diff));
        }
        if self.max_share_over_one.is_some_and(|m| c.share_over_one() > m) {
            out.push(format!("{pair}: {:.4}% of pixels differ by more than 1/255", 100.0 * c.share_over_one()));
        }
        out
    }
}

/// Per pixel, the largest channel difference.
fn channel_diffs<'a>(a: &'a Frame, b: &'a Frame) -> impl Iterator<Item = u8> + 'a {
    a.rgb
        .chunks_exact(3)
        .zip(b.rgb.chunks_exact(3))
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0))
}

/// Compares two renders of the same size.
pub fn compare(a: &Frame, b: &Frame) -> Comparison {
    assert_eq!((a.width, a.height), (b.width, b.height), "renders of different sizes");
    let pixels = (a.width * a.height) as usize;
    let diffs: Vec<u8> = channel_diffs(a, b).collect();
    Comparison {
        pixels,
        coverage_differs: a.triangle.iter().zip(&b.triangle).filter(|(x, y)| x != y).count(),
        max_diff: diffs.iter().copied().max().unwrap_or(0),
        mean_diff: diffs.iter().map(|&d| d as f64).sum::<f64>() / pixels.max(1) as f64,
        over_one: diffs.iter().filter(|&&d| d > 1).count(),
    }
}

/// Pixels of `a` that differ from `reference` by more than 1/255 in some channel where
/// that channel also lies outside the range of `reference`'s values within `radius`
/// pixels (a square of side 2 · `radius` + 1), widened by 1/255: differences that are not
/// a blend of nearby reference colors. A soft shadow edge against a hard one, as the
/// compute backend's filtered shadow lookups draw it against the cpu backend's shadow
/// rays, is such a blend (`tests/backends.rs` holds the lecture's shadows to it with a
/// radius of 4); a wrong color in a flat region is not.
pub fn outside_neighbourhood(a: &Frame, reference: &Frame, radius: u32) -> usize {
    assert_eq!((a.width, a.height), (reference.width, reference.height), "renders of different sizes");
    let (w, h, r) = (a.width as i64, a.height as i64, radius as i64);
    let mut count = 0;
    for y in 0..h {
        for x in 0..w {
            let (p, q) = (a.pixel(x as u32, y as u32), reference.pixel(x as u32, y as u32));
            let outside = (0..3).any(|k| {
                if p[k].abs_diff(q[k]) <= 1 {
                    return false;
                }
                let (mut lo, mut hi) = (u8::MAX, u8::MIN);
                for yy in (y - r).max(0)..=(y + r).min(h - 1) {
                    for xx in (x - r).max(0)..=(x + r).min(w - 1) {
                        let v = reference.pixel(xx as u32, yy as u32)[k];
                        (lo, hi) = (lo.min(v), hi.max(v));
                    }
                }
                p[k].saturating_add(1) < lo || p[k] > hi.saturating_add(1)
            });
            count += outside as usize;
        }
    }
    count
}

/// An RGB heat map: where the renders agree, the first image in dim grey (for context);
/// blue for a difference of 1/255, then through green and yellow to red at 16/255 and
/// more; magenta where the visible triangle differs.
pub fn heat_map(a: &Frame, b: &Frame) -> Frame {
    let rgb = channel_diffs(a, b)
        .zip(a.triangle.iter().zip(&b.triangle))
        .zip(a.rgb.chunks_exact(3))
        .flat_map(|((d, (ta, tb)), p)| {
            if ta != tb {
                return [255, 0, 255];
            }
            match d {
                0 => {
                    let grey = ((p[0] as u32 + p[1] as u32 + p[2] as u32) / 12) as u8; // at most 63
                    [grey; 3]
                }
                1 => [40, 40, 255],
                _ => {
                    let t = (d.min(16) as f32 - 2.0) / 14.0; // 0 at 2/255, 1 at 16/255
                    if t < 0.5 {
                        [0, (128.0 + 254.0 * t) as u8, (200.0 * (1.0 - 2.0 * t)) as u8]
                    } else {
                        [255, (255.0 * (2.0 - 2.0 * t)) as u8, 0]
                    }
                }
            }
        })
        .collect();
    Frame { width: a.width, height: a.height, rgb, ..Frame::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(rgb: Vec<u8>, triangle: Vec<u32>) -> Frame {
        Frame { width: 2, height: 1, rgb, triangle, ..Default::default() }
    }

    #[test]
    fn counts_every_kind_of_difference() {
        let a = image(vec![10, 10, 10, 200, 0, 0], vec![0, 1]);
        let b = image(vec![11, 10, 10, 190, 0, 0], vec![0, 2]);
        let c = compare(&a, &b);
        assert_eq!(c.coverage_differs, 1);
        assert_eq!(c.max_diff, 10);
        assert_eq!(c.over_one, 1);
        assert!((c.mean_diff - 5.5).abs() < 1e-12);
        let heat = heat_map(&a, &b);
        assert_eq!(&heat.rgb[..3], &[40, 40, 255]);
        assert_eq!(&heat.rgb[3..], &[255, 0, 255]);
    }

    #[test]
    fn tolerances_report_exactly_what_is_exceeded() {
        let c = Comparison { pixels: 100, coverage_differs: 2, max_diff: 3, mean_diff: 0.1, over_one: 1 };
        let none = Tolerances::default();
        assert!(none.violations("a vs b", &c).is_empty());
        let at_limits =
            Tolerances { max_coverage_diff: Some(2), max_color_diff: Some(3), max_share_over_one: Some(0.01) };
        assert!(at_limits.violations("a vs b", &c).is_empty());
        let tight = Tolerances { max_coverage_diff: Some(1), max_color_diff: Some(2), max_share_over_one: Some(0.005) };
        let v = tight.violations("a vs b", &c);
        assert_eq!(v.len(), 3, "{v:?}");
        assert!(v[0].contains("2 pixels") && v[1].contains("3/255") && v[2].contains("1.0000%"), "{v:?}");
    }

    #[test]
    fn a_soft_edge_against_a_hard_one_is_inside_the_neighbourhood() {
        // A hard edge (0 | 200) against a soft one (0, 50, 100, 150, 200) along a row.
        let row = |values: [u8; 5]| Frame {
            width: 5,
            height: 1,
            rgb: values.iter().flat_map(|&v| [v, v, v]).collect(),
            ..Frame::default()
        };
        let hard = row([0, 0, 200, 200, 200]);
        let soft = row([0, 50, 100, 150, 200]);
        assert_eq!(compare(&soft, &hard).over_one, 3);
        assert_eq!(outside_neighbourhood(&soft, &hard, 4), 0);
        // Within one pixel, 150 at x = 3 sees only 200s: outside, as 50 at x = 1 is not (0 and 200).
        assert_eq!(outside_neighbourhood(&soft, &hard, 1), 1);
        assert_eq!(outside_neighbourhood(&soft, &hard, 0), 3);
        // A value no nearby reference pixel has: outside at any radius.
        let wrong = row([0, 0, 255, 200, 200]);
        assert_eq!(outside_neighbourhood(&wrong, &hard, 4), 1);
        // Within 1/255 of the range is inside; off by one step everywhere counts nowhere.
        assert_eq!(outside_neighbourhood(&row([0, 0, 201, 201, 199]), &hard, 0), 0);
    }

    #[test]
    fn identical_renders_compare_equal() {
        let a = image(vec![1, 2, 3, 4, 5, 6], vec![7, 8]);
        let c = compare(&a, &a.clone());
        assert_eq!((c.coverage_differs, c.max_diff, c.over_one), (0, 0, 0));
    }
}
