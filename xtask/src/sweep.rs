//! `cargo xtask sweep`: Monte-Carlo over randomised plants, disturbances and
//! faults (ranges in `scenarios/sweep/sweep.toml`), every requested
//! controller on every draw, in parallel.
//!
//! Draw `i` comes from its own generator, ChaCha8 seeded with `seed` on the
//! stream `i`, and depends on nothing else (not the controller list, not the
//! thread count); results are collected in index order, so the same seed
//! gives byte-identical `runs.csv` and `report.md` on any number of threads.
//!
//! Per draw, with `U(a, b)` uniform: each plant mass and length
//! `x = x_0 (1 + U(-r, r))`, each viscous coefficient likewise; every
//! disturbance term's amplitude and frequency times `U(lo, hi)` (one factor
//! each per draw); one loss-of-effectiveness fault with onset `U(lo, hi)` and
//! per-joint severity `U(lo, hi)`. The controllers keep the base scenario's
//! nominal model. With a `[board]` section, also the board (after the draws
//! above, so that they do not change): encoder bits `b` from the integers
//! `{lo, ..., hi}` (resolution `2 pi / 2^b` on both joints), the measurement
//! delay from `{lo, ..., hi}` samples, and a differenced velocity with
//! probability `differenced`; the plant's `[sensor]` gets them and the
//! controllers are told them in `[board]`.
//!
//! The divergence rule, the statistics, `runs.csv`, `report.md` and the box
//! plots are the library's ([`repro::sweep`], [`repro::figures::boxes`]).

use std::fs;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use plant_sim::effects::VelocitySource;
use plant_sim::limits::{self, shown};
use plant_sim::metrics::log_metrics;
use plant_sim::scenario::{Document, Origin};
use plant_sim::{
    ActuatorFault, BoardSection, DisturbanceTerm, RunId, Scenario, ScenarioError, SensorModel,
};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Deserialize;

use repro::figures::boxes::box_plots;
use repro::output::Staging;
use repro::sweep::{report, runs_csv, windows, BoardSetup, Outcome, Setup, Statistics};

/// Options of `cargo xtask sweep`.
pub struct Options {
    /// Ranges file.
    pub ranges: PathBuf,
    /// Number of draws.
    pub runs: usize,
    /// Seed of every draw's generator.
    pub seed: u64,
    /// Run ids.
    pub controllers: Vec<RunId>,
    /// Output directory.
    pub out: PathBuf,
    /// Show a progress bar.
    pub progress: bool,
}

/// `lo..hi` of a uniform draw.
type Range2 = [f64; 2];

/// `[plant]` of the ranges file: relative half-ranges.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlantRanges {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    fv: f64,
}

/// `[disturbance]`: factors on the base terms.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct DisturbanceRanges {
    amplitude: Range2,
    omega: Range2,
}

/// `[fault]`: onset and per-joint severity.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultRanges {
    onset: Range2,
    severity: Range2,
}

/// `[board]`: the board's effects (integer ranges `{lo, ..., hi}`).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoardRanges {
    /// Encoder bits (resolution `2 pi / 2^bits`), in `[1, 52]`.
    encoder_bits: [u32; 2],
    /// Measurement delay (samples), within `controller_core::board::MAX_DELAY`.
    delay: [u32; 2],
    /// Probability of a differenced velocity, in `[0, 1]`.
    differenced: f64,
}

/// The ranges file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Ranges {
    base: PathBuf,
    duration: f64,
    divergence_bound: f64,
    plant: PlantRanges,
    disturbance: DisturbanceRanges,
    fault: FaultRanges,
    /// Absent: the base scenario's board and sensor, not drawn.
    #[serde(default)]
    board: Option<BoardRanges>,
}

