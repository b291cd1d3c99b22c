//! `cargo xtask pil` on the 6-joint PUMA 560 (issue 16): the combinations
//! the 6-joint firmware (`arm-puma560`) is not built for are refused before
//! anything is built or run, with a one-line error naming the option, and
//! no output directory. The PUMA 560 PIL run itself (QEMU, the firmware
//! build) is `cargo xtask test`'s (`xtask/src/test.rs`).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask is in the workspace")
        .to_path_buf()
}

/// Runs `cargo xtask pil` on the PUMA 560 scenario with `extra`; returns
/// its stderr after checking that it failed and wrote no output.
fn refused(name: &str, extra: &[&str]) -> String {
    let out = std::env::temp_dir().join(format!("xtask-pil-arm-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&out);
    let scenario = workspace().join("scenarios/arms/puma560.toml");
    let result = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("pil")
        .arg("--scenario")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert!(!result.status.success(), "{extra:?} was accepted: {stderr}");
    assert!(!out.exists(), "{extra:?}: an output directory was written");
    // Refused before the firmware build: cargo's progress never starts.
    assert!(
        !String::from_utf8_lossy(&result.stdout).contains("cargo build"),
        "{extra:?}: the firmware was built before the refusal"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    stderr
}

#[test]
fn pil_refuses_a_board_the_six_joint_firmware_is_not_built_for() {
    for board in ["netduinoplus2", "mps2-an385"] {
        let e = refused(board, &["--board", board]);
        assert!(
            e.contains(&format!("--board {board}"))
                && e.contains("6-joint puma560")
                && e.contains("--board mps2-an386 only"),
            "{e}"
        );
    }
}

#[test]
fn pil_refuses_the_fixed_point_scalar_for_the_six_joint_firmware() {
    let e = refused("fixed", &["--scalar", "fixed"]);
    assert!(
        e.contains("--scalar fixed") && e.contains("--scalar f32 only"),
        "{e}"
    );
}
