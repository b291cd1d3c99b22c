//! `cargo xtask pil`: processor in the loop. The firmware (`firmware/`)
//! runs on an emulated board (`crate::qemu`: QEMU's `mps2-an386`,
//! `netduinoplus2` (an STM32F405) or the Cortex-M3 `mps2-an385`, `f32` in
//! software there); the host simulates the arm and
//! steps the controller over the emulated UART through the `hil-bridge`
//! protocol; the outputs are those of `cargo xtask sil`, plus the
//! controller's step cost counted on the target, the firmware's size and
//! stack, and the agreement with the host's `f32` run.
//!
//! Timing: QEMU runs with `-icount shift=ICOUNT_SHIFT`: each instruction
//! advances virtual time by `2^ICOUNT_SHIFT` ns, and SysTick counts the
//! board's processor clock (25 or 168 MHz) on that time, so a SysTick
//! difference is `instructions * 2^ICOUNT_SHIFT * f / 1e9` ticks. The firmware puts the
//! SysTick difference around each step into `Command.step_cycles`;
//! [`crate::pil_counts`] converts it back to instructions.
//!
//! This module is the runner; the firmware's build is
//! [`crate::firmware_build`], QEMU's boot and the link [`crate::pil_boot`],
//! and the report's sections [`repro::pil`].

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use controller_core::real::{F32Boundary, Q32};
use controller_core::Controller;
use hil_bridge::host::{BridgeConfig, BridgeController};
use plant_sim::{run, AnyScenario, ArmKind, ArmModel, Log, Puma560, RunId, Scenario};
use repro::pil::{agreement, spread, Firmware, RunRecord, Target};

use crate::firmware_build::build_firmware_for;
pub use crate::firmware_build::{check_arm_build, check_firmware};
use crate::firmware_build::{sizes, vsqrt_count};
pub use crate::pil_boot::Link;
use crate::pil_boot::{board_args, check_firmware_params, controller_id, decode_log, param_set};
use crate::pil_counts::{instructions, read_facts, stress_states, STRESS_STATES};
use crate::qemu::{firmware_dir, qemu_available, Board, ICOUNT_SHIFT, QEMU_MISSING};
use crate::sil::{self, Runner};
use crate::Scalar;

/// The worst-case step budget on `board` for `arm`, instructions: for the
/// 2-link arm the Cortex-M4F's 2 500 of issue 3, on the Cortex-M3 the
/// 5 000 that issue 15 sets for the fixed-point `ofastsmc-digital`
/// (soft-float `f32` is not expected to meet it, and the report says so);
/// for the 6-joint PUMA 560 (Cortex-M4F only) the 15 000 of issue 16
/// (under 10 % of a 1 ms period at 168 MHz).
pub fn step_budget(board: Board, arm: ArmKind) -> f64 {
    match (arm, board.has_fpu()) {
        (ArmKind::Planar2, true) => 2500.0,
        (ArmKind::Planar2, false) => 5000.0,
        (ArmKind::Puma560, _) => 15000.0,
    }
}
/// How long one step waits for its `Command` before the bridge re-sends the
/// same `Sample` (lockstep, below): far above the round trip (median 1-5 ms,
/// up to 886 ms measured while five other sessions built on this 2-core
/// machine), so that re-sends are rare. In lockstep no wait changes a
/// result: a missing reply is re-asked for, never held.
const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

/// Options of `cargo xtask pil`.
pub struct Options {
    pub board: Board,
    pub link: Link,
    /// `f32` or `fixed` (the firmware's `scalar-fixed`).
    pub scalar: Scalar,
    pub scenario: PathBuf,
    pub controllers: Vec<RunId>,
    pub out: PathBuf,
}

/// The host run a PIL run must equal bit for bit: `cargo xtask sil
/// --scalar f32`, or for `fixed` the `Q32` controller behind the same `f32`
/// boundary as the firmware's (`F32Boundary`: the wire's `f32` samples and
/// torques, converted by integer operations).
fn host_reference<const N: usize, A: ArmModel<N>>(
    sc: &Scenario<N, A>,
    id: RunId,
    scalar: Scalar,
) -> Result<Log<N>, String> {
    if scalar != Scalar::Fixed {
        return sil::simulate(sc, id, Scalar::F32).map(|(log, _)| log);
    }
    let c = sc.controller::<Q32>(id).map_err(|e| e.to_string())?;
    let mut c = F32Boundary::new(c);
    Ok(match run(&sc.plant_setup(), &mut c, id.as_str()) {
        Ok(log) => log,
        Err((log, _)) => log,
    })
}

