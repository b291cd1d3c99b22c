//! Velocity and acceleration from sampled positions: a discrete third-order
//! tracking differentiator (the ESO of `docs/math.md` section 4d extended
//! with a position state), with a model acceleration as a known input.
//!
//! Per joint, with the acceleration `a = a_known + w` held over the sample
//! (`w` the unknown part the caller estimates):
//!
//! ```text
//! predict:  q- = q + Ts v + Ts^2 a / 2,   v- = v + Ts a                (exact for ZOH a)
//! correct:  eps = y - q-
//!           q = q- + l1 eps,  v = v- + (l2 / Ts) eps,  w += (l3 / Ts^2) eps
//! l1 = 1 - z0^3,  l2 = 3/2 (1 - z0)^2 (1 + z0),  l3 = (1 - z0)^3,  z0 = exp(-omega Ts)
//! ```
//!
//! The gains place the error recursion's three eigenvalues at `z0` (a triple
//! pole, the discrete image of `(s + omega)^3`): stable and non-oscillatory
//! for every `omega Ts > 0`. For a position that is a polynomial of degree 2
//! in `t` (constant acceleration, `a_known = 0`) the prediction is exact, so
//! the error decays to zero as `k^2 z0^k`.
//!
//! **Bandwidth from the encoder.** A position error bounded by `r/2`
//! (quantisation to the resolution `r`) reaches the velocity estimate
//! amplified by about `omega`, the acceleration by `omega^2`; a jerk `J` of the
//! unknown acceleration is followed with a lag of order `J / omega`. The two
//! balance at `omega = (2 J / r)^(1/3)` (Levant's scaling of the
//! differentiation error, `eps^(2/3) J^(1/3)` for the second derivative), capped
//! at `omega_max` (exact positions: `r = 0`): [`bandwidth`].

use nalgebra::SVector;

use crate::Real;

/// `omega = min(omega_max, (2 J / r)^(1/3))`; `omega_max` when `r = 0`.
///
/// ```
/// use controller_core::differentiator::bandwidth;
/// // 16-bit encoder, J = 612 rad/s^3: (2 * 612 / 9.587e-5)^(1/3) = 233.7 rad/s.
/// let w = bandwidth(9.587e-5_f64, 612.0, 500.0);
/// assert!((w - 233.7).abs() < 0.1);
/// assert_eq!(bandwidth(0.0_f64, 612.0, 500.0), 500.0);
/// ```
pub fn bandwidth<T: Real>(resolution: T, jerk: T, omega_max: T) -> T {
    if resolution > T::zero() {
        (T::c(2.0) * jerk / resolution)
            .powf(T::c(1.0 / 3.0))
            .min(omega_max)
    } else {
        omega_max
    }
}

/// The correction gains of the module docs, derived once.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DifferentiatorGains<T> {
    /// Sample time `Ts` (s).
    pub ts: T,
    /// Bandwidth `omega` (rad/s).
    pub omega: T,
    /// `l1`, on the position.
    pub l1: T,
    /// `l2 / Ts`, on the velocity.
    pub l2: T,
    /// `l3 / Ts^2`, on the unknown acceleration.
    pub l3: T,
}

impl<T: Real> DifferentiatorGains<T> {
    /// The gains for bandwidth `omega` at sample time `ts` (both > 0).
    pub fn new(omega: T, ts: T) -> Self {
        let z0 = (-omega * ts).exp();
        let one = T::one();
        let m = one - z0;
        Self {
            ts,
            omega,
            l1: one - z0 * z0 * z0,
            l2: T::c(1.5) * m * m * (one + z0) / ts,
            l3: m * m * m / (ts * ts),
        }
    }
}

/// One sample of the kinematics with the acceleration `a` held:
/// `(q + Ts v + Ts^2 a / 2, v + Ts a)`.
pub fn predict<T: Real, const N: usize>(
    ts: T,
    q: &SVector<T, N>,
    v: &SVector<T, N>,
    a: &SVector<T, N>,
) -> (SVector<T, N>, SVector<T, N>) {
    (q + (v + a * (ts * T::c(0.5))) * ts, v + a * ts)
}

