//! `report.md` and the terminal summary, computed from the runs' metrics
//! (which are computed from the CSV files as written).

use std::fmt::Write as _;
use std::path::PathBuf;

use plant_sim::metrics::JointMetrics;
use plant_sim::{RunId, Scenario};

use crate::runs::{Options, RunResult, Runner, SampleTimeRuns};

/// A number in 4 significant digits, fixed or scientific by magnitude.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

pub(crate) fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), num)
}

/// The metrics in report order: name, unit, accessor.
type Getter = fn(&JointMetrics) -> Option<f64>;
const METRICS: [(&str, &str, Getter); 12] = [
    ("e_max", "rad", |m| Some(m.e_max)),
    ("e_max_1s", "rad", |m| Some(m.e_max_1s)),
    ("e_max_fault", "rad", |m| Some(m.e_max_fault)),
    ("e_rms", "rad", |m| Some(m.e_rms)),
    ("t_settle", "s", |m| Some(m.t_settle)),
    ("t_reach", "s", |m| Some(m.t_reach)),
    ("u_max", "N m", |m| Some(m.u_max)),
    ("u_rms", "N m", |m| Some(m.u_rms)),
    ("tv", "N m/s", |m| Some(m.tv)),
    ("tv_1s", "N m/s", |m| Some(m.tv_1s)),
    ("obs_nrmse", "-", |m| m.obs_nrmse),
    ("obs_nrmse_total", "-", |m| m.obs_nrmse_total),
];

pub(crate) fn label(id: RunId) -> String {
    if id == RunId::AGITSMC {
        "agitsmc (reconstruction)".into()
    } else {
        id.as_str().into()
    }
}

/// One claim's verdict for one OFASTSMC run.
struct Verdict {
    holds: Option<bool>,
    evidence: String,
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// Reads one metric of a joint.
type Metric = fn(&JointMetrics) -> f64;

/// Relative reduction `1 - x / reference` per joint.
fn reduction(run: &RunResult, base: &RunResult, get: Metric) -> [f64; 2] {
    [0, 1].map(|j| 1.0 - get(&run.metrics[j]) / get(&base.metrics[j]))
}

fn reduction_claim(
    run: &RunResult,
    base: &RunResult,
    items: &[(&str, Metric)],
    threshold: f64,
) -> Verdict {
    let mut holds = true;
    let mut evidence = Vec::new();
    for (name, get) in items {
        let r = reduction(run, base, *get);
        holds &= r
            .iter()
            .all(|&x| x > threshold || (threshold == 0.0 && x >= 0.0));
        evidence.push(format!(
            "{name}: {} vs {} (j1, {}), {} vs {} (j2, {})",
            num(get(&run.metrics[0])),
            num(get(&base.metrics[0])),
            pct(r[0]),
            num(get(&run.metrics[1])),
            num(get(&base.metrics[1])),
            pct(r[1]),
        ));
    }
    Verdict {
        holds: Some(holds),
        evidence: evidence.join("; "),
    }
}

/// The paper's claims, as SPEC section 6 states how to check them.
struct Claim {
    text: &'static str,
    criterion: &'static str,
    check: fn(&RunResult, Option<&RunResult>, f64) -> Verdict,
}

fn needs_base(base: Option<&RunResult>, f: impl FnOnce(&RunResult) -> Verdict) -> Verdict {
    base.map_or(
        Verdict {
            holds: None,
            evidence: "agitsmc was not run".into(),
        },
        f,
    )
}

const CLAIMS: [Claim; 5] = [
    Claim {
        text: "Maximum joint position error reduced by more than 40 % versus AGITSMC",
        criterion: "e_max_1s and e_max_fault each > 40 % lower on both joints (e_max over [0, T] is |e1(0)| for every controller)",
        check: |run, base, _| {
            needs_base(base, |b| {
                reduction_claim(
                    run,
                    b,
                    &[("e_max_1s", |m| m.e_max_1s), ("e_max_fault", |m| m.e_max_fault)],
                    0.40,
                )
            })
        },
    },
    Claim {
        text: "Settling time shortened by about 25 %",
        criterion: "t_settle at least 25 % shorter on both joints",
        check: |run, base, _| {
            needs_base(base, |b| {
                let mut v = reduction_claim(run, b, &[("t_settle", |m| m.t_settle)], 0.25);
                let r = reduction(run, b, |m| m.t_settle);
                v.holds = Some(r.iter().all(|&x| x >= 0.25));
                v
            })
        },
    },
    Claim {
        text: "Smoother control signal (chattering mitigated)",
        criterion: "tv and tv_1s no higher than AGITSMC's on both joints",
        check: |run, base, _| {
            needs_base(base, |b| {
                reduction_claim(run, b, &[("tv", |m| m.tv), ("tv_1s", |m| m.tv_1s)], 0.0)
            })
        },
    },
    Claim {
        text: "The observer accurately estimates disturbance plus fault in real time",
        criterion: "obs_nrmse <= 0.10 on both joints",
        check: |run, _, _| {
            let v = [0, 1].map(|j| run.metrics[j].obs_nrmse);
            Verdict {
                holds: v.iter().all(Option::is_some).then(|| v.iter().flatten().all(|&x| x <= 0.10)),
                evidence: format!("obs_nrmse {} (j1), {} (j2)", opt(v[0]), opt(v[1])),
            }
        },
    },
    Claim {
        text: "Finite-time convergence of the sliding variable",
        criterion: "|s| <= phi for good from some t_reach < T, on both joints",
        check: |run, _, t_end| {
            let t = [0, 1].map(|j| run.metrics[j].t_reach);
            Verdict {
                holds: Some(t.iter().all(|&x| x < t_end)),
                evidence: format!("t_reach {} s (j1), {} s (j2), T = {} s", num(t[0]), num(t[1]), t_end),
            }
        },
    },
];

/// Every claim of the paper checked for `run` against `base` (AGITSMC):
/// the claim's text, the verdict word and the numbers (for `cargo xtask
/// report`), in the order of the report's claims.
pub fn claim_verdicts(
    run: &RunResult,
    base: Option<&RunResult>,
    t_end: f64,
) -> Vec<(&'static str, &'static str, String)> {
    CLAIMS
        .iter()
        .map(|c| {
            let v = (c.check)(run, base, t_end);
            (c.text, verdict_word(&v), v.evidence)
        })
        .collect()
}

fn verdict_word(v: &Verdict) -> &'static str {
    match v.holds {
        Some(true) => "holds",
        Some(false) => "does not hold",
        None => "not evaluated",
    }
}

