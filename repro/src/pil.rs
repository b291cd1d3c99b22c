//! The PIL sections of `cargo xtask pil`'s report and `metrics.json`: the
//! instruction counts of the controller's step on the emulated target
//! (scenario and stress states), the agreement with the host run, and the
//! firmware's size and stack; and the parsing of what the firmware and
//! `arm-none-eabi-size` write.

use std::time::Duration;

use hil_bridge::host::LinkStats;
use plant_sim::{Log, RunId};

/// The target of a PIL run, as the report states it.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    /// QEMU's `-machine`.
    pub machine: &'a str,
    /// The chip QEMU models.
    pub chip: &'a str,
    /// The clock SysTick counts under QEMU (Hz).
    pub systick_hz: f64,
    /// The real core the counts are scaled to: its clock (Hz).
    pub clock_hz: f64,
    /// The same, named.
    pub clock: &'a str,
    /// Whether the core has an FPU.
    pub has_fpu: bool,
    /// Flash and RAM the firmware may use (B).
    pub memory: (u64, u64),
    /// QEMU's `-icount shift`.
    pub icount_shift: u32,
    /// The worst-case step budget (instructions).
    pub step_budget: f64,
    /// Random states per controller in the stress pass.
    pub stress_states: usize,
    /// The controllers run in Q32.32 fixed point (else `f32`).
    pub fixed: bool,
}

/// The firmware image of a PIL run, as the report states it.
#[derive(Debug, Clone)]
pub struct Firmware {
    /// The ELF's path as shown (relative to `firmware/`).
    pub elf: String,
    /// Its sizes, or why they are not available.
    pub sizes: Result<Sizes, String>,
    /// Its `vsqrt.f32` instructions, `None` if not checked.
    pub vsqrt: Option<usize>,
}

/// Flash and RAM use of the ELF, from `arm-none-eabi-size -A`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sizes {
    /// `.vector_table` (B).
    pub vector_table: u64,
    /// `.text`, the code (B).
    pub text: u64,
    /// `.rodata`, the constants (B).
    pub rodata: u64,
    /// `.data`, initialised statics (B, in flash and in RAM).
    pub data: u64,
    /// `.bss`, zeroed statics (B).
    pub bss: u64,
    /// `.uninit`, statics left uninitialised (B).
    pub uninit: u64,
}

impl Sizes {
    /// Bytes of flash: vector table, code, constants, `.data`'s initial
    /// values.
    pub fn flash(&self) -> u64 {
        self.vector_table + self.text + self.rodata + self.data
    }
    /// Bytes of static RAM (the stack takes the rest).
    pub fn ram(&self) -> u64 {
        self.data + self.bss + self.uninit
    }
}

impl Sizes {
    /// The sizes in the output of `arm-none-eabi-size -A` (lines of
    /// section name and size; other sections and lines are ignored).
    pub fn parse(text: &str) -> Sizes {
        let mut s = Sizes::default();
        for line in text.lines() {
            let mut it = line.split_whitespace();
            let (Some(name), Some(size)) = (it.next(), it.next().and_then(|v| v.parse().ok()))
            else {
                continue;
            };
            match name {
                ".vector_table" => s.vector_table = size,
                ".text" => s.text = size,
                ".rodata" => s.rodata = size,
                ".data" => s.data = size,
                ".bss" => s.bss = size,
                ".uninit" => s.uninit = size,
                _ => {}
            }
        }
        s
    }
}

/// Min, median and max.
#[derive(Debug, Clone, Copy, Default)]
pub struct Spread {
    /// Number of values.
    pub n: usize,
    /// The smallest.
    pub min: f64,
    /// The median (the upper one of an even count).
    pub median: f64,
    /// The largest.
    pub max: f64,
}

/// The spread of `values` (all zero when there is none).
pub fn spread(values: &[f64]) -> Spread {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Spread {
        n: v.len(),
        min: v.first().copied().unwrap_or(0.0),
        median: v.get(v.len() / 2).copied().unwrap_or(0.0),
        max: v.last().copied().unwrap_or(0.0),
    }
}