/// The `cargo xtask pil` runner.
struct Pil {
    board: Board,
    /// The arm the firmware was built for (the scenario's).
    arm: ArmKind,
    link: Link,
    scalar: Scalar,
    elf: PathBuf,
    out: PathBuf,
    records: Vec<RunRecord>,
}

impl Pil {
    /// The target as the report states it.
    fn target(&self) -> Target<'_> {
        let (clock_hz, clock) = self.board.target_clock();
        Target {
            machine: self.board.machine(),
            chip: self.board.chip(),
            systick_hz: self.board.systick_hz(),
            clock_hz,
            clock,
            has_fpu: self.board.has_fpu(),
            memory: self.board.memory(),
            icount_shift: ICOUNT_SHIFT,
            step_budget: step_budget(self.board, self.arm),
            stress_states: STRESS_STATES,
            fixed: self.scalar == Scalar::Fixed,
        }
    }

    /// Refuses a scalar other than the firmware's.
    fn check_scalar(&self, scalar: Scalar) -> Result<(), String> {
        if scalar == self.scalar {
            Ok(())
        } else {
            Err(format!(
                "the firmware was built for {}, not {}",
                self.scalar.as_str(),
                scalar.as_str()
            ))
        }
    }

    /// Refuses a scenario of another arm than the firmware's.
    fn check_arm(&self, arm: ArmKind) -> Result<(), String> {
        if arm == self.arm {
            Ok(())
        } else {
            Err(format!(
                "the firmware was built for the {} arm, the scenario is of the {} arm",
                self.arm.name(),
                arm.name()
            ))
        }
    }

    fn run_one<const N: usize, A: ArmModel<N>>(
        &mut self,
        sc: &Scenario<N, A>,
        id: RunId,
    ) -> Result<(Log<N>, Option<String>), String> {
        self.check_arm(A::KIND)?;
        let cid = controller_id(id)?;
        check_firmware_params(sc, id)?;
        let (ts_us, set) = param_set(sc.timing.ts)?;
        let stress = !self.records.iter().any(|r| r.id == id);
        let dir = self.out.join("pil").join(format!("{id}_ts{ts_us}us"));
        fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let _ = fs::remove_file(dir.join("pil-target.txt"));

        let started = Instant::now();
        let board = board_args(&sc.board.board::<f32>());
        let (mut qemu, transport) =
            crate::pil_boot::boot(self.board, self.link, &self.elf, &dir, id, ts_us, &board)?;
        let mut config = BridgeConfig::new(cid, set, ts_us);
        config.reply_timeout = REPLY_TIMEOUT;
        config.request_timeout = Duration::from_millis(500);
        // Lockstep: each step waits for its own Command (re-sending the
        // Sample), so the run does not depend on the machine's load; 30 s
        // without an answer means QEMU is dead.
        config.lockstep = Some(Duration::from_secs(30));
        // tau_hat and the gains for the CSV (docs/protocol.md 9.1).
        config.telemetry = true;
        let mut bridge = BridgeController::connect(transport, config)
            .map_err(|e| format!("{id}: connecting to the firmware: {e}"))?;

        let result = run(&sc.plant_setup(), &mut bridge, id.as_str());
        let scenario_steps = bridge.step_cycles().len();
        let stats = bridge.stats();

        // The stress pass, twice over the same states: the counts must
        // repeat exactly.
        let mut stress_counts: Vec<Vec<u32>> = Vec::new();
        if stress {
            let states = stress_states::<N>(STRESS_STATES);
            for _ in 0..2 {
                // Disarm first: an `Arm` while armed does not reset the
                // controller, and each pass must start from the initial
                // state.
                bridge
                    .disarm()
                    .map_err(|e| format!("{id}: disarming for the stress pass: {e}"))?;
                bridge
                    .arm()
                    .map_err(|e| format!("{id}: re-arming for the stress pass: {e}"))?;
                let before = bridge.step_cycles().len();
                for s in &states {
                    let _ = bridge.step(s);
                }
                stress_counts.push(
                    bridge
                        .step_cycles()
                        .get(before..)
                        .unwrap_or_default()
                        .to_vec(),
                );
            }
        }
        bridge
            .disarm()
            .map_err(|e| format!("{id}: disarming: {e}"))?;
        // The firmware writes its report when it leaves Armed, before it
        // reads the next frame: the Ping's answer comes after the report.
        bridge.ping().map_err(|e| format!("{id}: ping: {e}"))?;
        if let Some(status) = qemu.exited() {
            return Err(format!(
                "{id}: the firmware exited during the run ({status}); see {}",
                dir.display()
            ));
        }
        let cycles = bridge.step_cycles().to_vec();
        drop(bridge);
        drop(qemu);
        let wall = started.elapsed();
        decode_log(&self.elf, &dir);

        let facts = read_facts(&dir.join("pil-target.txt"))?;
        // The counts are instructions only if the step counter is SysTick
        // on the clock the conversion assumes.
        let hz = self.board.systick_hz();
        if facts.step_counter != "systick" || facts.ticks_per_second as f64 != hz {
            return Err(format!(
                "{id}: the firmware counts steps in '{}' at {} Hz; on QEMU {} it must be SysTick ticks at {hz} Hz",
                facts.step_counter,
                facts.ticks_per_second,
                self.board.machine()
            ));
        }
        let counts: String = cycles
            .iter()
            .map(|&t| format!("{}\n", instructions(t, facts.cycles_read_overhead, hz)))
            .collect();
        let counts_path = dir.join("step_instructions.txt");
        fs::write(&counts_path, counts).map_err(|e| format!("{}: {e}", counts_path.display()))?;
        let insns = |c: &[u32]| -> Vec<f64> {
            c.iter()
                .map(|&t| instructions(t, facts.cycles_read_overhead, hz) as f64)
                .collect()
        };
        let steps = spread(&insns(cycles.get(..scenario_steps).unwrap_or_default()));
        let (stress_spread, deterministic) = match stress_counts.as_slice() {
            [a, b] => (
                Some(spread(&insns(a))),
                Some(insns(a) == insns(b) && a.len() == STRESS_STATES),
            ),
            _ => (None, None),
        };
        let (log, diverged) = match result {
            Ok(log) => (log, None),
            Err((log, e)) => (log, Some(e.to_string())),
        };
        let sil_log = host_reference(sc, id, self.scalar)?;
        let record = RunRecord {
            id,
            ts: sc.timing.ts,
            steps,
            stress: stress_spread,
            deterministic,
            stats,
            facts,
            agreement: agreement(&log, &sil_log),
            wall,
        };
        println!("{}", record.line());
        self.records.push(record);
        Ok((log, diverged))
    }
}