/// The correction by the measured position `y` of the prediction
/// `(q_pred, v_pred)`: the corrected `(q, v)` and the increment of the
/// unknown acceleration `w`.
pub fn correct<T: Real, const N: usize>(
    g: &DifferentiatorGains<T>,
    q_pred: &SVector<T, N>,
    v_pred: &SVector<T, N>,
    y: &SVector<T, N>,
) -> (SVector<T, N>, SVector<T, N>, SVector<T, N>) {
    let eps = y - q_pred;
    (q_pred + eps * g.l1, v_pred + eps * g.l2, eps * g.l3)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use nalgebra::SVector;
    use std::vec::Vec;

    type V = SVector<f64, 1>;

    /// Runs the differentiator alone (`a_known = 0`) on `y(t_k)`, returning
    /// the errors `(v_hat - v, w_hat - a)` at every sample.
    fn run(
        g: &DifferentiatorGains<f64>,
        n: usize,
        y: impl Fn(f64) -> f64,
        v: impl Fn(f64) -> f64,
        a: impl Fn(f64) -> f64,
    ) -> Vec<(f64, f64)> {
        let (mut q, mut vh, mut w) = (V::new(y(0.0)), V::zeros(), V::zeros());
        let mut out = Vec::new();
        for k in 1..n {
            let t = k as f64 * g.ts;
            let (qp, vp) = predict(g.ts, &q, &vh, &w);
            let (qc, vc, dw) = correct(g, &qp, &vp, &V::new(y(t)));
            q = qc;
            vh = vc;
            w += dw;
            out.push((vh.x - v(t), w.x - a(t)));
        }
        out
    }

    #[test]
    fn gains_place_a_triple_pole_at_exp_minus_omega_ts() {
        // The error recursion e+ = (I - K C) F e; its characteristic
        // polynomial must be (z - z0)^3: check trace, sum of 2x2 minors and
        // determinant numerically.
        let g = DifferentiatorGains::new(200.0, 1e-3);
        let ts: f64 = 1e-3;
        let z0 = (-0.2f64).exp();
        let f = nalgebra::Matrix3::new(1.0, ts, ts * ts / 2.0, 0.0, 1.0, ts, 0.0, 0.0, 1.0);
        let k = nalgebra::Vector3::new(g.l1, g.l2, g.l3);
        let c = nalgebra::RowVector3::new(1.0, 0.0, 0.0);
        let a = (nalgebra::Matrix3::identity() - k * c) * f;
        let minors = a.m11 * a.m22 - a.m12 * a.m21 + a.m11 * a.m33 - a.m13 * a.m31 + a.m22 * a.m33
            - a.m23 * a.m32;
        assert!((a.trace() - 3.0 * z0).abs() < 1e-12);
        assert!((minors - 3.0 * z0 * z0).abs() < 1e-12);
        assert!((a.determinant() - z0 * z0 * z0).abs() < 1e-12);
    }

    #[test]
    fn exact_on_polynomials_of_degree_two() {
        // q = 0.3 + 1.2 t - 2.5 t^2: the prediction is exact, so the errors
        // decay as k^2 z0^k; after 300 samples at omega Ts = 0.2 that is
        // 9e4 * e^-60 ~ 1e-21, below the rounding of the sums (1e-12).
        let g = DifferentiatorGains::new(200.0, 1e-3);
        let e = run(
            &g,
            400,
            |t| 0.3 + 1.2 * t - 2.5 * t * t,
            |t| 1.2 - 5.0 * t,
            |_| -5.0,
        );
        for &(ev, ea) in &e[300..] {
            assert!(ev.abs() < 1e-9 && ea.abs() < 1e-6, "{ev} {ea}");
        }
    }

    #[test]
    fn quantised_input_error_within_the_noise_gain_bound() {
        // With y = Q_r(q), the measurement error |eta| <= r/2 reaches the
        // velocity error through the impulse response h of the recursion:
        // |e_v| <= (r/2) sum |h| once the exact transient has died. The sum
        // is computed here from the recursion itself (400 samples: the tail
        // beyond is below 1e-20 of the head).
        let r = 9.587379924285257e-5;
        let w = bandwidth(r, 612.0, 500.0);
        let g = DifferentiatorGains::new(w, 1e-3);
        let imp = run(
            &g,
            400,
            |t| if (t - 1e-3).abs() < 1e-6 { 1.0 } else { 0.0 },
            |_| 0.0,
            |_| 0.0,
        );
        // The response to a unit measurement at k = 1 only.
        let gain_v: f64 = imp.iter().map(|e| e.0.abs()).sum();
        let gain_a: f64 = imp.iter().map(|e| e.1.abs()).sum();
        let quant = |x: f64| r * (x / r).round();
        let e = run(
            &g,
            3000,
            |t| quant(0.3 + 1.2 * t - 2.5 * t * t),
            |t| 1.2 - 5.0 * t,
            |_| -5.0,
        );
        let ev = e[500..].iter().map(|e| e.0.abs()).fold(0.0, f64::max);
        let ea = e[500..].iter().map(|e| e.1.abs()).fold(0.0, f64::max);
        // 1e-9: what is left of the exact transient after 500 samples.
        assert!(ev <= r / 2.0 * gain_v + 1e-9, "{ev} > {}", r / 2.0 * gain_v);
        assert!(ea <= r / 2.0 * gain_a + 1e-9, "{ea} > {}", r / 2.0 * gain_a);
        // And the bound is of the size the bandwidth rule says: ~omega r.
        assert!(r / 2.0 * gain_v < 4.0 * w * r, "{gain_v}");
    }
}
