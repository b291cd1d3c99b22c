//! `report.md` and the terminal summary of a run set on an arm other than
//! the paper's 2-link one (the 6-joint PUMA 560): the shared header, the
//! per-joint metrics table and the figures ([`crate::report`]), and, in
//! place of the paper's claims (which SPEC section 6 states for the
//! paper's scenario only), the promises of issue 16 for
//! `ofastsmc-digital`: `t_reach < 2 s` on every joint, and `e_max_1s` and
//! `e_max_fault` at least 40 % below AGITSMC's on every joint.

use std::fmt::Write as _;
use std::path::PathBuf;

use plant_sim::metrics::JointMetrics;
use plant_sim::{RunId, Scenario};

use crate::report::{figures_section, header, label, metrics_table, num, opt};
use crate::runs::{Options, RunResult, Runner, SampleTimeRuns};

/// The `t_reach` bound of the promise (s).
const T_REACH_MAX: f64 = 2.0;

/// The reduction of `e_max_1s` and `e_max_fault` against AGITSMC the
/// promise asks for (a fraction).
const ERROR_REDUCTION: f64 = 0.40;

/// One promise: its text and, for a run against AGITSMC, whether it holds
/// (`None`: AGITSMC was not run) and the numbers per joint.
pub struct Promise {
    /// What is promised.
    pub text: &'static str,
    /// Holds on every joint; `None` when it cannot be checked.
    pub holds: Option<bool>,
    /// The numbers, per joint.
    pub evidence: String,
}

/// Reads one metric of a joint.
type Metric = fn(&JointMetrics) -> f64;

/// The joints' values of `get` as `a / b / ...`.
fn joints<const N: usize>(r: &RunResult<N>, get: Metric) -> String {
    r.metrics
        .iter()
        .map(|m| num(get(m)))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The promises of issue 16 for `run` against `base` (AGITSMC).
pub fn promises<const N: usize>(run: &RunResult<N>, base: Option<&RunResult<N>>) -> Vec<Promise> {
    let reach = run.metrics.iter().all(|m| m.t_reach < T_REACH_MAX);
    let mut out = vec![Promise {
        text: "t_reach < 2 s on every joint (|s| <= phi for good)",
        holds: Some(reach),
        evidence: format!("t_reach {} s", joints(run, |m| m.t_reach)),
    }];
    let metrics: [(&'static str, &'static str, Metric); 2] = [
        (
            "e_max_1s at least 40 % below AGITSMC's on every joint",
            "e_max_1s",
            |m| m.e_max_1s,
        ),
        (
            "e_max_fault at least 40 % below AGITSMC's on every joint",
            "e_max_fault",
            |m| m.e_max_fault,
        ),
    ];
    for (text, name, get) in metrics {
        out.push(match base {
            None => Promise {
                text,
                holds: None,
                evidence: "agitsmc was not run".into(),
            },
            Some(b) => {
                let reduction: Vec<f64> = (0..N)
                    .map(|j| 1.0 - get(&run.metrics[j]) / get(&b.metrics[j]))
                    .collect();
                Promise {
                    text,
                    holds: Some(reduction.iter().all(|&r| r >= ERROR_REDUCTION)),
                    evidence: format!(
                        "{name} {} rad vs agitsmc {} rad; reduction {}",
                        joints(run, get),
                        joints(b, get),
                        reduction
                            .iter()
                            .map(|r| format!("{:.1} %", 100.0 * r))
                            .collect::<Vec<_>>()
                            .join(" / ")
                    ),
                }
            }
        });
    }
    out
}

fn verdict_word(holds: Option<bool>) -> &'static str {
    match holds {
        Some(true) => "holds",
        Some(false) => "does not hold",
        None => "not checked",
    }
}

/// The full `report.md` on an arm of `N` joints (module docs); no
/// sample-time study runs on it (`_sample_times` is empty).
pub fn arm_markdown<const N: usize, A>(
    sc: &Scenario<N, A>,
    opts: &Options,
    runner: &dyn Runner,
    results: &[RunResult<N>],
    _sample_times: &[SampleTimeRuns<N>],
    figs: &[PathBuf],
) -> String {
    let mut md = header(sc, opts, runner, results);
    metrics_table(&mut md, results);
    let _ = writeln!(
        md,
        "\n## Promises on this {N}-joint arm (issue 16)\n\n\
         The paper's claims are checked on the paper's 2-link scenario only; on this arm, \
         ofastsmc-digital against agitsmc, joints 1 to {N}. No sample-time study runs on \
         this arm.\n"
    );
    let base = results.iter().find(|r| r.id == RunId::AGITSMC);
    match results.iter().find(|r| r.id == RunId::OFASTSMC_DIGITAL) {
        None => {
            let _ = writeln!(md, "ofastsmc-digital was not run: no promise to check.\n");
        }
        Some(d) => {
            md.push_str("| promise | verdict | numbers (j1 / ... / jN) |\n|---|---|---|\n");
            for p in promises(d, base) {
                let _ = writeln!(
                    md,
                    "| {} | **{}** | {} |",
                    p.text,
                    verdict_word(p.holds),
                    p.evidence
                );
            }
            md.push('\n');
        }
    }
    figures_section(&mut md, figs);
    md
}

/// The terminal summary on an arm of `N` joints: per controller the worst
/// joint's `e_max_1s`, `e_max_fault` and `t_reach`, then the promises.
pub fn arm_summary<const N: usize, A>(sc: &Scenario<N, A>, results: &[RunResult<N>]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario `{}` ({N} joints, {} s at Ts = {} s)",
        sc.name, sc.timing.duration, sc.timing.ts
    );
    let _ = writeln!(
        s,
        "{:<26} {:>15} {:>15} {:>15} {:>15}",
        "controller (worst joint)", "e_max_1s rad", "e_max_fault rad", "t_reach s", "obs_nrmse"
    );
    let worst =
        |r: &RunResult<N>, get: Metric| r.metrics.iter().map(get).fold(f64::NEG_INFINITY, f64::max);
    for r in results {
        let obs = r
            .metrics
            .iter()
            .map(|m| m.obs_nrmse)
            .collect::<Option<Vec<f64>>>()
            .map(|v| v.into_iter().fold(f64::NEG_INFINITY, f64::max));
        let _ = writeln!(
            s,
            "{:<26} {:>15} {:>15} {:>15} {:>15}",
            label(r.id),
            num(worst(r, |m| m.e_max_1s)),
            num(worst(r, |m| m.e_max_fault)),
            num(worst(r, |m| m.t_reach)),
            opt(obs),
        );
    }
    let base = results.iter().find(|r| r.id == RunId::AGITSMC);
    if let Some(d) = results.iter().find(|r| r.id == RunId::OFASTSMC_DIGITAL) {
        let words: Vec<String> = promises(d, base)
            .iter()
            .enumerate()
            .map(|(i, p)| format!("{}:{}", i + 1, verdict_word(p.holds)))
            .collect();
        let _ = write!(
            s,
            "promises ofastsmc-digital: {} (1 t_reach < 2 s, 2 e_max_1s -40 %, 3 e_max_fault -40 %)",
            words.join(", ")
        );
    }
    s
}
