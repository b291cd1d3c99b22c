//! The report of `cargo xtask report`: every shipped scenario
//! (`scenarios/*.toml`) for every controller, one `report.md` with a table
//! per scenario and the paper's claims checked, and an overview of where
//! OFASTSMC wins and where it does not, by how much.
//!
//! The runs are those of `cargo xtask sil` (f64 controllers, the same
//! windows and metrics); the divergence rule is the sweep's
//! ([`crate::sweep::Outcome::of`]) with the bound [`DIVERGENCE_BOUND`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plant_sim::metrics::JointMetrics;
use plant_sim::{Log, RunId, Scenario};

use crate::report::{claim_verdicts, markdown_text, num};
use crate::runs::RunResult;
use crate::sweep::Outcome;

/// A run whose `max |e1|` over `[1 s, T]` exceeds this (rad) counts as
/// diverged: the reference spans about 1 rad per joint, so an error that
/// large after the transient means tracking is lost.
pub const DIVERGENCE_BOUND: f64 = 1.0;

/// The headline metrics of the overview: name, accessor (larger joint).
type Getter = fn(&JointMetrics) -> f64;
const HEADLINE: [(&str, Getter); 3] = [
    ("e_max_1s", |m| m.e_max_1s),
    ("e_rms", |m| m.e_rms),
    ("tv_1s", |m| m.tv_1s),
];

/// The larger of the two joints' values.
fn worst(o: &Outcome, get: Getter) -> f64 {
    get(&o.metrics[0]).max(get(&o.metrics[1]))
}

fn pair(o: &Outcome, get: Getter) -> String {
    format!("{} / {}", num(get(&o.metrics[0])), num(get(&o.metrics[1])))
}

/// The whole `report.md` of `cargo xtask report`: `per_scenario[i]` are
/// the outcomes of every controller of `RunId::ALL` (in that order) on
/// `scenarios[i]`, loaded from `files[i]`.
pub fn markdown(scenarios: &[Scenario], files: &[PathBuf], per_scenario: &[&[Outcome]]) -> String {
    let runs = per_scenario.iter().map(|o| o.len()).sum::<usize>();
    let mut md = String::new();
    let _ = writeln!(md, "# All scenarios, all controllers\n");
    let _ = writeln!(
        md,
        "Reproduce with `cargo xtask report`: every scenario of `scenarios/` for each of the {} \
         controllers (f64, as `cargo xtask sil`; {} runs). AGITSMC is a reconstruction \
         (SPEC section 5); `pid`, `computed-torque`, `smc`, `sta` are the textbook baselines, \
         tuned by the one rule of `docs/baselines.md`. A run diverged when the plant state \
         became non-finite, a metric is not finite, or max |e1| over [1 s, T] > {} rad.\n",
        RunId::ALL.len(),
        runs,
        DIVERGENCE_BOUND
    );
    overview(&mut md, scenarios, per_scenario);
    for (sc, (file, outs)) in scenarios.iter().zip(files.iter().zip(per_scenario)) {
        scenario_section(&mut md, sc, file, outs);
    }
    md
}

