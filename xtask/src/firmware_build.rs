//! The firmware's build and checks (it is outside the workspace): cargo in
//! `firmware/` for a board's target, the release build `pil` and `qemu`
//! boot, the firmware's own fmt / clippy / no-panic proofs, and what its
//! ELF holds (section sizes, `vsqrt.f32` instructions).

use std::path::{Path, PathBuf};
use std::process::Command;

use plant_sim::ArmKind;
use repro::pil::Sizes;
use repro::Scalar;

use crate::board::{firmware_dir, Board};

/// Runs cargo in `firmware/` for `board`'s target triple and CPU, warnings
/// denied, with the target directory `firmware/<target_dir>`.
pub(crate) fn firmware_cargo_in(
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

/// `cargo build --release` of the firmware's binary `bin` for `board`, its
/// default features off and `features` on, into `firmware/<target_dir>`
/// (through [`firmware_cargo_in`]: warnings denied).
pub(crate) fn build_bin(
    board: Board,
    what: &str,
    features: &str,
    bin: &str,
    target_dir: &str,
) -> Result<(), String> {
    firmware_cargo_in(
        board,
        what,
        &[
            "build",
            "--release",
            "--no-default-features",
            "--features",
            features,
            "--bin",
            bin,
        ],
        target_dir,
    )
}

/// Builds the firmware for `board` in release for the target, warnings
/// denied, with the controllers in `scalar` (`f32`, or `Q32` with the
/// firmware's `scalar-fixed` feature); returns the ELF path.
pub fn build_firmware(board: Board, scalar: Scalar) -> Result<PathBuf, String> {
    build_firmware_for(board, scalar, ArmKind::Planar2)
}

/// Refuses the builds of `arm` the firmware does not support: the 6-joint
/// PUMA 560 (`arm-puma560`) in `f32` on `mps2-an386` only (the STM32F405
/// build drives two torque outputs; the PUMA 560's counts are measured on
/// the Cortex-M4F of mps2-an386 alone; its fixed point is not built).
pub fn check_arm_build(board: Board, scalar: Scalar, arm: ArmKind) -> Result<(), String> {
    if arm == ArmKind::Planar2 {
        return Ok(());
    }
    if board != Board::Mps2An386 {
        return Err(format!(
            "--board {}: the {}-joint {} firmware is built for --board mps2-an386 only",
            board.machine(),
            arm.joints(),
            arm.name()
        ));
    }
    if scalar != Scalar::F32 {
        return Err(format!(
            "--scalar {}: the {}-joint {} firmware is built for --scalar f32 only",
            scalar.as_str(),
            arm.joints(),
            arm.name()
        ));
    }
    Ok(())
}

/// The firmware's target directory under `firmware/` for `board` and
/// `arm`: the board's, with `-puma560` appended for the PUMA 560.
pub fn target_dir(board: Board, arm: ArmKind) -> String {
    match arm {
        ArmKind::Planar2 => board.target_dir().to_string(),
        other => format!("{}-{}", board.target_dir(), other.name()),
    }
}

/// [`build_firmware`] for the arm `arm` (the firmware's `arm-puma560`
/// feature for the PUMA 560), after [`check_arm_build`].
pub fn build_firmware_for(board: Board, scalar: Scalar, arm: ArmKind) -> Result<PathBuf, String> {
    check_arm_build(board, scalar, arm)?;
    let mut features = board.feature().to_string();
    if scalar == Scalar::Fixed {
        features.push_str(",scalar-fixed");
    }
    if arm == ArmKind::Puma560 {
        features.push_str(",arm-puma560");
    }
    let dir = target_dir(board, arm);
    build_bin(
        board,
        &format!(
            "cargo build --release (firmware for {}, {}, {} joints)",
            board.machine(),
            board.target(),
            arm.joints()
        ),
        &features,
        "ofastsmc-firmware",
        &dir,
    )?;
    Ok(match arm {
        ArmKind::Planar2 => board.elf(),
        _ => firmware_dir()
            .join(dir)
            .join(board.target())
            .join("release/ofastsmc-firmware"),
    })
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
            build_bin(
                board,
                &format!(
                    "no-panic proof on {} ({what}): links only if no panic path remains",
                    board.machine()
                ),
                &features,
                bin,
                &format!("{}-no-panic-proof", board.target_dir()),
            )?;
        }
        // Issue 15: the fixed-point controllers (Q32) on the core without an
        // FPU, the same proof.
        if board == Board::Mps2An385 {
            build_bin(
                board,
                "no-panic proof on mps2-an385 in fixed point (the controllers' new, step and \
                 reset in Q32): links only if no panic path remains",
                &format!("{features},scalar-fixed"),
                "no-panic-proof",
                &format!("{}-no-panic-proof-fixed", board.target_dir()),
            )?;
        }
    }
    Ok(())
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
    Ok(Sizes::parse(&String::from_utf8_lossy(&out.stdout)))
}

/// How many `vsqrt.f32` instructions the ELF holds.
pub fn vsqrt_count(elf: &Path) -> Option<usize> {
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
