//! Per-joint metrics of a logged run (SPEC section 6).
//!
//! All metrics are computed from the logged samples `t_k`, `k = 0..=N`,
//! `t_0 = 0`, `t_N = T` (SPEC: "metrics use all logged rows"). For a window
//! starting at `a`, "over `[a, T]`" means over the samples with `t_k >= a`
//! (the comparison is exact; at the paper's `Ts = 1 ms` the window starts
//! `0.5`, `1.0`, `3.0` and the end `10.0` are all exactly `k Ts`).
//!
//! * `e_max = max_k |e1_k|` over `[0, T]`.
//! * `e_max_1s = max_k |e1_k|` over `[1 s, T]`.
//! * `e_max_fault = max_k |e1_k|` over `[3 s, T]` (fault onset).
//! * `e_rms = sqrt( (1/(N+1)) sum_k e1_k^2 )` over all rows.
//! * `t_settle = t_j` for the smallest `j` with `|e1_k| <= band` for all
//!   `k >= j`, `band = max(0.02 |e1_0|, 1e-3 rad)`; `t_0` if always in the
//!   band; `T` if the last sample is outside.
//! * `t_reach`: the same as `t_settle` on `s` with `band = phi`.
//! * `u_max = max_k |u_k|` over `[0, T]`.
//! * `u_rms = sqrt( (1/(N+1)) sum_k u_k^2 )` over all rows.
//! * `tv = sum_{k=0}^{N-1} |u_{k+1} - u_k| / T` (N m/s), the chattering index.
//! * `tv_1s = sum |u_{k+1} - u_k| / (T - 1 s)` over the pairs with
//!   `t_k >= 1 s` (so both samples are in the window), which leaves the
//!   reaching transient out.
//! * `obs_nrmse = RMS(tau_hat - tau_true) / RMS(tau_true)` over `[0.5 s, T]`,
//!   `tau_true = tau_d + tau_f`, `RMS(x) = sqrt(mean_k x_k^2)` over the
//!   window; `None` (serialized as `null`) for a controller without an
//!   observer.
//!
//! Here `T` is the time of the last sample used: [`joint_metrics`] first drops
//! the samples with `t > Windows::t_end`, so with a log that ends at `t_end`
//! (the normal case) every row is used and `T = t_end`.
//!
//! # Edge cases (decisions)
//!
//! * **No samples in a window** (including empty slices): the `f64`
//!   building blocks return `NaN` ("no value"); [`nrmse`] returns `None`.
//!   [`total_variation`] also returns `NaN` when the window holds fewer than
//!   two samples (no pair, so no variation) or when `t_last - from <= 0`.
//! * **Non-finite data**: `NaN` in the data propagates to the metric
//!   ([`max_abs`] does not skip it, unlike `f64::max`), so a diverged run
//!   shows `NaN` rather than a plausible number; in [`settle_time`] a `NaN`
//!   sample counts as outside the band. Note that JSON encoders such as
//!   `serde_json` write non-finite floats as `null`.
//! * **Zero reference in [`nrmse`]**: when `RMS(truth) == 0` over the window
//!   (a scenario without disturbance or fault) the normalized error is
//!   undefined, and [`nrmse`] returns `None`; `obs_nrmse` is then `None`
//!   too, as for a controller without an observer.
//! * **Mismatched lengths** panic, with a message naming the function and
//!   the lengths. This is host-side analysis of a log that the simulator
//!   writes with equal-length columns, so a mismatch is a programming error,
//!   not a data condition.
//! * **Order**: time must be non-decreasing (the log is in time order). This
//!   is not checked; [`settle_time`] and the `t_end` cut rely on it.
//! * **Band boundary**: `|x| == band` counts as inside the band.

use serde::Serialize;

/// Relative part of the settle band: `band = max(SETTLE_BAND_REL |e1(0)|, SETTLE_BAND_MIN)`.
pub const SETTLE_BAND_REL: f64 = 0.02;

/// Absolute floor of the settle band (rad).
pub const SETTLE_BAND_MIN: f64 = 1e-3;

/// Windows of the metrics (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Windows {
    /// End of every window, `T`; samples with `t > t_end` are not used.
    pub t_end: f64,
    /// Start of the windows that leave the reaching transient out
    /// (`e_max_1s`, `tv_1s`); 1 s in the paper scenario.
    pub after_transient: f64,
    /// Fault onset, start of the `e_max_fault` window; 3 s in the paper scenario.
    pub fault_onset: f64,
    /// Start of the `obs_nrmse` window (the observer's own transient left
    /// out); 0.5 s in the paper scenario.
    pub obs_from: f64,
}

