//! Fusion of a noisy measured velocity with the positions and the model's
//! acceleration: a steady-state Kalman filter per joint, for a board that
//! measures velocity and states its noise (`Board::dq_noise`;
//! `docs/math.md` section 4d item 8).
//!
//! Per joint, with the model acceleration `a` (from the torque applied over
//! the last sample, the disturbance estimate and the model at the last
//! estimate) and the filter's own acceleration correction `b`:
//!
//! ```text
//! predict:  q- = q + Ts v + Ts^2 (a + b) / 2,   v- = v + Ts (a + b),   b- = b
//! correct:  eq = y_q - q-,  ev = y_v - v-
//!           [q v b] = [q- v- b-] + K [eq ev]
//! ```
//!
//! `K` (3 x 2) is the steady-state Kalman gain of the white-jerk model
//! `x = [q v b]`, `x+ = F x + g j`, `F = [1 Ts Ts^2/2; 0 1 Ts; 0 0 1]`,
//! `g = [Ts^3/6 Ts^2/2 Ts]`, with the jerk's standard deviation `J` and the
//! measurement noise `R = diag(r_q^2 / 12, dq_noise^2)` (the encoder's
//! quantisation as a uniform error of one count `r_q`, the board's stated
//! velocity noise). No parameter of its own: `J = eso_rate_bound / mu`, the
//! rate bound the state estimator of item 2 uses. The gain is found once,
//! off the control step, by iterating the Riccati recursion in `f64`
//! ([`VelocityFilterGains::new`]).

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, SMatrix, SVector, Vector3};

use crate::linalg;
use crate::Real;

/// Largest number of Riccati iterations of [`VelocityFilterGains::new`]
/// (it stops as soon as the gain no longer changes by more than `1e-12`;
/// the slowest pole of the filter at `J Ts = 0.6 rad/s^2` per sample and
/// 2e-3 rad/s of noise is 0.99, which converges in a few thousand).
const RICCATI_ITERATIONS: usize = 20_000;

/// The filter's gains, per joint: row `i` of `K` is `(k_iq, k_iv)` for the
/// states `q`, `v`, `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct VelocityFilterGains<T: Real, const N: usize> {
    /// Sample time `Ts` (s).
    pub ts: T,
    /// Gains of the position state on the position and velocity innovations.
    pub q: (SVector<T, N>, SVector<T, N>),
    /// Gains of the velocity state (1/s and 1).
    pub v: (SVector<T, N>, SVector<T, N>),
    /// Gains of the acceleration correction (1/s^2 and 1/s).
    pub b: (SVector<T, N>, SVector<T, N>),
    /// Bound on `|b|` (rad/s^2): the disturbance bound over the smallest
    /// inertia, `observer_bound / mu`.
    pub b_max: T,
}

impl<T: Real, const N: usize> VelocityFilterGains<T, N> {
    /// The steady-state gains for sample time `ts`, per-joint encoder
    /// resolution `q_resolution` (rad), stated velocity noise `dq_noise`
    /// (rad/s RMS) and jerk `jerk` (rad/s^3); `None` when no joint states a
    /// velocity noise (the measured velocity is used as given) or the
    /// recursion does not give finite gains.
    ///
    /// ```
    /// use controller_core::velocity_filter::VelocityFilterGains;
    /// use nalgebra::Vector2;
    /// let r = Vector2::repeat(9.587e-5_f64);
    /// let g = VelocityFilterGains::new(1e-3, &r, &Vector2::repeat(2e-3), 612.0, 700.0).unwrap();
    /// // The velocity follows the measured one with about half its weight
    /// // per sample, and the encoder with a few per second.
    /// assert!((g.v.1[0] - 0.5372).abs() < 1e-4 && (g.v.0[0] - 3.517).abs() < 1e-3);
    /// assert!(VelocityFilterGains::new(1e-3, &r, &Vector2::zeros(), 612.0, 700.0).is_none());
    /// ```
    pub fn new(
        ts: T,
        q_resolution: &SVector<T, N>,
        dq_noise: &SVector<T, N>,
        jerk: T,
        b_max: T,
    ) -> Option<Self> {
        if dq_noise.iter().all(|&x| x <= T::zero()) {
            return None;
        }
        let mut out = Self {
            ts,
            q: (SVector::zeros(), SVector::zeros()),
            v: (SVector::zeros(), SVector::zeros()),
            b: (SVector::zeros(), SVector::zeros()),
            b_max,
        };
        for (j, (&r, &n)) in q_resolution.iter().zip(dq_noise.iter()).enumerate() {
            let k = riccati_gain(ts.to_f64(), r.to_f64(), n.to_f64(), jerk.to_f64())?;
            let set = |pair: &mut (SVector<T, N>, SVector<T, N>), row: usize| {
                if let (Some(a), Some(b)) = (pair.0.get_mut(j), pair.1.get_mut(j)) {
                    let at = |col: usize| k.get((row, col)).map_or(0.0, |x: &f64| *x);
                    *a = T::c(at(0));
                    *b = T::c(at(1));
                }
            };
            set(&mut out.q, 0);
            set(&mut out.v, 1);
            set(&mut out.b, 2);
        }
        Some(out)
    }
}