impl Runner for Pil {
    fn check(&self, sc: &Scenario) -> Result<(), String> {
        self.check_arm(ArmKind::Planar2)?;
        param_set(sc.timing.ts).map(drop)
    }

    fn check_puma560(&self, sc: &Scenario<6, Puma560>) -> Result<(), String> {
        self.check_arm(ArmKind::Puma560)?;
        param_set(sc.timing.ts).map(drop)
    }

    fn simulate_puma560(
        &mut self,
        sc: &Scenario<6, Puma560>,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log<6>, Option<String>), String> {
        self.check_scalar(scalar)?;
        self.run_one(sc, id)
    }

    fn set_output_dir(&mut self, dir: &Path) {
        self.out = dir.to_path_buf();
    }

    fn simulate(
        &mut self,
        sc: &Scenario,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log, Option<String>), String> {
        self.check_scalar(scalar)?;
        self.run_one(sc, id)
    }

    fn command(&self, scenario: &str, ids: &str, _scalar: Scalar) -> String {
        format!("cargo xtask pil --scenario {scenario} --controllers {ids}")
    }

    fn report_sections(&self) -> String {
        let elf = self.elf.strip_prefix(firmware_dir()).unwrap_or(&self.elf);
        let firmware = Firmware {
            elf: elf.display().to_string(),
            sizes: sizes(&self.elf),
            vsqrt: vsqrt_count(&self.elf),
        };
        repro::pil::report_sections(&self.target(), &self.records, &firmware)
    }

    fn json(&self) -> Option<serde_json::Value> {
        let s = sizes(&self.elf).unwrap_or_default();
        Some(repro::pil::json(&self.target(), &self.records, s))
    }
}

