//! Criterion benchmarks of the serial-chain model on the host: one model
//! evaluation as the controllers make it (`terms`: `H`, `C q'`, `C^T q'`,
//! `G`; then `bias`, i.e. `C q' + G + Fv q'`) of the PUMA 560
//! (`SerialChain<_, 6>`) in `f64` and `f32`, and for comparison in the same
//! run the same through the full matrix (`dynamics`, `H` and `C`, then `C q'`
//! and `C^T q'` as products: `model-full-c`), of the paper's arm as a chain
//! (`SerialChain<f64, 2>`) and in closed form (`Planar2Dof`), the PUMA's
//! recursive Newton-Euler inverse dynamics,
//! and one `ofastsmc-digital` step (digital law, extended state observer,
//! default parameters) with the PUMA 560 and, for comparison in the same
//! run, the paper's arm as the nominal model.
//!
//! The states are a fixed stream of 1 024 quasi-random joint states (a Weyl
//! sequence: `q` over [-pi, pi], `q'` over [-3, 3] rad/s); the controller
//! sees a smooth reference (`qd_i = 0.5 sin(0.5 t + i)`) with tracking errors
//! of up to 0.05 rad and 0.5 rad/s from the same sequence, and is `reset()`
//! once per pass over the stream.
//!
//! Run with (results in `docs/performance.md`):
//!
//! ```text
//! cargo bench -p controller-core --bench chain
//! ```

mod common;

use std::hint::black_box;

use controller_core::{
    puma560, ControlLaw, Manipulator, ObserverKind, Ofastsmc, OfastsmcParams, Planar2Dof, Real,
    SerialChain, StepInput,
};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::SVector;

/// Length of the stream (a power of two).
const SAMPLES: usize = 1024;

/// Coordinate `dim` of sample `k` in `[-1, 1)`: `2 frac(k sqrt(p)) - 1` for
/// the `dim`-th prime `p`.
fn weyl(k: usize, dim: usize) -> f64 {
    const PRIMES: [f64; 12] = [2., 3., 5., 7., 11., 13., 17., 19., 23., 29., 31., 37.];
    2.0 * (0.5 + k as f64 * PRIMES[dim % 12].sqrt()).fract() - 1.0
}

/// The joint states `(q, q')` of the stream, in `T`.
fn states<T: Real, const N: usize>() -> Vec<(SVector<T, N>, SVector<T, N>)> {
    let pi = std::f64::consts::PI;
    (0..SAMPLES)
        .map(|k| {
            (
                SVector::from_fn(|i, _| T::c(pi * weyl(k, i))),
                SVector::from_fn(|i, _| T::c(3.0 * weyl(k, N + i))),
            )
        })
        .collect()
}

/// The controller's input stream for `N` joints over 10 s.
fn inputs<T: Real, const N: usize>() -> Vec<StepInput<T, N>> {
    (0..SAMPLES)
        .map(|k| {
            let t = k as f64 * 10.0 / SAMPLES as f64;
            let v = |f: &dyn Fn(usize) -> f64| SVector::<T, N>::from_fn(|i, _| T::c(f(i)));
            let phase = |i: usize| 0.5 * t + i as f64;
            StepInput {
                t: T::c(t),
                q: v(&|i| 0.5 * phase(i).sin() + 0.05 * weyl(k, i)),
                dq: v(&|i| 0.25 * phase(i).cos() + 0.5 * weyl(k, N + i)),
                qd: v(&|i| 0.5 * phase(i).sin()),
                dqd: v(&|i| 0.25 * phase(i).cos()),
                ddqd: v(&|i| -0.125 * phase(i).sin()),
                tau_applied: None,
            }
        })
        .collect()
}

/// Benchmarks `terms` + `bias` of `model` over the state stream, or with
/// `full_c` `dynamics` with `bias` and `C^T q'`.
fn bench_model<T: Real, M: Manipulator<T, N>, const N: usize>(
    c: &mut Criterion,
    id: &str,
    model: M,
    full_c: bool,
) {
    let states = states::<T, N>();
    let mut k = 0;
    c.bench_function(id, |b| {
        b.iter(|| {
            let (q, dq) = black_box(&states[k]);
            k = (k + 1) % SAMPLES;
            if full_c {
                let d = model.dynamics(q, dq);
                (d.h, d.bias(dq), d.c.tr_mul(dq))
            } else {
                let d = model.terms(q, dq);
                (d.h, d.bias(dq), d.ct_dq)
            }
        })
    });
}

/// Benchmarks one `ofastsmc-digital` step with the nominal model `model`.
fn bench_digital_step<T: Real, M: Manipulator<T, N>, const N: usize>(
    c: &mut Criterion,
    id: &str,
    model: M,
) {
    let params = OfastsmcParams::<T> {
        law: ControlLaw::Digital,
        observer: ObserverKind::Eso,
        ..Default::default()
    };
    let controller = Ofastsmc::new(params, model).expect("default parameters are valid");
    c.bench_function(id, common::step_routine(controller, inputs::<T, N>()));
}

fn chain(c: &mut Criterion) {
    bench_model::<f64, _, 2>(c, "model/planar2dof/f64", Planar2Dof::default(), false);
    let chain = SerialChain::from_planar(&Planar2Dof::default()).expect("valid arm");
    bench_model::<f64, _, 2>(c, "model/planar-chain/f64", chain, false);
    bench_model::<f64, _, 6>(c, "model/puma560/f64", puma560::<f64>(), false);
    bench_model::<f64, _, 6>(c, "model-full-c/puma560/f64", puma560::<f64>(), true);
    bench_model::<f32, _, 6>(c, "model/puma560/f32", puma560::<f32>(), false);
    bench_model::<f32, _, 6>(c, "model-full-c/puma560/f32", puma560::<f32>(), true);
    let arm = puma560::<f64>();
    let states = states::<f64, 6>();
    let mut k = 0;
    c.bench_function("rnea/puma560/f64", |b| {
        b.iter(|| {
            let (q, dq) = black_box(&states[k]);
            k = (k + 1) % SAMPLES;
            arm.inverse_dynamics(q, dq, dq)
        })
    });
    let planar = Planar2Dof::<f64>::default();
    bench_digital_step(c, "step/ofastsmc-digital-planar2dof/f64", planar);
    bench_digital_step(c, "step/ofastsmc-digital-puma560/f64", puma560::<f64>());
    bench_digital_step(c, "step/ofastsmc-digital-puma560/f32", puma560::<f32>());
}

criterion_group!(benches, chain);
criterion_main!(benches);
