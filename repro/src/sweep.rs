//! Monte-Carlo statistics of `cargo xtask sweep`: the metrics it reports,
//! the divergence rule, `runs.csv`, and the report's statistics.
//!
//! A run counts as diverged when the plant diverged (non-finite state), any
//! metric is not finite, or `max |e1|` over `[1 s, T]` exceeds the
//! divergence bound. Statistics (median, 95th percentile, worst) are over
//! the runs that did not diverge, per controller, of the larger of the two
//! joints' values; percentiles by the nearest-rank rule (the value of rank
//! `ceil(p n)` in ascending order). The draws themselves (the ranges file,
//! the generators) are `cargo xtask sweep`'s.

use std::fmt::Write as _;
use std::path::Path;

use plant_sim::metrics::{JointMetrics, Windows};
use plant_sim::{RunId, Scenario};

use crate::report::num;

/// Reads one metric of a joint.
pub type Getter = fn(&JointMetrics) -> f64;

/// The metrics of the sweep, in CSV and report order: name, unit, accessor.
pub const METRICS: [(&str, &str, Getter); 8] = [
    ("e_max_1s", "rad", |m| m.e_max_1s),
    ("e_max_fault", "rad", |m| m.e_max_fault),
    ("e_rms", "rad", |m| m.e_rms),
    ("t_settle", "s", |m| m.t_settle),
    ("u_max", "N m", |m| m.u_max),
    ("u_rms", "N m", |m| m.u_rms),
    ("tv", "N m/s", |m| m.tv),
    ("tv_1s", "N m/s", |m| m.tv_1s),
];

/// One controller on one scenario: the metrics of both joints, and why the
/// run counts as diverged, if it does.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Per-joint metrics (SPEC section 6).
    pub metrics: [JointMetrics; 2],
    /// `Some(reason)` when the run diverged (see the module docs).
    pub diverged: Option<String>,
}

impl Outcome {
    /// The outcome of a run with `metrics` whose plant diverged for the
    /// reason `plant` (if it did); `bound` is the divergence bound on
    /// `max |e1|` over `[1 s, T]` (rad). The plant's reason comes first,
    /// then a non-finite metric, then the bound.
    pub fn of(metrics: [JointMetrics; 2], plant: Option<String>, bound: f64) -> Outcome {
        let diverged = plant.or_else(|| {
            let finite = metrics
                .iter()
                .all(|m| METRICS.iter().all(|(_, _, get)| get(m).is_finite()));
            let e = metrics[0].e_max_1s.max(metrics[1].e_max_1s);
            if !finite {
                Some("a metric is not finite".into())
            } else if e > bound {
                Some(format!(
                    "max |e1| over [1 s, T] = {} rad > {bound} rad",
                    num(e)
                ))
            } else {
                None
            }
        });
        Outcome { metrics, diverged }
    }
}

/// The metric windows of a scenario, as `cargo xtask sil` uses them.
pub fn windows(sc: &Scenario) -> Windows {
    Windows {
        fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
        ..Windows::paper(sc.timing.duration)
    }
}

/// `runs.csv`: a header (`run,controller,<draw_header>,diverged`, then
/// `<metric>_1,<metric>_2` for each of [`METRICS`]) and one line per row
/// `(draw index, run id, the draw's CSV fields, outcome)`.
pub fn runs_csv<'a>(
    draw_header: &str,
    rows: impl IntoIterator<Item = (usize, RunId, String, &'a Outcome)>,
) -> String {
    let mut csv = format!("run,controller,{draw_header},diverged");
    for (name, _, _) in METRICS {
        let _ = write!(csv, ",{name}_1,{name}_2");
    }
    csv.push('\n');
    for (i, id, draw, o) in rows {
        let _ = write!(csv, "{i},{id},{draw},{}", u8::from(o.diverged.is_some()));
        for (_, _, get) in METRICS {
            let _ = write!(csv, ",{},{}", get(&o.metrics[0]), get(&o.metrics[1]));
        }
        csv.push('\n');
    }
    csv
}

/// The statistics' input, per controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Statistics {
    /// Per controller (in the order given), per metric of [`METRICS`]: the
    /// values of the runs that did not diverge (larger joint), in run order.
    pub values: Vec<(RunId, Vec<Vec<f64>>)>,
    /// Per controller (same order): how many runs diverged.
    pub diverged: Vec<usize>,
}

