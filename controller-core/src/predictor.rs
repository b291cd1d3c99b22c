//! Delay compensation: the present state from a measurement `n` samples
//! old and the torques sent since, over the nominal model (a Smith-type
//! predictor on the manipulator's own dynamics).
//!
//! With the estimate `(q, v)` of `t_{k-n}` and the torques
//! `u_{k-n}, ..., u_{k-1}` held over the samples that followed, `n` steps of
//!
//! ```text
//! a_j = H^-1 (u_j + d_hat - b(v_j)),   (q, v) <- predict(q, v, a_j)
//! ```
//!
//! (`predict` of [`crate::differentiator`], exact for a held acceleration)
//! with `H` and the bias torque `b(v) = C v + G + Fv v` of the model frozen
//! at one state and `d_hat` held. The caller chooses the state and the form
//! of `b`: `H`, `C`, `G` at the estimate with `C` applied to each predicted
//! velocity ([`Dynamics::bias`]), or the whole bias torque of one state
//! (one sample of delay: the estimator's prior). The model terms are
//! frozen over the `n` samples (`n <= MAX_DELAY`): their change over `n Ts`
//! is of order `n Ts |q'|` in the angles, which the observer's disturbance
//! estimate absorbs with the rest of the model error. For a model whose
//! terms do not depend on the state and no disturbance the prediction is
//! exact.

use nalgebra::{SMatrix, SVector};

use crate::board::MAX_DELAY;
use crate::differentiator;
#[cfg(doc)]
use crate::model::Dynamics;
use crate::Real;

/// The last `MAX_DELAY + 1` torques sent, newest first.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TorqueHistory<T: Real, const N: usize> {
    /// `u[j]` was sent `j` samples before the newest.
    pub u: [SVector<T, N>; MAX_DELAY + 1],
}

impl<T: Real, const N: usize> TorqueHistory<T, N> {
    /// All torques zero (nothing sent yet).
    pub fn new() -> Self {
        Self {
            u: [SVector::zeros(); MAX_DELAY + 1],
        }
    }

    /// Records the torque just sent (the oldest is dropped).
    pub fn push(&mut self, u: SVector<T, N>) {
        self.u.copy_within(0..MAX_DELAY, 1);
        self.u[0] = u;
    }

    /// The torque sent `age` samples before the newest (`age` clamped to
    /// `MAX_DELAY`).
    pub fn get(&self, age: usize) -> SVector<T, N> {
        self.u[age.min(MAX_DELAY)]
    }
}

impl<T: Real, const N: usize> Default for TorqueHistory<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The nominal acceleration `H^-1 (u + d_hat - bias)` with the bias torque
/// `bias = C v + G + Fv v` ([`Dynamics::bias`]) and the inverse inertia
/// `h_inv` (the caller's, computed once).
pub fn acceleration<T: Real, const N: usize>(
    h_inv: &SMatrix<T, N, N>,
    bias: &SVector<T, N>,
    u: &SVector<T, N>,
    d_hat: &SVector<T, N>,
) -> SVector<T, N> {
    h_inv * (u + d_hat - bias)
}

/// The outcome of [`present`]: the predicted state and the acceleration of
/// its first sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction<T: Real, const N: usize> {
    /// Position `n` samples after the estimate (rad).
    pub q: SVector<T, N>,
    /// Velocity `n` samples after the estimate (rad/s).
    pub v: SVector<T, N>,
    /// The acceleration over the first predicted sample, with the bias at
    /// the estimate's velocity, under `u_{k-n}` (rad/s^2); `None` when
    /// `n = 0`. It is the estimator's `a_next` once the newest torque is
    /// recorded (the torque then `n` samples old is `u_{k-n}`), so the
    /// caller need not compute it again.
    pub a_first: Option<SVector<T, N>>,
}