/// What the firmware wrote to `pil-target.txt`.
#[derive(Debug, Clone, Default)]
pub struct TargetFacts {
    /// The step counter's rate (Hz).
    pub ticks_per_second: u64,
    /// What the step counter counts (`systick`).
    pub step_counter: String,
    /// Ticks of reading the counter back to back.
    pub cycles_read_overhead: u32,
    /// Stack of one controller step below its caller (B).
    pub step_stack_bytes: u64,
    /// The whole firmware's stack high-water mark (B).
    pub stack_high_water_bytes: u64,
    /// The stack region (B).
    pub stack_region_bytes: u64,
    /// Bytes the UART receiver lost.
    pub rx_overruns: u64,
}

impl TargetFacts {
    /// The `key=value` lines of `pil-target.txt` (unknown keys and lines
    /// ignored, an unreadable number taken as 0).
    pub fn parse(text: &str) -> TargetFacts {
        let mut f = TargetFacts::default();
        for line in text.lines() {
            let Some((k, v)) = line.split_once('=') else {
                continue;
            };
            let n: u64 = v.trim().parse().unwrap_or(0);
            match k {
                "ticks_per_second" => f.ticks_per_second = n,
                "step_counter" => f.step_counter = v.trim().to_string(),
                "cycles_read_overhead" => f.cycles_read_overhead = u32::try_from(n).unwrap_or(0),
                "step_stack_bytes" => f.step_stack_bytes = n,
                "stack_high_water_bytes" => f.stack_high_water_bytes = n,
                "stack_region_bytes" => f.stack_region_bytes = n,
                "rx_overruns" => f.rx_overruns = n,
                _ => {}
            }
        }
        f
    }
}

/// One controller's PIL run (a scenario, possibly a sample-time variant).
pub struct RunRecord {
    /// The run id.
    pub id: RunId,
    /// The sample time (s).
    pub ts: f64,
    /// Instructions per step over the scenario.
    pub steps: Spread,
    /// Instructions per step over the stress states (first run of an id).
    pub stress: Option<Spread>,
    /// The stress pass repeated with the same states gave the same counts.
    pub deterministic: Option<bool>,
    /// The host's link statistics.
    pub stats: LinkStats,
    /// What the firmware reported.
    pub facts: TargetFacts,
    /// Per-sample agreement with `cargo xtask sil --scalar f32`.
    pub agreement: Agreement,
    /// Wall-clock time of the run (boot to the last reply).
    pub wall: Duration,
}

impl RunRecord {
    /// The most instructions of a step, over the scenario and the stress
    /// states.
    pub fn worst(&self) -> f64 {
        self.stress
            .map_or(self.steps.max, |s| s.max.max(self.steps.max))
    }
}

/// How the PIL log agrees with the host's direct `f32` run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Agreement {
    /// Samples compared (the shorter log's).
    pub samples: usize,
    /// Samples whose q (every joint) is bit-identical.
    pub identical: usize,
    /// Largest |q difference| (rad).
    pub max_abs_q: f64,
    /// Largest |torque difference| (N m).
    pub max_abs_u: f64,
}

/// How `pil` agrees with `sil`, sample by sample.
pub fn agreement<const N: usize>(pil: &Log<N>, sil: &Log<N>) -> Agreement {
    let mut a = Agreement {
        samples: pil.rows.len().min(sil.rows.len()),
        ..Agreement::default()
    };
    for (p, s) in pil.rows.iter().zip(&sil.rows) {
        let mut same = true;
        for j in 0..N {
            let dq = (p.q[j] - s.q[j]).abs();
            let du = (p.u[j] - s.u[j]).abs();
            a.max_abs_q = a.max_abs_q.max(dq);
            a.max_abs_u = a.max_abs_u.max(du);
            same &= p.q[j].to_bits() == s.q[j].to_bits();
        }
        a.identical += usize::from(same);
    }
    a
}