impl Statistics {
    /// Groups `outcomes` by controller: `runs[k]` is the run id of
    /// `outcomes[k]`, `ids` the controllers in report order.
    pub fn of(ids: &[RunId], runs: &[RunId], outcomes: &[Outcome]) -> Statistics {
        let of = |id: RunId| runs.iter().zip(outcomes).filter(move |(j, _)| **j == id);
        let values = ids
            .iter()
            .map(|&id| {
                let ok: Vec<&Outcome> = of(id)
                    .filter(|(_, o)| o.diverged.is_none())
                    .map(|(_, o)| o)
                    .collect();
                let per_metric = METRICS
                    .iter()
                    .map(|(_, _, get)| {
                        ok.iter()
                            .map(|o| get(&o.metrics[0]).max(get(&o.metrics[1])))
                            .collect()
                    })
                    .collect();
                (id, per_metric)
            })
            .collect();
        let diverged = ids
            .iter()
            .map(|&id| of(id).filter(|(_, o)| o.diverged.is_some()).count())
            .collect();
        Statistics { values, diverged }
    }
}

/// What the sweep's report says of its setup.
pub struct Setup<'a> {
    /// Number of draws.
    pub runs: usize,
    /// Seed of every draw's generator.
    pub seed: u64,
    /// The base scenario, as the ranges file names it.
    pub base: &'a Path,
    /// Duration of every run (s).
    pub duration: f64,
    /// The divergence bound on `max |e1|` over `[1 s, T]` (rad).
    pub divergence_bound: f64,
    /// The board's ranges, when the sweep draws the board.
    pub board: Option<BoardSetup>,
}

/// The board's ranges of a sweep (integer ranges `{lo, ..., hi}`).
#[derive(Debug, Clone, Copy)]
pub struct BoardSetup {
    /// Encoder bits.
    pub encoder_bits: [u32; 2],
    /// Measurement delay (samples).
    pub delay: [u32; 2],
    /// Probability of a differenced velocity.
    pub differenced: f64,
}

/// The value of nearest rank `ceil(p n)` of `sorted` (ascending), `NaN` if empty.
pub fn rank(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let k = ((p * n as f64).ceil() as usize).clamp(1, n);
    sorted[k - 1]
}

/// `v` in ascending order (`f64::total_cmp`: NaN last).
pub fn sorted(v: &[f64]) -> Vec<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s
}