/// `cargo xtask pil`.
pub fn main(opts: &Options) -> Result<(), String> {
    // The arm decides the firmware's build: read it, and refuse a
    // combination the firmware does not build, before anything else.
    let arm = AnyScenario::load(&opts.scenario)
        .map_err(|e| e.to_string())?
        .arm();
    check_arm_build(opts.board, opts.scalar, arm)?;
    if !qemu_available() {
        return Err(QEMU_MISSING.into());
    }
    if !opts.board.has_uart() && opts.link == Link::Uart {
        return Err(format!(
            "--board {}: the firmware has no UART driver for this board; use --link semihosting",
            opts.board.machine()
        ));
    }
    let elf = build_firmware_for(opts.board, opts.scalar, arm)?;
    // `f32_math::sqrt`'s `vsqrt.f32` is for hard-float targets only; on a
    // core without an FPU it would fault.
    let vsqrt = vsqrt_count(&elf);
    if let (false, Some(n @ 1..)) = (opts.board.has_fpu(), vsqrt) {
        return Err(format!(
            "the {} firmware has {n} vsqrt.f32 instructions, but its core has no FPU",
            opts.board.machine()
        ));
    }
    let mut pil = Pil {
        board: opts.board,
        arm,
        link: opts.link,
        scalar: opts.scalar,
        elf: elf.clone(),
        out: opts.out.clone(),
        records: Vec::new(),
    };
    let started = Instant::now();
    sil::run_and_report(
        &sil::Options {
            scenario: opts.scenario.clone(),
            controllers: opts.controllers.clone(),
            scalar: opts.scalar,
            out: opts.out.clone(),
        },
        &mut pil,
    )?;
    let s = sizes(&elf)?;
    println!(
        "firmware ({}): flash {} B, static RAM {} B; vsqrt.f32 instructions: {}",
        opts.board.machine(),
        s.flash(),
        s.ram(),
        vsqrt.map_or("not checked".into(), |n| n.to_string())
    );
    for r in &pil.records {
        println!(
            "  {} Ts {} ms: step stack {} B, high-water {} B of {} B",
            r.id,
            r.ts * 1e3,
            r.facts.step_stack_bytes,
            r.facts.stack_high_water_bytes,
            r.facts.stack_region_bytes
        );
    }
    println!("pil: {:.1} s", started.elapsed().as_secs_f64());
    let names = |f: &dyn Fn(&RunRecord) -> bool| -> Vec<String> {
        pil.records
            .iter()
            .filter(|r| f(r))
            .map(|r| format!("{} (Ts {} ms)", r.id, r.ts * 1e3))
            .collect()
    };
    // The budget fails the run where it is a requirement (a core with an
    // FPU); on the Cortex-M3 soft-float `f32` is not expected to meet the
    // fixed-point budget: the report's table says "no" and the run goes on.
    let budget = step_budget(pil.board, pil.arm);
    let over = names(&|r| r.worst() > budget);
    if pil.board.has_fpu() && !over.is_empty() {
        return Err(format!(
            "a step took more than the budget of {budget:.0} instructions: {}",
            over.join(", ")
        ));
    }
    let unrepeatable = names(&|r| r.deterministic == Some(false));
    if !unrepeatable.is_empty() {
        return Err(format!(
            "step counts did not repeat over the same states: {}",
            unrepeatable.join(", ")
        ));
    }
    // Over a fault-free link the run is the host's f32 run bit for bit
    // (docs/protocol.md section 6.1); anything else is a defect.
    let differ = names(&|r| r.agreement.identical != r.agreement.samples);
    if !differ.is_empty() {
        return Err(format!(
            "the PIL run differs from the host's SIL run: {}",
            differ.join(", ")
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_budget_is_the_issues_for_the_arm_and_the_core() {
        assert_eq!(step_budget(Board::Mps2An386, ArmKind::Planar2), 2500.0);
        assert_eq!(step_budget(Board::Netduinoplus2, ArmKind::Planar2), 2500.0);
        assert_eq!(step_budget(Board::Mps2An385, ArmKind::Planar2), 5000.0);
        // Issue 16: N = 6 on the Cortex-M4F.
        assert_eq!(step_budget(Board::Mps2An386, ArmKind::Puma560), 15000.0);
    }

    #[test]
    fn only_the_m4f_f32_build_of_the_puma560_is_accepted() {
        assert!(check_arm_build(Board::Mps2An386, Scalar::F32, ArmKind::Puma560).is_ok());
        for board in [Board::Netduinoplus2, Board::Mps2An385] {
            let e = check_arm_build(board, Scalar::F32, ArmKind::Puma560).unwrap_err();
            assert!(
                e.starts_with(&format!("--board {}:", board.machine())),
                "{e}"
            );
        }
        let e = check_arm_build(Board::Mps2An386, Scalar::Fixed, ArmKind::Puma560).unwrap_err();
        assert!(e.starts_with("--scalar fixed:"), "{e}");
        // The 2-link arm: every board and scalar, as before.
        for board in Board::ALL {
            assert!(check_arm_build(board, Scalar::Fixed, ArmKind::Planar2).is_ok());
        }
    }
}
