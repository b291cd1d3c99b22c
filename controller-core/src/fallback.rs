//! The torque of a fault step, chosen by the caller.
//!
//! A controller answers a step it cannot compute (a non-finite measurement
//! or reference, a non-finite torque) with zero torque and a fault flag
//! ([`StepOutput::safe`]), leaving its state untouched. Zero torque is the
//! safe state of a protocol and of an arm resting on its stops, but an arm
//! under gravity falls. [`WithFallback`] wraps any [`Controller`] and
//! replaces the torque of a fault step by the caller's [`FaultPolicy`]:
//!
//! - [`FaultPolicy::Zero`] (the default, what every controller does alone):
//!   `u = 0`;
//! - [`FaultPolicy::HoldLast`]: the last torque of a step without fault
//!   (zero before the first);
//! - [`FaultPolicy::Gravity`]: the nominal model's gravity torque `G(q)` at
//!   the measured positions when they are finite, else at the last finite
//!   ones (zero before any).
//!
//! The status keeps its fault flag, so the caller still sees the fault; a
//! fallback holds as long as the faults last: the device's watchdog bounds
//! that time. The fallback torque is not clipped: `HoldLast` repeats a torque
//! that was within the limits, `Gravity` is the model's (within any limit
//! that can hold the arm).

use nalgebra::SVector;

use crate::controller::{Controller, StepInput, StepOutput, Telemetry};
use crate::model::Manipulator;
use crate::Real;

/// What a fault step commands; see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
#[non_exhaustive]
pub enum FaultPolicy {
    /// Zero torque (the controllers' own answer).
    #[default]
    Zero,
    /// The last torque of a step without fault.
    HoldLast,
    /// The nominal gravity torque `G(q)` only.
    Gravity,
}

/// A controller `C` whose fault steps command the torque of a
/// [`FaultPolicy`]; `M` is the nominal model the `Gravity` policy uses.
///
/// ```
/// use controller_core::fallback::{FaultPolicy, WithFallback};
/// use controller_core::{Controller, Manipulator, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let arm = Planar2Dof::<f64>::default();
/// let c = Ofastsmc::new(OfastsmcParams::sampled(), arm).unwrap();
/// let mut c = WithFallback::new(c, arm, FaultPolicy::Gravity);
/// let q = Vector2::new(0.5, 0.2);
/// let z = Vector2::zeros();
/// let bad = StepInput { t: 0.0, q, dq: Vector2::new(f64::NAN, 0.0), qd: q, dqd: z, ddqd: z, tau_applied: None };
/// let out = c.step(&bad);
/// assert!(out.status.is_fault());
/// assert_eq!(out.torque, arm.dynamics(&q, &z).g); // holds the arm up
/// ```
#[derive(Debug, Clone)]
pub struct WithFallback<C, M, T: Real, const N: usize> {
    inner: C,
    model: M,
    policy: FaultPolicy,
    /// The torque of the last step without fault.
    last_torque: SVector<T, N>,
    /// The last finite measured positions.
    last_q: Option<SVector<T, N>>,
}

impl<C: Controller<T, N>, M: Manipulator<T, N>, T: Real, const N: usize> WithFallback<C, M, T, N> {
    /// Wraps `inner` with `policy`; `model` gives `G(q)` for
    /// [`FaultPolicy::Gravity`] (the controller's nominal model).
    pub fn new(inner: C, model: M, policy: FaultPolicy) -> Self {
        Self {
            inner,
            model,
            policy,
            last_torque: SVector::zeros(),
            last_q: None,
        }
    }

    /// The policy.
    pub fn policy(&self) -> FaultPolicy {
        self.policy
    }

    /// Changes the policy (from the next fault step on).
    pub fn set_policy(&mut self, policy: FaultPolicy) {
        self.policy = policy;
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// The wrapped controller, mutable (e.g. for its `set_params`).
    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }

    /// The torque of a fault step under the policy.
    #[cold]
    fn fallback(&self) -> SVector<T, N> {
        match self.policy {
            FaultPolicy::Zero => SVector::zeros(),
            FaultPolicy::HoldLast => self.last_torque,
            FaultPolicy::Gravity => self
                .last_q
                .map(|q| self.model.dynamics(&q, &SVector::zeros()).g)
                .filter(|g| g.iter().all(|x| x.is_finite()))
                .unwrap_or_else(SVector::zeros),
        }
    }
}

impl<C: Controller<T, N>, M: Manipulator<T, N>, T: Real, const N: usize> Controller<T, N>
    for WithFallback<C, M, T, N>
{
    #[inline]
    fn step(&mut self, input: &StepInput<T, N>) -> StepOutput<T, N> {
        if input.q.iter().all(|x| x.is_finite()) {
            self.last_q = Some(input.q);
        }
        let out = self.inner.step(input);
        if out.status.is_fault() {
            // A fault step's output is the safe one (zero diagnostics): a
            // new one, so that `out` is never changed and the inner step
            // can write the caller's output directly.
            return StepOutput {
                torque: self.fallback(),
                ..StepOutput::safe(out.status)
            };
        }
        self.last_torque = out.torque;
        out
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.last_torque = SVector::zeros();
        self.last_q = None;
    }

    fn sample_time(&self) -> T {
        self.inner.sample_time()
    }

    fn telemetry(&self) -> Telemetry {
        self.inner.telemetry()
    }
}