impl Ranges {
    /// What the report says of this sweep.
    fn setup(&self, opts: &Options) -> Setup<'_> {
        Setup {
            runs: opts.runs,
            seed: opts.seed,
            base: &self.base,
            duration: self.duration,
            divergence_bound: self.divergence_bound,
            board: self.board.map(|b| BoardSetup {
                encoder_bits: b.encoder_bits,
                delay: b.delay,
                differenced: b.differenced,
            }),
        }
    }

    /// Reads the ranges file (a regular file within the scenario file size
    /// limit) and its base scenario; every error names the key and its line.
    fn load(path: &Path) -> Result<(Ranges, Scenario), String> {
        let file = path.display().to_string();
        let located = |e: ScenarioError| ScenarioError {
            file: Some(file.clone()),
            ..e
        };
        let text = limits::read_bounded(path, limits::MAX_SCENARIO_BYTES)
            .map_err(|m| format!("{file}: {m}"))?;
        let doc = Document::parse(&text).map_err(|e| located(e).to_string())?;
        doc.check_arrays(2, "lo and hi")
            .map_err(|e| located(e).to_string())?;
        let r: Ranges = doc.deserialize().map_err(|e| located(e).to_string())?;
        let origin = Origin {
            file: Some(file.clone()),
            lines: doc.lines(),
        };
        let bad = |key: &str, why: String| Err(origin.error(key, why).to_string());
        for (key, v) in [
            ("plant.m1", r.plant.m1),
            ("plant.m2", r.plant.m2),
            ("plant.l1", r.plant.l1),
            ("plant.l2", r.plant.l2),
            ("plant.fv", r.plant.fv),
        ] {
            if !(0.0..1.0).contains(&v) {
                return bad(
                    key,
                    format!("= {} is not allowed: must be in [0, 1)", shown(v)),
                );
            }
        }
        for (key, [lo, hi], min) in [
            ("disturbance.amplitude", r.disturbance.amplitude, 0.0),
            ("disturbance.omega", r.disturbance.omega, 0.0),
            ("fault.onset", r.fault.onset, 0.0),
            ("fault.severity", r.fault.severity, 0.0),
        ] {
            if !(lo.is_finite() && hi.is_finite() && min <= lo && lo <= hi) {
                return bad(
                    key,
                    format!(
                        "= [{}, {}] is not allowed: must be [lo, hi] with 0 <= lo <= hi, finite",
                        shown(lo),
                        shown(hi)
                    ),
                );
            }
        }
        if r.fault.severity[1] > 1.0 {
            return bad("fault.severity", "must lie in [0, 1]".into());
        }
        if let Some(b) = &r.board {
            let max_delay = controller_core::board::MAX_DELAY as u32;
            for (key, [lo, hi], min, max) in [
                ("board.encoder_bits", b.encoder_bits, 1, 52),
                ("board.delay", b.delay, 0, max_delay),
            ] {
                if !(min <= lo && lo <= hi && hi <= max) {
                    return bad(
                        key,
                        format!(
                            "= [{lo}, {hi}] is not allowed: must be [lo, hi] with {min} <= lo <= hi <= {max}"
                        ),
                    );
                }
            }
            if !(0.0..=1.0).contains(&b.differenced) {
                return bad(
                    "board.differenced",
                    format!(
                        "= {} is not allowed: must be in [0, 1]",
                        shown(b.differenced)
                    ),
                );
            }
        }
        if !(r.divergence_bound.is_finite() && r.divergence_bound > 0.0) {
            return bad(
                "divergence_bound",
                format!(
                    "= {} is not allowed: must be in (0, inf)",
                    shown(r.divergence_bound)
                ),
            );
        }
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&r.base);
        let mut base = Scenario::load(&base_path).map_err(|e| e.to_string())?;
        // The scenario files' rules and limits, at the base's sample time.
        let t = &base.timing;
        limits::check_timing(t.ts, r.duration, t.substeps).map_err(|(_, e)| {
            origin
                .error(
                    "duration",
                    format!("{} (at the base scenario's ts = {} s)", e.0, shown(t.ts)),
                )
                .to_string()
        })?;
        base.timing.duration = r.duration;
        Ok((r, base))
    }
}

/// The parameters of one draw.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Draw {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    fv: [f64; 2],
    amplitude: f64,
    omega: f64,
    onset: f64,
    severity: [f64; 2],
    /// The board drawn, if the ranges have one.
    board: Option<BoardDraw>,
}

/// The board of one draw.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BoardDraw {
    encoder_bits: u32,
    delay: u32,
    differenced: bool,
}

impl BoardDraw {
    /// `2 pi / 2^bits` (rad).
    fn resolution(&self) -> f64 {
        std::f64::consts::TAU / 2f64.powi(self.encoder_bits as i32)
    }
}