/// The steady-state Kalman gain of the module docs for one joint, or
/// `None` if it is not finite. Joints with no stated noise (or exact
/// positions) get a floor of `1e-12` on the standard deviation, so that
/// the innovation's covariance stays invertible.
fn riccati_gain(ts: f64, r_q: f64, dq_noise: f64, jerk: f64) -> Option<Matrix3x2<f64>> {
    let f = Matrix3::new(1.0, ts, ts * ts / 2.0, 0.0, 1.0, ts, 0.0, 0.0, 1.0);
    let g = Vector3::new(ts * ts * ts / 6.0, ts * ts / 2.0, ts) * jerk;
    let q = g * g.transpose();
    let h = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    // A count's uniform error has variance r^2 / 12.
    let s_q = (r_q * r_q / 12.0).max(1e-24);
    let s_v = (dq_noise * dq_noise).max(1e-24);
    let r = Matrix2::new(s_q, 0.0, 0.0, s_v);
    let mut p = Matrix3::<f64>::identity();
    let mut k = Matrix3x2::<f64>::zeros();
    for _ in 0..RICCATI_ITERATIONS {
        let pp = f * p * f.transpose() + q;
        let s = h * pp * h.transpose() + r;
        let next = pp * h.transpose() * s.try_inverse()?;
        p = (Matrix3::identity() - next * h) * pp;
        let change = (next - k).amax();
        k = next;
        if change <= 1e-12 * k.amax() {
            break;
        }
    }
    k.iter().all(|x| x.is_finite()).then_some(k)
}

/// The filter's memory.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct VelocityFilterState<T: Real, const N: usize> {
    /// Position estimate (rad).
    pub q: SVector<T, N>,
    /// Velocity estimate (rad/s).
    pub v: SVector<T, N>,
    /// The filter's acceleration correction `b` (rad/s^2).
    pub b: SVector<T, N>,
    /// The model acceleration without the torque, `H^-1 (d_hat - bias)`, at
    /// the last estimate (rad/s^2).
    pub a_free: SVector<T, N>,
    /// `H^-1` at the last estimate, which turns the torque applied over the
    /// sample into acceleration.
    pub h_inv: SMatrix<T, N, N>,
}

impl<T: Real, const N: usize> VelocityFilterState<T, N> {
    /// The state before the first sample (the first estimate is the
    /// measurement itself).
    pub fn zeros() -> Self {
        let z = SVector::zeros();
        Self {
            q: z,
            v: z,
            b: z,
            a_free: z,
            h_inv: SMatrix::zeros(),
        }
    }

