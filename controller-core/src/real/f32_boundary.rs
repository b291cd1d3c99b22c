//! [`F32Boundary`]: a controller in [`Q32`] behind an `f32` interface, for a
//! link or a firmware whose samples and commands are `f32` (the
//! `hil-bridge` protocol) on a core without an FPU.
//!
//! The conversions are [`Q32::from_f32`] and [`Q32::to_f32`], integer
//! operations only, so the step stays free of floating-point arithmetic; the
//! host runs the same type for the SIL run a PIL run is compared with, so
//! both evaluate the same integer arithmetic on the same `f32` inputs.

use super::Q32;
use crate::controller::{Controller, StepInput, StepOutput, Telemetry};

/// `C` (a controller in [`Q32`]) stepped on `f32` samples, answering `f32`
/// outputs.
///
/// ```
/// use controller_core::real::{F32Boundary, Q32};
/// use controller_core::{Controller, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let c = Ofastsmc::new(OfastsmcParams::<Q32>::default(), Planar2Dof::default()).unwrap();
/// let mut c = F32Boundary::new(c);
/// let z = Vector2::<f32>::zeros();
/// let out = c.step(&StepInput { t: 0.0, q: z, dq: z, qd: z, dqd: z, ddqd: z, tau_applied: None });
/// assert!(!out.status.is_fault());
/// ```
#[derive(Debug, Clone)]
pub struct F32Boundary<C> {
    inner: C,
}

impl<C> F32Boundary<C> {
    /// Wraps `inner`.
    pub fn new(inner: C) -> Self {
        Self { inner }
    }

    /// The controller in [`Q32`].
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

/// The `f32` sample in [`Q32`] ([`Q32::from_f32`] per value).
pub fn input_from_f32<const N: usize>(input: &StepInput<f32, N>) -> StepInput<Q32, N> {
    input.map_scalar(Q32::from_f32)
}

/// The [`Q32`] output in `f32` ([`Q32::to_f32`] per value).
pub fn output_to_f32<const N: usize>(out: &StepOutput<Q32, N>) -> StepOutput<f32, N> {
    out.map_scalar(Q32::to_f32)
}

impl<C: Controller<Q32, N>, const N: usize> Controller<f32, N> for F32Boundary<C> {
    fn step(&mut self, input: &StepInput<f32, N>) -> StepOutput<f32, N> {
        output_to_f32(&self.inner.step(&input_from_f32(input)))
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn sample_time(&self) -> f32 {
        self.inner.sample_time().to_f32()
    }

    fn telemetry(&self) -> Telemetry {
        self.inner.telemetry()
    }
}
