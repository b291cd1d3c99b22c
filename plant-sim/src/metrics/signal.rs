//! The per-signal building blocks of the metrics ([`super`]): windowed
//! maximum, RMS, settle time, total variation and normalised RMS error,
//! each on plain slices of one joint's samples. The formulas and the edge
//! cases are in the [parent module's docs](super).

/// Relative part of the settle band: `band = max(SETTLE_BAND_REL |e1(0)|, SETTLE_BAND_MIN)`.
pub const SETTLE_BAND_REL: f64 = 0.02;

/// Absolute floor of the settle band (rad).
pub const SETTLE_BAND_MIN: f64 = 1e-3;

/// Panics unless `a` and `b` have the same length.
pub(super) fn check_len(what: &str, name_a: &str, a: &[f64], name_b: &str, b: &[f64]) {
    assert!(
        a.len() == b.len(),
        "metrics::{what}: length mismatch: {name_a} has {} samples, {name_b} has {}",
        a.len(),
        b.len()
    );
}

/// `max(a, b)` that propagates `NaN` (unlike `f64::max`, which drops it).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// `max |x_k|` over the samples with `t_k >= from`.
///
/// Returns `NaN` if no sample is in the window, or if any sample in it is `NaN`.
///
/// # Panics
/// If `t` and `x` differ in length.
pub fn max_abs(t: &[f64], x: &[f64], from: f64) -> f64 {
    check_len("max_abs", "t", t, "x", x);
    t.iter()
        .zip(x)
        .filter(|(&tk, _)| tk >= from)
        .map(|(_, xk)| xk.abs())
        .reduce(nan_max)
        .unwrap_or(f64::NAN)
}

/// Root mean square `sqrt( (1/n) sum_k x_k^2 )` of all samples.
///
/// Returns `NaN` for an empty slice. Plain summation: the relative rounding
/// error is at most about `n` ulps (about `2e-12` for the 10 001 rows of a
/// paper run).
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let sum_sq: f64 = x.iter().map(|v| v * v).sum();
    (sum_sq / x.len() as f64).sqrt()
}

/// `|v| <= band`; false for a `NaN` `v` or `band`.
fn in_band(v: f64, band: f64) -> bool {
    v.abs() <= band
}

/// Settle time: `t_j` for the smallest `j` such that `|x_k| <= band` for all
/// `k >= j`.
///
/// Returns `t_0` if every sample is in the band, the last time `T` if the
/// last sample is outside, and `NaN` for empty slices. A `NaN` sample counts
/// as outside; so does every sample when `band` is negative or `NaN`.
///
/// # Panics
/// If `t` and `x` differ in length.
pub fn settle_time(t: &[f64], x: &[f64], band: f64) -> f64 {
    check_len("settle_time", "t", t, "x", x);
    // `!in_band` rather than `|x| > band`, so that NaN counts as outside.
    match x.iter().rposition(|&v| !in_band(v, band)) {
        None => t.first().copied().unwrap_or(f64::NAN),
        // `k < len`, so `t[k]` exists; `t[k + 1]` exists unless `k` is the last sample.
        Some(k) => t.get(k + 1).copied().unwrap_or(t[k]),
    }
}

/// The settle band of `t_settle`: `max(0.02 |e0|, 1e-3)`, `e0 = e1(0)`.
///
/// A `NaN` `e0` gives the floor `1e-3`.
pub fn settle_band(e0: f64) -> f64 {
    (SETTLE_BAND_REL * e0.abs()).max(SETTLE_BAND_MIN)
}