/// The overview: per scenario and headline metric, `ofastsmc-digital`
/// against the best controller that is not an OFASTSMC variant.
fn overview(md: &mut String, scenarios: &[Scenario], per_scenario: &[&[Outcome]]) {
    let _ = writeln!(
        md,
        "## Overview: ofastsmc-digital against the best non-OFASTSMC controller\n\n\
         Per scenario and metric (larger joint), the value of `ofastsmc-digital`, the best \
         (lowest) value among agitsmc and the four baselines that did not diverge, and the \
         ratio best other / digital: above 1 digital wins by that factor, below 1 it loses.\n"
    );
    md.push_str("| scenario | digital diverged |");
    for (name, _) in HEADLINE {
        let _ = write!(md, " {name}: digital | best other | other / digital |");
    }
    md.push_str("\n|---|---|");
    for _ in HEADLINE {
        md.push_str("---:|---|---:|");
    }
    md.push('\n');
    let digital = index(RunId::OFASTSMC_DIGITAL);
    for (sc, outs) in scenarios.iter().zip(per_scenario) {
        let d = &outs[digital];
        let _ = write!(
            md,
            "| {} | {} |",
            markdown_text(&sc.name),
            if d.diverged.is_some() {
                "**yes**"
            } else {
                "no"
            }
        );
        for (_, get) in HEADLINE {
            let best = RunId::ALL
                .iter()
                .zip(outs.iter())
                .filter(|(id, o)| !id.is_ofastsmc() && o.diverged.is_none())
                .map(|(id, o)| (*id, worst(o, get)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let dv = worst(d, get);
            match best {
                Some((id, v)) => {
                    let ratio = v / dv;
                    let r = if ratio >= 1.0 {
                        num(ratio)
                    } else {
                        format!("**{}**", num(ratio))
                    };
                    let _ = write!(md, " {} | {} ({id}) | {r} |", num(dv), num(v));
                }
                None => {
                    let _ = write!(md, " {} | - | - |", num(dv));
                }
            }
        }
        md.push('\n');
    }
    md.push('\n');
}

fn index(id: RunId) -> usize {
    RunId::ALL.iter().position(|&x| x == id).unwrap_or(0)
}

fn scenario_section(md: &mut String, sc: &Scenario, file: &Path, outs: &[Outcome]) {
    let shown = file
        .strip_prefix(crate::runs::workspace_root())
        .unwrap_or(file)
        .display();
    let _ = writeln!(
        md,
        "## {}\n\n{} (`{shown}`, Ts = {} s, T = {} s; \
         `cargo xtask sil --scenario {shown} --controllers ...` writes its logs and figures).\n",
        markdown_text(&sc.name),
        markdown_text(&sc.description),
        sc.timing.ts,
        sc.timing.duration
    );
    md.push_str(
        "| controller | diverged | e_max_1s (rad) j1 / j2 | e_max_fault (rad) | e_rms (rad) | t_settle (s) | tv_1s (N m/s) | u_max (N m) | obs_nrmse |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for (id, o) in RunId::ALL.iter().zip(outs) {
        let obs = [0, 1].map(|j| o.metrics[j].obs_nrmse.map_or("-".into(), num));
        let _ = writeln!(
            md,
            "| {id} | {} | {} | {} | {} | {} | {} | {} | {} / {} |",
            o.diverged.as_deref().unwrap_or("no"),
            pair(o, |m| m.e_max_1s),
            pair(o, |m| m.e_max_fault),
            pair(o, |m| m.e_rms),
            pair(o, |m| m.t_settle),
            pair(o, |m| m.tv_1s),
            pair(o, |m| m.u_max),
            obs[0],
            obs[1],
        );
    }
    // The paper's claims, each OFASTSMC variant against AGITSMC.
    let result = |id: RunId| RunResult {
        id,
        log: Log::default(),
        metrics: outs[index(id)].metrics,
        diverged: outs[index(id)].diverged.clone(),
    };
    let base = result(RunId::AGITSMC);
    let _ = writeln!(
        md,
        "\nThe paper's claims against agitsmc (criteria as in `cargo xtask sil`'s report: \
         1 e_max_1s and e_max_fault > 40 % lower, 2 t_settle >= 25 % shorter, 3 tv and tv_1s \
         no higher, 4 obs_nrmse <= 0.10, 5 t_reach < T; both joints):\n"
    );
    md.push_str("| run | 1 error | 2 settling | 3 smoother | 4 observer | 5 finite-time s |\n|---|---|---|---|---|---|\n");
    let mut evidence = String::new();
    for id in RunId::ALL.into_iter().filter(|id| id.is_ofastsmc()) {
        let run = result(id);
        let v = claim_verdicts(&run, Some(&base), sc.timing.duration);
        let _ = write!(md, "| {id} |");
        for (_, word, _) in &v {
            let _ = write!(md, " {word} |");
        }
        md.push('\n');
        if id == RunId::OFASTSMC_DIGITAL {
            for (text, word, ev) in &v {
                let _ = writeln!(evidence, "- {text}: **{word}**; {ev}");
            }
        }
    }
    let _ = writeln!(md, "\nofastsmc-digital's numbers:\n\n{evidence}");
}
