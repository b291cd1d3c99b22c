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

use crate::controller::{commanded_torque, Controller, Status, StepInput, StepOutput, Terms};
use crate::error::{check, ParamError};
use crate::model::Manipulator;
use crate::real::sign;
use crate::Real;

/// Super-twisting parameters; [`Default`] as in the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct SuperTwistingParams<T> {
    /// Sample time `Ts` (s), > 0.
    pub ts: T,
    /// Surface slope `lambda` (1/s), > 0.
    pub lambda: T,
    /// Gain `k1` of the square-root term (rad^(1/2)/s^(3/2)), > 0.
    pub k1: T,
    /// Gain `k2` of the integral term (rad/s^3), > 0.
    pub k2: T,
    /// Optional symmetric torque limit per joint (N m), > 0 when set.
    pub torque_limit: Option<T>,
}

impl<T: Real> Default for SuperTwistingParams<T> {
    fn default() -> Self {
        // Levant's gains for L = 250 rad/s^3.
        let l = T::c(250.0);
        Self {
            ts: T::c(1e-3),
            lambda: T::c(10.0),
            k1: T::c(1.5) * l.sqrt_r(),
            k2: T::c(1.1) * l,
            torque_limit: None,
        }
    }
}

impl<T: Real> SuperTwistingParams<T> {
    /// Checks every field; the error names the first invalid one and its range.
    ///
    /// ```
    /// use controller_core::SuperTwistingParams;
    /// let p = SuperTwistingParams::<f64> { k2: f64::NAN, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "k2");
    /// ```
    pub fn validate(&self) -> Result<(), ParamError> {
        check::positive("ts", self.ts)?;
        check::positive("lambda", self.lambda)?;
        check::positive("k1", self.k1)?;
        check::positive("k2", self.k2)?;
        check::positive_if_set("torque_limit", self.torque_limit)?;
        Ok(())
    }

    /// The same parameters in another scalar type (rounded to nearest).
    pub fn cast<U: Real>(&self) -> SuperTwistingParams<U> {
        SuperTwistingParams {
            ts: U::c(self.ts.to_f64()),
            lambda: U::c(self.lambda.to_f64()),
            k1: U::c(self.k1.to_f64()),
            k2: U::c(self.k2.to_f64()),
            torque_limit: self.torque_limit.map(|x| U::c(x.to_f64())),
        }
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
/// let inp = StepInput { t: 0.0, q: z, dq: z, qd: Vector2::new(0.5, -1.0), dqd: z, ddqd: z, tau_applied: None };
/// c.step(&inp);
/// // s = lambda e1 = [-5, 10]: z moved by -Ts k2 sign(s).
/// assert_eq!(c.state().z, Vector2::new(1e-3 * p.k2, -1e-3 * p.k2));
/// ```
#[derive(Debug, Clone)]
pub struct SuperTwisting<T: Real, M, const N: usize> {
    params: SuperTwistingParams<T>,
    model: M,
    /// The board's per-joint torque limits ([`crate::Board::limits`]).
    board_limit: SVector<T, N>,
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
            board_limit: crate::Board::ideal().limits(),
            state: SuperTwistingState {
                z: SVector::zeros(),
            },
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SuperTwistingParams<T> {
        &self.params
    }

    /// The nominal model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The current state.
    pub fn state(&self) -> &SuperTwistingState<T, N> {
        &self.state
    }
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
        let (torque, clipped, status) =
            match commanded_torque(&terms, p.torque_limit, &self.board_limit) {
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
}

crate::board::board_limits_only!(SuperTwisting);
