//! `cargo xtask test`: every check CI runs, in order, stopping at the first
//! failure: the toolchain against the MSRV, format, clippy, the workspace
//! tests, the examples, rustdoc, the `thumbv7em-none-eabihf` builds of
//! `controller-core` and `hil-bridge`,
//! the Python package's checks and pytest suite (when python3 is present),
//! the firmware's checks and no-panic proofs for each board (the Cortex-M4F
//! boards and the Cortex-M3 `mps2-an385`, `thumbv7m-none-eabi`), and a
//! short processor-in-the-loop run on QEMU on each board (skipped, saying
//! so, when `qemu-system-arm` is missing).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::command::run;

const TARGET: &str = "thumbv7em-none-eabihf";

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// Adds the embedded `target` with rustup when it is missing.
fn ensure_target(target: &str) -> Result<(), String> {
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup not found ({e}); install {target} by hand"))?;
    if String::from_utf8_lossy(&installed.stdout)
        .lines()
        .any(|l| l.trim() == target)
    {
        return Ok(());
    }
    run(
        &format!("rustup target add {target}"),
        Command::new("rustup").args(["target", "add", target]),
    )
}

/// `major.minor.patch` of a version string (`"1.95"` is `1.95.0`; a
/// pre-release or build suffix such as `-nightly` is ignored).
fn parse_version(v: &str) -> Option<(u64, u64, u64)> {
    let core = v.trim().split(['-', '+']).next()?;
    let mut parts = core.split('.').map(|p| p.parse::<u64>().ok());
    let major = parts.next()??;
    let minor = parts.next().unwrap_or(Some(0))?;
    let patch = parts.next().unwrap_or(Some(0))?;
    Some((major, minor, patch))
}

/// Checks that the running `rustc` is at least the workspace's
/// `rust-version` (the MSRV, which is the tested toolchain, not a searched
/// lower bound: see the README).
fn check_msrv() -> Result<(), String> {
    let manifest = crate::sil::workspace_root().join("Cargo.toml");
    let text = std::fs::read_to_string(&manifest)
        .map_err(|e| format!("cannot read {}: {e}", manifest.display()))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e| format!("{}: {e}", manifest.display()))?;
    let msrv = table
        .get("workspace")
        .and_then(|w| w.get("package"))
        .and_then(|p| p.get("rust-version"))
        .and_then(|v| v.as_str())
        .ok_or_else(|| {
            format!(
                "{}: no [workspace.package] rust-version",
                manifest.display()
            )
        })?;
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(&rustc)
        .arg("--version")
        .output()
        .map_err(|e| format!("cannot run `{rustc} --version`: {e}"))?;
    let version_line = String::from_utf8_lossy(&out.stdout).trim().to_string();
    // "rustc 1.95.0 (59807616e 2026-04-14)"
    let running = version_line
        .split_whitespace()
        .nth(1)
        .and_then(parse_version)
        .ok_or_else(|| format!("cannot parse `{rustc} --version`: {version_line:?}"))?;
    let wanted =
        parse_version(msrv).ok_or_else(|| format!("cannot parse rust-version {msrv:?}"))?;
    println!("==> toolchain: {version_line}; rust-version (MSRV) {msrv}");
    if running < wanted {
        return Err(format!(
            "{version_line} is older than the workspace's rust-version {msrv} (the tested \
             toolchain, root Cargo.toml): install it with `rustup toolchain install {msrv}`"
        ));
    }
    Ok(())
}

/// Length of the short PIL runs, s: long enough for the fault at 3 s and
/// the settling the report checks to be crossed once; the stress pass
/// (4 000 steps) comes on top.
const SHORT_PIL_S: f64 = 4.0;

/// One PIL run of `ofastsmc-digital` over the semihosting link on `board`
/// in `scalar`, written to `out/<machine>-<name>`; fails as `cargo xtask
/// pil` does (a step over the budget, a stress pass that does not repeat,
/// a log that is not the host's run bit for bit).
fn semihosted_pil(
    board: crate::qemu::Board,
    scalar: crate::Scalar,
    scenario: PathBuf,
    out: &Path,
    name: &str,
) -> Result<(), String> {
    crate::pil::main(&crate::pil::Options {
        board,
        link: crate::pil::Link::Semihosting,
        scalar,
        scenario,
        controllers: vec![plant_sim::RunId::OFASTSMC_DIGITAL],
        out: out.join(format!("{}-{name}", board.machine())),
    })
}

