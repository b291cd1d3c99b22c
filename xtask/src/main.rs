//! Project tasks, run as `cargo xtask <task>`:
//!
//! - `cargo xtask sil`: the paper reproduction (software in the loop): runs
//!   the scenario for each controller, writes the CSV logs, `metrics.json`,
//!   `report.md` and the figures.
//! - `cargo xtask sweep`: Monte-Carlo over randomised plants, disturbances
//!   and faults, in parallel; per-run metrics CSV, statistics, box plots.
//! - `cargo xtask report`: every shipped scenario for every controller, one
//!   report with the paper's claims checked per scenario.
//! - `cargo xtask pil`: processor in the loop: the firmware on QEMU
//!   (`mps2-an386`), the same outputs as `sil` plus the target's step cost,
//!   size and stack.
//! - `cargo xtask pil-chain`: the instructions of one `ofastsmc-digital`
//!   step with the 6-joint PUMA 560 model on QEMU's `mps2-an386`.
//! - `cargo xtask qemu`: boots the firmware on QEMU with its UART on a
//!   local TCP port, for a host in any language.
//! - `cargo xtask hil`: the same, each controller step run over the
//!   `hil-bridge` link (in memory, TCP, a serial port, a pty), with link
//!   statistics and fault injection.
//! - `cargo xtask test`: every check CI runs (format, clippy, tests, the
//!   `no_std` target build and feature combinations).

mod board;
mod chain_count;
mod command;
// The firmware's table of controllers (which run ids it carries), compiled
// on the host: `pil` and `qemu` ask it, its tests extend the registry.
// The firmware's step and build are unused here; its cargo features
// (`scalar-fixed`) are the firmware's, not xtask's (xtask builds it as f32).
#[allow(dead_code, unexpected_cfgs)]
#[path = "../../firmware/src/controllers.rs"]
mod firmware;
mod firmware_build;
mod hil;
mod pil;
mod pil_boot;
mod pil_counts;
mod python;
mod qemu;
mod report_all;
mod run_ids;
mod sil;
mod sweep;
mod test;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use plant_sim::limits;
use plant_sim::RunId;
use run_ids::RunList;

#[derive(Parser)]
#[command(name = "cargo xtask", about = "OFASTSMC project tasks", version)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

/// Scalar type the controllers run in (the library's, a clap `ValueEnum`).
pub use repro::Scalar;

/// `--runs` of the sweep: in `[1, limits::MAX_SWEEP_RUNS]`.
fn sweep_runs(s: &str) -> Result<usize, String> {
    let runs: usize = s
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of runs"))?;
    limits::check_sweep_runs(runs).map_err(|e| e.to_string())?;
    Ok(runs)
}

