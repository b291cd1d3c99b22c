//! What the step benchmarks (`step.rs`, `chain.rs`) share: one controller
//! stepped over a fixed input stream.

use std::hint::black_box;

use controller_core::{Controller, Real, StepInput};
use criterion::Bencher;

/// Steps `controller` once over `inputs` and panics at the first fault
/// (naming the input), so that the stream exercises the control law, not
/// the safe path; then returns the routine that benchmarks one
/// `Controller::step` per iteration, cycling through the stream. The
/// controller is `reset()` at the start of each cycle, so that its adaptive
/// gains and integrals stay in the range of a run instead of drifting to
/// their limits (one reset per `inputs.len()` steps). The input goes
/// through `black_box` and the output is returned to criterion, which
/// black-boxes it.
pub fn step_routine<T: Real, C: Controller<T, N>, const N: usize>(
    mut controller: C,
    inputs: Vec<StepInput<T, N>>,
) -> impl FnMut(&mut Bencher<'_>) {
    for input in &inputs {
        let out = controller.step(input);
        assert!(
            !out.status.is_fault(),
            "fault {:?} on {input:?}",
            out.status
        );
    }
    let mut k = 0;
    move |b| {
        b.iter(|| {
            if k == 0 {
                controller.reset();
            }
            let out = controller.step(black_box(&inputs[k]));
            k = (k + 1) % inputs.len();
            out
        })
    }
}