/// Total variation rate: `sum |u_{k+1} - u_k|` over the consecutive pairs
/// whose samples both have `t >= from`, divided by `t_last - from`.
///
/// With `from = 0` on a log that starts at 0 this is the SPEC's `tv`
/// (divided by `T`); with `from = 1 s` it is `tv_1s` (divided by `T - 1 s`).
/// Note the divisor uses `from`, not the first sample time in the window.
///
/// Returns `NaN` when the window holds fewer than two samples, or when
/// `t_last - from` is not positive (repeated times).
///
/// # Panics
/// If `t` and `u` differ in length.
pub fn total_variation(t: &[f64], u: &[f64], from: f64) -> f64 {
    check_len("total_variation", "t", t, "u", u);
    let mut sum = 0.0;
    let mut pairs = 0usize;
    let mut t_last = f64::NAN;
    for (tw, uw) in t.windows(2).zip(u.windows(2)) {
        if tw[0] >= from && tw[1] >= from {
            sum += (uw[1] - uw[0]).abs();
            pairs += 1;
            t_last = tw[1];
        }
    }
    let span = t_last - from;
    if pairs == 0 || span.is_nan() || span <= 0.0 {
        return f64::NAN;
    }
    sum / span
}

/// Normalized RMS error `RMS(estimate - truth) / RMS(truth)` over the samples
/// with `t_k >= from`.
///
/// Returns `None` when no sample is in the window or when `RMS(truth)` over
/// the window is exactly 0 (the ratio is undefined). `NaN` in the data gives
/// `Some(NaN)`.
///
/// # Panics
/// If `estimate`, `truth` and `t` do not all have the same length.
pub fn nrmse(estimate: &[f64], truth: &[f64], t: &[f64], from: f64) -> Option<f64> {
    check_len("nrmse", "t", t, "estimate", estimate);
    check_len("nrmse", "t", t, "truth", truth);
    let mut n = 0usize;
    let mut err_sq = 0.0;
    let mut truth_sq = 0.0;
    for ((&tk, &ek), &rk) in t.iter().zip(estimate).zip(truth) {
        if tk >= from {
            n += 1;
            err_sq += (ek - rk) * (ek - rk);
            truth_sq += rk * rk;
        }
    }
    if n == 0 || truth_sq == 0.0 {
        return None;
    }
    // sqrt(err_sq / n) / sqrt(truth_sq / n); the sample count cancels.
    Some((err_sq / truth_sq).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{PI, SQRT_2};
    use proptest::prelude::*;

    /// Sample times `k dt`, `k = 0..n`, computed as products like the simulator's.
    fn times(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    /// Relative closeness `|a - b| <= tol max(|a|, |b|)`.
    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * a.abs().max(b.abs())
    }

    // ---- max_abs ----

    #[test]
    fn max_abs_of_a_ramp() {
        // x_k = 4 - k at t_k = k, k = 0..=6: 4, 3, 2, 1, 0, -1, -2.
        // Every value and its |.| is exact in f64, so equality is exact.
        let t = times(7, 1.0);
        let x: Vec<f64> = (0..7).map(|k| 4.0 - k as f64).collect();
        assert_eq!(max_abs(&t, &x, 0.0), 4.0);
        // A window start equal to a sample time includes that sample.
        assert_eq!(max_abs(&t, &x, 1.0), 3.0);
        assert_eq!(max_abs(&t, &x, 2.0), 2.0);
        // From 2.5: samples 1, 0, -1, -2 -> the negative tail wins with 2.
        assert_eq!(max_abs(&t, &x, 2.5), 2.0);
        assert_eq!(max_abs(&t, &x, 4.0), 2.0);
        assert_eq!(max_abs(&t, &x, 6.0), 2.0);
    }

    #[test]
    fn max_abs_empty_window_is_nan() {
        let t = times(7, 1.0);
        let x = vec![1.0; 7];
        assert!(max_abs(&t, &x, 6.5).is_nan());
        assert!(max_abs(&[], &[], 0.0).is_nan());
    }

    #[test]
    fn max_abs_propagates_nan_but_ignores_it_outside_the_window() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [f64::NAN, 1.0, 5.0, -2.0];
        assert!(max_abs(&t, &x, 0.0).is_nan());
        assert_eq!(max_abs(&t, &x, 1.0), 5.0);
        let y = [1.0, 7.0, f64::NAN, -2.0];
        assert!(max_abs(&t, &y, 0.0).is_nan());
    }

    #[test]
    #[should_panic(expected = "metrics::max_abs: length mismatch: t has 3 samples, x has 2")]
    fn max_abs_length_mismatch_panics() {
        max_abs(&[0.0, 1.0, 2.0], &[0.0, 1.0], 0.0);
    }

    // ---- rms ----

    #[test]
    fn rms_of_a_sine_over_whole_periods() {
        // x_k = A sin(2 pi k / N), k = 0..M N: M whole periods of N samples.
        // For N >= 3, sum_{k<N} sin^2(2 pi k / N) = N/2 exactly, so
        // RMS = A / sqrt(2). Rounding: each term carries a few ulps from
        // sin and the square, and the plain sum of M N = 320 terms adds at
        // most ~320 ulps relative (~7e-14); 1e-12 relative covers both.
        let (a, n, m) = (3.0, 64, 5);
        let x: Vec<f64> = (0..n * m)
            .map(|k| a * (2.0 * PI * k as f64 / n as f64).sin())
            .collect();
        assert!(close(rms(&x), a / SQRT_2, 1e-12), "rms = {}", rms(&x));
    }

    #[test]
    fn rms_of_simple_signals() {
        // Constant c: RMS = |c| (exact: n c^2 / n with n = 8 and c = -1.5
        // exact in binary, sqrt of an exact square is exact).
        assert_eq!(rms(&[-1.5; 8]), 1.5);
        // [3, -4]: sqrt((9 + 16) / 2) = sqrt(12.5), the same operations.
        assert_eq!(rms(&[3.0, -4.0]), 12.5_f64.sqrt());
        // A ramp 1..=4: (1 + 4 + 9 + 16) / 4 = 7.5, exact.
        assert_eq!(rms(&[1.0, 2.0, 3.0, 4.0]), 7.5_f64.sqrt());
    }

    #[test]
    fn rms_empty_is_nan_and_nan_propagates() {
        assert!(rms(&[]).is_nan());
        assert!(rms(&[1.0, f64::NAN]).is_nan());
    }

    // ---- settle_time ----

    #[test]
    fn settle_time_leaving_the_band_once_late() {
        // Small everywhere (0.01 < band 0.1) except x_7 = 0.5: the last
        // sample outside is k = 7, so the settle time is t_8.
        let t = times(20, 0.1);
        let mut x = vec![0.01; 20];
        x[7] = -0.5;
        assert_eq!(settle_time(&t, &x, 0.1), t[8]);
    }

    #[test]
    fn settle_time_always_in_band_is_t0() {
        // t_0 = 0.25, not 0, to tell t_0 from a hard-coded zero.
        let t: Vec<f64> = (0..10).map(|k| 0.25 + k as f64 * 0.125).collect();
        let x = vec![0.05; 10];
        assert_eq!(settle_time(&t, &x, 0.1), 0.25);
    }

    #[test]
    fn settle_time_last_sample_out_is_t_end() {
        let t = times(10, 0.125);
        let mut x = vec![0.0; 10];
        x[9] = 1.0;
        assert_eq!(settle_time(&t, &x, 0.1), t[9]);
        assert_eq!(t[9], 1.125);
    }

    #[test]
    fn settle_time_band_boundary_is_inside() {
        // |x| == band counts as in the band: settles at t_1.
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [0.5, 0.25, -0.25, 0.25];
        assert_eq!(settle_time(&t, &x, 0.25), 1.0);
    }

    #[test]
    fn settle_time_of_an_exponential_decay() {
        // x(t) = e^-t sampled at dt = 0.01, band 0.02: monotone, so the
        // settle time is the first sample with e^-t <= 0.02, i.e.
        // t >= ln 50 = 3.9120...; the first such sample is k = 392 (t = 3.92,
        // e^-3.92 = 0.01984 vs e^-3.91 = 0.02004), both far from the band
        // compared with the ~1e-16 rounding of exp.
        let t = times(1001, 0.01);
        let x: Vec<f64> = t.iter().map(|tk| (-tk).exp()).collect();
        assert_eq!(settle_time(&t, &x, 0.02), t[392]);
    }

    #[test]
    fn settle_time_nan_counts_as_outside_and_empty_is_nan() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [0.0, f64::NAN, 0.0, 0.0];
        assert_eq!(settle_time(&t, &x, 0.1), 2.0);
        assert!(settle_time(&[], &[], 0.1).is_nan());
        // A NaN band: nothing is inside, so the last sample is outside -> T.
        assert_eq!(settle_time(&t, &[0.0; 4], f64::NAN), 3.0);
    }

    #[test]
    #[should_panic(expected = "metrics::settle_time: length mismatch")]
    fn settle_time_length_mismatch_panics() {
        settle_time(&[0.0, 1.0], &[0.0], 0.1);
    }

    #[test]
    fn settle_band_rule() {
        // 0.02 * 0.5 = 0.01 > 1e-3; 0.02 * 0.01 = 2e-4 < 1e-3 -> floor.
        assert_eq!(settle_band(-0.5), 0.02 * 0.5);
        assert_eq!(settle_band(0.01), 1e-3);
        assert_eq!(settle_band(0.0), 1e-3);
        assert_eq!(settle_band(f64::NAN), 1e-3);
    }

    // ---- total_variation ----

    #[test]
    fn total_variation_of_a_square_wave() {
        // dt = 1/64 (exact in binary, so every t_k and window start is
        // exact), 129 samples, T = 2. u = +A for k/16 even, -A otherwise:
        // switches at k = 16, 32, ..., 128, i.e. 8 jumps of 2A -> 16 A / 2 = 8 A.
        // A = 1.5: every |jump| = 3 and partial sum is exact.
        let a = 1.5;
        let t = times(129, 1.0 / 64.0);
        let u: Vec<f64> = (0..129)
            .map(|k| if (k / 16) % 2 == 0 { a } else { -a })
            .collect();
        assert_eq!(t[128], 2.0);
        assert_eq!(total_variation(&t, &u, 0.0), 8.0 * a);
        // From 1.0 (= t_64): pairs (k, k+1) with k >= 64, jumps at
        // k+1 = 80, 96, 112, 128 (the jump into k = 64 has t_63 < 1 and is
        // left out): 4 * 2A = 8A over T - 1 = 1 -> 8A, the same rate.
        assert_eq!(total_variation(&t, &u, 1.0), 8.0 * a);
    }

    #[test]
    fn total_variation_divides_by_t_last_minus_from() {
        // from = 0.5 lies between samples: pairs (1,2), (2,3) -> 0 + 1 = 1,
        // divided by 3 - 0.5 = 2.5 (not by 3 - 1 = 2) -> 0.4.
        let t = [0.0, 1.0, 2.0, 3.0];
        let u = [0.0, 5.0, 5.0, 6.0];
        assert_eq!(total_variation(&t, &u, 0.5), 1.0 / 2.5);
        // Whole run: 5 + 0 + 1 = 6 over T = 3.
        assert_eq!(total_variation(&t, &u, 0.0), 2.0);
    }

    #[test]
    fn total_variation_of_a_ramp_and_a_constant() {
        // u = c t over [0, T]: sum |du| = c T, so TV = c T / T = c. Each
        // difference c t_{k+1} - c t_k carries the rounding of the products
        // (an ulp of u <= 37, ~7e-15 absolute); 1000 of them against a sum
        // of 37 give <= 2e-13 relative; tolerance 1e-10.
        let c = 3.7;
        let t = times(1001, 0.01);
        let u: Vec<f64> = t.iter().map(|tk| c * tk).collect();
        assert!(close(total_variation(&t, &u, 0.0), c, 1e-10));
        assert_eq!(total_variation(&t, &[2.0; 1001], 0.0), 0.0);
    }

    #[test]
    fn total_variation_needs_two_samples() {
        let t = [0.0, 1.0, 2.0];
        let u = [0.0, 1.0, 3.0];
        // One sample in the window: no pair.
        assert!(total_variation(&t, &u, 1.5).is_nan());
        assert!(total_variation(&t, &u, 2.5).is_nan());
        assert!(total_variation(&[], &[], 0.0).is_nan());
        assert!(total_variation(&[0.0], &[1.0], 0.0).is_nan());
        // Repeated times: t_last - from = 0.
        assert!(total_variation(&[1.0, 1.0], &[0.0, 1.0], 1.0).is_nan());
    }

    #[test]
    #[should_panic(expected = "metrics::total_variation: length mismatch")]
    fn total_variation_length_mismatch_panics() {
        total_variation(&[0.0, 1.0], &[0.0, 1.0, 2.0], 0.0);
    }

    // ---- nrmse ----

    #[test]
    fn nrmse_of_truth_plus_offset() {
        // truth = A sin(2 pi k / N) over whole periods inside the window,
        // estimate = truth + c: RMS(error) = |c|, RMS(truth) = A / sqrt(2),
        // so NRMSE = |c| sqrt(2) / A. Before `from` the estimate is garbage
        // and must be left out. Rounding: as in the sine RMS test plus
        // (truth + c) - truth, a few ulps of A per term; 1e-12 relative.
        let (a, c, n) = (2.0, -0.3, 50);
        let dt = 1.0 / 64.0;
        let skip = 32; // samples before from = 32 dt = 0.5
        let total = skip + 4 * n;
        let t = times(total, dt);
        let truth: Vec<f64> = (0..total)
            .map(|k| a * (2.0 * PI * (k as f64 - skip as f64) / n as f64).sin())
            .collect();
        let estimate: Vec<f64> = truth
            .iter()
            .enumerate()
            .map(|(k, r)| if k < skip { 1e6 } else { r + c })
            .collect();
        let got = nrmse(&estimate, &truth, &t, 0.5).expect("defined");
        assert!(close(got, c.abs() * SQRT_2 / a, 1e-12), "nrmse = {got}");
    }

    #[test]
    fn nrmse_perfect_estimate_is_zero() {
        let t = times(5, 1.0);
        let r = [1.0, -2.0, 0.5, 3.0, 0.0];
        assert_eq!(nrmse(&r, &r, &t, 0.0), Some(0.0));
    }

    #[test]
    fn nrmse_undefined_cases_are_none() {
        let t = times(4, 1.0);
        // Zero truth over the window: the ratio is undefined, even with a
        // nonzero error (and with zero error, 0/0).
        assert_eq!(nrmse(&[0.1; 4], &[0.0; 4], &t, 0.0), None);
        assert_eq!(nrmse(&[0.0; 4], &[0.0; 4], &t, 0.0), None);
        // Truth nonzero only before the window: still zero inside it.
        assert_eq!(nrmse(&[0.0; 4], &[5.0, 0.0, 0.0, 0.0], &t, 1.0), None);
        // Empty window and empty slices.
        assert_eq!(nrmse(&[1.0; 4], &[1.0; 4], &t, 10.0), None);
        assert_eq!(nrmse(&[], &[], &[], 0.0), None);
        // NaN data is not hidden: Some(NaN).
        let got = nrmse(&[f64::NAN, 1.0, 1.0, 1.0], &[1.0; 4], &t, 0.0);
        assert!(got.is_some_and(f64::is_nan));
    }

    #[test]
    #[should_panic(expected = "metrics::nrmse: length mismatch: t has 3 samples, truth has 2")]
    fn nrmse_length_mismatch_panics() {
        nrmse(&[0.0; 3], &[0.0; 2], &[0.0, 1.0, 2.0], 0.0);
    }

    // ---- properties ----

    proptest! {
        #[test]
        fn metrics_bounds_hold(x in prop::collection::vec(-1e3f64..1e3, 1..200),
                               band in 0.0f64..500.0,
                               from in -1.0f64..250.0) {
            let t = times(x.len(), 1.0);
            let all = max_abs(&t, &x, f64::NEG_INFINITY);
            // RMS never exceeds the max (up to the rounding of the mean).
            prop_assert!(rms(&x) <= all * (1.0 + 1e-12));
            // The window's max never exceeds the whole run's.
            let w = max_abs(&t, &x, from);
            prop_assert!(w.is_nan() || w <= all);
            // The settle time is one of the sample times.
            let ts = settle_time(&t, &x, band);
            prop_assert!(t.contains(&ts));
            // Total variation is non-negative where defined.
            let tv = total_variation(&t, &x, from);
            prop_assert!(tv.is_nan() || tv >= 0.0);
        }
    }
}
