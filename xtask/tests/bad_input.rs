//! Bad input end to end, through the built `xtask` binary: every malformed
//! scenario of `tests/fixtures/malformed/` and ranges file of
//! `tests/fixtures/malformed_ranges/` gets a one-line error naming the key
//! and the line, a non-zero exit and no output directory; bad command
//! lines are refused; a FIFO or `/dev/zero` as the scenario neither blocks
//! nor fills memory; an interrupted `sil` or `sweep` (SIGINT by PID
//! part-way) leaves the previous output directory byte for byte as it was.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask is in the workspace")
        .to_path_buf()
}

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-bad-input-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `cmd`, killing it (and failing) if it takes longer than `limit`:
/// bad input must never hang.
fn run_bounded(mut cmd: Command, limit: Duration) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("{cmd:?} did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).trim().to_string()
}

/// The `# expect: key=K line=N` and `# args: ...` header of a fixture.
fn expectation(path: &Path) -> (String, usize, Vec<String>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let expect = lines
        .next()
        .and_then(|l| l.strip_prefix("# expect: "))
        .unwrap();
    let (key, line) = expect.split_once(' ').unwrap();
    let key = key.strip_prefix("key=").unwrap().to_string();
    let line = line.strip_prefix("line=").unwrap().parse().unwrap();
    let args = lines
        .next()
        .and_then(|l| l.strip_prefix("# args:"))
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect();
    (key, line, args)
}

fn fixtures(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(workspace().join("tests/fixtures").join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 6, "{dir}: {files:?}");
    files
}

/// Checks a refused command: non-zero exit, one line naming the file, the
/// line and the key, and nothing in `scratch` (no output, no staging).
fn check_refused(o: &Output, file: &Path, key: &str, line: usize, scratch: &Path) {
    let err = stderr(o);
    let name = file.display();
    assert!(!o.status.success(), "{name}: accepted");
    assert_eq!(err.lines().count(), 1, "{name}: not one line:\n{err}");
    assert!(
        err.contains(&format!("{name}:{line}: ")),
        "{name}: not at line {line}: {err}"
    );
    if !key.is_empty() {
        assert!(
            err.contains(&format!("key `{key}`")),
            "{name}: key `{key}` not named: {err}"
        );
    }
    let left: Vec<_> = fs::read_dir(scratch).unwrap().collect();
    assert!(left.is_empty(), "{name}: left {left:?}");
}

