//! `cargo xtask pil-chain`: the instructions of one `ofastsmc-digital` step
//! with the 6-joint PUMA 560 as its nominal model, counted on QEMU's
//! `mps2-an386` (Cortex-M4F) by the firmware's `chain-count` binary
//! (`firmware/src/bin/chain-count.rs`), against the budget of issue 16:
//! [`BUDGET`] instructions per step.
//!
//! The firmware writes SysTick ticks; under `-icount shift=ICOUNT_SHIFT`
//! they convert to exact instruction counts as in `cargo xtask pil`
//! ([`crate::pil_counts::instructions`], less the ticks of reading the counter).
//! Writes `chain-count.md` and `chain-count.json` to the output directory
//! (with the firmware's raw `chain-count.txt`) and fails when a step
//! faulted, the repeated stress pass counted differently, or the most
//! instructions of a step exceed the budget.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use crate::firmware_build;
use crate::pil_counts;
use crate::qemu::{self, Board, Launch, Serial, ICOUNT_SHIFT};
use repro::pil::{spread, Spread};

/// Issue 16's budget: instructions per `N = 6` step of `ofastsmc-digital`
/// (at one cycle per instruction 8.9 % of a 1 ms period at 168 MHz; the
/// issue: under 10 %).
pub const BUDGET: f64 = 15_000.0;

/// The board the count runs on.
const BOARD: Board = Board::Mps2An386;

/// Options of `cargo xtask pil-chain`.
pub struct Options {
    /// Output directory.
    pub out: PathBuf,
}

/// The firmware's `chain-count.txt`: scalar facts and tick lists.
#[derive(Debug, Default)]
struct Raw {
    values: HashMap<String, String>,
    lists: HashMap<String, Vec<u32>>,
}

impl Raw {
    fn parse(text: &str) -> Result<Raw, String> {
        let mut raw = Raw::default();
        for line in text.lines() {
            let Some((key, value)) = line.split_once('=') else {
                continue;
            };
            if key.ends_with("_ticks") || key.ends_with("_ticks_again") {
                let list = value
                    .split(',')
                    .map(|x| x.parse::<u32>().map_err(|e| format!("{key}: `{x}`: {e}")))
                    .collect::<Result<Vec<_>, _>>()?;
                raw.lists.insert(key.into(), list);
            } else {
                raw.values.insert(key.into(), value.into());
            }
        }
        if raw.values.get("end").map(String::as_str) != Some("1") {
            return Err("chain-count.txt is incomplete (no `end=1`)".into());
        }
        Ok(raw)
    }

    fn value(&self, key: &str) -> Result<&str, String> {
        self.values
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| format!("chain-count.txt has no `{key}`"))
    }

    fn number(&self, key: &str) -> Result<u32, String> {
        let v = self.value(key)?;
        v.parse().map_err(|e| format!("{key}: `{v}`: {e}"))
    }

    /// The list `key` as instructions per step.
    fn instructions(&self, key: &str) -> Result<Vec<f64>, String> {
        let overhead = self.number("tick_read_overhead")?;
        let hz = BOARD.systick_hz();
        Ok(self
            .lists
            .get(key)
            .ok_or_else(|| format!("chain-count.txt has no `{key}`"))?
            .iter()
            .map(|&t| pil_counts::instructions(t, overhead, hz) as f64)
            .collect())
    }
}

/// The counts of one `chain-count` run, in instructions.
#[derive(Debug)]
struct Counts {
    stress_states: u32,
    trajectory_steps: u32,
    faults: u32,
    repeatable: bool,
    stress_step: Spread,
    stress_model: Spread,
    trajectory_step: Spread,
    trajectory_model: Spread,
    full_step: Spread,
    full_model: Spread,
}

impl Counts {
    fn from_raw(raw: &Raw) -> Result<Counts, String> {
        let s = |key: &str| raw.instructions(key).map(|v| spread(&v));
        Ok(Counts {
            stress_states: raw.number("stress_states")?,
            trajectory_steps: raw.number("trajectory_steps")?,
            faults: raw.number("stress_faults")?
                + raw.number("trajectory_faults")?
                + raw.number("full_coriolis_stress_faults")?,
            repeatable: raw.instructions("stress_step_ticks")?
                == raw.instructions("stress_step_ticks_again")?,
            stress_step: s("stress_step_ticks")?,
            stress_model: s("stress_model_ticks")?,
            trajectory_step: s("trajectory_step_ticks")?,
            trajectory_model: s("trajectory_model_ticks")?,
            full_step: s("full_coriolis_stress_step_ticks")?,
            full_model: s("full_coriolis_stress_model_ticks")?,
        })
    }

