//! The standard super-twisting algorithm (Levant's STA) on a linear sliding
//! surface, with its integral term, a baseline.
//!
//! Per joint, at the sample `t_k`, with the controller's nominal model:
//!
//! ```text
//! e1 = q - qd,  e2 = q' - qd'
//! s  = e2 + lambda e1
//! v  = -k1 |s|^(1/2) sign(s) + z_k
//! u  = C q' + G + Fv q' + H (qd'' - lambda e2 + v)
//! z_{k+1} = z_k - Ts k2 sign(s_k),   z_0 = 0        (explicit Euler; u_k uses z_k)
//! ```
//!
//! On the model, `s' = v + H^-1 d`: for `|d/dt (H^-1 d)| <= L` the
//! continuous-time STA reaches `s = s' = 0` in finite time with Levant's
//! gains `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L`, and `z` converges to `-H^-1 d`,
//! so `tau_hat = -H z` estimates the lumped disturbance (reported in
//! [`StepOutput::tau_hat`]). Defaults (`docs/baselines.md`): `lambda = 10 rad/s`
//! (the bandwidth rule of every baseline) and `L = omega D = 250 rad/s^3`
//! (the boundary-layer SMC's perturbation bound `D = 25 rad/s^2` varying at
//! the loop bandwidth `omega = 10 rad/s`), so `k1 = 23.72`, `k2 = 275`.
//!
//! A joint whose torque was clipped by the optional torque limit does not
//! integrate `z` at that step (anti-windup).
//!
//! Telemetry ([`StepOutput`]): `terms.equivalent = C q' + G + Fv q' + H (qd'' - lambda e2)`,
//! `terms.switching = -H k1 |s|^(1/2) sign(s)`, `terms.observer = H z`
//! (`= -tau_hat`).

use nalgebra::SVector;

use crate::controller::{
    commanded_torque, Controller, Status, StepInput, StepOutput, Telemetry, Terms,
};
use crate::error::ParamError;
use crate::model::Manipulator;
use crate::params::{accessors, params};
use crate::real::sign;
use crate::Real;

params! {
    /// Super-twisting parameters; [`Default`] as in the [module docs](self).
    ///
    /// ```
    /// use controller_core::SuperTwistingParams;
    /// let p = SuperTwistingParams::<f64> { k2: f64::NAN, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "k2");
    /// ```
    pub struct SuperTwistingParams<T> {
        /// Sample time `Ts` (s), > 0.
        ts: T = T::c(1e-3); positive,
        /// Surface slope `lambda` (1/s), > 0.
        lambda: T = T::c(10.0); positive,
        /// Gain `k1` of the square-root term (rad^(1/2)/s^(3/2)), > 0
        /// (default: Levant's `1.5 sqrt(L)` for `L = 250 rad/s^3`).
        k1: T = T::c(1.5) * T::c(250.0).sqrt_r(); positive,
        /// Gain `k2` of the integral term (rad/s^3), > 0 (default: `1.1 L`).
        k2: T = T::c(1.1) * T::c(250.0); positive,
        /// Optional symmetric torque limit per joint (N m), > 0 when set.
        torque_limit: Option<T> = None; positive_if_set,
    }
}

/// The mutable state of [`SuperTwisting`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SuperTwistingState<T: Real, const N: usize> {
    /// Integral term `z` to be used at the next step (rad/s^2).
    pub z: SVector<T, N>,
}

/// The super-twisting controller for an `N`-joint model `M`.
///
/// ```
/// use controller_core::{Controller, Planar2Dof, StepInput, SuperTwisting, SuperTwistingParams};
/// use nalgebra::Vector2;
/// let p = SuperTwistingParams::<f64>::default();
/// let mut c = SuperTwisting::new(p, Planar2Dof::default()).unwrap();
/// let z = Vector2::zeros();
/// let inp = StepInput { t: 0.0, q: z, dq: z, qd: Vector2::new(0.5, -1.0), dqd: z, ddqd: z };
/// let _ = c.step(&inp);
/// // s = lambda e1 = [-5, 10]: z moved by -Ts k2 sign(s).
/// assert_eq!(c.state().z, Vector2::new(1e-3 * p.k2, -1e-3 * p.k2));
/// ```
#[derive(Debug, Clone)]
pub struct SuperTwisting<T: Real, M, const N: usize> {
    params: SuperTwistingParams<T>,
    model: M,
    state: SuperTwistingState<T, N>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> SuperTwisting<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller in its initial state.
    pub fn new(params: SuperTwistingParams<T>, model: M) -> Result<Self, ParamError> {
        params.validate()?;
        model.validate()?;
        Ok(Self {
            params,
            model,
            state: SuperTwistingState {
                z: SVector::zeros(),
            },
        })
    }
}

accessors!(SuperTwisting, SuperTwistingParams, SuperTwistingState; set_params);

impl<T: Real, M: Manipulator<T, N>, const N: usize> SuperTwisting<T, M, N> {
    /// After `set_params`: the integral term `z` is kept.
    fn carry_over(&mut self) {}
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Controller<T, N> for SuperTwisting<T, M, N> {
    fn step(&mut self, inp: &StepInput<T, N>) -> StepOutput<T, N> {
        if !inp.is_finite() {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        let p = &self.params;
        let e1 = inp.q - inp.qd;
        let e2 = inp.dq - inp.dqd;
        let s = e2 + e1 * p.lambda;
        let d = self.model.dynamics(&inp.q, &inp.dq);
        let z = self.state.z;
        let root = s.map(|x| x.abs().sqrt_r() * sign(x) * p.k1);
        let observer = d.h * z;
        let terms = Terms {
            equivalent: d.bias(&inp.dq) + d.h * (inp.ddqd - e2 * p.lambda),
            linear: SVector::zeros(),
            switching: -(d.h * root),
            observer,
        };
        let (torque, clipped, status) = match commanded_torque(&terms, p.torque_limit) {
            Ok(t) => t,
            Err(safe) => return safe,
        };
        let mut next = z;
        for ((zi, &si), &clip) in next.iter_mut().zip(s.iter()).zip(clipped.iter()) {
            if !clip {
                *zi -= p.ts * p.k2 * sign(si);
            }
        }
        self.state.z = next;
        StepOutput {
            torque,
            terms,
            e1,
            e2,
            s,
            tau_hat: -observer,
            status,
            ..StepOutput::safe(Status::OK)
        }
    }

    fn reset(&mut self) {
        self.state.z = SVector::zeros();
    }

    fn sample_time(&self) -> T {
        self.params.ts
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            surface: true,
            tau_hat: true,
            ..Telemetry::BASIC
        }
    }
}