impl Windows {
    /// The paper scenario's windows for a run of duration `t_end`:
    /// `after_transient = 1.0`, `fault_onset = 3.0`, `obs_from = 0.5`.
    pub fn paper(t_end: f64) -> Self {
        Self {
            t_end,
            after_transient: 1.0,
            fault_onset: 3.0,
            obs_from: 0.5,
        }
    }

    /// The windows of scenario `sc`: [`Windows::paper`] for its duration,
    /// with the fault window from its first fault's onset (3 s without one).
    pub fn of_scenario(sc: &crate::Scenario) -> Self {
        Self {
            fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
            ..Windows::paper(sc.timing.duration)
        }
    }
}

/// One joint's logged series, all the same length, in time order.
#[derive(Debug, Clone, Copy)]
pub struct JointSeries<'a> {
    /// Sample times `t_k` (s), non-decreasing.
    pub t: &'a [f64],
    /// Position error `e1 = q - qd` (rad).
    pub e: &'a [f64],
    /// Sliding variable `s`.
    pub s: &'a [f64],
    /// Commanded torque `u` (N m).
    pub u: &'a [f64],
    /// Observer estimate `tau_hat` (N m); `None` when the controller has no observer.
    pub tau_hat: Option<&'a [f64]>,
    /// The lumped torque the observer estimates, `tau_d + tau_f` (N m).
    pub tau_true: &'a [f64],
    /// The whole uncertainty the nominal model sees (N m): `tau_d + tau_f`
    /// plus any model mismatch; `None` when not logged.
    pub tau_total: Option<&'a [f64]>,
    /// Boundary-layer width `phi`, the band of `t_reach`.
    pub phi: f64,
}

/// The metrics of one joint (SPEC section 6; formulas in the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointMetrics {
    /// `max |e1|` over `[0, T]` (rad).
    pub e_max: f64,
    /// `max |e1|` over `[after_transient, T]` (rad).
    pub e_max_1s: f64,
    /// `max |e1|` over `[fault_onset, T]` (rad).
    pub e_max_fault: f64,
    /// RMS of `e1` over all rows (rad).
    pub e_rms: f64,
    /// Settling time of `e1` into `max(0.02 |e1(0)|, 1e-3 rad)` (s).
    pub t_settle: f64,
    /// Settling time of `s` into `[-phi, phi]` (s).
    pub t_reach: f64,
    /// `max |u|` over `[0, T]` (N m).
    pub u_max: f64,
    /// RMS of `u` over all rows (N m).
    pub u_rms: f64,
    /// Total variation of `u` over `[0, T]`, divided by `T` (N m/s).
    pub tv: f64,
    /// Total variation of `u` over `[after_transient, T]`, divided by
    /// `T - after_transient` (N m/s).
    pub tv_1s: f64,
    /// `RMS(tau_hat - tau_total) / RMS(tau_total)` over `[obs_from, T]`: the
    /// observer against the whole uncertainty (differs from `obs_nrmse` only
    /// under model mismatch); `None` as for `obs_nrmse`.
    pub obs_nrmse_total: Option<f64>,
    /// `RMS(tau_hat - tau_true) / RMS(tau_true)` over `[obs_from, T]`;
    /// `None` (serialized as `null`) without an observer or when
    /// `RMS(tau_true)` is 0.
    pub obs_nrmse: Option<f64>,
}