    /// The most instructions of a step over both passes.
    fn worst(&self) -> f64 {
        self.stress_step.max.max(self.trajectory_step.max)
    }

    /// What does not hold, if anything.
    fn failures(&self) -> Vec<String> {
        let mut f = Vec::new();
        if self.faults > 0 {
            f.push(format!("{} steps reported a fault", self.faults));
        }
        if !self.repeatable {
            f.push("the repeated stress pass counted different instructions".into());
        }
        if self.worst() > BUDGET {
            f.push(format!(
                "the most instructions of a step, {:.0}, exceed the budget of {BUDGET:.0}",
                self.worst()
            ));
        }
        f
    }

    fn markdown(&self, command: &str) -> String {
        let row = |what: &str, n: u32, step: &Spread, model: &Spread| {
            format!(
                "| {what} | {n} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} % |\n",
                step.min,
                step.median,
                step.max,
                model.median,
                100.0 * model.median / step.median
            )
        };
        let (hz, core) = BOARD.target_clock();
        let mut md = format!(
            "# `ofastsmc-digital` with the PUMA 560 (N = 6) on the target\n\n\
             `cargo xtask pil-chain`: the firmware's `chain-count` binary on QEMU's {} ({}), \
             `f32`, default parameters, Ts = 1 ms, ideal board. Instructions per step \
             (SysTick ticks under `-icount shift={ICOUNT_SHIFT}`, less the counter read), \
             not CPU cycles. Budget (issue 16): {BUDGET:.0} instructions per step.\n\n\
             | pass | steps | step min | step median | step max | model median | model share |\n\
             |---|---|---|---|---|---|---|\n",
            BOARD.machine(),
            BOARD.chip()
        );
        md.push_str(&row(
            "stress (seeded random states)",
            self.stress_states,
            &self.stress_step,
            &self.stress_model,
        ));
        md.push_str(&row(
            "trajectory (open loop, seeded errors)",
            self.trajectory_steps,
            &self.trajectory_step,
            &self.trajectory_model,
        ));
        md.push_str(&row(
            "stress, full-C terms (before)",
            self.stress_states,
            &self.full_step,
            &self.full_model,
        ));
        md.push_str(&format!(
            "\nThe model is `Manipulator::terms` alone on the same inputs (the step evaluates it \
             once). The stress pass repeated from the initial state counted {}. Worst step: \
             {:.0} instructions, {:.1} % of a 1 ms period at {} and one cycle per instruction. \
             Faults: {}.\n\nQEMU: `{command}`\n",
            if self.repeatable {
                "the same instructions step by step"
            } else {
                "DIFFERENT instructions"
            },
            self.worst(),
            100.0 * self.worst() / (hz * 1e-3),
            core,
            self.faults
        ));
        md
    }

    fn json(&self) -> serde_json::Value {
        let s = |x: &Spread| serde_json::json!({"n": x.n, "min": x.min, "median": x.median, "max": x.max});
        serde_json::json!({
            "board": BOARD.machine(),
            "run_id": "ofastsmc-digital",
            "model": "puma560",
            "joints": 6,
            "scalar": "f32",
            "icount_shift": ICOUNT_SHIFT,
            "budget_instructions": BUDGET,
            "faults": self.faults,
            "stress_repeatable": self.repeatable,
            "stress_step_instructions": s(&self.stress_step),
            "stress_model_instructions": s(&self.stress_model),
            "trajectory_step_instructions": s(&self.trajectory_step),
            "trajectory_model_instructions": s(&self.trajectory_model),
            "full_coriolis_stress_step_instructions": s(&self.full_step),
            "full_coriolis_stress_model_instructions": s(&self.full_model),
        })
    }
}

