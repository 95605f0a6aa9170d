//! Statistics of a small sample of runs (one value per seed), as the reproduction's report
//! gives them: mean, sample standard deviation, the interquartile mean that rliable recommends
//! for few runs, and a percentile-bootstrap confidence interval of the mean that is a
//! deterministic function of the data and a seed.
//!
//! Every function takes the values as a slice and returns `None` for an empty one; non-finite
//! values are the caller's to leave out.

/// The mean; `None` for no values.
pub fn mean(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    Some(values.iter().sum::<f64>() / values.len() as f64)
}

/// The sample standard deviation (divisor n − 1, numpy's `std(ddof=1)`); 0 for one value,
/// `None` for none.
pub fn sample_std(values: &[f64]) -> Option<f64> {
    let m = mean(values)?;
    if values.len() == 1 {
        return Some(0.0);
    }
    let ss: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
    Some((ss / (values.len() - 1) as f64).sqrt())
}

/// The interquartile mean: the mean of the middle 50% of the sorted values, with scipy's
/// `trim_mean(x, 0.25)` semantics: ⌊n/4⌋ values are cut from each end (none for n < 4), the
/// rest averaged.
pub fn iqm(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted.len() / 4;
    mean(&sorted[cut..sorted.len() - cut])
}

/// The `q`-quantile (0 ≤ q ≤ 1) of sorted values with linear interpolation between the
/// closest ranks (numpy's default `linear` method).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The number of bootstrap resamples the report uses.
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;