/// A uniform draw in `[0, 1)` from the top 53 bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: Range2) -> f64 {
    lo + (hi - lo) * unit(rng)
}

/// A uniform draw from the integers `{lo, ..., hi}`.
fn integer(rng: &mut ChaCha8Rng, [lo, hi]: [u32; 2]) -> u32 {
    let n = f64::from(hi - lo + 1);
    lo + ((unit(rng) * n) as u32).min(hi - lo)
}

impl Draw {
    /// Draw `index` of `seed`: its own ChaCha8 stream.
    fn new(r: &Ranges, base: &Scenario, seed: u64, index: u64) -> Draw {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index);
        let mut rel = |x: f64, h: f64| x * (1.0 + uniform(&mut rng, [-h, h]));
        let p = &base.plant;
        let (m1, m2, l1, l2) = (
            rel(p.m1, r.plant.m1),
            rel(p.m2, r.plant.m2),
            rel(p.l1, r.plant.l1),
            rel(p.l2, r.plant.l2),
        );
        let fv = [rel(p.fv[0], r.plant.fv), rel(p.fv[1], r.plant.fv)];
        let amplitude = uniform(&mut rng, r.disturbance.amplitude);
        let omega = uniform(&mut rng, r.disturbance.omega);
        let onset = uniform(&mut rng, r.fault.onset);
        let severity = [
            uniform(&mut rng, r.fault.severity),
            uniform(&mut rng, r.fault.severity),
        ];
        let board = r.board.map(|b| BoardDraw {
            encoder_bits: integer(&mut rng, b.encoder_bits),
            delay: integer(&mut rng, b.delay),
            differenced: unit(&mut rng) < b.differenced,
        });
        Draw {
            m1,
            m2,
            l1,
            l2,
            fv,
            amplitude,
            omega,
            onset,
            severity,
            board,
        }
    }

    /// The base scenario with this draw applied.
    fn scenario(&self, base: &Scenario) -> Scenario {
        let mut sc = base.clone();
        sc.controller_model = Some(base.nominal_model());
        sc.plant.m1 = self.m1;
        sc.plant.m2 = self.m2;
        sc.plant.l1 = self.l1;
        sc.plant.l2 = self.l2;
        sc.plant.fv = self.fv;
        let (a, w) = (self.amplitude, self.omega);
        for term in &mut sc.disturbance {
            match term {
                DisturbanceTerm::Sine {
                    amplitude, omega, ..
                }
                | DisturbanceTerm::Cosine {
                    amplitude, omega, ..
                } => {
                    *amplitude *= a;
                    *omega *= w;
                }
                DisturbanceTerm::Constant { value, .. } => *value *= a,
            }
        }
        sc.fault = vec![ActuatorFault::LossOfEffectiveness {
            onset: self.onset,
            end: None,
            factor: self.severity,
        }];
        if let Some(b) = &self.board {
            let r = b.resolution();
            let velocity = if b.differenced {
                VelocitySource::Differenced
            } else {
                VelocitySource::Measured
            };
            sc.sensor = Some(SensorModel {
                q_resolution: [r, r],
                delay: b.delay,
                velocity,
                ..base.sensor.unwrap_or_default()
            });
            sc.board = BoardSection {
                q_resolution: [r, r],
                delay: b.delay,
                velocity,
                ..base.board
            };
        }
        sc
    }

    const CSV_HEADER: &'static str =
        "m1,m2,l1,l2,fv_1,fv_2,dist_amplitude,dist_omega,fault_onset,fault_1,fault_2,encoder_bits,delay,differenced";

    /// The draw's columns; the board's are empty without one.
    fn csv(&self) -> String {
        let board = self.board.map_or(",,".into(), |b| {
            format!("{},{},{}", b.encoder_bits, b.delay, u8::from(b.differenced))
        });
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{board}",
            self.m1,
            self.m2,
            self.l1,
            self.l2,
            self.fv[0],
            self.fv[1],
            self.amplitude,
            self.omega,
            self.onset,
            self.severity[0],
            self.severity[1]
        )
    }
}

