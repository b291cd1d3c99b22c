//! `cargo xtask sil` and `cargo xtask hil` on the 6-joint PUMA 560
//! (issue 16), through the built `xtask` binary, on a 1 s copy of
//! scenarios/arms/puma560.toml (the full 10 s runs are the README's
//! commands): every controller's CSV with 6 joints, `metrics.json` with
//! `joint_1` ... `joint_6`, the report's 6-joint metrics table and the
//! issue's promises, the per-joint figures; over the in-memory link the
//! logs are byte for byte those of the direct f32 run.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The default controllers of `sil` and `hil`.
const IDS: [&str; 5] = [
    "ofastsmc-paper",
    "ofastsmc-corrected",
    "ofastsmc-eso",
    "ofastsmc-digital",
    "agitsmc",
];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask is in the workspace")
        .to_path_buf()
}

/// A fresh scratch directory holding the PUMA 560 scenario shortened to
/// 1 s (its fault onset, 3 s, is then past the end: the fault window is
/// empty, which the metrics handle; the promises are checked on the full
/// run, not here).
fn short_puma(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("xtask-puma560-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let text = fs::read_to_string(workspace().join("scenarios/arms/puma560.toml")).unwrap();
    let short = text.replace("duration = 10.0", "duration = 1.0");
    assert_ne!(short, text, "the scenario's duration line moved");
    let path = dir.join("puma560_1s.toml");
    fs::write(&path, short).unwrap();
    (dir, path)
}

fn run(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "xtask {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// What both commands write for the 6-joint arm.
fn check_outputs(out: &Path) {
    for id in IDS {
        let csv = fs::read_to_string(out.join(format!("{id}.csv"))).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(
            header.contains("q_6") && !header.contains("q_7"),
            "{header}"
        );
        // 1 s at 1 ms: 1001 samples and the header.
        assert_eq!(csv.lines().count(), 1002, "{id}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let digital = &json["controllers"]["ofastsmc-digital"];
    for j in 1..=6 {
        assert!(digital[format!("joint_{j}")]["e_max"].is_f64(), "joint_{j}");
    }
    assert!(digital.get("joint_7").is_none());
    let report = fs::read_to_string(out.join("report.md")).unwrap();
    let table_header = report
        .lines()
        .find(|l| l.starts_with("| metric | unit |"))
        .expect("the metrics table");
    // A column per controller and joint: 5 x 6 after metric and unit.
    assert_eq!(table_header.matches(" j6 |").count(), IDS.len());
    assert_eq!(table_header.matches('|').count(), 2 + 5 * 6 + 1);
    let e_max_row = report
        .lines()
        .find(|l| l.starts_with("| e_max_1s | rad |"))
        .expect("the e_max_1s row");
    assert_eq!(e_max_row.matches('|').count(), 2 + 5 * 6 + 1);
    assert!(report.contains("## Promises on this 6-joint arm (issue 16)"));
    for promise in [
        "| t_reach < 2 s on every joint",
        "| e_max_1s at least 40 % below AGITSMC's on every joint",
        "| e_max_fault at least 40 % below AGITSMC's on every joint",
    ] {
        assert!(report.contains(promise), "{promise}");
    }
    // The paper's claims are the 2-link scenario's, not this arm's.
    assert!(!report.contains("## The paper's claims"));
    for kind in ["q", "e", "s", "u"] {
        for j in 1..=6 {
            let png = out.join(format!("{kind}{j}.png"));
            assert!(fs::metadata(&png).unwrap().len() > 0, "{}", png.display());
            assert!(report.contains(&format!("![{kind}{j}.png]({kind}{j}.png)")));
        }
    }
}

#[test]
fn sil_and_hil_write_the_six_joint_report_and_the_link_equals_the_direct_f32_run() {
    let (dir, scenario) = short_puma("sil-hil");
    let scenario = scenario.to_str().unwrap();
    let (sil, sil_f32, hil) = (dir.join("sil"), dir.join("sil-f32"), dir.join("hil"));
    run(&[
        "sil",
        "--scenario",
        scenario,
        "--out",
        sil.to_str().unwrap(),
    ]);
    check_outputs(&sil);
    run(&[
        "hil",
        "--scenario",
        scenario,
        "--out",
        hil.to_str().unwrap(),
    ]);
    check_outputs(&hil);
    let report = fs::read_to_string(hil.join("report.md")).unwrap();
    assert!(report.contains("### Against the direct run"));
    // The in-memory link carries f32 values and the device runs the f32
    // controller: each log equals the direct f32 run's byte for byte.
    run(&[
        "sil",
        "--scenario",
        scenario,
        "--scalar",
        "f32",
        "--out",
        sil_f32.to_str().unwrap(),
    ]);
    for id in IDS {
        let direct = fs::read(sil_f32.join(format!("{id}.csv"))).unwrap();
        let bridged = fs::read(hil.join(format!("{id}.csv"))).unwrap();
        assert!(
            direct == bridged,
            "{id}: the bridged log differs from the direct f32 run"
        );
    }
    let _ = fs::remove_dir_all(&dir);
}