/// A percentile-bootstrap confidence interval of the mean at `level` (e.g. 0.95): `resamples`
/// samples of the values drawn with replacement, the mean of each, and the (1 − level)/2 and
/// (1 + level)/2 quantiles of those means. The draws come from a SplitMix64 generator seeded
/// with `seed`, so the interval is a function of the values, the level, the resample count
/// and the seed. `None` for no values or no resamples.
pub fn bootstrap_ci(values: &[f64], level: f64, resamples: usize, seed: u64) -> Option<(f64, f64)> {
    if values.is_empty() || resamples == 0 {
        return None;
    }
    let n = values.len();
    let mut rng = SplitMix64(seed);
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| {
            let sum: f64 = (0..n).map(|_| values[rng.below(n)]).sum();
            sum / n as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    let alpha = (1.0 - level.clamp(0.0, 1.0)) / 2.0;
    Some((
        quantile_sorted(&means, alpha)?,
        quantile_sorted(&means, 1.0 - alpha)?,
    ))
}

/// A percentile-bootstrap confidence interval at `level` of mean(a) − k·mean(b), for two
/// independent samples (the seeds of two methods): each resample draws `a` and `b` apart, with
/// replacement. With `k = 1` it is the interval of the difference of the means; with `k = 2`
/// "a is more than twice b" holds on the whole interval exactly when it lies above 0, which,
/// unlike a ratio, stays defined when b's resampled mean is 0 (a baseline that never earns a
/// reward). Seeded as [`bootstrap_ci`]; `None` if either sample is empty.
pub fn bootstrap_diff_ci(
    a: &[f64],
    b: &[f64],
    k: f64,
    level: f64,
    resamples: usize,
    seed: u64,
) -> Option<(f64, f64)> {
    if a.is_empty() || b.is_empty() || resamples == 0 {
        return None;
    }
    let mut rng = SplitMix64(seed);
    let mean_of = |v: &[f64], rng: &mut SplitMix64| {
        (0..v.len()).map(|_| v[rng.below(v.len())]).sum::<f64>() / v.len() as f64
    };
    let mut diffs: Vec<f64> = (0..resamples)
        .map(|_| {
            let ma = mean_of(a, &mut rng);
            ma - k * mean_of(b, &mut rng)
        })
        .collect();
    diffs.sort_by(f64::total_cmp);
    let alpha = (1.0 - level.clamp(0.0, 1.0)) / 2.0;
    Some((
        quantile_sorted(&diffs, alpha)?,
        quantile_sorted(&diffs, 1.0 - alpha)?,
    ))
}

/// SplitMix64 (Steele, Lea and Flood 2014): small, fast, and the same sequence everywhere.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform index below `n` (Lemire's multiply-shift; the bias is below 2⁻⁵⁰ here).
    fn below(&mut self, n: usize) -> usize {
        ((self.next() as u128 * n as u128) >> 64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn the_difference_interval_lies_on_the_side_of_a_clear_difference() {
        let a = [0.30, 0.32, 0.28, 0.31, 0.29];
        let b = [0.10, 0.12, 0.09, 0.11, 0.10];
        let (lo, hi) = bootstrap_diff_ci(&a, &b, 1.0, 0.95, 10_000, 0).unwrap();
        assert!(
            lo > 0.15 && hi < 0.23 && lo < 0.196 && 0.196 < hi,
            "{lo} {hi}"
        );
        // Twice b is below a as well, four times b is above: the interval moves to the other
        // side of 0.
        assert!(bootstrap_diff_ci(&a, &b, 2.0, 0.95, 10_000, 0).unwrap().0 > 0.0);
        assert!(bootstrap_diff_ci(&a, &b, 4.0, 0.95, 10_000, 0).unwrap().1 < 0.0);
        // Overlapping noisy samples: the interval straddles 0.
        let c = [0.0, 0.4, 0.1, 0.3, 0.2];
        let d = [0.3, 0.0, 0.2, 0.1, 0.35];
        let (lo, hi) = bootstrap_diff_ci(&c, &d, 1.0, 0.95, 10_000, 0).unwrap();
        assert!(lo < 0.0 && hi > 0.0, "{lo} {hi}");
        // A baseline that never earns anything: defined, and the same as the one-sample interval.
        let zero = [0.0; 5];
        assert_eq!(
            bootstrap_diff_ci(&a, &zero, 2.0, 0.95, 1000, 3).map(|x| x.0 > 0.0),
            Some(true)
        );
        assert_eq!(bootstrap_diff_ci(&a, &[], 1.0, 0.95, 1000, 0), None);
    }

    #[test]
    fn mean_and_sample_std_by_hand() {
        assert_eq!(mean(&[]), None);
        assert_eq!(sample_std(&[]), None);
        assert!(close(mean(&[1.0, 2.0, 6.0]).unwrap(), 3.0));
        // deviations -2, -1, 3: squares 4 + 1 + 9 = 14, / 2 = 7.
        assert!(close(sample_std(&[1.0, 2.0, 6.0]).unwrap(), 7f64.sqrt()));
        assert_eq!(sample_std(&[4.2]), Some(0.0));
    }

    #[test]
    fn iqm_is_scipys_trim_mean_at_a_quarter() {
        assert_eq!(iqm(&[]), None);
        // n < 4: nothing cut.
        assert!(close(iqm(&[3.0, 1.0, 2.0]).unwrap(), 2.0));
        // n = 4: one cut from each end of 1, 2, 3, 10 → mean(2, 3).
        assert!(close(iqm(&[10.0, 1.0, 3.0, 2.0]).unwrap(), 2.5));
        // n = 5: int(1.25) = 1 from each end of 2, 3, 4, 5, 100 → mean(3, 4, 5).
        assert!(close(iqm(&[5.0, 100.0, 2.0, 3.0, 4.0]).unwrap(), 4.0));
        assert!(close(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap(), 3.0));
        // n = 8: two from each end of 0..8 → mean(2, 3, 4, 5) = 3.5.
        let v: Vec<f64> = (0..8).map(f64::from).rev().collect();
        assert!(close(iqm(&v).unwrap(), 3.5));
    }

    #[test]
    fn quantiles_interpolate_as_numpy() {
        let s = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&s, 0.0), Some(1.0));
        assert_eq!(quantile_sorted(&s, 1.0), Some(4.0));
        // numpy.quantile([1,2,3,4], 0.25) = 1.75, 0.5 = 2.5
        assert!(close(quantile_sorted(&s, 0.25).unwrap(), 1.75));
        assert!(close(quantile_sorted(&s, 0.5).unwrap(), 2.5));
        assert_eq!(quantile_sorted(&[], 0.5), None);
    }

    #[test]
    fn bootstrap_is_deterministic_contains_the_mean_and_is_degenerate_for_constants() {
        let v = [0.1, 0.4, 0.35, 0.8, 0.05];
        let a = bootstrap_ci(&v, 0.95, 2000, 7).unwrap();
        let b = bootstrap_ci(&v, 0.95, 2000, 7).unwrap();
        assert_eq!(a, b, "same data and seed, same interval");
        let c = bootstrap_ci(&v, 0.95, 2000, 8).unwrap();
        assert_ne!(a, c, "another seed draws other resamples");
        let m = mean(&v).unwrap();
        assert!(a.0 < m && m < a.1, "{a:?} holds the mean {m}");
        // Within the data's range, and narrower at a lower level.
        assert!(a.0 >= 0.05 && a.1 <= 0.8);
        let narrow = bootstrap_ci(&v, 0.5, 2000, 7).unwrap();
        assert!(narrow.0 > a.0 && narrow.1 < a.1, "{narrow:?} inside {a:?}");
        assert_eq!(bootstrap_ci(&[0.3; 5], 0.95, 500, 1), Some((0.3, 0.3)));
        assert_eq!(bootstrap_ci(&[2.0], 0.95, 500, 1), Some((2.0, 2.0)));
        assert_eq!(bootstrap_ci(&[], 0.95, 500, 1), None);
        assert_eq!(bootstrap_ci(&v, 0.95, 0, 1), None);
    }

    #[test]
    fn bootstrap_draws_every_index_uniformly() {
        let mut rng = SplitMix64(3);
        let mut counts = [0usize; 5];
        for _ in 0..50_000 {
            counts[rng.below(5)] += 1;
        }
        for c in counts {
            assert!((9_500..10_500).contains(&c), "{counts:?}");
        }
    }
}
