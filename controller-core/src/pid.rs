//! PID with gravity compensation, a baseline: independent-joint PID feedback
//! plus the nominal gravity torque, no model-based feedforward of the
//! reference.
//!
//! Per joint, at the sample `t_k`, with the diagonal `m_i = H_ii(q)` of the
//! nominal inertia (so that one set of gains in acceleration units fits
//! joints of very different inertia) and the nominal gravity `G(q)`:
//!
//! ```text
//! e1 = q - qd,  e2 = q' - qd'
//! I_k = clamp(I_{k-1} + Ts e1_{k-1}, -integral_limit, integral_limit),  I_0 = 0
//! u   = G(q) - m (kp e1 + ki I_k + kd e2)
//! ```
//!
//! (explicit Euler: the integral used at step k holds the errors of the steps
//! before it). The default gains place a triple pole at `-omega`,
//! `omega = 10 rad/s`, on the decoupled joint model `m e1'' = u - G`:
//! `(s + omega)^3 = s^3 + kd s^2 + kp s + ki`, so `kd = 3 omega`,
//! `kp = 3 omega^2`, `ki = omega^3` (the bandwidth rule of every baseline,
//! `docs/baselines.md`).
//!
//! Anti-windup: the integral is clamped to `integral_limit`, and a joint
//! whose torque was clipped by the optional torque limit does not integrate
//! at that step.
//!
//! Telemetry ([`StepOutput`]): `terms.equivalent = G`,
//! `terms.linear = -m (kp e1 + kd e2)`, `terms.observer = -m ki I` (the
//! integral action); `s` is the filtered error `e2 + (kp / kd) e1`.

use nalgebra::SVector;

use crate::controller::{
    commanded_torque, Controller, Status, StepInput, StepOutput, Telemetry, Terms,
};
use crate::error::ParamError;
use crate::model::Manipulator;
use crate::params::{accessors, params};
use crate::Real;

params! {
    /// PID parameters. [`Default`]: a triple closed-loop pole at `-10 rad/s`
    /// (`kp = 300`, `ki = 1000`, `kd = 30`), `integral_limit = 0.1 rad s`,
    /// `Ts = 1 ms`, no torque limit.
    ///
    /// `integral_limit` is 30 times the integral the paper scenario's largest
    /// steady torque needs (about 12 N m on joint 1 after the fault, over
    /// `m_1 ki` of about 4500 N m/(rad s)): it bounds wind-up without limiting
    /// the integral action.
    ///
    /// ```
    /// use controller_core::PidParams;
    /// let p = PidParams::<f32> { ki: -1.0, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "ki");
    /// ```
    pub struct PidParams<T> {
        /// Sample time `Ts` (s), > 0.
        ts: T = T::c(1e-3); positive,
        /// Proportional gain `kp` (1/s^2), > 0.
        kp: T = T::c(300.0); positive,
        /// Integral gain `ki` (1/s^3), >= 0.
        ki: T = T::c(1000.0); non_negative,
        /// Derivative gain `kd` (1/s), > 0.
        kd: T = T::c(30.0); positive,
        /// Bound on `|I|` per joint (rad s), > 0.
        integral_limit: T = T::c(0.1); positive,
        /// Optional symmetric torque limit per joint (N m), > 0 when set.
        torque_limit: Option<T> = None; positive_if_set,
    }
}

/// The mutable state of [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PidState<T: Real, const N: usize> {
    /// Integral `I` of `e1` to be used at the next step (rad s).
    pub integral: SVector<T, N>,
}

/// PID with gravity compensation for an `N`-joint model `M`.
///
/// ```
/// use controller_core::{Controller, Pid, PidParams, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let mut c = Pid::new(PidParams::<f32>::default(), Planar2Dof::default()).unwrap();
/// let z = Vector2::zeros();
/// // At rest on the reference, hanging down: no torque.
/// let out = c.step(&StepInput { t: 0.0, q: z, dq: z, qd: z, dqd: z, ddqd: z });
/// assert_eq!(out.torque, z);
/// ```
#[derive(Debug, Clone)]
pub struct Pid<T: Real, M, const N: usize> {
    params: PidParams<T>,
    model: M,
    state: PidState<T, N>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Pid<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller in its initial state.
    pub fn new(params: PidParams<T>, model: M) -> Result<Self, ParamError> {
        params.validate()?;
        model.validate()?;
        Ok(Self {
            params,
            model,
            state: PidState {
                integral: SVector::zeros(),
            },
        })
    }
}

accessors!(Pid, PidParams, PidState; set_params);

impl<T: Real, M: Manipulator<T, N>, const N: usize> Pid<T, M, N> {
    /// After `set_params`: the integral is kept, clamped to the new
    /// `integral_limit`.
    fn carry_over(&mut self) {
        let l = self.params.integral_limit;
        self.state.integral = self.state.integral.map(|i| i.clamp(-l, l));
    }
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Controller<T, N> for Pid<T, M, N> {
    fn step(&mut self, inp: &StepInput<T, N>) -> StepOutput<T, N> {
        if !inp.is_finite() {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        let p = &self.params;
        let e1 = inp.q - inp.qd;
        let e2 = inp.dq - inp.dqd;
        let d = self.model.dynamics(&inp.q, &inp.dq);
        let m = d.h.diagonal();
        let integral = self.state.integral;
        let terms = Terms {
            equivalent: d.g,
            linear: -m.component_mul(&(e1 * p.kp + e2 * p.kd)),
            switching: SVector::zeros(),
            observer: -m.component_mul(&integral) * p.ki,
        };
        let (torque, clipped, status) = match commanded_torque(&terms, p.torque_limit) {
            Ok(t) => t,
            Err(safe) => return safe,
        };
        let mut next = integral;
        for ((i, &e), &clip) in next.iter_mut().zip(e1.iter()).zip(clipped.iter()) {
            if !clip {
                *i = (*i + p.ts * e).clamp(-p.integral_limit, p.integral_limit);
            }
        }
        self.state.integral = next;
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

    fn reset(&mut self) {
        self.state.integral = SVector::zeros();
    }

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