#[derive(Subcommand)]
enum Task {
    /// Reproduce the paper: run a scenario for each controller and write
    /// logs, metrics, a report with the paper's claims checked, and figures.
    Sil {
        /// Scenario file (TOML) [default: <workspace>/scenarios/paper.toml].
        /// Relative paths are taken from the current directory.
        #[arg(long)]
        scenario: Option<PathBuf>,
        // The help lists the registry's run ids with their descriptions.
        #[arg(
            long,
            value_parser = RunList::parse,
            default_value_t = RunList::paper(),
            help = run_ids::help("Comma-separated run ids", RunId::ALL)
        )]
        controllers: RunList,
        /// Scalar type of the controllers (the plant always runs in f64).
        #[arg(long, value_enum, default_value_t = Scalar::F64)]
        scalar: Scalar,
        /// Output directory, created if missing [default: <workspace>/runs/paper].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Monte-Carlo sweep: randomised plant parameters, disturbance amplitudes
    /// and frequencies, fault onset and severity (ranges in a TOML file), every
    /// controller on every draw, in parallel. Writes runs.csv (per-run metrics),
    /// report.md (median, 95th percentile, worst, divergence share) and box
    /// plots. The same seed gives the same bytes on any number of threads.
    Sweep {
        /// Number of random draws (each run for every controller), in
        /// [1, 100000].
        #[arg(long, default_value_t = 1000, value_parser = sweep_runs)]
        runs: usize,
        /// Seed: draw i uses ChaCha8 seeded with it, on stream i.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Comma-separated run ids (see `sil --help`).
        #[arg(
            long,
            value_parser = RunList::parse,
            default_value_t = RunList(vec![RunId::OFASTSMC_DIGITAL, RunId::AGITSMC, RunId::STA])
        )]
        controllers: RunList,
        /// Ranges file [default: <workspace>/scenarios/sweep/sweep.toml].
        #[arg(long)]
        ranges: Option<PathBuf>,
        /// Output directory, created if missing [default: <workspace>/runs/sweep].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run every shipped scenario (scenarios/*.toml) for every controller and
    /// write one report: a table per scenario, the paper's claims checked,
    /// and where OFASTSMC wins or loses, by how much.
    Report {
        /// Output directory, created if missing [default: <workspace>/runs/all].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a scenario over the hil-bridge link: each controller step goes
    /// as a `Sample` frame to a device running the same controller in f32
    /// and comes back as a `Command`. Writes what `sil` writes, plus link
    /// statistics and the metrics' change against the direct f32 run.
    Hil {
        /// Scenario file (TOML) [default: <workspace>/scenarios/paper.toml].
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Comma-separated run ids (see `sil --help`).
        #[arg(
            long,
            value_parser = RunList::parse,
            default_value_t = RunList::paper()
        )]
        controllers: RunList,
        /// Output directory [default: <workspace>/runs/hil].
        #[arg(long)]
        out: Option<PathBuf>,
        /// mem (in-process device on simulated time, deterministic), tcp
        /// (in-process device thread in real time over loopback TCP),
        /// tcp:ADDR (a device listening at ADDR), serial:PATH@BAUD (a
        /// device on a serial port), pty (in-process device thread on a
        /// pseudo-terminal pair). All but mem send one sample per period of
        /// the wall clock.
        #[arg(long, default_value = "mem")]
        transport: hil::TransportSpec,
        /// Probability, per frame and direction, that a frame is dropped,
        /// and (independently) that it is corrupted.
        #[arg(long, default_value_t = 0.0)]
        fault_rate: f64,
        /// Seed of the fault injector.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Watchdog timeout of an in-process device (mem, tcp, pty), in
        /// sample periods [default: 3 for mem; for tcp and pty 2 s or 3
        /// periods, whichever is longer: this host is not real-time].
        #[arg(long)]
        watchdog_periods: Option<u32>,
        /// Share (0..1) of the replies that may be missing or refused
        /// before the run counts as a failed link (exit code 1).
        #[arg(long, default_value_t = hil::DEFAULT_MAX_MISSING)]
        max_missing: f64,
    },
    /// Run every check of CI: cargo fmt --check, clippy -D warnings, all
    /// workspace tests, rustdoc, and the thumbv7em-none-eabihf builds of
    /// controller-core (each feature alone and all together) and hil-bridge.
    Test,
    /// Processor in the loop: build the firmware, boot it on QEMU
    /// (mps2-an386; netduinoplus2: an STM32F405; mps2-an385: a Cortex-M3
    /// without FPU), run the scenario over its UART (or semihosting,
    /// `--link`), and write
    /// the outputs of `sil` plus the step cost counted on the target, the
    /// firmware's size and stack, and the agreement with `sil --scalar f32`.
    /// Needs qemu-system-arm and binutils-arm-none-eabi.
    Pil {
        /// The emulated board: mps2-an386 (QEMU's Cortex-M4 demo board),
        /// netduinoplus2 (an STM32F405RG) or mps2-an385 (the Cortex-M3
        /// image, soft-float `f32`).
        #[arg(long, value_enum, default_value = "mps2-an386")]
        board: qemu::Board,
        /// Scenario file (TOML) [default: <workspace>/scenarios/paper.toml].
        /// Its controller parameters and nominal model must be the
        /// defaults of its arm (the firmware's parameter set 0); a PUMA 560
        /// scenario (`[arm] model = "puma560"`) runs on the 6-joint
        /// firmware, built for mps2-an386 in f32 only.
        #[arg(long)]
        scenario: Option<PathBuf>,
        // The help lists the run ids the firmware carries.
        #[arg(
            long,
            value_parser = RunList::parse,
            default_value_t = RunList::firmware(),
            help = run_ids::help(
                "Comma-separated run ids the firmware carries",
                firmware::carried(controller_core::Registry::STANDARD)
            )
        )]
        controllers: RunList,
        /// Scalar of the firmware's controllers: f32, or fixed (Q32.32, the
        /// firmware's `scalar-fixed` feature; compared with the host's Q32
        /// controller behind the same f32 boundary).
        #[arg(long, value_enum, default_value_t = Scalar::F32)]
        scalar: Scalar,
        /// Output directory, created if missing [default: <workspace>/runs/pil].
        #[arg(long)]
        out: Option<PathBuf>,
        /// The firmware's link to the host: uart (the board's UART driver,
        /// as on a board; one QEMU thread hand-off per byte) or
        /// semihosting (whole frames through two named pipes, several
        /// times faster; exercises everything but the UART driver; see
        /// docs/performance.md).
        #[arg(long, value_enum, default_value = "uart")]
        link: pil::Link,
    },
    /// Count the instructions of one ofastsmc-digital step with the 6-joint
    /// PUMA 560 as its model on QEMU's mps2-an386 (the firmware's
    /// chain-count binary): min, median and max over seeded stress states
    /// and a short trajectory, the model's share, against the budget of
    /// 15 000 instructions (fails above it).
    PilChain {
        /// Output directory, created if missing [default: <workspace>/runs/pil-chain].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Boot the firmware on QEMU with its UART on a local TCP port
    /// (QEMU listens; the firmware boots when a host connects), print the
    /// exact QEMU command line, and run it until it exits (Ctrl-C).
    Qemu {
        /// The emulated board.
        #[arg(long, value_enum, default_value = "mps2-an386")]
        board: qemu::Board,
        /// The run id the firmware boots with.
        #[arg(long, value_parser = run_ids::firmware_run, default_value = "ofastsmc-digital")]
        controller: RunId,
        /// The TCP port on 127.0.0.1.
        #[arg(long, default_value_t = 4000)]
        port: u16,
        /// Directory for the firmware's defmt log (defmt.bin) [default:
        /// <workspace>/runs/qemu].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Sil {
            scenario,
            controllers,
            scalar,
            out,
        } => sil::main(&sil::Options {
            scenario: sil::resolve(scenario, "scenarios/paper.toml"),
            controllers: controllers.0,
            scalar,
            out: sil::resolve(out, "runs/paper"),
        }),
        Task::Sweep {
            runs,
            seed,
            controllers,
            ranges,
            out,
        } => sweep::main(&sweep::Options {
            ranges: sil::resolve(ranges, "scenarios/sweep/sweep.toml"),
            runs,
            seed,
            controllers: controllers.0,
            out: sil::resolve(out, "runs/sweep"),
            progress: true,
        }),
        Task::Report { out } => report_all::main(&report_all::Options {
            scenarios: sil::resolve(None, "scenarios"),
            out: sil::resolve(out, "runs/all"),
        }),
        Task::Hil {
            scenario,
            controllers,
            out,
            transport,
            fault_rate,
            seed,
            watchdog_periods,
            max_missing,
        } => hil::Bridge::new(transport, fault_rate, seed, watchdog_periods, max_missing).and_then(
            |mut runner| {
                hil::main(
                    &sil::Options {
                        scenario: sil::resolve(scenario, "scenarios/paper.toml"),
                        controllers: controllers.0,
                        scalar: Scalar::F32,
                        out: sil::resolve(out, "runs/hil"),
                    },
                    &mut runner,
                )
            },
        ),
        Task::Test => test::main(),
        Task::Pil {
            board,
            scenario,
            controllers,
            scalar,
            out,
            link,
        } => pil::main(&pil::Options {
            board,
            link,
            scalar,
            scenario: sil::resolve(scenario, "scenarios/paper.toml"),
            controllers: controllers.0,
            out: sil::resolve(out, "runs/pil"),
        }),
        Task::PilChain { out } => chain_count::main(&chain_count::Options {
            out: sil::resolve(out, "runs/pil-chain"),
        }),
        Task::Qemu {
            board,
            controller,
            port,
            out,
        } => qemu::main(&qemu::Options {
            board,
            controller,
            port,
            out: sil::resolve(out, "runs/qemu"),
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