/// Builds the `chain-count` firmware (release) and returns its ELF.
fn build() -> Result<PathBuf, String> {
    let features = format!("{},chain-count", BOARD.feature());
    firmware_build::build_bin(
        BOARD,
        &format!(
            "cargo build --release --bin chain-count ({})",
            BOARD.machine()
        ),
        &features,
        "chain-count",
        BOARD.target_dir(),
    )?;
    Ok(qemu::firmware_dir()
        .join(BOARD.target_dir())
        .join(BOARD.target())
        .join("release/chain-count"))
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// `cargo xtask pil-chain`.
pub fn main(opts: &Options) -> Result<(), String> {
    if !qemu::qemu_available() {
        return Err(qemu::QEMU_MISSING.into());
    }
    let elf = build()?;
    fs::create_dir_all(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    let report = opts.out.join("chain-count.txt");
    // A stale report must not pass for this run's.
    let _ = fs::remove_file(&report);
    // No UART: the binary only writes its report over semihosting.
    let launch = Launch {
        board: BOARD,
        elf,
        args: Vec::new(),
        serial: Serial::Semihosting,
    };
    println!("==> {}", launch.command_line());
    let mut qemu = launch.spawn(&opts.out)?;
    let status = qemu.wait()?;
    let text = fs::read_to_string(&report).map_err(|e| {
        format!(
            "{}: {e} (QEMU exited with {status}: {})",
            report.display(),
            qemu.stderr()
        )
    })?;
    let counts = Counts::from_raw(&Raw::parse(&text)?)?;
    let md = counts.markdown(&launch.command_line());
    write(&opts.out.join("chain-count.md"), &md)?;
    let json = serde_json::to_string_pretty(&counts.json()).map_err(|e| e.to_string())?;
    write(&opts.out.join("chain-count.json"), &json)?;
    print!("{md}");
    let failures = counts.failures();
    if !status.success() {
        return Err(format!("the chain-count firmware exited with {status}"));
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 64 ticks at 25 MHz and 256 ns per instruction are 10 instructions.
    fn report(step: &str, again: &str, faults: u32) -> String {
        format!(
            "run_id=ofastsmc-digital\ntick_read_overhead=64\nstress_states=3\n\
             stress_faults={faults}\nstress_step_ticks={step}\nstress_step_ticks_again={again}\n\
             stress_model_ticks=640,640,640\ntrajectory_steps=2\ntrajectory_faults=0\n\
             trajectory_step_ticks=1280,1344\ntrajectory_model_ticks=640,704\n\
             full_coriolis_stress_faults=0\nfull_coriolis_stress_step_ticks=1280,1280,1280\n\
             full_coriolis_stress_model_ticks=640,640,640\nend=1\n"
        )
    }

    #[test]
    fn ticks_become_instructions_less_the_counter_read() {
        let raw = Raw::parse(&report("640,1280,1920", "640,1280,1920", 0)).unwrap();
        let c = Counts::from_raw(&raw).unwrap();
        assert_eq!(
            (c.stress_step.min, c.stress_step.median, c.stress_step.max),
            (90.0, 190.0, 290.0)
        );
        assert_eq!(
            (c.trajectory_step.min, c.trajectory_step.max),
            (190.0, 200.0)
        );
        assert!(c.repeatable);
        assert!(c.failures().is_empty(), "{:?}", c.failures());
    }

    #[test]
    fn a_fault_a_different_repeat_or_an_overrun_fails_the_count() {
        let c = |step: &str, again: &str, faults| {
            Counts::from_raw(&Raw::parse(&report(step, again, faults)).unwrap()).unwrap()
        };
        assert_eq!(c("640,640,640", "640,640,640", 1).failures().len(), 1);
        assert_eq!(c("640,640,640", "640,640,704", 0).failures().len(), 1);
        // 15 001 instructions plus the read: 96 070.4 ticks.
        let over = c("96071,640,640", "96071,640,640", 0);
        assert_eq!(over.worst(), 15_001.0);
        assert_eq!(over.failures().len(), 1);
    }

    #[test]
    fn an_incomplete_report_is_refused() {
        let text = report("640", "640", 0).replace("end=1\n", "");
        assert!(Raw::parse(&text).unwrap_err().contains("incomplete"));
    }
}
