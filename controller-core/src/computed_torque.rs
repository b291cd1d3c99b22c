//! Computed-torque control (CTC): PD on the tracking error plus the nominal
//! inverse dynamics of the [`Manipulator`] model, a baseline.
//!
//! Per sample `t_k`, with the nominal `H`, `C`, `G`, `Fv` of the controller's
//! own model:
//!
//! ```text
//! e1 = q - qd,  e2 = q' - qd'
//! u  = H(q) (qd'' - kd e2 - kp e1) + C(q, q') q' + G(q) + Fv q'
//! ```
//!
//! On an exact model without disturbance the loop is the linear
//! `e1'' + kd e1' + kp e1 = 0` per joint. The default gains place a double
//! pole at `-omega`, `omega = 10 rad/s` (`kp = omega^2`, `kd = 2 omega`), the
//! bandwidth rule shared by every baseline (`docs/baselines.md`).
//!
//! Telemetry ([`StepOutput`]): `terms.equivalent = C q' + G + Fv q' + H qd''`,
//! `terms.linear = -H (kd e2 + kp e1)`; `s` is the filtered error
//! `e2 + (kp / kd) e1`, whose zero set is the PD loop's slow mode (`t_reach`
//! is measured on it); no gains, no observer. The optional torque limit clips
//! each joint to `[-torque_limit, torque_limit]` (CTC has no state to freeze).

use nalgebra::SVector;

use crate::controller::{
    commanded_torque, Controller, Status, StepInput, StepOutput, Telemetry, Terms,
};
use crate::error::ParamError;
use crate::model::Manipulator;
use crate::params::{accessors, params};
use crate::Real;

params! {
    /// Computed-torque parameters. [`Default`]: a double closed-loop pole at
    /// `-10 rad/s` (`kp = 100`, `kd = 20`), `Ts = 1 ms`, no torque limit.
    ///
    /// ```
    /// use controller_core::ComputedTorqueParams;
    /// let p = ComputedTorqueParams::<f64> { kd: 0.0, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "kd");
    /// ```
    pub struct ComputedTorqueParams<T> {
        /// Sample time `Ts` (s), > 0.
        ts: T = T::c(1e-3); positive,
        /// Position gain `kp` (1/s^2), > 0.
        kp: T = T::c(100.0); positive,
        /// Velocity gain `kd` (1/s), > 0.
        kd: T = T::c(20.0); positive,
        /// Optional symmetric torque limit per joint (N m), > 0 when set.
        torque_limit: Option<T> = None; positive_if_set,
    }
}

/// The computed-torque controller for an `N`-joint model `M` (stateless).
///
/// ```
/// use controller_core::{ComputedTorque, ComputedTorqueParams, Controller, Manipulator, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let arm = Planar2Dof::<f64>::default();
/// let mut c = ComputedTorque::new(ComputedTorqueParams::default(), arm).unwrap();
/// let (q, dq) = (Vector2::new(0.1, 0.2), Vector2::new(0.3, -0.1));
/// let inp = StepInput { t: 0.0, q, dq, qd: Vector2::zeros(), dqd: Vector2::zeros(), ddqd: Vector2::zeros() };
/// let u = c.step(&inp).torque;
/// // On the exact model, the resulting acceleration is -kd e2 - kp e1.
/// let ddq = arm.acceleration(&q, &dq, &u).unwrap();
/// assert!((ddq - (-dq * 20.0 - q * 100.0)).norm() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct ComputedTorque<T: Real, M, const N: usize> {
    params: ComputedTorqueParams<T>,
    model: M,
    _joints: core::marker::PhantomData<[T; N]>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> ComputedTorque<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller.
    pub fn new(params: ComputedTorqueParams<T>, model: M) -> Result<Self, ParamError> {
        params.validate()?;
        model.validate()?;
        Ok(Self {
            params,
            model,
            _joints: core::marker::PhantomData,
        })
    }
}

accessors!(ComputedTorque, ComputedTorqueParams; set_params);

impl<T: Real, M: Manipulator<T, N>, const N: usize> ComputedTorque<T, M, N> {
    /// After `set_params`: nothing to carry over (no state).
    fn carry_over(&mut self) {}
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Controller<T, N> for ComputedTorque<T, M, N> {
    fn step(&mut self, inp: &StepInput<T, N>) -> StepOutput<T, N> {
        if !inp.is_finite() {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        let p = &self.params;
        let e1 = inp.q - inp.qd;
        let e2 = inp.dq - inp.dqd;
        let d = self.model.dynamics(&inp.q, &inp.dq);
        let terms = Terms {
            equivalent: d.bias(&inp.dq) + d.h * inp.ddqd,
            linear: -(d.h * (e2 * p.kd + e1 * p.kp)),
            switching: SVector::zeros(),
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
            s: e2 + e1 * (p.kp / p.kd),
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