/// `s` as one line of Markdown text that shows exactly `s`: control
/// characters (line breaks) become spaces, `&`, `<`, `>` HTML entities (no
/// tag, no entity of the text is interpreted), the characters Markdown
/// gives a meaning inside a line (emphasis, links, images, code, table
/// cells) are escaped with a backslash, and so is a leading
/// block marker (heading, list, quote).
pub fn markdown_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for (i, c) in s.chars().enumerate() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '\\' | '`' | '*' | '_' | '[' | ']' | '!' | '|' | '~' => {
                out.push('\\');
                out.push(c);
            }
            '#' | '+' | '-' | '=' if i == 0 => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    // `1. item` or `1) item` at the start would be an ordered list.
    let digits = out.chars().take_while(char::is_ascii_digit).count();
    if digits > 0 && out[digits..].starts_with('.') {
        out.insert(digits, '\\');
    }
    out
}

/// The top of `report.md`, whatever the arm: the title, the scenario,
/// the command that reproduces it, the run set, the AGITSMC note and the
/// runs that diverged.
pub(crate) fn header<const N: usize, A>(
    sc: &Scenario<N, A>,
    opts: &Options,
    runner: &dyn Runner,
    results: &[RunResult<N>],
) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Paper reproduction: scenario {}\n",
        markdown_text(&sc.name)
    );
    let _ = writeln!(md, "{}\n", markdown_text(&sc.description));
    let ids: Vec<&str> = results.iter().map(|r| r.id.as_str()).collect();
    let _ = writeln!(
        md,
        "Reproduce with `{}`. \
         Controllers in `{}`; plant in f64, RK4 with {} sub-steps, Ts = {} s, T = {} s. \
         Every number below is computed from the CSV files beside this report.\n",
        runner.command(
            &opts
                .scenario
                .strip_prefix(crate::runs::workspace_root())
                .unwrap_or(&opts.scenario)
                .display()
                .to_string(),
            &ids.join(","),
            opts.scalar
        ),
        opts.scalar.as_str(),
        sc.timing.substeps,
        sc.timing.ts,
        sc.timing.duration,
    );
    let _ = writeln!(
        md,
        "**AGITSMC is a reconstruction**: the paper's reference [22] is not available, only its \
         parameters; SPEC section 5 fixes the controller used here (see docs/math.md).\n"
    );
    for r in results {
        if let Some(d) = &r.diverged {
            let _ = writeln!(
                md,
                "**{}: the plant diverged**: {d}. Its metrics cover the samples up to then.\n",
                r.id
            );
        }
    }
    md
}

