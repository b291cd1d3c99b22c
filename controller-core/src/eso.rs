//! Finite-time extended state observer of the lumped disturbance
//! `d = tau_d + tau_f` (plus any model error), on the generalized momentum.
//!
//! With `p = H(q) q'` and `H' = C + C^T` (property P2), (1) gives
//!
//! ```text
//! p' = u + d + beta,    beta = C(q, q')^T q' - G(q) - Fv q'
//! ```
//!
//! which needs no acceleration and no inverse of `H`. Per joint, the observer
//! is a super-twisting (Levant) observer with linear terms,
//!
//! ```text
//! e = p - p_hat
//! p_hat' = u + beta + d_hat + k1 |e|^(1/2) sign(e) + l1 e
//! d_hat' =                    k2 sign(e)           + l2 e
//! ```
//!
//! discretised **implicitly** (backward Euler in the corrections, in the
//! manner of Acary and Brogliato), so that its set-valued `sign` does not
//! chatter in discrete time. At sample `k`, with the command `u_{k-1}` held
//! over the last interval and the trapezoidal mean of `beta`:
//!
//! ```text
//! w   = p_k - p_hat_{k-1} - Ts (u_{k-1} + (beta_{k-1} + beta_k)/2 + d_hat_{k-1})
//! e_k (1 + Ts l1 + Ts^2 l2) + (Ts k1 |e_k|^(1/2) + Ts^2 k2) sigma = w,   sigma in Sgn(e_k)
//! ```
//!
//! solved in closed form: if `|w| <= Ts^2 k2` then `e_k = 0` and
//! `sigma = w / (Ts^2 k2)`; otherwise `sigma = sign(w)` and `r = |e_k|^(1/2)`
//! is the positive root of `a r^2 + Ts k1 r + Ts^2 k2 - |w| = 0`. Then
//!
//! ```text
//! d_hat_k = d_hat_{k-1} + Ts (k2 sigma + l2 e_k),    p_hat_k = p_k - e_k
//! ```
//!
//! Gains: `l1 = 2 omega`, `l2 = omega^2` (a double pole at `-omega`; the
//! implicit linear part has the double discrete eigenvalue `1/(1 + omega Ts)`,
//! stable for every `omega Ts`), `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L` (Levant's
//! choice for a disturbance rate `|d'| <= L`). For a constant `d` the error
//! reaches exactly zero in a finite number of samples; within the implicit
//! zone (`|d - d_hat| <= Ts k2`) the estimate follows `d` with one sample of
//! lag.

use nalgebra::SVector;

use crate::error::{check, ParamError};
use crate::model::ModelTerms;
use crate::real::sign;
use crate::Real;

/// Parameters of the observer. [`Default`]: `omega = 500 rad/s`,
/// `rate_bound = 50 N m/s`, `Ts = 1 ms`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct EsoParams<T> {
    /// Sample time `Ts` (s), > 0.
    pub ts: T,
    /// Bandwidth `omega` of the linear part (rad/s), > 0.
    pub omega: T,
    /// Assumed bound `L` on the disturbance rate `|d'|` (N m/s), > 0.
    pub rate_bound: T,
}

impl<T: Real> Default for EsoParams<T> {
    fn default() -> Self {
        Self {
            ts: T::c(1e-3),
            omega: T::c(500.0),
            rate_bound: T::c(50.0),
        }
    }
}

impl<T: Real> EsoParams<T> {
    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::positive("ts", self.ts)?;
        check::positive("eso_omega", self.omega)?;
        check::positive("eso_rate_bound", self.rate_bound)?;
        Ok(())
    }
}

/// The observer's memory, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EsoState<T: Real, const N: usize> {
    /// Momentum estimate `p_hat` (N m s).
    pub p_hat: SVector<T, N>,
    /// Disturbance estimate `d_hat` (N m).
    pub d_hat: SVector<T, N>,
    /// `beta` at the previous sample.
    pub beta_prev: SVector<T, N>,
    /// `false` until the first sample.
    pub started: bool,
}

impl<T: Real, const N: usize> EsoState<T, N> {
    /// The state before the first sample.
    pub fn new() -> Self {
        Self {
            p_hat: SVector::zeros(),
            d_hat: SVector::zeros(),
            beta_prev: SVector::zeros(),
            started: false,
        }
    }
}

impl<T: Real, const N: usize> Default for EsoState<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The momentum `p = H q'` and `beta = C^T q' - G - Fv q'` of the observer,
/// from the model terms at the measured state.
pub fn momentum_terms<T: Real, const N: usize>(
    d: &ModelTerms<T, N>,
    dq: &SVector<T, N>,
) -> (SVector<T, N>, SVector<T, N>) {
    let p = d.h * dq;
    let beta = d.ct_dq - d.g - d.fv.component_mul(dq);
    (p, beta)
}