impl RunRecord {
    /// The terminal's one-line summary of the run.
    pub fn line(&self) -> String {
        let r = self;
        format!(
        "pil {} (Ts {} ms): {} steps, instructions min/median/max {:.0}/{:.0}/{:.0}; q bit-identical to the host's SIL run in {}/{} samples (max |dq| {:.3e} rad); {:.1} s",
        r.id,
        r.ts * 1e3,
        r.steps.n,
        r.steps.min,
        r.steps.median,
        r.steps.max,
        r.agreement.identical,
        r.agreement.samples,
        r.agreement.max_abs_q,
        r.wall.as_secs_f64()
        )
    }
}

/// Share (%) of a 1 ms period that `insns` instructions take at the
/// target's real core clock, for 1 and 3 cycles per instruction.
fn period_share(target: &Target<'_>, insns: f64) -> (f64, f64) {
    let one = insns / target.clock_hz / 1e-3 * 100.0;
    (one, 3.0 * one)
}

/// The PIL sections of `report.md`: the target timing (instruction
/// counts of the scenario and the stress states, the budget), the
/// agreement with the host run, the firmware's size and stack.
pub fn report_sections(target: &Target<'_>, records: &[RunRecord], firmware: &Firmware) -> String {
    let mut md = String::from("\n## Target timing (PIL)\n\n");
    let (clock_hz, clock) = (target.clock_hz, target.clock);
    let budget = target.step_budget;
    let (icount, stress) = (target.icount_shift, target.stress_states);
    let (scalar, slow) = if target.fixed {
        (
            "Q32.32 fixed point, integer arithmetic only (`--scalar fixed`)",
            "A Cortex-M needs at least one cycle per instruction, more for loads, taken \
             branches, long multiplies and flash wait states",
        )
    } else if target.has_fpu {
        (
            "f32 in the FPU",
            "A Cortex-M4F needs at least one cycle per instruction, more for loads, taken \
             branches, `vdiv.f32`/`vsqrt.f32` (14 cycles) and flash wait states",
        )
    } else {
        (
            "f32 in software: no FPU, the compiler's IEEE single-precision routines",
            "A Cortex-M3 needs at least one cycle per instruction, more for loads, taken \
             branches, the long multiplies and divides of the soft-float routines and \
             flash wait states",
        )
    };
    md.push_str(&format!(
        "The firmware on QEMU `{}` ({}, {scalar}; QEMU's model of the chip, not silicon), \
         `-icount shift={icount}`: \
         the counts are **instructions executed** by one `Controller::step` (SysTick ticks \
         at {} MHz x 1e3 / ({} x 2^{icount}), rounded, less the {} ticks of reading the counter), not CPU cycles. \
         {slow}; the share of \
         the 1 ms period at {clock} is given for 1 and for 3 cycles per instruction. \
         Stress: {stress} seeded random states (|q| < 4, |q'| < 16, |qd''| < 64), \
         run twice. Budget: {budget:.0} instructions.\n\n",
        target.machine,
        target.chip,
        target.systick_hz / 1e6,
        target.systick_hz / 1e6,
        records.first().map_or(0, |r| r.facts.cycles_read_overhead)
    ));
    md.push_str(&format!("| run id | Ts (ms) | steps | min | median | max | stress min | stress median | stress max | stress repeatable | 1 ms at {:.0} MHz (1-3 CPI) | within budget |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n", clock_hz / 1e6));
    for r in records {
        let worst = r.worst();
        let (lo, hi) = period_share(target, worst);
        let (smin, smed, smax) = r.stress.map_or(("-".into(), "-".into(), "-".into()), |s| {
            (
                format!("{:.0}", s.min),
                format!("{:.0}", s.median),
                format!("{:.0}", s.max),
            )
        });
        md.push_str(&format!(
            "| `{}` | {} | {} | {:.0} | {:.0} | {:.0} | {smin} | {smed} | {smax} | {} | {lo:.2} %-{hi:.2} % | {} |\n",
            r.id,
            r.ts * 1e3,
            r.steps.n,
            r.steps.min,
            r.steps.median,
            r.steps.max,
            r.deterministic.map_or("-", |d| if d { "yes" } else { "**no**" }),
            if worst <= budget { "yes" } else { "**no**" },
        ));
    }
    md.push_str(if target.fixed {
        "\n## PIL against the host Q32 run\n\nPer sample, the PIL log against the host's `Q32` controller behind the firmware's `f32` boundary (`controller_core::real::F32Boundary`; same scenario, same controller, stepped directly on the host).\n"
    } else {
        "\n## PIL against the host f32 run\n\nPer sample, the PIL log against `cargo xtask sil --scalar f32` (same scenario, same controller, stepped directly on the host).\n"
    });
    md.push_str("\n\n| run id | Ts (ms) | samples | q bit-identical | max abs q difference (rad) | max abs torque difference (N m) | replies missing | round trip median / p99 / max (ms) | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in records {
        let rtt = r.stats.latency.map_or("-".into(), |l| {
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            format!("{:.3} / {:.3} / {:.3}", ms(l.median), ms(l.p99), ms(l.max))
        });
        md.push_str(&format!(
            "| `{}` | {} | {} | {} | {:.3e} | {:.3e} | {} | {rtt} | {:.1} |\n",
            r.id,
            r.ts * 1e3,
            r.agreement.samples,
            r.agreement.identical,
            r.agreement.max_abs_q,
            r.agreement.max_abs_u,
            r.stats.replies_missing,
            r.wall.as_secs_f64(),
        ));
    }
    md.push_str("\nThe bridge carries the torque, s, the observer estimate and the two gains back (the telemetry extension, docs/protocol.md 9.1): the CSV's columns, the observer error and the gain figures are the firmware controller's.\n");
    md.push_str(&firmware_section(target, firmware, records));
    md
}