/// The metrics table of `report.md` (SPEC section 6): a row per metric, a
/// column per controller and joint.
pub(crate) fn metrics_table<const N: usize>(md: &mut String, results: &[RunResult<N>]) {
    let _ = writeln!(md, "## Metrics (SPEC section 6)\n");
    let _ = write!(md, "| metric | unit |");
    for r in results {
        for j in 1..=N {
            let _ = write!(md, " {} j{j} |", label(r.id));
        }
    }
    let _ = write!(md, "\n|---|---|");
    for _ in results {
        md.push_str(&"---:|".repeat(N));
    }
    md.push('\n');
    for (name, unit, get) in METRICS {
        let _ = write!(md, "| {name} | {unit} |");
        for r in results {
            for m in &r.metrics {
                let _ = write!(md, " {} |", opt(get(m)));
            }
        }
        md.push('\n');
    }
}

/// The figures section of `report.md`: each figure inline.
pub(crate) fn figures_section(md: &mut String, figs: &[PathBuf]) {
    let _ = writeln!(md, "## Figures\n");
    for f in figs {
        if let Some(name) = f.file_name().map(|n| n.to_string_lossy()) {
            let _ = writeln!(md, "![{name}]({name})\n");
        }
    }
}

/// The full `report.md` of the paper's 2-link arm.
pub fn markdown(
    sc: &Scenario,
    opts: &Options,
    runner: &dyn Runner,
    results: &[RunResult],
    sample_times: &[SampleTimeRuns],
    figs: &[PathBuf],
) -> String {
    let mut md = header(sc, opts, runner, results);
    metrics_table(&mut md, results);

    let _ = writeln!(md, "\n## The paper's claims\n");
    let base = results.iter().find(|r| r.id == RunId::AGITSMC);
    let ofast: Vec<&RunResult> = results.iter().filter(|r| r.id.is_ofastsmc()).collect();
    if ofast.is_empty() {
        let _ = writeln!(md, "No OFASTSMC run in this set: no claim to check.");
    }
    for claim in &CLAIMS {
        let _ = writeln!(
            md,
            "### {}\n\nCriterion: {}.\n",
            claim.text, claim.criterion
        );
        let _ = writeln!(
            md,
            "| run | verdict | numbers (run vs agitsmc, reduction) |\n|---|---|---|"
        );
        for r in &ofast {
            let v = (claim.check)(r, base, sc.timing.duration);
            let _ = writeln!(
                md,
                "| {} | **{}** | {} |",
                r.id,
                verdict_word(&v),
                v.evidence
            );
        }
        md.push('\n');
    }

    digital_sections(&mut md, sc, results, sample_times);

    figures_section(&mut md, figs);
    md
}