/// Solves `a e + (b |e|^(1/2) + c) sigma = w`, `sigma in Sgn(e)`, for
/// `(e, sigma)` with `a, b, c > 0` (the implicit super-twisting correction).
///
/// ```
/// use controller_core::eso::implicit_correction;
/// // Inside the zone |w| <= c the error is exactly zero:
/// assert_eq!(implicit_correction(0.5_f64, 2.0, 1.0, 1.0), (0.0, 0.5));
/// // Outside it, e solves 2 e + sqrt(e) + 1 = 4: sqrt(e) = 1, e = 1.
/// let (e, s) = implicit_correction(4.0_f64, 2.0, 1.0, 1.0);
/// assert!((e - 1.0).abs() < 1e-15 && s == 1.0);
/// ```
pub fn implicit_correction<T: Real>(w: T, a: T, b: T, c: T) -> (T, T) {
    let aw = w.abs();
    if aw <= c {
        (T::zero(), w / c)
    } else {
        // a r^2 + b r - (|w| - c) = 0, r = |e|^(1/2) >= 0, in the form
        // without cancellation.
        let m = aw - c;
        let r = T::c(2.0) * m / (b + (b * b + T::c(4.0) * a * m).sqrt_r());
        let sg = sign(w);
        (sg * r * r, sg)
    }
}

/// The observer's gains, derived once from [`EsoParams`] (so that the
/// control step does not recompute them).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EsoGains<T> {
    /// Sample time `Ts`.
    pub ts: T,
    /// `l2 = omega^2`.
    pub l2: T,
    /// `k2 = 1.1 L`.
    pub k2: T,
    /// `a = 1 + Ts l1 + Ts^2 l2` with `l1 = 2 omega`.
    pub a: T,
    /// `b = Ts k1` with `k1 = 1.5 sqrt(L)`.
    pub b: T,
    /// `c = Ts^2 k2`.
    pub c: T,
}

impl<T: Real> EsoParams<T> {
    /// The gains of the module docs.
    pub fn gains(&self) -> EsoGains<T> {
        let ts = self.ts;
        let l1 = T::c(2.0) * self.omega;
        let l2 = self.omega * self.omega;
        let k1 = T::c(1.5) * self.rate_bound.sqrt_r();
        let k2 = T::c(1.1) * self.rate_bound;
        EsoGains {
            ts,
            l2,
            k2,
            a: T::one() + ts * l1 + ts * ts * l2,
            b: ts * k1,
            c: ts * ts * k2,
        }
    }
}

/// One observer update at sample `k` from the momentum terms `(p, beta)` at
/// `k` and the command `u_prev` held over the last interval. Pure: returns
/// the new state (its `d_hat` is the estimate at `k`). Derives the gains;
/// [`update_with`] takes them precomputed.
pub fn update<T: Real, const N: usize>(
    params: &EsoParams<T>,
    st: &EsoState<T, N>,
    p: &SVector<T, N>,
    beta: &SVector<T, N>,
    u_prev: &SVector<T, N>,
) -> EsoState<T, N> {
    update_with(&params.gains(), st, p, beta, u_prev)
}

/// [`update`] with the gains precomputed by [`EsoParams::gains`].
pub fn update_with<T: Real, const N: usize>(
    g: &EsoGains<T>,
    st: &EsoState<T, N>,
    p: &SVector<T, N>,
    beta: &SVector<T, N>,
    u_prev: &SVector<T, N>,
) -> EsoState<T, N> {
    if !st.started {
        // The first sample starts the momentum estimate; the disturbance
        // estimate is kept (zero from `EsoState::new`, or a preloaded one).
        return EsoState {
            p_hat: *p,
            d_hat: st.d_hat,
            beta_prev: *beta,
            started: true,
        };
    }
    let drift = u_prev + (st.beta_prev + beta) * T::c(0.5) + st.d_hat;
    let w = p - st.p_hat - drift * g.ts;
    let mut e = SVector::<T, N>::zeros();
    let mut sigma = SVector::<T, N>::zeros();
    for ((ei, si), &wi) in e.iter_mut().zip(sigma.iter_mut()).zip(w.iter()) {
        (*ei, *si) = implicit_correction(wi, g.a, g.b, g.c);
    }
    EsoState {
        p_hat: p - e,
        d_hat: st.d_hat + (sigma * g.k2 + e * g.l2) * g.ts,
        beta_prev: *beta,
        started: true,
    }
}
