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
//! SysTick difference around each step into `Command.step_cycles`; this
//! module converts it back to instructions.

use std::fs;
use std::io::Read as _;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use controller_core::real::{F32Boundary, Q32};
use controller_core::{AgitsmcParams, Controller, OfastsmcParams, Planar2Dof, StepInput};
use hil_bridge::host::{
    BridgeConfig, BridgeController, FifoTransport, LinkStats, TcpTransport, Transport,
};
use hil_bridge::ControllerId;
use nalgebra::Vector2;
use plant_sim::{run, Log, RunId, Scenario};

use crate::qemu::{self, Board, Launch, Qemu, Serial, ICOUNT_SHIFT, WATCHDOG_OFF};
use crate::sil::{self, Runner};
use crate::Scalar;

/// The worst-case step budget on `board`, instructions: the Cortex-M4F's
/// 2 500 of issue 3; on the Cortex-M3 the 5 000 that issue 15 sets for
/// the fixed-point `ofastsmc-digital` (soft-float `f32` is not expected to
/// meet it, and the report says so).
fn step_budget(board: Board) -> f64 {
    if board.has_fpu() {
        2500.0
    } else {
        5000.0
    }
}
/// Random states per controller in the stress pass.
const STRESS_STATES: usize = 2000;
/// Seed of the stress states.
const STRESS_SEED: u64 = 0x0FA5_75AC;
/// Longest wait for QEMU to connect to the host's socket (or open its
/// named pipes): 60 s, because a QEMU pinned to a CPU that other jobs
/// saturated was seen not to get there within 20 s (load average 15).
const CONNECT_TIMEOUT: Duration = Duration::from_secs(60);
/// How long one step waits for its `Command` before the bridge re-sends the
/// same `Sample` (lockstep, below): far above the round trip (median 1-5 ms,
/// up to 886 ms measured while five other sessions built on this 2-core
/// machine), so that re-sends are rare. In lockstep no wait changes a
/// result: a missing reply is re-asked for, never held.
const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

/// The firmware's link to the host in a PIL run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Link {
    /// The board's UART: its interrupt-driven driver, as on a board; QEMU
    /// hands each byte from one thread to the other.
    Uart,
    /// Whole frames through two named pipes over semihosting
    /// (`firmware/src/link.rs`): the same device and step code, not the UART
    /// driver; QEMU stands still while the firmware waits.
    Semihosting,
}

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

use qemu::{firmware_dir, qemu_available, QEMU_MISSING};

