//! `cargo xtask test`: every check CI runs, in order, stopping at the first
//! failure: format, clippy, the workspace tests, rustdoc, the
//! `thumbv7em-none-eabihf` builds of `controller-core` and `hil-bridge`,
//! the Python package's checks and pytest suite (when python3 is present),
//! the firmware's checks and no-panic proof, and a processor-in-the-loop
//! run on QEMU (skipped, saying so, when `qemu-system-arm` is missing).

use std::process::Command;

const TARGET: &str = "thumbv7em-none-eabihf";

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn run(what: &str, cmd: &mut Command) -> Result<(), String> {
    println!("==> {what}");
    let status = cmd
        .current_dir(crate::sil::workspace_root())
        .status()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// Adds the embedded target with rustup when it is missing.
fn ensure_target() -> Result<(), String> {
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup not found ({e}); install {TARGET} by hand"))?;
    if String::from_utf8_lossy(&installed.stdout)
        .lines()
        .any(|l| l.trim() == TARGET)
    {
        return Ok(());
    }
    run(
        &format!("rustup target add {TARGET}"),
        Command::new("rustup").args(["target", "add", TARGET]),
    )
}

/// Runs fmt, clippy, the workspace tests and the no_std builds.
pub fn main() -> Result<(), String> {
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
                "e2e-tests",
            ])
            .env("RUSTDOCFLAGS", "-D warnings"),
    )?;
    ensure_target()?;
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
    // The Python package (outside the workspace), when python3 is present.
    crate::python::check()?;
    // The firmware (outside the workspace) and processor in the loop.
    crate::pil::check_firmware()?;
    if crate::pil::qemu_available() {
        crate::pil::main(&crate::pil::Options {
            scenario: crate::sil::workspace_root().join("scenarios/paper.toml"),
            controllers: vec!["ofastsmc-digital".into()],
            out: crate::sil::workspace_root().join("target/xtask-test-pil"),
        })?;
    } else {
        println!(
            "PIL test skipped: qemu-system-arm not found (install: apt-get install -y qemu-system-arm)"
        );
    }
    println!("all checks passed");
    Ok(())
}