/// The PIL entries of `metrics.json` (under `runner`).
pub fn json(target: &Target<'_>, records: &[RunRecord], sizes: Sizes) -> serde_json::Value {
    let runs: Vec<serde_json::Value> = records
        .iter()
        .map(|r| {
            serde_json::json!({
                "controller": r.id.as_str(),
                "ts": r.ts,
                "instructions": {"n": r.steps.n, "min": r.steps.min, "median": r.steps.median, "max": r.steps.max},
                "stress_instructions": r.stress.map(|s| serde_json::json!({"n": s.n, "min": s.min, "median": s.median, "max": s.max})),
                "stress_repeatable": r.deterministic,
                "q_bit_identical_samples": r.agreement.identical,
                "samples": r.agreement.samples,
                "max_abs_q_difference": r.agreement.max_abs_q,
                "max_abs_torque_difference": r.agreement.max_abs_u,
                "replies_missing": r.stats.replies_missing,
                "step_stack_bytes": r.facts.step_stack_bytes,
                "stack_high_water_bytes": r.facts.stack_high_water_bytes,
                "rx_overruns": r.facts.rx_overruns,
            })
        })
        .collect();
    let s = sizes;
    serde_json::json!({
        "pil": {
            "board": target.machine,
            "icount_shift": target.icount_shift,
            "flash_bytes": s.flash(),
            "ram_bytes": s.ram(),
            "runs": runs,
        }
    })
}