/// The one-screen terminal summary.
pub fn summary(sc: &Scenario, results: &[RunResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario `{}` ({} s at Ts = {} s)",
        sc.name, sc.timing.duration, sc.timing.ts
    );
    let _ = writeln!(
        s,
        "{:<26} {:>21} {:>21} {:>15} {:>15} {:>21} {:>15}",
        "controller (j1 / j2)",
        "e_max_1s rad",
        "e_max_fault rad",
        "t_settle s",
        "t_reach s",
        "tv N m/s",
        "obs_nrmse"
    );
    for r in results {
        let pair =
            |get: Getter| format!("{} / {}", opt(get(&r.metrics[0])), opt(get(&r.metrics[1])));
        let _ = writeln!(
            s,
            "{:<26} {:>21} {:>21} {:>15} {:>15} {:>21} {:>15}",
            label(r.id),
            pair(|m| Some(m.e_max_1s)),
            pair(|m| Some(m.e_max_fault)),
            pair(|m| Some(m.t_settle)),
            pair(|m| Some(m.t_reach)),
            pair(|m| Some(m.tv)),
            pair(|m| m.obs_nrmse),
        );
    }
    let base = results.iter().find(|r| r.id == RunId::AGITSMC);
    for r in results.iter().filter(|r| r.id.is_ofastsmc()) {
        let verdicts: Vec<String> = CLAIMS
            .iter()
            .enumerate()
            .map(|(i, c)| {
                format!(
                    "{}:{}",
                    i + 1,
                    verdict_word(&(c.check)(r, base, sc.timing.duration))
                )
            })
            .collect();
        let _ = writeln!(s, "claims {}: {}", r.id, verdicts.join(", "));
    }
    let _ = write!(
        s,
        "(claims: 1 error -40 %, 2 settling -25 %, 3 smoother, 4 observer, 5 finite-time s)"
    );
    s
}

/// A target of the digital design: name, whether it holds, the numbers.
fn target_row(name: &str, holds: bool, numbers: String) -> String {
    let v = if holds { "met" } else { "**not met**" };
    format!("| {name} | {v} | {numbers} |\n")
}

fn pair(get: Metric, r: &RunResult) -> String {
    format!("{} / {}", num(get(&r.metrics[0])), num(get(&r.metrics[1])))
}

/// `x <= factor * base` on both joints for metric `get`.
fn within(get: Metric, run: &RunResult, base: &RunResult, factor: f64) -> bool {
    (0..2).all(|j| get(&run.metrics[j]) <= factor * get(&base.metrics[j]))
}

