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

/// [`build_firmware`] for the arm `arm` (the firmware's `arm-puma560`
/// feature for the PUMA 560), after [`check_arm_build`]. Every arm builds
/// in the board's target directory, so that the dependencies are built
/// once (a directory of its own cost the 6-joint build some 70 s of CPU);
/// cargo puts each build's ELF at the same path (`ofastsmc-firmware`,
/// written again from its cache at every build), so the 6-joint one is
/// copied to `ofastsmc-firmware-puma560` next to it right after its build,
/// and that copy is the path returned.
pub fn build_firmware_for(board: Board, scalar: Scalar, arm: ArmKind) -> Result<PathBuf, String> {
    check_arm_build(board, scalar, arm)?;
    let mut features = board.feature().to_string();
    if scalar == Scalar::Fixed {
        features.push_str(",scalar-fixed");
    }
    if arm == ArmKind::Puma560 {
        features.push_str(",arm-puma560");
    }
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
        board.target_dir(),
    )?;
    let elf = board.elf();
    if arm == ArmKind::Planar2 {
        return Ok(elf);
    }
    let copy = elf.with_file_name(format!("ofastsmc-firmware-{}", arm.name()));
    std::fs::copy(&elf, &copy)
        .map_err(|e| format!("{} -> {}: {e}", elf.display(), copy.display()))?;
    Ok(copy)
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
    // Every board with the 2-link arm, and the 6-joint PUMA 560 build
    // (issue 16) on the one board it is built for.
    let builds = Board::ALL
        .map(|b| (b, ArmKind::Planar2))
        .into_iter()
        .chain([(Board::Mps2An386, ArmKind::Puma560)]);
    for (board, arm) in builds {
        let mut features = format!("{},no-panic-proof", board.feature());
        if arm == ArmKind::Puma560 {
            features.push_str(",arm-puma560");
        }
        let on = format!("{}, {} joints", board.machine(), arm.joints());
        firmware_cargo_in(
            board,
            &format!("cargo clippy (firmware for {on}, warnings denied)"),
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
        build_firmware_for(board, Scalar::F32, arm)?;
        // The 6-joint build too: its 6 x 6 inverses (the ESO's `H^-1`, the
        // takeover's Jacobian) go through `controller_core::linalg`, whose
        // Gauss-Jordan has no panic path (nalgebra's LU above 4 x 4 had).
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
                &format!("no-panic proof on {on} ({what}): links only if no panic path remains"),
                &features,
                bin,
                &format!("{}-no-panic-proof", board.target_dir()),
            )?;
        }
        // Issue 15: the fixed-point controllers (Q32) on the core without an
        // FPU, the same proof.
        if board == Board::Mps2An385 && arm == ArmKind::Planar2 {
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
