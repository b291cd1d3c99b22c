//! Criterion benchmark of one full closed-loop run of the paper scenario
//! (`Scenario::default()`): 10 s at 1 kHz (10 001 controller steps,
//! 10 000 sample intervals), RK4 with 10 sub-steps per sample, disturbance
//! (38) and fault (39), every sample logged into memory (`plant_sim::run`),
//! for each run id of `RunId::ALL` (the OFASTSMC variants, AGITSMC and the
//! four baselines) with the controller in `f64`.
//!
//! Each iteration is one `plant_sim::run` on a fresh clone of the controller;
//! building that clone and dropping the returned log are outside the timing
//! (`iter_batched`, one run per batch). A run takes milliseconds, so the
//! group uses flat sampling, criterion's minimum sample size (10) and a 1 s
//! warm-up plus 2 s measurement per run id: the whole bench takes well under
//! a minute once built.
//!
//! Run with (results in `docs/performance.md`):
//!
//! ```text
//! cargo bench -p plant-sim --bench closed_loop
//! ```

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode};
use plant_sim::{run, RunId, Scenario};

fn closed_loop(c: &mut Criterion) {
    let sc = Scenario::default();
    let setup = sc.plant_setup();
    let mut g = c.benchmark_group("closed_loop");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2));
    for id in RunId::ALL {
        let template = sc
            .controller::<f64>(id)
            .expect("paper parameters are valid");
        // The run must complete (no divergence) and log every sample.
        let log = run(&setup, &mut template.clone(), id.as_str())
            .unwrap_or_else(|(_, e)| panic!("{id}: paper run diverged: {e:?}"));
        assert_eq!(log.rows.len() as u64, setup.timing.intervals() + 1);
        g.bench_function(id.as_str(), |b| {
            b.iter_batched(
                || template.clone(),
                |mut controller| run(&setup, &mut controller, id.as_str()),
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