/// The targets of `ofastsmc-digital` against `agitsmc` (docs/math.md), at
/// the scenario's sample time and at the other sample times of the study.
fn digital_sections(
    md: &mut String,
    sc: &Scenario,
    results: &[RunResult],
    sample_times: &[SampleTimeRuns],
) {
    let find = |rs: &'_ [RunResult], id| rs.iter().position(|r| r.id == id);
    let (Some(d), Some(a)) = (
        find(results, RunId::OFASTSMC_DIGITAL),
        find(results, RunId::AGITSMC),
    ) else {
        return;
    };
    let (d, a) = (&results[d], &results[a]);
    let _ = writeln!(
        md,
        "## Targets of the digital design (ofastsmc-digital vs agitsmc, Ts = {} s)\n",
        sc.timing.ts
    );
    md.push_str("| target (both joints) | verdict | ofastsmc-digital j1 / j2 vs agitsmc j1 / j2 |\n|---|---|---|\n");
    let vs = |get: Metric| format!("{} vs {}", pair(get, d), pair(get, a));
    // (target, metric, factor): run <= factor x agitsmc on both joints.
    let relative: [(&str, Metric, f64); 5] = [
        ("tv <= 3 x AGITSMC's", |m| m.tv, 3.0),
        ("tv_1s <= AGITSMC's", |m| m.tv_1s, 1.0),
        ("e_max_1s >= 40 % lower", |m| m.e_max_1s, 0.6),
        ("e_max_fault >= 40 % lower", |m| m.e_max_fault, 0.6),
        ("t_settle >= 25 % shorter", |m| m.t_settle, 0.75),
    ];
    for (name, get, factor) in relative {
        md.push_str(&target_row(name, within(get, d, a, factor), vs(get)));
    }
    let t_end = sc.timing.duration;
    let reach_ok = (0..2).all(|j| d.metrics[j].t_reach < 2.0_f64.min(t_end));
    md.push_str(&target_row(
        "t_reach < 2 s (abs(s) <= phi for good)",
        reach_ok,
        pair(|m| m.t_reach, d),
    ));
    let obs = [0, 1].map(|j| d.metrics[j].obs_nrmse);
    let obs_ok = obs.iter().all(|o| o.is_some_and(|x| x <= 0.10));
    md.push_str(&target_row(
        "obs_nrmse <= 0.10 (ESO)",
        obs_ok,
        format!("{} / {}", opt(obs[0]), opt(obs[1])),
    ));
    md.push('\n');

    if sample_times.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "## Other sample times (ofastsmc-digital vs agitsmc)\n\n\
         The same scenario at each sample time (RK4 sub-steps Ts/{}); logs in `ts_<ms>ms/`. \
         Target: stable (no divergence, finite metrics) and tv <= 3 x AGITSMC's on both joints.\n",
        sc.timing.substeps
    );
    md.push_str("| Ts (ms) | verdict | tv digital j1 / j2 | tv agitsmc j1 / j2 | tv_1s digital | t_reach digital (s) | e_max_1s digital (rad) | e_max_1s agitsmc (rad) |\n|---:|---|---:|---:|---:|---:|---:|---:|\n");
    for st in sample_times {
        let (Some(d), Some(a)) = (
            find(&st.runs, RunId::OFASTSMC_DIGITAL),
            find(&st.runs, RunId::AGITSMC),
        ) else {
            continue;
        };
        let (d, a) = (&st.runs[d], &st.runs[a]);
        let stable = d.diverged.is_none()
            && d.metrics
                .iter()
                .all(|m| m.e_max.is_finite() && m.tv.is_finite());
        let ok = stable && within(|m| m.tv, d, a, 3.0);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            st.ts * 1e3,
            if ok { "met" } else { "**not met**" },
            pair(|m| m.tv, d),
            pair(|m| m.tv, a),
            pair(|m| m.tv_1s, d),
            pair(|m| m.t_reach, d),
            pair(|m| m.e_max_1s, d),
            pair(|m| m.e_max_1s, a),
        );
    }
    md.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use plant_sim::Log;

    /// AGITSMC-like metrics of one joint: round numbers, so that the
    /// reductions below are exact in binary (1 - 0.5 = 0.5, 1 - 0.75 = 0.25).
    fn base_joint() -> JointMetrics {
        JointMetrics {
            e_max: 1.0,
            e_max_1s: 0.1,
            e_max_fault: 0.2,
            e_rms: 0.05,
            t_settle: 2.0,
            t_reach: 1.5,
            u_max: 100.0,
            u_rms: 20.0,
            tv: 400.0,
            tv_1s: 200.0,
            obs_nrmse_total: None,
            obs_nrmse: None,
        }
    }

    fn run(id: RunId, metrics: [JointMetrics; 2]) -> RunResult {
        RunResult {
            id,
            log: Log::default(),
            metrics,
            diverged: None,
        }
    }

    /// An OFASTSMC run built from the base by `f` on both joints.
    fn ofastsmc(f: impl Fn(&mut JointMetrics)) -> RunResult {
        let mut m = base_joint();
        f(&mut m);
        run(RunId::OFASTSMC_DIGITAL, [m, m])
    }

    fn agitsmc() -> RunResult {
        run(RunId::AGITSMC, [base_joint(), base_joint()])
    }

    /// The verdict words of the five claims, for `run` against `base`,
    /// `T = 10 s`.
    fn words(run: &RunResult, base: Option<&RunResult>) -> Vec<&'static str> {
        claim_verdicts(run, base, 10.0)
            .into_iter()
            .map(|(_, word, _)| word)
            .collect()
    }

    /// Errors halved, settling 30 % shorter, torque smoother, observer
    /// within 5 %, `s` reached at 1 s: every claim holds.
    fn winner() -> RunResult {
        ofastsmc(|m| {
            m.e_max_1s *= 0.5;
            m.e_max_fault *= 0.5;
            m.t_settle *= 0.7;
            m.tv *= 0.9;
            m.tv_1s *= 0.9;
            m.obs_nrmse = Some(0.05);
            m.t_reach = 1.0;
        })
    }

    #[test]
    fn every_claim_holds_for_a_run_that_beats_agitsmc_on_every_criterion() {
        let v = claim_verdicts(&winner(), Some(&agitsmc()), 10.0);
        assert_eq!(v.len(), CLAIMS.len());
        assert!(v.iter().all(|(_, w, _)| *w == "holds"), "{v:?}");
        // The evidence gives both numbers and the reduction, per joint.
        assert_eq!(
            v[0].2,
            "e_max_1s: 0.05000 vs 0.1000 (j1, 50.0 %), 0.05000 vs 0.1000 (j2, 50.0 %); \
             e_max_fault: 0.1000 vs 0.2000 (j1, 50.0 %), 0.1000 vs 0.2000 (j2, 50.0 %)"
        );
    }

    #[test]
    fn each_claim_fails_on_its_own_criterion() {
        let base = agitsmc();
        let failing = |f: &dyn Fn(&mut JointMetrics)| {
            let mut r = winner();
            f(&mut r.metrics[1]);
            words(&r, Some(&base))
        };
        let holds = "holds";
        let fails = "does not hold";
        // Claim 1: more than 40 % lower on both joints; 39 % on one fails.
        assert_eq!(failing(&|m| m.e_max_fault = 0.61 * 0.2)[0], fails);
        assert_eq!(failing(&|m| m.e_max_fault = 0.59 * 0.2)[0], holds);
        // Claim 2 is inclusive: exactly 25 % shorter holds, 20 % does not.
        assert_eq!(failing(&|m| m.t_settle = 1.5)[1], holds);
        assert_eq!(failing(&|m| m.t_settle = 1.6)[1], fails);
        // Claim 3: no higher than AGITSMC's; equal holds, higher fails.
        assert_eq!(failing(&|m| m.tv_1s = 200.0)[2], holds);
        assert_eq!(failing(&|m| m.tv_1s = 201.0)[2], fails);
        // Claim 4: the observer just above 10 %.
        assert_eq!(failing(&|m| m.obs_nrmse = Some(0.1001))[3], fails);
        // Claim 5: s not reached before T.
        assert_eq!(failing(&|m| m.t_reach = 10.0)[4], fails);
        // An error larger than AGITSMC's fails claim 1, whatever the others.
        assert_eq!(
            failing(&|m| m.e_max_1s = 0.2),
            [fails, holds, holds, holds, holds]
        );
    }

    #[test]
    fn a_missing_metric_or_baseline_is_not_evaluated_rather_than_passed() {
        // No observer on joint 2: claim 4 cannot be checked.
        let mut r = winner();
        r.metrics[1].obs_nrmse = None;
        let v = claim_verdicts(&r, Some(&agitsmc()), 10.0);
        assert_eq!(v[3].1, "not evaluated");
        assert_eq!(v[3].2, "obs_nrmse 0.05000 (j1), - (j2)");
        // Without AGITSMC the three comparisons are not evaluated; the two
        // absolute claims still are.
        let v = claim_verdicts(&winner(), None, 10.0);
        let words: Vec<&str> = v.iter().map(|(_, w, _)| *w).collect();
        assert_eq!(
            words,
            [
                "not evaluated",
                "not evaluated",
                "not evaluated",
                "holds",
                "holds"
            ]
        );
        assert!(v[..3].iter().all(|(_, _, e)| e == "agitsmc was not run"));
    }

    #[test]
    fn a_nan_metric_does_not_pass_a_claim() {
        // A NaN error compares false both ways: the reduction claim fails.
        let base = agitsmc();
        let mut r = winner();
        r.metrics[0].e_max_1s = f64::NAN;
        r.metrics[0].t_reach = f64::NAN;
        let w = words(&r, Some(&base));
        assert_eq!((w[0], w[4]), ("does not hold", "does not hold"));
    }

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(1.0), "1.000");
        assert_eq!(num(-12.345_67), "-12.35");
        assert_eq!(num(0.012_345), "0.01235");
        assert_eq!(num(1.234_5e-3), "1.234e-3");
        assert_eq!(num(12_345.0), "1.234e4");
        assert_eq!(num(f64::INFINITY), "inf");
    }

    #[test]
    fn scenario_text_cannot_inject_markdown_or_html() {
        assert_eq!(markdown_text("paper"), "paper");
        assert_eq!(
            markdown_text("<script>alert(1)</script> & co"),
            "&lt;script&gt;alert(1)&lt;/script&gt; &amp; co"
        );
        assert_eq!(
            markdown_text("a | *b* _c_ [l](u) ![i](u) `x`"),
            "a \\| \\*b\\* \\_c\\_ \\[l\\](u) \\!\\[i\\](u) \\`x\\`"
        );
        // Line breaks cannot start a block; a leading marker is escaped.
        assert_eq!(markdown_text("x\n# h\r\n- y"), "x # h  - y");
        assert_eq!(markdown_text("# h"), "\\# h");
        assert_eq!(markdown_text("- y"), "\\- y");
        assert_eq!(markdown_text("12. y"), "12\\. y");
    }
}