#[test]
fn each_malformed_scenario_is_refused_in_one_line_naming_key_and_line() {
    let dir = scratch("scenarios");
    for file in fixtures("malformed") {
        let (key, line, args) = expectation(&file);
        let mut cmd = xtask();
        cmd.arg("sil")
            .arg("--scenario")
            .arg(&file)
            .arg("--out")
            .arg(dir.join("out"))
            .args(&args);
        let o = run_bounded(cmd, Duration::from_secs(60));
        check_refused(&o, &file, &key, line, &dir);
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn each_malformed_ranges_file_is_refused_in_one_line_naming_key_and_line() {
    let dir = scratch("ranges");
    for file in fixtures("malformed_ranges") {
        let (key, line, args) = expectation(&file);
        let mut cmd = xtask();
        cmd.args(["sweep", "--runs", "2", "--ranges"])
            .arg(&file)
            .arg("--out")
            .arg(dir.join("out"))
            .args(&args);
        let o = run_bounded(cmd, Duration::from_secs(60));
        check_refused(&o, &file, &key, line, &dir);
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_same_limits_apply_to_hil() {
    let dir = scratch("hil-limits");
    for name in [
        "ts_tiny",
        "substeps_max",
        "initial_q_three_joints",
        "eps_underflows_f32",
    ] {
        let file = workspace().join(format!("tests/fixtures/malformed/{name}.toml"));
        let (key, line, _) = expectation(&file);
        let mut cmd = xtask();
        cmd.args(["hil", "--scenario"])
            .arg(&file)
            .arg("--out")
            .arg(dir.join("out"));
        let o = run_bounded(cmd, Duration::from_secs(60));
        check_refused(&o, &file, &key, line, &dir);
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn hil_refuses_a_sample_time_that_is_not_whole_microseconds() {
    let dir = scratch("hil-ts");
    let file = dir.join("ts.toml");
    fs::write(&file, "[timing]\nts = 0.0010005\nduration = 1.0005\n").unwrap();
    let out = dir.join("out");
    let o = run_bounded(
        {
            let mut c = xtask();
            c.args(["hil", "--controllers", "pid", "--scenario"])
                .arg(&file)
                .arg("--out")
                .arg(&out);
            c
        },
        Duration::from_secs(60),
    );
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains(":2: key `timing.ts`"), "{err}");
    assert!(err.contains("whole number of microseconds"), "{err}");
    assert!(!out.exists());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_command_lines_are_refused() {
    let dir = scratch("cli");
    let out = dir.join("out");
    let cases: [(&[&str], &str); 6] = [
        (
            &["sil", "--controllers", "pid,sta,pid"],
            "`pid` is given twice",
        ),
        (
            &["sil", "--controllers", "pid,nope"],
            "unknown controller `nope`",
        ),
        (&["sweep", "--runs", "0"], "must be in [1, 100000]"),
        (&["sweep", "--runs", "1000000000"], "must be in [1, 100000]"),
        (
            &["hil", "--transport", "serial:/dev/null@0"],
            "baud rate 0 is not allowed: must be in [1200, 4000000]",
        ),
        (
            &["hil", "--transport", "serial:/dev/null@99999999"],
            "baud rate 99999999 is not allowed",
        ),
    ];
    for (args, expected) in cases {
        let mut cmd = xtask();
        cmd.args(args).arg("--out").arg(&out);
        let o = run_bounded(cmd, Duration::from_secs(60));
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_fifo_a_device_or_a_huge_file_as_scenario_is_refused_without_blocking() {
    let dir = scratch("files");
    let fifo = dir.join("fifo.toml");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let big = dir.join("big.toml");
    fs::write(&big, "#".repeat(2 << 20)).unwrap();
    let out = dir.join("out");
    for (file, expected) in [
        (fifo.as_path(), "not a regular file (a FIFO)"),
        (
            Path::new("/dev/zero"),
            "not a regular file (a character device)",
        ),
        (dir.as_path(), "not a regular file (a directory)"),
        (
            big.as_path(),
            "the file has 2097152 bytes: more than the limit of 1048576",
        ),
    ] {
        let mut cmd = xtask();
        cmd.args(["sil", "--scenario"])
            .arg(file)
            .arg("--out")
            .arg(&out);
        let o = run_bounded(cmd, Duration::from_secs(30));
        assert!(!o.status.success(), "{}", file.display());
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(expected), "{err}");
        assert!(!out.exists());
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn name_and_description_are_escaped_in_the_report() {
    let dir = scratch("escape");
    let file = dir.join("sc.toml");
    fs::write(
        &file,
        "name = \"<img src=x onerror=alert(1)>\"\n\
         description = \"| *bold* [link](http://x) `code`\\n# heading\"\n\
         [timing]\nduration = 0.2\n",
    )
    .unwrap();
    let out = dir.join("out");
    let mut cmd = xtask();
    cmd.args(["sil", "--controllers", "pid", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(&out);
    let o = run_bounded(cmd, Duration::from_secs(120));
    assert!(o.status.success(), "{}", stderr(&o));
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    let head: Vec<&str> = md.lines().take(3).collect();
    assert_eq!(
        head,
        [
            "# Paper reproduction: scenario &lt;img src=x onerror=alert(1)&gt;",
            "",
            "\\| \\*bold\\* \\[link\\](http://x) \\`code\\` # heading",
        ]
    );
    assert!(!md.contains("<img"));
    fs::remove_dir_all(&dir).unwrap();
}

/// Every file under `dir` with its bytes, in path order.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.clone(), fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Starts `args` with `--out out` over a previous output, waits until
/// `ready` holds for the staging directory, sends SIGINT to the PID, and
/// checks: non-zero exit, the previous output byte for byte as it was, and
/// nothing else beside it but the staging directory marked incomplete.
fn interrupt(name: &str, args: &[&str], ready: fn(&Path) -> bool) {
    let dir = scratch(name);
    let out = dir.join("out");
    fs::create_dir_all(out.join("ts_2ms")).unwrap();
    fs::write(out.join("metrics.json"), "{\"previous\": true}\n").unwrap();
    fs::write(out.join("report.md"), "# the previous report\n").unwrap();
    fs::write(out.join("ts_2ms/agitsmc.csv"), "t\n0\n").unwrap();
    let before = snapshot(&out);

    let mut child = xtask()
        .args(args)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let staging = dir.join(format!(".out.incomplete-{}", child.id()));
    let start = Instant::now();
    while !ready(&staging) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the interrupt"
        );
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "never got part-way"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert!(!status.success(), "exit {status:?} after SIGINT");
    assert_eq!(snapshot(&out), before, "the previous output changed");
    let mut beside: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "out")
        .collect();
    beside.retain(|n| !n.contains(".incomplete-"));
    assert!(beside.is_empty(), "{beside:?}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_sil_leaves_the_previous_output_as_it_was() {
    // Interrupted once the first CSV is written: part-way through the runs.
    interrupt("sigint-sil", &["sil"], |staging| {
        fs::read_dir(staging).is_ok_and(|d| {
            d.flatten()
                .any(|e| e.path().extension().is_some_and(|x| x == "csv"))
        })
    });
}

#[test]
fn an_interrupted_sweep_leaves_the_previous_output_as_it_was() {
    // The sweep stages its outputs at the end: interrupted while it runs.
    interrupt("sigint-sweep", &["sweep", "--runs", "200"], |_| {
        std::thread::sleep(Duration::from_millis(1500));
        true
    });
}