/// The paper scenario with its duration cut to [`SHORT_PIL_S`], written to
/// `dir/short.toml`.
fn short_scenario(dir: &Path) -> Result<PathBuf, String> {
    short_copy(dir, "scenarios/paper.toml", "short.toml")
}

/// The scenario `scenario` (relative to the workspace) with its duration
/// cut to [`SHORT_PIL_S`], written to `dir/name`.
fn short_copy(dir: &Path, scenario: &str, name: &str) -> Result<PathBuf, String> {
    let paper = crate::sil::workspace_root().join(scenario);
    let text = std::fs::read_to_string(&paper).map_err(|e| format!("{}: {e}", paper.display()))?;
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| format!("{}: {e}", paper.display()))?;
    // A scenario without `[timing]` has the paper's timing: the table is
    // added with the duration alone.
    let timing = doc
        .entry("timing")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(timing) = timing.as_table_mut() else {
        return Err(format!("{}: `timing` is not a table", paper.display()));
    };
    timing.insert("duration".into(), toml::Value::Float(SHORT_PIL_S));
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join(name);
    std::fs::write(&path, doc.to_string()).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Runs the MSRV check, fmt, clippy, the workspace tests and the no_std
/// builds.
pub fn main() -> Result<(), String> {
    check_msrv()?;
    run(
        "cargo fmt --check",
        cargo().args(["fmt", "--all", "--", "--check"]),
    )?;
    run(
        "cargo clippy (host, all targets, all features)",
        cargo().args([
            "clippy",
            "--workspace",
            "--all-targets",
            "--all-features",
            "--",
            "-D",
            "warnings",
        ]),
    )?;
    run(
        "cargo test (workspace, release)",
        cargo().args(["test", "--workspace", "--release"]),
    )?;
    // The examples run (each checks its own result), so they cannot rot.
    for (package, example) in [
        ("plant-sim", "closed_loop"),
        ("controller-core", "custom_manipulator"),
        ("hil-bridge", "device_stream"),
    ] {
        run(
            &format!("cargo run --example {example} ({package})"),
            cargo().args(["run", "--release", "-p", package, "--example", example]),
        )?;
    }
    run(
        "cargo doc (libraries, warnings denied)",
        cargo()
            .args([
                "doc",
                "--no-deps",
                "-p",
                "controller-core",
                "-p",
                "plant-sim",
                "-p",
                "hil-bridge",
                "-p",
                "repro",
                "-p",
                "e2e-tests",
            ])
            .env("RUSTDOCFLAGS", "-D warnings"),
    )?;
    ensure_target(TARGET)?;
    // Each feature alone and all together, built and linted for the target.
    for features in ["", "defmt", "serde", "defmt,serde"] {
        let label = if features.is_empty() {
            "no features"
        } else {
            features
        };
        for task in ["build", "clippy"] {
            let mut cmd = cargo();
            cmd.args([task, "-p", "controller-core", "--target", TARGET])
                .args(["--no-default-features", "--features", features]);
            if task == "clippy" {
                cmd.args(["--", "-D", "warnings"]);
            }
            run(
                &format!("cargo {task} controller-core --target {TARGET} ({label})"),
                &mut cmd,
            )?;
        }
    }
    // The protocol crate's no_std half, as the firmware will use it.
    for task in ["build", "clippy"] {
        let mut cmd = cargo();
        cmd.args([
            task,
            "-p",
            "hil-bridge",
            "--target",
            TARGET,
            "--no-default-features",
        ]);
        if task == "clippy" {
            cmd.args(["--", "-D", "warnings"]);
        }
        run(
            &format!("cargo {task} hil-bridge --target {TARGET} (no_std)"),
            &mut cmd,
        )?;
    }
    // The golden frames against an encoder that shares no code with the
    // crate (written from docs/protocol.md), when python3 is present.
    let python3 = Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if python3 {
        run(
            "golden frames cross-check (hil-bridge/tests/golden_frames.py, Python from docs/protocol.md)",
            Command::new("python3").arg("hil-bridge/tests/golden_frames.py"),
        )?;
    } else {
        println!("golden-frame cross-check skipped: python3 not found");
    }
    // The Python package (outside the workspace), when python3 is present.
    crate::python::check()?;
    // The firmware (outside the workspace) and processor in the loop, for
    // every board's target (the Cortex-M3's too).
    for board in crate::qemu::Board::ALL {
        ensure_target(board.target())?;
    }
    crate::pil::check_firmware()?;
    if crate::qemu::qemu_available() {
        let out = crate::sil::workspace_root().join("target/xtask-test-pil");
        let scenario = short_scenario(&out)?;
        for board in crate::qemu::Board::ALL {
            println!(
                "==> PIL on {} (the paper scenario cut to {SHORT_PIL_S} s)",
                board.machine()
            );
            // Both links; the semihosting link must count every step as
            // the UART does (the same firmware, the same steps).
            let mut counts = Vec::new();
            for (link, dir) in [
                (crate::pil::Link::Uart, board.machine().to_string()),
                (
                    crate::pil::Link::Semihosting,
                    format!("{}-semihosting", board.machine()),
                ),
            ] {
                crate::pil::main(&crate::pil::Options {
                    board,
                    link,
                    scalar: crate::Scalar::F32,
                    scenario: scenario.clone(),
                    controllers: vec![plant_sim::RunId::OFASTSMC_DIGITAL],
                    out: out.join(&dir),
                })?;
                let path = out
                    .join(&dir)
                    .join("pil/ofastsmc-digital_ts1000us/step_instructions.txt");
                counts.push(
                    std::fs::read_to_string(&path)
                        .map_err(|e| format!("{}: {e}", path.display()))?,
                );
            }
            if counts.first() != counts.last() {
                return Err(format!(
                    "PIL on {}: the semihosting link's step counts differ from the UART's",
                    board.machine()
                ));
            }
        }
        // Issue 12: the longest board path (board.toml's board at the
        // largest delay a controller compensates, 4 samples) on the
        // Cortex-M4F: fails on a step over the 2 500-instruction budget
        // (scenario or stress states) or a PIL log that is not the host's
        // f32 run bit for bit. The same firmware (the board is a boot
        // argument).
        let board = crate::qemu::Board::Mps2An386;
        println!(
            "==> PIL of the board path on {} (scenarios/pil/board_max_delay.toml cut to {SHORT_PIL_S} s)",
            board.machine()
        );
        let short = short_copy(
            &out,
            "scenarios/pil/board_max_delay.toml",
            "short-board-max-delay.toml",
        )?;
        semihosted_pil(board, crate::Scalar::F32, short, &out, "board-max-delay")?;
        // Issue 15: the fixed-point controllers on the Cortex-M3 (no FPU),
        // bit-identical to the host's Q32 run.
        let board = crate::qemu::Board::Mps2An385;
        println!(
            "==> PIL on {} in fixed point (the paper scenario cut to {SHORT_PIL_S} s)",
            board.machine()
        );
        semihosted_pil(board, crate::Scalar::Fixed, scenario.clone(), &out, "fixed")?;
        // Issue 16: the 6-joint PUMA 560 on the Cortex-M4F over the bridge
        // (the firmware's `arm-puma560` build): fails on a step over the
        // 15 000-instruction budget of N = 6 (scenario or stress states), a
        // stress pass that does not repeat, or a PIL log that is not the
        // host's f32 run bit for bit. It covers what `cargo xtask
        // pil-chain` asserted here before (budget, repeatability) on the
        // firmware's own step; pil-chain stays the command for the model's
        // share.
        let board = crate::qemu::Board::Mps2An386;
        println!(
            "==> PIL of the 6-joint PUMA 560 on {} (scenarios/arms/puma560.toml cut to {SHORT_PIL_S} s)",
            board.machine()
        );
        let short = short_copy(&out, "scenarios/arms/puma560.toml", "short-puma560.toml")?;
        semihosted_pil(board, crate::Scalar::F32, short, &out, "puma560")?;
    } else {
        println!(
            "PIL test skipped: qemu-system-arm not found (install: apt-get install -y qemu-system-arm)"
        );
    }
    println!("all checks passed");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_version;

    #[test]
    fn parse_version_reads_rustc_and_manifest_forms() {
        assert_eq!(parse_version("1.95"), Some((1, 95, 0)));
        assert_eq!(parse_version("1.95.0"), Some((1, 95, 0)));
        assert_eq!(parse_version("1.96.0-nightly"), Some((1, 96, 0)));
        assert_eq!(parse_version("1"), Some((1, 0, 0)));
        assert_eq!(parse_version("one.95"), None);
        // The comparison is numeric, not lexicographic.
        assert!(parse_version("1.100").unwrap() > parse_version("1.95.3").unwrap());
    }
}
