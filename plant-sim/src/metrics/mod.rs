//! Per-joint metrics of a logged run (SPEC section 6), for an arm of any
//! joint count: [`log_metrics`] returns one [`JointMetrics`] per joint. The
//! per-signal building blocks are in `metrics/signal.rs` (re-exported here).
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

mod signal;

use serde::Serialize;

use signal::check_len;
pub use signal::{
    max_abs, nrmse, rms, settle_band, settle_time, total_variation, SETTLE_BAND_MIN,
    SETTLE_BAND_REL,
};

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
    pub fn of_scenario<const N: usize, A>(sc: &crate::Scenario<N, A>) -> Self {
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
pub fn log_metrics<const N: usize>(
    log: &crate::Log<N>,
    phi: f64,
    windows: &Windows,
    has_observer: bool,
) -> [JointMetrics; N] {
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
}
