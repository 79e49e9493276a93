//! Summary statistics of frame times: median, nearest-rank percentiles, spread.
//!
//! - The **median** of `n` values is the middle one of the sorted values for odd `n`,
//!   and the mean of the two middle ones for even `n`.
//! - The **p-th percentile** (`0 < p ≤ 100`) is by the nearest-rank method: the value of
//!   rank `⌈p/100 · n⌉` (1-based) among the sorted values, so always one of the values
//!   measured (p90 of 5 frames is the largest, p90 of 20 frames the 18th). `p = 0` is the
//!   least value.
//! - The **standard deviation** is the sample standard deviation,
//!   `√(Σ (x − x̄)² / (n − 1))`; none for a single value.

use serde::{Deserialize, Serialize};

/// The median of `values` (see the module's definition); `None` for no values.
pub fn median(values: &[f64]) -> Option<f64> {
    let sorted = sorted(values);
    let n = sorted.len();
    match n {
        0 => None,
        n if n % 2 == 1 => Some(sorted[n / 2]),
        n => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

/// The nearest-rank `p`-th percentile of `sorted` (ascending), `p` in [0, 100]; `None`
/// for no values.
pub fn percentile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (p.clamp(0.0, 100.0) / 100.0 * sorted.len() as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, sorted.len()) - 1])
}

/// The nearest-rank `p`-th percentile of `values`, in any order.
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    percentile_sorted(&sorted(values), p)
}

/// The sample standard deviation (n − 1 in the denominator); `None` below two values.
pub fn standard_deviation(values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let squares: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
    Some((squares / (n - 1) as f64).sqrt())
}

fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// A pass's times over the timed frames, as `passes` in the JSON holds them: the summary
/// and every frame's time, in the order the frames were rendered.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Times {
    pub median_ms: Option<f64>,
    pub p90_ms: Option<f64>,
    pub p99_ms: Option<f64>,
    pub min_ms: Option<f64>,
    pub max_ms: Option<f64>,
    /// The sample standard deviation; `None` (JSON `null`) below two frames.
    pub sd_ms: Option<f64>,
    /// Every timed frame's time, in the order rendered.
    pub frames_ms: Vec<f64>,
}

impl Times {
    /// The summary of `frames_ms` (milliseconds, in the order rendered).
    pub fn of(frames_ms: Vec<f64>) -> Times {
        let sorted = sorted(&frames_ms);
        Times {
            median_ms: median(&sorted),
            p90_ms: percentile_sorted(&sorted, 90.0),
            p99_ms: percentile_sorted(&sorted, 99.0),
            min_ms: sorted.first().copied(),
            max_ms: sorted.last().copied(),
            sd_ms: standard_deviation(&frames_ms),
            frames_ms,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_of_known_inputs() {
        // 1..=10 in a shuffled order: rank ⌈p/100 · 10⌉.
        let ten = [7.0, 3.0, 10.0, 1.0, 9.0, 2.0, 8.0, 4.0, 6.0, 5.0];
        for (p, expected) in [(0.0, 1.0), (5.0, 1.0), (10.0, 1.0), (11.0, 2.0), (50.0, 5.0), (90.0, 9.0)] {
            assert_eq!(percentile(&ten, p), Some(expected), "p{p}");
        }
        assert_eq!(percentile(&ten, 91.0), Some(10.0));
        assert_eq!(percentile(&ten, 99.0), Some(10.0));
        assert_eq!(percentile(&ten, 100.0), Some(10.0));
        // Five frames: p90 and p99 are the slowest (ranks ⌈4.5⌉ = ⌈4.95⌉ = 5), p50 the third.
        let five = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(percentile(&five, 90.0), Some(5.0));
        assert_eq!(percentile(&five, 99.0), Some(5.0));
        assert_eq!(percentile(&five, 50.0), Some(3.0));
        assert_eq!(percentile(&five, 60.0), Some(3.0));
        assert_eq!(percentile(&five, 61.0), Some(4.0));
        // 1..=200: p99 is rank 198, p90 rank 180.
        let many: Vec<f64> = (1..=200).rev().map(f64::from).collect();
        assert_eq!(percentile(&many, 99.0), Some(198.0));
        assert_eq!(percentile(&many, 90.0), Some(180.0));
        assert_eq!(percentile(&[], 50.0), None);
        assert_eq!(percentile(&[4.0], 99.0), Some(4.0));
    }

    #[test]
    fn median_and_standard_deviation_of_known_inputs() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&[]), None);
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, squares 32, sample variance 32 / 7.
        let sd = standard_deviation(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert!((sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12, "{sd}");
        assert_eq!(standard_deviation(&[1.0]), None);
        assert_eq!(standard_deviation(&[3.0, 3.0]), Some(0.0));
    }

    #[test]
    fn times_keep_every_frame_in_order() {
        let t = Times::of(vec![3.0, 1.0, 2.0]);
        assert_eq!(t.frames_ms, [3.0, 1.0, 2.0]);
        assert_eq!(
            (t.median_ms, t.min_ms, t.max_ms, t.p90_ms, t.p99_ms),
            (Some(2.0), Some(1.0), Some(3.0), Some(3.0), Some(3.0))
        );
        assert_eq!(t.sd_ms, Some(1.0));
        let none = Times::of(Vec::new());
        assert_eq!((none.median_ms, none.sd_ms), (None, None));
    }
}