/// Runs `id` on `sc` (f64) and computes its metrics in memory, with the
/// windows of `cargo xtask sil`; `bound` is the divergence bound on
/// `max |e1|` over `[1 s, T]` (rad) ([`Outcome::of`]).
pub fn outcome(sc: &Scenario, id: RunId, bound: f64) -> Result<Outcome, String> {
    let (log, plant) = crate::sil::simulate(sc, id, crate::Scalar::F64)?;
    let metrics = log_metrics(&log, sc.phi(id), &windows(sc), id.has_observer());
    Ok(Outcome::of(metrics, plant, bound))
}

/// Everything `cargo xtask sweep` writes, as text, so that the determinism
/// test can compare it.
struct SweepOutput {
    csv: String,
    report: String,
    /// Per controller (in the order given), per metric: the values of the
    /// runs that did not diverge (larger joint).
    values: Vec<(RunId, Vec<Vec<f64>>)>,
}

/// Runs the sweep on the current rayon pool.
fn sweep(
    ranges: &Ranges,
    base: &Scenario,
    ids: &[RunId],
    opts: &Options,
) -> Result<SweepOutput, String> {
    let draws: Vec<Draw> = (0..opts.runs as u64)
        .map(|i| Draw::new(ranges, base, opts.seed, i))
        .collect();
    let bar = if opts.progress {
        let b = ProgressBar::new((draws.len() * ids.len()) as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
        {
            b.set_style(style);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let jobs: Vec<(usize, RunId)> = (0..draws.len())
        .flat_map(|i| ids.iter().map(move |&id| (i, id)))
        .collect();
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|&(i, id)| {
            let r = outcome(&draws[i].scenario(base), id, ranges.divergence_bound);
            bar.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();

    let csv = runs_csv(
        Draw::CSV_HEADER,
        jobs.iter()
            .zip(&outcomes)
            .map(|(&(i, id), o)| (i, id, draws[i].csv(), o)),
    );
    let runs: Vec<RunId> = jobs.iter().map(|&(_, id)| id).collect();
    let stats = Statistics::of(ids, &runs, &outcomes);
    let report = report(&ranges.setup(opts), &stats);
    Ok(SweepOutput {
        csv,
        report,
        values: stats.values,
    })
}

/// `cargo xtask sweep`: everything checked first, the outputs staged and
/// put in place of `opts.out` only when all are written.
pub fn main(opts: &Options) -> Result<(), String> {
    let ids = plant_sim::check_distinct(&opts.controllers)?;
    limits::check_sweep_runs(opts.runs).map_err(|e| e.to_string())?;
    let (ranges, base) = Ranges::load(&opts.ranges)?;
    for &id in &ids {
        base.controller::<f64>(id).map_err(|e| e.to_string())?;
    }
    let start = std::time::Instant::now();
    let out = sweep(&ranges, &base, &ids, opts)?;
    let elapsed = start.elapsed().as_secs_f64();
    let staging = Staging::new(&opts.out)?;
    let dir = staging.dir();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write("runs.csv", &out.csv)?;
    write("report.md", &out.report)?;
    let figs = box_plots(dir, &out.values)?;
    staging.commit()?;
    println!(
        "{} runs x {} controllers in {elapsed:.1} s on {} threads; wrote to {}: runs.csv, report.md, {} box plots",
        opts.runs,
        ids.len(),
        rayon::current_num_threads(),
        opts.out.display(),
        figs.len()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(runs: usize) -> Options {
        Options {
            ranges: crate::sil::workspace_root().join("scenarios/sweep/sweep.toml"),
            runs,
            seed: 7,
            controllers: vec![RunId::OFASTSMC_DIGITAL, RunId::PID],
            out: PathBuf::new(),
            progress: false,
        }
    }

    /// The same seed gives byte-identical CSV and report on 1 and 2 threads.
    /// 6 draws of 1 s (short runs: the claim is about ordering and
    /// seeding, which the duration does not affect), so that the two
    /// threads of the second pool interleave jobs.
    #[test]
    fn same_seed_same_bytes_on_one_and_two_threads() {
        let opts = options(6);
        let (mut ranges, mut base) = Ranges::load(&opts.ranges).unwrap();
        ranges.duration = 1.0;
        base.timing.duration = 1.0;
        let ids = [RunId::OFASTSMC_DIGITAL, RunId::PID];
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| sweep(&ranges, &base, &ids, &opts).unwrap())
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.csv, two.csv);
        assert_eq!(one.report, two.report);
        // A header plus one line per draw and controller.
        assert_eq!(one.csv.lines().count(), 1 + 6 * 2);
        // A different seed gives different draws.
        let other = Options {
            seed: 8,
            ..options(6)
        };
        let three = sweep(&ranges, &base, &ids, &other).unwrap();
        assert_ne!(one.csv, three.csv);
    }

    /// Draws stay in their ranges and depend only on (seed, index).
    #[test]
    fn draws_are_in_range_and_reproducible() {
        let opts = options(1);
        let (ranges, base) = Ranges::load(&opts.ranges).unwrap();
        for i in 0..200 {
            let d = Draw::new(&ranges, &base, 1, i);
            assert_eq!(d, Draw::new(&ranges, &base, 1, i));
            let within = |x: f64, x0: f64, r: f64| (x / x0 - 1.0).abs() <= r;
            assert!(within(d.m1, base.plant.m1, ranges.plant.m1), "{d:?}");
            assert!(within(d.l2, base.plant.l2, ranges.plant.l2), "{d:?}");
            let [lo, hi] = ranges.fault.onset;
            assert!((lo..hi).contains(&d.onset), "{d:?}");
            for s in d.severity {
                let [lo, hi] = ranges.fault.severity;
                assert!((lo..hi).contains(&s), "{d:?}");
            }
            let (b, rb) = (d.board.unwrap(), ranges.board.unwrap());
            assert!((rb.encoder_bits[0]..=rb.encoder_bits[1]).contains(&b.encoder_bits));
            assert!((rb.delay[0]..=rb.delay[1]).contains(&b.delay));
            let sc = d.scenario(&base);
            assert_eq!(sc.board.delay, b.delay);
            assert_eq!(sc.sensor.unwrap().q_resolution, sc.board.q_resolution);
        }
        // Every value of the integer ranges occurs in 200 draws (for 3 delay
        // values the chance that one is missing is below 3 (2/3)^200).
        let delays: std::collections::BTreeSet<u32> = (0..200)
            .map(|i| Draw::new(&ranges, &base, 1, i).board.unwrap().delay)
            .collect();
        let rb = ranges.board.unwrap();
        assert_eq!(delays, (rb.delay[0]..=rb.delay[1]).collect());
    }

    /// Without a `[board]` section the draws are those of before it existed
    /// (the board is drawn after everything else).
    #[test]
    fn board_draws_leave_the_other_draws_unchanged() {
        let opts = options(1);
        let (ranges, base) = Ranges::load(&opts.ranges).unwrap();
        let without = Ranges {
            board: None,
            ..ranges.clone()
        };
        for i in 0..20 {
            let a = Draw::new(&ranges, &base, 3, i);
            let b = Draw::new(&without, &base, 3, i);
            assert_eq!(Draw { board: None, ..a }, b);
            assert_eq!(b.scenario(&base).board, base.board);
        }
    }

    /// Issue 12's target: `ofastsmc-digital` diverges in none of the 1000
    /// draws of `cargo xtask sweep --runs 1000` (seed 1, the default), board
    /// draws included (measured: 0 of 1000, worst e_max_1s 0.025 rad against
    /// the 1 rad bound; AGITSMC diverged in 21, the STA in 92). About 20 s of
    /// CPU in release mode.
    #[test]
    fn digital_never_diverges_in_the_1000_run_board_sweep() {
        let opts = Options {
            runs: 1000,
            seed: 1,
            ..options(1000)
        };
        let (ranges, base) = Ranges::load(&opts.ranges).unwrap();
        assert!(ranges.board.is_some(), "the sweep draws the board");
        let out = sweep(&ranges, &base, &[RunId::OFASTSMC_DIGITAL], &opts).unwrap();
        let e_max_1s = &out.values[0].1[0];
        let worst = e_max_1s.iter().copied().fold(0.0, f64::max);
        assert_eq!(
            e_max_1s.len(),
            1000,
            "diverged: {} of 1000",
            1000 - e_max_1s.len()
        );
        assert!(worst <= ranges.divergence_bound, "{worst}");
    }
}