/// The sweep's `report.md`: the setup, the divergence share of every
/// controller, and per metric the median, 95th percentile and worst value
/// of the runs that did not diverge, with the box plot's link.
pub fn report(setup: &Setup<'_>, stats: &Statistics) -> String {
    let (values, diverged) = (&stats.values, &stats.diverged);
    let mut md = String::new();
    let ids: Vec<&str> = values.iter().map(|(id, _)| id.as_str()).collect();
    let _ = writeln!(md, "# Monte-Carlo sweep\n");
    let _ = writeln!(
        md,
        "Reproduce with `cargo xtask sweep --runs {} --seed {} --controllers {}` \
         (ranges: `scenarios/sweep/sweep.toml`, base `{}`, {} s per run). \
         Per-run metrics of both joints in `runs.csv`.\n",
        setup.runs,
        setup.seed,
        ids.join(","),
        setup.base.display(),
        setup.duration
    );
    let _ = writeln!(
        md,
        "A run diverged when the plant state became non-finite, a metric is not finite, \
         or max |e1| over [1 s, T] > {} rad. Statistics are over the runs that did not \
         diverge, of the larger of the two joints' values; percentiles by nearest rank.\n",
        setup.divergence_bound
    );
    if let Some(b) = &setup.board {
        let _ = writeln!(
            md,
            "Each run's board, in the plant's sensor and told to the controllers: encoders of \
             {}-{} bits, a delay of {}-{} samples, a differenced velocity with probability {}.\n",
            b.encoder_bits[0], b.encoder_bits[1], b.delay[0], b.delay[1], b.differenced
        );
    }
    md.push_str("| controller | diverged |\n|---|---:|\n");
    for ((id, _), d) in values.iter().zip(diverged) {
        let _ = writeln!(
            md,
            "| {id} | {d} of {} ({:.1} %) |",
            setup.runs,
            100.0 * *d as f64 / setup.runs.max(1) as f64
        );
    }
    for (m, (name, unit, _)) in METRICS.iter().enumerate() {
        let _ = writeln!(
            md,
            "\n## {name} ({unit})\n\n| controller | median | 95th percentile | worst |\n|---|---:|---:|---:|"
        );
        for (id, per_metric) in values.iter() {
            let s = sorted(&per_metric[m]);
            let _ = writeln!(
                md,
                "| {id} | {} | {} | {} |",
                num(rank(&s, 0.5)),
                num(rank(&s, 0.95)),
                num(s.last().copied().unwrap_or(f64::NAN))
            );
        }
        let _ = writeln!(md, "\n![{name}](box_{name}.png)");
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Metrics of one joint with every sweep metric equal to `x`.
    fn joint(x: f64) -> JointMetrics {
        JointMetrics {
            e_max: x,
            e_max_1s: x,
            e_max_fault: x,
            e_rms: x,
            t_settle: x,
            t_reach: x,
            u_max: x,
            u_rms: x,
            tv: x,
            tv_1s: x,
            obs_nrmse_total: None,
            obs_nrmse: None,
        }
    }

    fn ok(j1: f64, j2: f64) -> Outcome {
        Outcome::of([joint(j1), joint(j2)], None, 1.0)
    }

    #[test]
    fn nearest_rank_percentiles() {
        let s = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        // ceil(0.5 * 10) = 5th, ceil(0.95 * 10) = 10th.
        assert_eq!(rank(&s, 0.5), 5.0);
        assert_eq!(rank(&s, 0.95), 10.0);
        assert_eq!(rank(&s[..3], 0.5), 2.0);
        assert!(rank(&[], 0.5).is_nan());
        assert_eq!(sorted(&[3.0, f64::NAN, -1.0])[..2], [-1.0, 3.0]);
    }

    #[test]
    fn divergence_rule_plant_first_then_non_finite_then_the_bound() {
        // The plant's reason wins over everything else.
        let o = Outcome::of([joint(f64::NAN), joint(5.0)], Some("plant".into()), 1.0);
        assert_eq!(o.diverged.as_deref(), Some("plant"));
        // One non-finite metric on one joint.
        let mut m = [joint(0.1), joint(0.1)];
        m[1].tv_1s = f64::INFINITY;
        let o = Outcome::of(m, None, 1.0);
        assert_eq!(o.diverged.as_deref(), Some("a metric is not finite"));
        // The bound is on e_max_1s of the larger joint, strictly above.
        assert_eq!(ok(0.1, 1.0).diverged, None);
        assert_eq!(
            ok(0.1, 1.5).diverged.as_deref(),
            Some("max |e1| over [1 s, T] = 1.500 rad > 1 rad")
        );
    }

    #[test]
    fn statistics_group_by_controller_and_keep_the_larger_joint() {
        let (a, b) = (RunId::OFASTSMC_DIGITAL, RunId::AGITSMC);
        let runs = [a, b, a, b, a];
        let outcomes = [
            ok(0.1, 0.3),
            ok(0.2, 0.1),
            ok(0.5, 0.4),
            ok(0.1, 2.0), // diverged: above the bound
            ok(0.25, 0.05),
        ];
        let stats = Statistics::of(&[b, a], &runs, &outcomes);
        assert_eq!(stats.diverged, [1, 0]);
        assert_eq!(stats.values[0].0, b);
        assert_eq!(stats.values[1].0, a);
        // Every metric of the sweep, in run order, larger joint.
        assert_eq!(stats.values[0].1.len(), METRICS.len());
        assert!(stats.values[0].1.iter().all(|v| v == &[0.2]));
        assert!(stats.values[1].1.iter().all(|v| v == &[0.3, 0.5, 0.25]));
    }

    #[test]
    fn report_states_median_95th_percentile_worst_and_divergence_share() {
        let id = RunId::OFASTSMC_DIGITAL;
        let mut outcomes: Vec<Outcome> = (1..=10).map(|k| ok(f64::from(k) * 0.05, 0.0)).collect();
        outcomes.push(Outcome::of(
            [joint(0.1), joint(0.1)],
            Some("plant".into()),
            1.0,
        ));
        let runs = vec![id; outcomes.len()];
        let stats = Statistics::of(&[id], &runs, &outcomes);
        let md = report(
            &Setup {
                runs: 11,
                seed: 3,
                base: Path::new("scenarios/paper.toml"),
                duration: 10.0,
                divergence_bound: 1.0,
                board: None,
            },
            &stats,
        );
        assert!(
            md.contains("`cargo xtask sweep --runs 11 --seed 3 --controllers ofastsmc-digital`")
        );
        assert!(
            md.contains("| ofastsmc-digital | 1 of 11 (9.1 %) |"),
            "{md}"
        );
        // Values 0.05 ... 0.50: median the 5th (0.25), 95th percentile and
        // worst the 10th; the diverged run is left out.
        assert!(md.contains("## e_max_1s (rad)"));
        assert!(
            md.contains("| ofastsmc-digital | 0.2500 | 0.5000 | 0.5000 |"),
            "{md}"
        );
        assert!(md.contains("![tv_1s](box_tv_1s.png)"));
        assert!(!md.contains("board"));
    }

    #[test]
    fn runs_csv_has_one_header_and_one_line_per_run() {
        let o = [ok(0.1, 0.2), ok(0.3, 2.0)];
        let csv = runs_csv(
            "m1,m2",
            [
                (0, RunId::PID, "1,2".to_string(), &o[0]),
                (1, RunId::PID, "3,4".to_string(), &o[1]),
            ],
        );
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("run,controller,m1,m2,diverged,e_max_1s_1,e_max_1s_2,"));
        let columns = 5 + 2 * METRICS.len();
        assert!(
            lines.iter().all(|l| l.split(',').count() == columns),
            "{csv}"
        );
        assert!(lines[1].starts_with("0,pid,1,2,0,0.1,0.2,"));
        assert!(lines[2].starts_with("1,pid,3,4,1,0.3,2,"));
    }
}