/// The "Firmware size and stack" section.
fn firmware_section(target: &Target<'_>, firmware: &Firmware, records: &[RunRecord]) -> String {
    let mut md = String::from("\n## Firmware size and stack\n\n");
    let (flash_total, ram_total) = target.memory;
    match &firmware.sizes {
        Ok(s) => md.push_str(&format!(
            "`arm-none-eabi-size -A {}` ({}): flash {} B (vector table {}, .text {}, .rodata {}, .data {}) of {} KiB; static RAM {} B (.data {}, .bss {}, .uninit {}) of {} KiB.\n\n",
            firmware.elf, target.machine, s.flash(), s.vector_table, s.text, s.rodata, s.data, flash_total >> 10, s.ram(), s.data, s.bss, s.uninit, ram_total >> 10
        )),
        Err(e) => md.push_str(&format!("sizes not available: {e}\n\n")),
    }
    match firmware.vsqrt {
        Some(n) => md.push_str(&format!("`vsqrt.f32` instructions in the ELF: {n}.\n\n")),
        None => md.push_str("`arm-none-eabi-objdump` not available: `vsqrt.f32` not checked.\n\n"),
    }
    md.push_str("Stack (painted with a pattern; the deepest word overwritten): one controller step below its caller, measured at boot, and the whole firmware's high-water mark at the end of the run.\n\n| run id | Ts (ms) | step stack (B) | high-water (B) | stack region (B) | rx overruns |\n|---|---|---|---|---|---|\n");
    for r in records {
        md.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            r.id,
            r.ts * 1e3,
            r.facts.step_stack_bytes,
            r.facts.stack_high_water_bytes,
            r.facts.stack_region_bytes,
            r.facts.rx_overruns
        ));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use plant_sim::log::Sample;

    #[test]
    fn sizes_are_read_from_size_dash_a_and_sum_to_flash_and_ram() {
        // The shape of `arm-none-eabi-size -A` (header, sections, total).
        let text = "ofastsmc-firmware  :\n\
                    section            size        addr\n\
                    .vector_table      1024           0\n\
                    .text             60000        1024\n\
                    .rodata            9000       61024\n\
                    .data                16   536870912\n\
                    .bss                200   536870928\n\
                    .uninit              88   536871128\n\
                    .defmt                5           0\n\
                    Total             70333\n";
        let s = Sizes::parse(text);
        assert_eq!(s.flash(), 1024 + 60000 + 9000 + 16);
        assert_eq!(s.ram(), 16 + 200 + 88);
        assert_eq!(Sizes::parse("no sizes here").flash(), 0);
    }

    #[test]
    fn target_facts_read_known_keys_and_ignore_the_rest() {
        let f = TargetFacts::parse(
            "ticks_per_second=25000000\nstep_counter=systick\ncycles_read_overhead=12\n\
             step_stack_bytes=432\nunknown=7\nnot a pair\nrx_overruns=x\n",
        );
        assert_eq!(f.ticks_per_second, 25_000_000);
        assert_eq!(f.step_counter, "systick");
        assert_eq!(f.cycles_read_overhead, 12);
        assert_eq!(f.step_stack_bytes, 432);
        assert_eq!(f.rx_overruns, 0);
    }

    #[test]
    fn spread_gives_min_upper_median_and_max() {
        let s = spread(&[5.0, 1.0, 4.0, 2.0]);
        assert_eq!((s.n, s.min, s.median, s.max), (4, 1.0, 4.0, 5.0));
        let e = spread(&[]);
        assert_eq!((e.n, e.min, e.median, e.max), (0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn agreement_counts_bit_identical_samples_and_the_largest_differences() {
        let log = |q: [f64; 2], u: f64| Log {
            controller: "c".into(),
            rows: vec![
                Sample::default(),
                Sample {
                    q,
                    u: [u, 0.0],
                    ..Sample::default()
                },
            ],
        };
        let a = agreement(&log([1.0, 2.0], 3.0), &log([1.0, 2.0], 3.0));
        assert_eq!((a.samples, a.identical), (2, 2));
        let a = agreement(&log([1.0, 2.5], 3.25), &log([1.0, 2.0], 3.0));
        assert_eq!((a.samples, a.identical), (2, 1));
        assert_eq!((a.max_abs_q, a.max_abs_u), (0.5, 0.25));
        // -0.0 equals 0.0 but is not the same bits.
        let a = agreement(&log([-0.0, 0.0], 0.0), &log([0.0, 0.0], 0.0));
        assert_eq!((a.identical, a.max_abs_q), (1, 0.0));
    }
}