/// Runs cargo in `firmware/` for `board`'s target triple and CPU, warnings
/// denied, with the target directory `firmware/<target_dir>`.
fn firmware_cargo_in(
    board: Board,
    what: &str,
    args: &[&str],
    target_dir: &str,
) -> Result<(), String> {
    let dir = firmware_dir();
    println!("==> {what}");
    // `--target` goes before a `--`: after it, it would reach rustc for
    // every crate, build scripts included, instead of cargo.
    let split = args.iter().position(|&a| a == "--").unwrap_or(args.len());
    let (cargo_args, tool_args) = args.split_at(split);
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(&dir)
        .args(cargo_args)
        .args(["--target", board.target()])
        .args(tool_args)
        .env("CARGO_TARGET_DIR", dir.join(target_dir))
        .env_remove("RUSTFLAGS")
        .env(
            "CARGO_ENCODED_RUSTFLAGS",
            format!(
                "-Dwarnings\x1f-Clink-arg=-Tlink.x\x1f-Clink-arg=-Tdefmt.x\x1f-Ctarget-cpu={}",
                board.target_cpu()
            ),
        )
        .status()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// Builds the firmware for `board` in release for the target, warnings
/// denied, with the controllers in `scalar` (`f32`, or `Q32` with the
/// firmware's `scalar-fixed` feature); returns the ELF path.
pub fn build_firmware(board: Board, scalar: Scalar) -> Result<PathBuf, String> {
    let features = match scalar {
        Scalar::Fixed => format!("{},scalar-fixed", board.feature()),
        _ => board.feature().to_string(),
    };
    firmware_cargo_in(
        board,
        &format!(
            "cargo build --release (firmware for {}, {})",
            board.machine(),
            board.target()
        ),
        &[
            "build",
            "--release",
            "--no-default-features",
            "--features",
            &features,
            "--bin",
            "ofastsmc-firmware",
        ],
        board.target_dir(),
    )?;
    Ok(board.elf())
}

/// The firmware's own checks (it is outside the workspace): `cargo fmt
/// --check`, clippy with warnings denied, the release build, and the
/// link-time proofs that the controllers and the whole firmware have no
/// panic path (`firmware/README.md`, "No panic path").
pub fn check_firmware() -> Result<(), String> {
    let dir = firmware_dir();
    println!("==> cargo fmt --check (firmware)");
    let fmt = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(&dir)
        .args(["fmt", "--", "--check"])
        .status()
        .map_err(|e| format!("cargo fmt (firmware): {e}"))?;
    if !fmt.success() {
        return Err(format!("cargo fmt --check (firmware) failed ({fmt})"));
    }
    for board in Board::ALL {
        let features = format!("{},no-panic-proof", board.feature());
        firmware_cargo_in(
            board,
            &format!(
                "cargo clippy (firmware for {}, warnings denied)",
                board.machine()
            ),
            &[
                "clippy",
                "--release",
                "--bins",
                "--no-default-features",
                "--features",
                &features,
                "--",
                "-D",
                "warnings",
            ],
            board.target_dir(),
        )?;
        build_firmware(board, Scalar::F32)?;
        // The proofs build into their own directory, so that the firmware
        // built above (normal panic handler) is not rebuilt for the PIL run.
        for (what, bin) in [
            ("the controllers' new, step and reset", "no-panic-proof"),
            (
                "the whole firmware: device loop, codec, board",
                "ofastsmc-firmware",
            ),
        ] {
            firmware_cargo_in(
                board,
                &format!(
                    "no-panic proof on {} ({what}): links only if no panic path remains",
                    board.machine()
                ),
                &[
                    "build",
                    "--release",
                    "--no-default-features",
                    "--features",
                    &features,
                    "--bin",
                    bin,
                ],
                &format!("{}-no-panic-proof", board.target_dir()),
            )?;
        }
    }
    Ok(())
}

/// Flash and RAM use of the ELF, from `arm-none-eabi-size -A`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sizes {
    pub vector_table: u64,
    pub text: u64,
    pub rodata: u64,
    pub data: u64,
    pub bss: u64,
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

/// Section sizes of `elf` with `arm-none-eabi-size -A`.
pub fn sizes(elf: &Path) -> Result<Sizes, String> {
    let out = Command::new("arm-none-eabi-size")
        .arg("-A")
        .arg(elf)
        .output()
        .map_err(|e| {
            format!("arm-none-eabi-size: {e} (install: apt-get install -y binutils-arm-none-eabi)")
        })?;
    let mut s = Sizes::default();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let mut it = line.split_whitespace();
        let (Some(name), Some(size)) = (it.next(), it.next().and_then(|v| v.parse().ok())) else {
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
    Ok(s)
}

/// How many `vsqrt.f32` instructions the ELF holds.
fn vsqrt_count(elf: &Path) -> Option<usize> {
    let out = Command::new("arm-none-eabi-objdump")
        .arg("-d")
        .arg(elf)
        .output()
        .ok()?;
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter(|l| l.contains("vsqrt.f32"))
            .count(),
    )
}

/// SysTick ticks at `hz` as instructions, rounded: at 256 ns per
/// instruction, 6.4 ticks per instruction at 25 MHz and 43.008 at
/// 168 MHz. A tick difference is exact to +-1 tick (each end is the floor
/// of virtual ns over the tick), at most 0.16 instruction, so rounding
/// gives the exact instruction count (with shift 6 at 25 MHz, 1.6 ticks
/// per instruction, it would not).
fn ticks_to_instructions(ticks: u32, hz: f64) -> i64 {
    (f64::from(ticks) * (1e9 / hz) / f64::from(1u32 << ICOUNT_SHIFT)).round() as i64
}

/// Instructions of a step from its `step_cycles` (SysTick ticks at `hz`),
/// less those of reading the counter (`overhead`, back-to-back reads, in
/// ticks).
fn instructions(ticks: u32, overhead: u32, hz: f64) -> i64 {
    ticks_to_instructions(ticks, hz) - ticks_to_instructions(overhead, hz)
}

/// Min, median and max.
#[derive(Debug, Clone, Copy, Default)]
struct Spread {
    n: usize,
    min: f64,
    median: f64,
    max: f64,
}

fn spread(values: &[f64]) -> Spread {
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
struct TargetFacts {
    ticks_per_second: u64,
    step_counter: String,
    cycles_read_overhead: u32,
    step_stack_bytes: u64,
    stack_high_water_bytes: u64,
    stack_region_bytes: u64,
    rx_overruns: u64,
}

fn read_facts(path: &Path) -> Result<TargetFacts, String> {
    let text = fs::read_to_string(path)
        .map_err(|e| format!("{}: {e} (the firmware writes it at Disarm)", path.display()))?;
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
    Ok(f)
}

/// One controller's PIL run (a scenario, possibly a sample-time variant).
struct RunRecord {
    id: RunId,
    ts: f64,
    /// Instructions per step over the scenario.
    steps: Spread,
    /// Instructions per step over the stress states (first run of an id).
    stress: Option<Spread>,
    /// The stress pass repeated with the same states gave the same counts.
    deterministic: Option<bool>,
    stats: LinkStats,
    facts: TargetFacts,
    /// Per-sample agreement with `cargo xtask sil --scalar f32`.
    agreement: Agreement,
    wall: Duration,
}

impl RunRecord {
    /// The most instructions of a step, over the scenario and the stress
    /// states.
    fn worst(&self) -> f64 {
        self.stress
            .map_or(self.steps.max, |s| s.max.max(self.steps.max))
    }
}

/// How the PIL log agrees with the host's direct `f32` run.
#[derive(Debug, Clone, Copy, Default)]
struct Agreement {
    samples: usize,
    /// Samples whose q (both joints) is bit-identical.
    identical: usize,
    max_abs_q: f64,
    max_abs_u: f64,
}

fn agreement(pil: &Log, sil: &Log) -> Agreement {
    let mut a = Agreement {
        samples: pil.rows.len().min(sil.rows.len()),
        ..Agreement::default()
    };
    for (p, s) in pil.rows.iter().zip(&sil.rows) {
        let mut same = true;
        for j in 0..2 {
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

/// Waits for QEMU's UART to connect.
fn accept(listener: &TcpListener, qemu: &mut Qemu) -> Result<TcpStream, String> {
    listener
        .set_nonblocking(true)
        .map_err(|e| format!("listener: {e}"))?;
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    loop {
        match listener.accept() {
            Ok((stream, _)) => {
                stream
                    .set_nonblocking(false)
                    .map_err(|e| format!("socket: {e}"))?;
                return Ok(stream);
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(format!("accept: {e}")),
        }
        if let Some(status) = qemu.exited() {
            let err = qemu.stderr();
            return Err(format!("QEMU exited before connecting ({status}): {err}"));
        }
        if Instant::now() > deadline {
            return Err(format!("QEMU did not connect within {CONNECT_TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A small seeded generator (SplitMix64) for the stress states.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-a, a].
    fn sym(&mut self, a: f64) -> f64 {
        let u = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        (2.0 * u - 1.0) * a
    }
    fn vec(&mut self, a: f64) -> Vector2<f64> {
        Vector2::new(self.sym(a), self.sym(a))
    }
}

/// The stress states: uniform over the working ranges of the protocol's
/// table (|q| < 4 rad, |q'| < 16 rad/s, |q''_d| < 64 rad/s^2), time in
/// [0, 16) s, so errors and sliding variables span small to large values
/// and the gains reach their limits.
fn stress_states(n: usize) -> Vec<StepInput<f64, 2>> {
    let mut g = SplitMix(STRESS_SEED);
    (0..n)
        .map(|_| StepInput {
            t: 8.0 + g.sym(8.0),
            q: g.vec(4.0),
            dq: g.vec(16.0),
            qd: g.vec(4.0),
            dqd: g.vec(16.0),
            ddqd: g.vec(64.0),
            tau_applied: None,
        })
        .collect()
}

/// The host run a PIL run must equal bit for bit: `cargo xtask sil
/// --scalar f32`, or for `fixed` the `Q32` controller behind the same `f32`
/// boundary as the firmware's (`F32Boundary`: the wire's `f32` samples and
/// torques, converted by integer operations).
fn host_reference(sc: &Scenario, id: RunId, scalar: Scalar) -> Result<Log, String> {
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
    link: Link,
    scalar: Scalar,
    elf: PathBuf,
    out: PathBuf,
    records: Vec<RunRecord>,
}

/// The firmware's parameter set for sample time `ts` (s): 0 for the
/// paper's 1 ms, else the sample time in microseconds (the firmware's
/// registry, `firmware/README.md`).
fn param_set(ts: f64) -> Result<(u32, u16), String> {
    let us = (ts * 1e6).round();
    if !(1.0..=65535.0).contains(&us) || (us * 1e-6 - ts).abs() > 1e-12 {
        return Err(format!(
            "Ts = {ts} s is not a whole number of microseconds up to 65535: the firmware has no parameter set for it"
        ));
    }
    let us = us as u32;
    Ok((us, if us == 1000 { 0 } else { us as u16 }))
}

/// Checks that the scenario's controller parameters and nominal model are
/// the firmware's (the `Default`s of `controller-core`).
fn check_firmware_params(sc: &Scenario, id: RunId) -> Result<(), String> {
    if sc.nominal_model() != Planar2Dof::default() {
        return Err(format!("{id}: the scenario's nominal model is not the paper's arm, which is all the firmware carries"));
    }
    let same = match id.ofastsmc_variant() {
        Some((law, observer)) => {
            sc.ofastsmc_params(law, observer)
                == OfastsmcParams {
                    ts: sc.timing.ts,
                    law,
                    observer,
                    ..OfastsmcParams::default()
                }
        }
        None => {
            sc.agitsmc_params()
                == AgitsmcParams {
                    ts: sc.timing.ts,
                    ..AgitsmcParams::default()
                }
        }
    };
    if same {
        Ok(())
    } else {
        Err(format!("{id}: the scenario's controller parameters differ from the paper's, which are all the firmware carries (parameter set 0)"))
    }
}

/// The boot arguments that tell the firmware's controller the scenario's
/// `[board]` (`firmware/src/controllers.rs`, `board_arg`): the `f32` values
/// the host's `sil --scalar f32` controller gets, as their bits; none for
/// the ideal board.
fn board_args(b: &controller_core::Board<f32, 2>) -> Vec<String> {
    let bits = |v: &Vector2<f32>| format!("{:08x}:{:08x}", v.x.to_bits(), v.y.to_bits());
    let mut args = Vec::new();
    if let Some(l) = &b.torque_limit {
        args.push(format!("torque_limit={}", bits(l)));
    }
    if b.q_resolution != Vector2::zeros() {
        args.push(format!("q_resolution={}", bits(&b.q_resolution)));
    }
    if b.delay > 0 {
        args.push(format!("delay={}", b.delay));
    }
    if b.velocity == controller_core::VelocitySource::Differenced {
        args.push("velocity=differenced".into());
    }
    args
}

/// The protocol id of a run id the firmware carries (docs/protocol.md
/// section 7.3).
fn controller_id(id: RunId) -> Result<ControllerId, String> {
    crate::firmware::controller_id(id.as_str())
        .ok_or_else(|| format!("{id}: the firmware does not carry this controller"))
}

impl Pil {
    /// Starts QEMU in `dir` with the firmware for run `id` at `ts_us`, told
    /// the board by `board_args` ([`board_args`]), and opens the link to it.
    fn boot(
        &self,
        dir: &Path,
        id: RunId,
        ts_us: u32,
        board_args: &[String],
    ) -> Result<(Qemu, Box<dyn Transport>), String> {
        let launch = |serial| Launch {
            board: self.board,
            elf: self.elf.clone(),
            args: [
                id.as_str().into(),
                format!("ts_us={ts_us}"),
                WATCHDOG_OFF.into(),
                // The law's own first torque, as the SIL run it is compared
                // with (the firmware's default is the bumpless start).
                "start=law".into(),
            ]
            .into_iter()
            .chain(board_args.iter().cloned())
            .collect(),
            serial,
        };
        match self.link {
            Link::Uart => {
                let listener = TcpListener::bind("127.0.0.1:0")
                    .map_err(|e| format!("bind 127.0.0.1:0: {e}"))?;
                let port = listener
                    .local_addr()
                    .map_err(|e| format!("socket: {e}"))?
                    .port();
                let mut qemu = launch(Serial::Connect(port)).spawn(dir)?;
                let stream = accept(&listener, &mut qemu)?;
                let transport = TcpTransport::new(stream).map_err(|e| format!("socket: {e}"))?;
                Ok((qemu, Box::new(transport)))
            }
            Link::Semihosting => {
                let to = dir.join("link-to-device");
                let from = dir.join("link-from-device");
                for p in [&to, &from] {
                    let _ = fs::remove_file(p);
                    let ok = Command::new("mkfifo")
                        .arg(p)
                        .status()
                        .is_ok_and(|s| s.success());
                    if !ok {
                        return Err(format!("mkfifo {}: failed", p.display()));
                    }
                }
                let mut qemu = launch(Serial::Semihosting).spawn(dir)?;
                match FifoTransport::open(&to, &from, CONNECT_TIMEOUT) {
                    Ok(t) => Ok((qemu, Box::new(t))),
                    Err(e) => Err(match qemu.exited() {
                        Some(status) => format!("QEMU exited with {status}: {}", qemu.stderr()),
                        None => format!("{}: {e}", dir.display()),
                    }),
                }
            }
        }
    }

    fn run_one(&mut self, sc: &Scenario, id: RunId) -> Result<(Log, Option<String>), String> {
        let cid = controller_id(id)?;
        check_firmware_params(sc, id)?;
        let (ts_us, set) = param_set(sc.timing.ts)?;
        let stress = !self.records.iter().any(|r| r.id == id);
        let dir = self.out.join("pil").join(format!("{id}_ts{ts_us}us"));
        fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let _ = fs::remove_file(dir.join("pil-target.txt"));

        let started = Instant::now();
        let board = board_args(&sc.board.board::<f32>());
        let (mut qemu, transport) = self.boot(&dir, id, ts_us, &board)?;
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
            let states = stress_states(STRESS_STATES);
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
        print_record(&record);
        self.records.push(record);
        Ok((log, diverged))
    }
}

/// Decodes the firmware's `defmt` log with `defmt-print` when it is
/// installed (`cargo install defmt-print`), into `dir/firmware.log`.
fn decode_log(elf: &Path, dir: &Path) {
    let target = dir.join("firmware.log");
    let Ok(input) = fs::File::open(dir.join("defmt.bin")) else {
        return;
    };
    let decoded = Command::new("defmt-print")
        .arg("-e")
        .arg(elf)
        .stdin(input)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .and_then(|mut child| {
            let mut text = String::new();
            if let Some(out) = child.stdout.as_mut() {
                out.read_to_string(&mut text)?;
            }
            child.wait()?;
            Ok(text)
        });
    let text = decoded.unwrap_or_else(|e| {
        format!(
            "defmt-print not available ({e}): install it with `cargo install defmt-print`, then\n\
             defmt-print -e {} < {}\n",
            elf.display(),
            dir.join("defmt.bin").display()
        )
    });
    let _ = fs::write(target, text);
}

fn print_record(r: &RunRecord) {
    println!(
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
    );
}

/// Share of a 1 ms period that `insns` instructions take at `board`'s real
/// core clock ([`Board::target_clock`]), for 1 and 3 cycles per
/// instruction.
fn period_share(board: Board, insns: f64) -> (f64, f64) {
    let one = insns / board.target_clock().0 / 1e-3 * 100.0;
    (one, 3.0 * one)
}

impl Runner for Pil {
    fn check(&self, sc: &Scenario) -> Result<(), String> {
        param_set(sc.timing.ts).map(drop)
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
        if scalar != self.scalar {
            return Err(format!(
                "the firmware was built for {}, not {}",
                self.scalar.as_str(),
                scalar.as_str()
            ));
        }
        self.run_one(sc, id)
    }

    fn command(&self, scenario: &str, ids: &str, _scalar: Scalar) -> String {
        format!("cargo xtask pil --scenario {scenario} --controllers {ids}")
    }

    fn report_sections(&self) -> String {
        let mut md = String::from("\n## Target timing (PIL)\n\n");
        let (clock_hz, clock) = self.board.target_clock();
        let budget = step_budget(self.board);
        let (scalar, slow) = if self.scalar == Scalar::Fixed {
            (
                "Q32.32 fixed point, integer arithmetic only (`--scalar fixed`)",
                "A Cortex-M needs at least one cycle per instruction, more for loads, taken \
                 branches, long multiplies and flash wait states",
            )
        } else if self.board.has_fpu() {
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
             `-icount shift={ICOUNT_SHIFT}`: \
             the counts are **instructions executed** by one `Controller::step` (SysTick ticks \
             at {} MHz x 1e3 / ({} x 2^{ICOUNT_SHIFT}), rounded, less the {} ticks of reading the counter), not CPU cycles. \
             {slow}; the share of \
             the 1 ms period at {clock} is given for 1 and for 3 cycles per instruction. \
             Stress: {STRESS_STATES} seeded random states (|q| < 4, |q'| < 16, |qd''| < 64), \
             run twice. Budget: {budget:.0} instructions.\n\n",
            self.board.machine(),
            self.board.chip(),
            self.board.systick_hz() / 1e6,
            self.board.systick_hz() / 1e6,
            self.records.first().map_or(0, |r| r.facts.cycles_read_overhead)
        ));
        md.push_str(&format!("| run id | Ts (ms) | steps | min | median | max | stress min | stress median | stress max | stress repeatable | 1 ms at {:.0} MHz (1-3 CPI) | within budget |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n", clock_hz / 1e6));
        for r in &self.records {
            let worst = r.worst();
            let (lo, hi) = period_share(self.board, worst);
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
        md.push_str(if self.scalar == Scalar::Fixed {
            "\n## PIL against the host Q32 run\n\nPer sample, the PIL log against the host's `Q32` controller behind the firmware's `f32` boundary (`controller_core::real::F32Boundary`; same scenario, same controller, stepped directly on the host).\n"
        } else {
            "\n## PIL against the host f32 run\n\nPer sample, the PIL log against `cargo xtask sil --scalar f32` (same scenario, same controller, stepped directly on the host).\n"
        });
        md.push_str("\n\n| run id | Ts (ms) | samples | q bit-identical | max abs q difference (rad) | max abs torque difference (N m) | replies missing | round trip median / p99 / max (ms) | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n");
        for r in &self.records {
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
        md.push_str(&firmware_section(self.board, &self.elf, &self.records));
        md
    }

    fn json(&self) -> Option<serde_json::Value> {
        let runs: Vec<serde_json::Value> = self
            .records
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
        let s = sizes(&self.elf).unwrap_or_default();
        Some(serde_json::json!({
            "pil": {
                "board": self.board.machine(),
                "icount_shift": ICOUNT_SHIFT,
                "flash_bytes": s.flash(),
                "ram_bytes": s.ram(),
                "runs": runs,
            }
        }))
    }
}

/// The "Firmware size and stack" section.
fn firmware_section(board: Board, elf: &Path, records: &[RunRecord]) -> String {
    let mut md = String::from("\n## Firmware size and stack\n\n");
    let (flash_total, ram_total) = board.memory();
    match sizes(elf) {
        Ok(s) => md.push_str(&format!(
            "`arm-none-eabi-size -A {}` ({}): flash {} B (vector table {}, .text {}, .rodata {}, .data {}) of {} KiB; static RAM {} B (.data {}, .bss {}, .uninit {}) of {} KiB.\n\n",
            elf.strip_prefix(firmware_dir()).unwrap_or(elf).display(), board.machine(), s.flash(), s.vector_table, s.text, s.rodata, s.data, flash_total >> 10, s.ram(), s.data, s.bss, s.uninit, ram_total >> 10
        )),
        Err(e) => md.push_str(&format!("sizes not available: {e}\n\n")),
    }
    match vsqrt_count(elf) {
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

/// `cargo xtask pil`.
pub fn main(opts: &Options) -> Result<(), String> {
    if !qemu_available() {
        return Err(QEMU_MISSING.into());
    }
    let elf = build_firmware(opts.board, opts.scalar)?;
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
    let budget = step_budget(pil.board);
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
