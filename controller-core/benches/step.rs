//! Criterion benchmarks of one controller step (`Controller::step`) on the
//! host: OFASTSMC with the printed (`Paper`) and the `Corrected` control law,
//! and AGITSMC, each in `f64`, `f32` and the fixed-point `Q32`, with the paper's default parameters
//! and the paper's arm (`Planar2Dof::default()`) as the nominal model.
//!
//! The input is a fixed, varied stream of 1 024 `StepInput`s: the paper
//! reference (40) at 1 024 instants spread over the 10 s run, with
//! pseudo-random tracking errors of random sign and log-uniform magnitude
//! (position 1e-6..1 rad, velocity 1e-5..1 rad/s, which covers both the
//! `eps` floor of the corrected law and the start-up transient). The
//! benchmark cycles through the stream, so the branches and the `powf`/`exp`
//! code paths see data as in a run (`common::step_routine`: one reset per
//! pass over the stream).
//!
//! Run with (results in `docs/performance.md`):
//!
//! ```text
//! cargo bench -p controller-core --bench step
//! ```

mod common;

use controller_core::real::Q32;
use controller_core::{
    Agitsmc, AgitsmcParams, Board, ControlLaw, Controller, ObserverKind, Ofastsmc, OfastsmcParams,
    Planar2Dof, Real, StepInput, VelocitySource,
};
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion};
use nalgebra::Vector2;

/// Length of the input stream (a power of two).
const SAMPLES: usize = 1024;
/// Duration of the paper run the reference instants are spread over (s).
const RUN: f64 = 10.0;

/// xorshift64: a small, deterministic generator, so every run benchmarks the
/// same stream.
struct XorShift(u64);

impl XorShift {
    /// Uniform in `[0, 1)`.
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Random sign, magnitude log-uniform in `[lo, hi)`.
    fn error(&mut self, lo: f64, hi: f64) -> f64 {
        let m = lo * (hi / lo).powf(self.uniform());
        if self.uniform() < 0.5 {
            -m
        } else {
            m
        }
    }
}

/// The input stream, built in `f64` and rounded to `T` as the sampled loop
/// does.
fn inputs<T: Real>() -> Vec<StepInput<T, 2>> {
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    let to_t = |v: Vector2<f64>| v.map(T::c);
    (0..SAMPLES)
        .map(|j| {
            let t = j as f64 * RUN / SAMPLES as f64;
            // Paper (40) and its exact derivatives.
            let ex = (-t).exp();
            let (s, c) = (0.5 * t).sin_cos();
            let qd = Vector2::new(1.5 - ex, 1.0 + 0.5 * s);
            let dqd = Vector2::new(ex, 0.25 * c);
            let ddqd = Vector2::new(-ex, -0.125 * s);
            let e1 = Vector2::new(rng.error(1e-6, 1.0), rng.error(1e-6, 1.0));
            let e2 = Vector2::new(rng.error(1e-5, 1.0), rng.error(1e-5, 1.0));
            StepInput {
                t: T::c(t),
                q: to_t(qd + e1),
                dq: to_t(dqd + e2),
                qd: to_t(qd),
                dqd: to_t(dqd),
                ddqd: to_t(ddqd),
                tau_applied: None,
            }
        })
        .collect()
}

/// Benchmarks `controller.step` over the input stream.
fn bench_step<T: Real, C: Controller<T, 2>>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    id: BenchmarkId,
    controller: C,
) {
    group.bench_function(id, common::step_routine(controller, inputs::<T>()));
}

fn ofastsmc<T: Real>(law: ControlLaw, observer: ObserverKind) -> Ofastsmc<T, Planar2Dof<T>, 2> {
    let params = OfastsmcParams::<T> {
        law,
        observer,
        ..Default::default()
    };
    Ofastsmc::new(params, Planar2Dof::default()).expect("paper parameters are valid")
}

fn agitsmc<T: Real>() -> Agitsmc<T, Planar2Dof<T>, 2> {
    Agitsmc::new(AgitsmcParams::default(), Planar2Dof::default())
        .expect("paper parameters are valid")
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    for (name, law, observer) in [
        ("ofastsmc-paper", ControlLaw::Paper, ObserverKind::Paper),
        (
            "ofastsmc-corrected",
            ControlLaw::Corrected,
            ObserverKind::Paper,
        ),
        ("ofastsmc-eso", ControlLaw::Paper, ObserverKind::Eso),
        ("ofastsmc-digital", ControlLaw::Digital, ObserverKind::Eso),
    ] {
        bench_step(
            &mut g,
            BenchmarkId::new(name, "f64"),
            ofastsmc::<f64>(law, observer),
        );
        bench_step(
            &mut g,
            BenchmarkId::new(name, "f32"),
            ofastsmc::<f32>(law, observer),
        );
        bench_step(
            &mut g,
            BenchmarkId::new(name, "fixed"),
            ofastsmc::<Q32>(law, observer),
        );
    }
    // The digital law on board.toml's board: the state estimator and the
    // one-sample delay predictor (the most work a step does).
    let board = |c: Ofastsmc<f64, Planar2Dof<f64>, 2>| {
        c.with_board(Board {
            torque_limit: Some(Vector2::repeat(80.0)),
            q_resolution: Vector2::repeat(9.587379924285257e-5),
            delay: 1,
            velocity: VelocitySource::Differenced,
            ..Board::ideal()
        })
        .expect("board.toml's board is valid")
    };
    bench_step(
        &mut g,
        BenchmarkId::new("ofastsmc-digital-board", "f64"),
        board(ofastsmc::<f64>(ControlLaw::Digital, ObserverKind::Eso)),
    );
    bench_step(&mut g, BenchmarkId::new("agitsmc", "f64"), agitsmc::<f64>());
    bench_step(&mut g, BenchmarkId::new("agitsmc", "f32"), agitsmc::<f32>());
    bench_step(
        &mut g,
        BenchmarkId::new("agitsmc", "fixed"),
        agitsmc::<Q32>(),
    );
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