/// Panics unless `a` and `b` have the same length.
fn check_len(what: &str, name_a: &str, a: &[f64], name_b: &str, b: &[f64]) {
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

/// All metrics of one joint (SPEC section 6).
///
/// Uses the samples with `t <= windows.t_end` (normally all of them); `T` in
/// the formulas is the time of the last sample used. An empty series gives
/// `NaN` for every `f64` metric and `None` for `obs_nrmse`.
///
/// # Panics
/// If any series (including `tau_hat` when present) differs in length from `t`.
pub fn joint_metrics(series: &JointSeries<'_>, windows: &Windows) -> JointMetrics {
    let t_all = series.t;
    check_len("joint_metrics", "t", t_all, "e", series.e);
    check_len("joint_metrics", "t", t_all, "s", series.s);
    check_len("joint_metrics", "t", t_all, "u", series.u);
    check_len("joint_metrics", "t", t_all, "tau_true", series.tau_true);
    if let Some(hat) = series.tau_hat {
        check_len("joint_metrics", "t", t_all, "tau_hat", hat);
    }
    if let Some(total) = series.tau_total {
        check_len("joint_metrics", "t", t_all, "tau_total", total);
    }

    // Time is non-decreasing, so the samples with t <= t_end are a prefix.
    let n = t_all.partition_point(|&tk| tk <= windows.t_end);
    let t = &t_all[..n];
    let e = &series.e[..n];
    let s = &series.s[..n];
    let u = &series.u[..n];
    let tau_true = &series.tau_true[..n];

    let band = e.first().map_or(SETTLE_BAND_MIN, |&e0| settle_band(e0));

    JointMetrics {
        e_max: max_abs(t, e, 0.0),
        e_max_1s: max_abs(t, e, windows.after_transient),
        e_max_fault: max_abs(t, e, windows.fault_onset),
        e_rms: rms(e),
        t_settle: settle_time(t, e, band),
        t_reach: settle_time(t, s, series.phi),
        u_max: max_abs(t, u, 0.0),
        u_rms: rms(u),
        tv: total_variation(t, u, 0.0),
        tv_1s: total_variation(t, u, windows.after_transient),
        obs_nrmse: series
            .tau_hat
            .and_then(|hat| nrmse(&hat[..n], tau_true, t, windows.obs_from)),
        obs_nrmse_total: series
            .tau_hat
            .zip(series.tau_total)
            .and_then(|(hat, total)| nrmse(&hat[..n], &total[..n], t, windows.obs_from)),
    }
}

/// The metrics of every joint of a logged run.
///
/// `has_observer` selects whether `obs_nrmse` is computed (from the log's
/// `tau_hat` against `tau_d + tau_f`) or `None`; `phi` is the band of
/// `t_reach`.
pub fn log_metrics(
    log: &crate::Log,
    phi: f64,
    windows: &Windows,
    has_observer: bool,
) -> [JointMetrics; crate::JOINTS] {
    let t = log.series("t", 0);
    core::array::from_fn(|j| {
        let tau_d = log.series("tau_d", j);
        let tau_f = log.series("tau_f", j);
        let tau_true: Vec<f64> = tau_d.iter().zip(&tau_f).map(|(d, f)| d + f).collect();
        let tau_hat = log.series("tau_hat", j);
        let tau_total = log.series("tau_total", j);
        joint_metrics(
            &JointSeries {
                t: &t,
                e: &log.series("e", j),
                s: &log.series("s", j),
                u: &log.series("u", j),
                tau_hat: has_observer.then_some(tau_hat.as_slice()),
                tau_total: Some(&tau_total),
                tau_true: &tau_true,
                phi,
            },
            windows,
        )
    })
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

    // ---- Windows ----

    #[test]
    fn paper_windows() {
        let w = Windows::paper(10.0);
        assert_eq!(
            w,
            Windows {
                t_end: 10.0,
                after_transient: 1.0,
                fault_onset: 3.0,
                obs_from: 0.5
            }
        );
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

    // ---- joint_metrics ----

    /// A hand-made 11-sample run at t = 0, 1, ..., 10 (T = 10).
    struct Run {
        t: Vec<f64>,
        e: Vec<f64>,
        s: Vec<f64>,
        u: Vec<f64>,
        hat: Vec<f64>,
        truth: Vec<f64>,
    }

    fn hand_run() -> Run {
        Run {
            t: times(11, 1.0),
            // band = max(0.02 * 1.0, 1e-3) = 0.02. Outside: k = 0, 1, 2, 4
            // (k = 8 is exactly on the band, inside) -> t_settle = t_5 = 5.
            e: vec![
                1.0, -0.5, 0.25, 0.01, 0.125, 0.015, 0.0, 0.01, -0.02, 0.0, 0.005,
            ],
            // phi = 0.05. Outside: k = 1, 2 (k = 4 on the band) -> t_reach = 3.
            s: vec![0.0, 0.3, -0.1, 0.04, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            u: vec![0.0, 2.0, -2.0, 2.0, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            // t_0 = 0 is before obs_from = 0.5: its estimate is left out.
            hat: vec![100.0, 1.1, 1.1, 1.1, 1.1, 1.1, 1.1, 1.1, 1.1, 1.1, 1.1],
            truth: vec![1.0; 11],
        }
    }

    fn series(r: &Run, with_observer: bool) -> JointSeries<'_> {
        JointSeries {
            t: &r.t,
            e: &r.e,
            s: &r.s,
            u: &r.u,
            tau_hat: with_observer.then_some(r.hat.as_slice()),
            tau_total: None,
            tau_true: &r.truth,
            phi: 0.05,
        }
    }

    fn check_hand_metrics(m: &JointMetrics) {
        // e: |e| max over all = 1; over t >= 1: 0.5; over t >= 3: 0.125.
        assert_eq!(m.e_max, 1.0);
        assert_eq!(m.e_max_1s, 0.5);
        assert_eq!(m.e_max_fault, 0.125);
        // sum e^2 = 1 + 0.25 + 0.0625 + 1e-4 + 0.015625 + 2.25e-4 + 0 + 1e-4
        //         + 4e-4 + 0 + 2.5e-5 = 1.32897500, over 11 samples.
        // Only the decimal terms round (~1e-17 each): 1e-14 relative.
        assert!(close(m.e_rms, (1.328975_f64 / 11.0).sqrt(), 1e-14));
        assert_eq!(m.t_settle, 5.0);
        assert_eq!(m.t_reach, 3.0);
        // u: max |u| = 2; sum u^2 = 4 * 4 + 1 = 17 over 11 samples (exact).
        assert_eq!(m.u_max, 2.0);
        assert_eq!(m.u_rms, (17.0_f64 / 11.0).sqrt());
        // |du| = 2, 4, 4, 4, 2, 0, 0, 0, 0, 1: 17 over T = 10;
        // from t = 1 the first jump (0 -> 2) is out: 15 over 10 - 1 = 9.
        assert_eq!(m.tv, 17.0 / 10.0);
        assert_eq!(m.tv_1s, 15.0 / 9.0);
    }

    #[test]
    fn joint_metrics_of_a_hand_made_run() {
        let r = hand_run();
        let m = joint_metrics(&series(&r, true), &Windows::paper(10.0));
        check_hand_metrics(&m);
        // Over t >= 0.5 (k = 1..=10): error 0.1 each (1.1 - 1 rounds by
        // ~1e-16), truth 1 -> NRMSE 0.1; tolerance 1e-14 relative.
        let nr = m.obs_nrmse.expect("observer present");
        assert!(close(nr, 0.1, 1e-14), "obs_nrmse = {nr}");
    }

    #[test]
    fn joint_metrics_without_observer_has_no_nrmse() {
        let r = hand_run();
        let m = joint_metrics(&series(&r, false), &Windows::paper(10.0));
        check_hand_metrics(&m);
        assert_eq!(m.obs_nrmse, None);
    }

    #[test]
    fn joint_metrics_ignores_samples_after_t_end() {
        // Two extra samples past T = 10 with huge values change nothing.
        let mut r = hand_run();
        r.t.extend([11.0, 12.0]);
        r.e.extend([9.0, 9.0]);
        r.s.extend([9.0, 9.0]);
        r.u.extend([500.0, -500.0]);
        r.hat.extend([-50.0, 50.0]);
        r.truth.extend([1.0, 1.0]);
        let long = joint_metrics(&series(&r, true), &Windows::paper(10.0));
        let short_run = hand_run();
        let short = joint_metrics(&series(&short_run, true), &Windows::paper(10.0));
        assert_eq!(long, short);
    }

    #[test]
    fn joint_metrics_of_an_empty_series() {
        let empty: [f64; 0] = [];
        let s = JointSeries {
            t: &empty,
            e: &empty,
            s: &empty,
            u: &empty,
            tau_hat: Some(&empty),
            tau_total: None,
            tau_true: &empty,
            phi: 0.05,
        };
        let m = joint_metrics(&s, &Windows::paper(10.0));
        for v in [
            m.e_max,
            m.e_max_1s,
            m.e_max_fault,
            m.e_rms,
            m.t_settle,
            m.t_reach,
            m.u_max,
            m.u_rms,
            m.tv,
            m.tv_1s,
        ] {
            assert!(v.is_nan());
        }
        assert_eq!(m.obs_nrmse, None);
    }

    #[test]
    #[should_panic(
        expected = "metrics::joint_metrics: length mismatch: t has 11 samples, tau_hat has 10"
    )]
    fn joint_metrics_length_mismatch_panics() {
        let mut r = hand_run();
        r.hat.pop();
        joint_metrics(&series(&r, true), &Windows::paper(10.0));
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