    /// Predicts over the last sample under the torque `applied` and
    /// corrects with the measured position `y_q` and velocity `y_v`
    /// (module docs); `first`: take the measurement as the estimate.
    /// Returns the new state. Not inlined: the steps without a filter
    /// keep their code (measured on the Cortex-M4F, docs/performance.md).
    #[inline(never)]
    pub fn correct(
        &self,
        g: &VelocityFilterGains<T, N>,
        y_q: &SVector<T, N>,
        y_v: &SVector<T, N>,
        applied: &SVector<T, N>,
        first: bool,
    ) -> Self {
        if first {
            return Self {
                q: *y_q,
                v: *y_v,
                ..Self::zeros()
            };
        }
        let ts = g.ts;
        let a = self.a_free + self.h_inv * applied + self.b;
        let qp = self.q + (self.v + a * (ts * T::c(0.5))) * ts;
        let vp = self.v + a * ts;
        let eq = y_q - qp;
        let ev = y_v - vp;
        let gain =
            |k: &(SVector<T, N>, SVector<T, N>)| k.0.component_mul(&eq) + k.1.component_mul(&ev);
        let bm = g.b_max;
        Self {
            q: qp + gain(&g.q),
            v: vp + gain(&g.v),
            b: (self.b + gain(&g.b)).map(|x| x.clamp(-bm, bm)),
            ..*self
        }
    }

    /// The same estimate with the model terms at it, for the next
    /// prediction: `a_free = H^-1 (d_hat - bias)` and `H^-1`; both zero if
    /// `H` is not invertible there (an absurd state: the filter then
    /// follows the measurements through `b` alone). Not inlined, as
    /// [`VelocityFilterState::correct`].
    #[inline(never)]
    pub fn with_model(
        self,
        h: &SMatrix<T, N, N>,
        bias: &SVector<T, N>,
        d_hat: &SVector<T, N>,
    ) -> Self {
        let h_inv = linalg::try_inverse(h).unwrap_or_else(SMatrix::zeros);
        Self {
            a_free: h_inv * (d_hat - bias),
            h_inv,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn gains_give_a_stable_error_recursion() {
        // The error recursion of predict + correct is e+ = (I - K H) F e:
        // every eigenvalue inside the unit circle. With a stated noise the
        // slowest mode is below 0.999 (0.99 at the 16-bit encoder and 2e-3
        // rad/s); with none (the floor: an exact velocity) the position
        // error has only its own noisy measurement to correct a slow
        // drift, and the slowest mode is 1 - 5e-5, still below 1.
        let ts = 1e-3;
        for (r, n, bound) in [
            (9.587e-5, 2e-3, 0.999),
            (1e-6, 1e-4, 0.999),
            (0.0, 2e-3, 0.999),
            (9.587e-5, 0.0, 1.0),
        ] {
            let k = riccati_gain(ts, r, n, 612.0).unwrap();
            let f = Matrix3::new(1.0, ts, ts * ts / 2.0, 0.0, 1.0, ts, 0.0, 0.0, 1.0);
            let h = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
            let a = (Matrix3::identity() - k * h) * f;
            let rho = a
                .complex_eigenvalues()
                .iter()
                .fold(0.0f64, |m, z| m.max((z.re * z.re + z.im * z.im).sqrt()));
            assert!(rho < bound, "r {r}, noise {n}: spectral radius {rho}");
        }
    }

    #[test]
    fn a_constant_acceleration_the_model_knows_is_followed_exactly() {
        // With the model's acceleration exact and noise-free measurements,
        // the prediction is exact and the innovations are zero: the
        // estimate is the true state at every sample (to rounding).
        let r = Vector2::repeat(1e-4);
        let g = VelocityFilterGains::new(1e-3, &r, &Vector2::repeat(2e-3), 612.0, 700.0).unwrap();
        let acc = Vector2::new(2.0, -1.0);
        let mut st = VelocityFilterState::zeros();
        st.h_inv = nalgebra::Matrix2::identity();
        for k in 0..200 {
            let t = f64::from(k) * 1e-3;
            let q = Vector2::new(0.1, 0.2) + acc * (t * t / 2.0);
            let v = acc * t;
            // a_free + h_inv u = acc with u = 0.
            st.a_free = acc;
            st = st.correct(&g, &q, &v, &Vector2::zeros(), k == 0);
            assert!(
                (st.q - q).amax() < 1e-12 && (st.v - v).amax() < 1e-12,
                "k {k}"
            );
            assert!(st.b.amax() < 1e-9, "k {k}");
        }
    }
}
