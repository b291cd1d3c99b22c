//! The Python package's checks in `cargo xtask test`, run when `python3`
//! is present (skipped, saying so, otherwise): `cargo fmt` and `cargo
//! clippy` of `python/` (outside the workspace, see python/Cargo.toml), a
//! release build of the extension installed with pip into a venv under
//! `target/python-venv`, and its pytest suite, which compares the package
//! bit for bit with `cargo xtask sil`'s outputs written here first (paper
//! scenario, every controller, f64 and f32).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::command::run;
use crate::sil::{self, workspace_root};
use crate::Scalar;

fn cargo(root: &Path, venv_python: &Path) -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    // The workspace's target dir: the dependencies shared with the
    // workspace are built once.
    cmd.env("CARGO_TARGET_DIR", root.join("target"))
        .env("PYO3_PYTHON", venv_python);
    cmd
}

/// The venv's interpreter, creating the venv (with maturin, pytest,
/// pandas and mujoco) when missing; `None` when there is no `python3` with `venv`.
fn venv(root: &Path) -> Result<Option<PathBuf>, String> {
    let dir = root.join("target/python-venv");
    let python = dir.join("bin/python");
    if python.exists() {
        return Ok(Some(python));
    }
    let found = Command::new("python3")
        .args(["-c", "import venv, ensurepip"])
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        return Ok(None);
    }
    run(
        "python3 -m venv target/python-venv",
        Command::new("python3").args(["-m", "venv"]).arg(&dir),
    )?;
    run(
        "pip install maturin pytest pandas mujoco (into the venv)",
        Command::new(&python).args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "maturin>=1.9.4,<2",
            "pytest",
            "pandas",
            // The MuJoCo example's agreement test.
            "mujoco",
        ]),
    )?;
    Ok(Some(python))
}

/// `PATH` with the venv's `bin/` (the directory of `python`) first.
fn search_path(python: &Path) -> std::ffi::OsString {
    let bin = python.parent().map(Path::to_path_buf).unwrap_or_default();
    let rest = std::env::var_os("PATH").unwrap_or_default();
    std::env::join_paths(std::iter::once(bin).chain(std::env::split_paths(&rest))).unwrap_or(rest)
}

/// The checks of `python/`; see the module docs.
pub fn check() -> Result<(), String> {
    let root = workspace_root();
    let Some(python) = venv(&root)? else {
        println!(
            "Python package checks skipped: no python3 with venv and ensurepip \
             (Debian: apt-get install -y python3-venv)"
        );
        return Ok(());
    };
    let manifest = root.join("python/Cargo.toml");
    run(
        "cargo fmt --check (python/)",
        cargo(&root, &python)
            .args(["fmt", "--manifest-path"])
            .arg(&manifest)
            .args(["--", "--check"]),
    )?;
    run(
        "cargo clippy (python/, warnings denied)",
        cargo(&root, &python)
            .args(["clippy", "--release", "--all-targets", "--manifest-path"])
            .arg(&manifest)
            .args(["--", "-D", "warnings"]),
    )?;
    run(
        "pip install ./python (release build of the extension)",
        Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--no-build-isolation"])
            .args(["--force-reinstall", "--no-deps"])
            .arg(root.join("python"))
            .env("CARGO_TARGET_DIR", root.join("target"))
            .env("PIP_DISABLE_PIP_VERSION_CHECK", "1")
            // maturin's PEP 517 hook runs the venv's `maturin` by name.
            .env("PATH", search_path(&python)),
    )?;
    let sil_dir = root.join("target/xtask-test-python/sil");
    for scalar in [Scalar::F64, Scalar::F32] {
        sil::main(&sil::Options {
            scenario: root.join("scenarios/paper.toml"),
            controllers: plant_sim::RunId::ALL.to_vec(),
            scalar,
            out: sil_dir.join(scalar.as_str()),
        })?;
    }
    println!("==> pytest python/tests");
    let status = Command::new(&python)
        .args(["-m", "pytest", "-q", "python/tests"])
        .env("OFASTSMC_SIL_DIR", &sil_dir)
        .current_dir(&root)
        .status()
        .map_err(|e| format!("pytest: cannot start: {e}"))?;
    match status.code() {
        Some(0) => Ok(()),
        // pytest's "no tests collected": the suite is missing, not passed.
        Some(5) => Err("pytest collected no tests in python/tests".into()),
        _ => Err(format!("pytest failed ({status})")),
    }
}
