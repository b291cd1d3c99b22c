//! Classic sliding mode control with a boundary layer (Slotine's
//! `sat(s/phi)`), a baseline: a linear surface, the nominal equivalent
//! control, and a fixed switching gain.
//!
//! Per joint, at the sample `t_k`, with the controller's nominal model:
//!
//! ```text
//! e1 = q - qd,  e2 = q' - qd'
//! s  = e2 + lambda e1
//! u  = C q' + G + Fv q' + H (qd'' - lambda e2 - k sat(s / phi))
//! ```
//!
//! so that, on the model, `s' = -k sat(s/phi) + H^-1 d` for a lumped
//! disturbance `d`: `s` reaches the layer `|s| <= phi` in finite time when
//! `k > |H^-1 d|`. Defaults (`docs/baselines.md`): `lambda = 10 rad/s` (the
//! bandwidth rule of every baseline), `phi = 0.05` (the boundary layer of
//! OFASTSMC and AGITSMC), `k = 25 rad/s^2`, the bound on `|H^-1 (tau_d + tau_f)|`
//! of the paper scenario (disturbance (38) plus a 40 % / 30 % loss of a
//! torque of at most 30 N m / 12.5 N m, through `H^-1` along the reference).
//! In the sampled loop the layer's linear gain `k / phi` must keep
//! `Ts k / phi < 2`: 0.5 at 1 ms, 2.5 at 5 ms (where `s` limit-cycles in the
//! layer).
//!
//! Telemetry ([`StepOutput`]): `terms.equivalent = C q' + G + Fv q' + H (qd'' - lambda e2)`,
//! `terms.switching = -H k sat(s/phi)`; no adaptive gain, no observer.

use nalgebra::SVector;

use crate::controller::{
    commanded_torque, Controller, Status, StepInput, StepOutput, Telemetry, Terms,
};
use crate::error::ParamError;
use crate::model::Manipulator;
use crate::params::{accessors, params};
use crate::real::sat;
use crate::Real;

params! {
    /// Boundary-layer SMC parameters; [`Default`] as in the [module docs](self).
    ///
    /// ```
    /// use controller_core::BoundarySmcParams;
    /// let p = BoundarySmcParams::<f64> { phi: 0.0, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "phi");
    /// ```
    pub struct BoundarySmcParams<T> {
        /// Sample time `Ts` (s), > 0.
        ts: T = T::c(1e-3); positive,
        /// Surface slope `lambda` (1/s), > 0.
        lambda: T = T::c(10.0); positive,
        /// Switching gain `k` (rad/s^2), >= 0.
        k: T = T::c(25.0); non_negative,
        /// Boundary-layer width `phi` (rad/s), > 0.
        phi: T = T::c(0.05); positive,
        /// Optional symmetric torque limit per joint (N m), > 0 when set.
        torque_limit: Option<T> = None; positive_if_set,
    }
}

/// The boundary-layer SMC for an `N`-joint model `M` (stateless).
///
/// ```
/// use controller_core::{BoundarySmc, BoundarySmcParams, Controller, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let mut c = BoundarySmc::new(BoundarySmcParams::<f64>::default(), Planar2Dof::default()).unwrap();
/// let z = Vector2::zeros();
/// let out = c.step(&StepInput { t: 0.0, q: z, dq: z, qd: Vector2::new(0.5, 1.0), dqd: z, ddqd: z });
/// // s = lambda e1 = -[5, 10]: far outside the layer, sat = -1.
/// assert_eq!(out.s, Vector2::new(-5.0, -10.0));
/// ```
#[derive(Debug, Clone)]
pub struct BoundarySmc<T: Real, M, const N: usize> {
    params: BoundarySmcParams<T>,
    model: M,
    _joints: core::marker::PhantomData<[T; N]>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> BoundarySmc<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller.
    pub fn new(params: BoundarySmcParams<T>, model: M) -> Result<Self, ParamError> {
        params.validate()?;
        model.validate()?;
        Ok(Self {
            params,
            model,
            _joints: core::marker::PhantomData,
        })
    }
}

accessors!(BoundarySmc, BoundarySmcParams; set_params);

impl<T: Real, M: Manipulator<T, N>, const N: usize> BoundarySmc<T, M, N> {
    /// After `set_params`: nothing to carry over (no state).
    fn carry_over(&mut self) {}
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Controller<T, N> for BoundarySmc<T, M, N> {
    fn step(&mut self, inp: &StepInput<T, N>) -> StepOutput<T, N> {
        if !inp.is_finite() {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        let p = &self.params;
        let e1 = inp.q - inp.qd;
        let e2 = inp.dq - inp.dqd;
        let s = e2 + e1 * p.lambda;
        let d = self.model.dynamics(&inp.q, &inp.dq);
        let terms = Terms {
            equivalent: d.bias(&inp.dq) + d.h * (inp.ddqd - e2 * p.lambda),
            linear: SVector::zeros(),
            switching: -(d.h * s.map(|x| sat(x / p.phi) * p.k)),
            observer: SVector::zeros(),
        };
        let (torque, _, status) = match commanded_torque(&terms, p.torque_limit) {
            Ok(t) => t,
            Err(safe) => return safe,
        };
        StepOutput {
            torque,
            terms,
            e1,
            e2,
            s,
            status,
            ..StepOutput::safe(Status::OK)
        }
    }

    fn reset(&mut self) {}

    fn sample_time(&self) -> T {
        self.params.ts
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            surface: true,
            ..Telemetry::BASIC
        }
    }
}