/// The state `n` samples after `(q, v)` under the torques of `history`
/// (`u_{k-n}` at age `n - 1`, ..., `u_{k-1}` at age 0) and `d_hat`, with the
/// model frozen: the bias torque `bias(v)` at each predicted velocity `v`
/// (e.g. `|v| d.bias(v)` for [`Dynamics`] `d` at the estimate), the inverse
/// inertia `h_inv`. `n = 0` returns `(q, v)` and no work.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn present<T: Real, const N: usize>(
    ts: T,
    bias: impl Fn(&SVector<T, N>) -> SVector<T, N>,
    h_inv: &SMatrix<T, N, N>,
    q: &SVector<T, N>,
    v: &SVector<T, N>,
    d_hat: &SVector<T, N>,
    history: &TorqueHistory<T, N>,
    n: usize,
) -> Prediction<T, N> {
    let Some(oldest) = n.min(MAX_DELAY).checked_sub(1) else {
        return Prediction {
            q: *q,
            v: *v,
            a_first: None,
        };
    };
    let a_first = acceleration(h_inv, &bias(v), &history.get(oldest), d_hat);
    let (mut q, mut v) = differentiator::predict(ts, q, v, &a_first);
    for age in (0..oldest).rev() {
        let a = acceleration(h_inv, &bias(&v), &history.get(age), d_hat);
        (q, v) = differentiator::predict(ts, &q, &v, &a);
    }
    Prediction {
        q,
        v,
        a_first: Some(a_first),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Dynamics;
    use nalgebra::{Matrix2, Vector2};

    /// A model whose terms do not depend on the state: `H` constant,
    /// `C = 0`, `G` constant, `Fv = 0`. Under a held torque the motion over
    /// a sample is exactly quadratic, which is what the predictor assumes.
    fn constant_model() -> Dynamics<f64, 2> {
        Dynamics {
            h: Matrix2::new(2.0, 0.3, 0.3, 0.5),
            c: Matrix2::zeros(),
            g: Vector2::new(1.0, -0.5),
            fv: Vector2::zeros(),
        }
    }

    #[test]
    fn exact_for_the_nominal_model_without_disturbance() {
        let d = constant_model();
        let h_inv = d.h.try_inverse().unwrap();
        let ts = 1e-3;
        // The exact solution of H q'' = u_j - G over each sample, in closed
        // form: q(t + Ts) = q + Ts v + Ts^2 a / 2 with a = H^-1 (u_j - G).
        let torques = [
            Vector2::new(3.0, 1.0),
            Vector2::new(-2.0, 0.5),
            Vector2::new(0.7, -4.0),
            Vector2::new(5.0, 2.0),
        ];
        let mut history = TorqueHistory::new();
        let (q0, v0) = (Vector2::new(0.4, -1.1), Vector2::new(2.0, 0.3));
        let (mut q, mut v) = (q0, v0);
        for u in torques {
            let a = d.h.lu().solve(&(u - d.g)).unwrap();
            q += v * ts + a * (ts * ts / 2.0);
            v += a * ts;
            history.push(u);
        }
        let b = |v: &Vector2<f64>| d.bias(v);
        let p = present(ts, b, &h_inv, &q0, &v0, &Vector2::zeros(), &history, 4);
        let (qp, vp) = (p.q, p.v);
        // Rounding only: a few ulps of |q| ~ 1.
        assert!(
            (qp - q).amax() < 1e-14 && (vp - v).amax() < 1e-12,
            "{qp} {q} {vp} {v}"
        );
        // The first sample's acceleration is the one under the oldest
        // torque, bit for bit what `acceleration` gives.
        let a0 = acceleration(&h_inv, &d.bias(&v0), &torques[0], &Vector2::zeros());
        assert_eq!(p.a_first, Some(a0));
        // n = 0 is the measurement itself.
        let p0 = present(ts, b, &h_inv, &q0, &v0, &Vector2::zeros(), &history, 0);
        assert_eq!((p0.q, p0.v, p0.a_first), (q0, v0, None));
    }

    #[test]
    fn history_keeps_the_newest_first() {
        let mut h = TorqueHistory::<f64, 1>::new();
        for k in 0..7 {
            h.push(SVector::<f64, 1>::new(f64::from(k)));
        }
        assert_eq!(h.get(0).x, 6.0);
        assert_eq!(h.get(4).x, 2.0);
        assert_eq!(h.get(9).x, 2.0); // clamped to MAX_DELAY
    }
}
