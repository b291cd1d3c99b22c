//! Criterion benchmark of one full 10 s closed-loop run of
//! `ofastsmc-digital` (controller in f64) on the 6-joint PUMA 560
//! (`scenarios/arms/puma560.toml`) and, in the same run, on the paper's
//! 2-link arm (`Scenario::default()`): 1 kHz, RK4 with 10 sub-steps per
//! sample, every sample logged (`plant_sim::run`). Issue 16's target: the
//! PUMA run at most 10 times the 2-link run.
//!
//! As in `benches/closed_loop.rs`, each iteration is one run on a fresh
//! clone of the controller (`iter_batched`, the clone and the dropped log
//! outside the timing), flat sampling with criterion's minimum of 10
//! samples.
//!
//! Run with (results in `docs/performance.md`):
//!
//! ```text
//! cargo bench -p plant-sim --bench arms
//! ```

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode};
use plant_sim::{run, ArmModel, RunId, Scenario};

/// Benchmarks `ofastsmc-digital` on `sc` as `arms/<name>`.
fn bench_arm<const N: usize, A: ArmModel<N>>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    sc: &Scenario<N, A>,
) {
    let id = RunId::OFASTSMC_DIGITAL;
    let setup = sc.plant_setup();
    let template = sc
        .controller::<f64>(id)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    // The run must complete (no divergence) and log every sample.
    let log = run(&setup, &mut template.clone(), id.as_str())
        .unwrap_or_else(|(_, e)| panic!("{name}: diverged: {e}"));
    assert_eq!(log.rows.len() as u64, setup.timing.intervals() + 1);
    g.bench_function(name, |b| {
        b.iter_batched(
            || template.clone(),
            |mut controller| run(&setup, &mut controller, id.as_str()),
            BatchSize::PerIteration,
        )
    });
}

fn arms(c: &mut Criterion) {
    let puma_file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/arms/puma560.toml");
    let puma = plant_sim::scenario::Scenario::<6, plant_sim::Puma560>::load_arm(&puma_file)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("arms");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2));
    bench_arm(&mut g, "planar2", &Scenario::default());
    bench_arm(&mut g, "puma560", &puma);
    g.finish();
}

criterion_group!(benches, arms);
criterion_main!(benches);
