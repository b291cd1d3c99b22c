//! Resource limits of a run, a sweep and a scenario file, checked before
//! anything is allocated for them, the same for every command (`sil`,
//! `hil`, `pil`, `report`, `sweep`): a scenario that passes
//! [`crate::Scenario::parse`] fits them, and a command that changes the
//! timing (the sample-time study, the sweep's duration) checks again with
//! [`check_timing`].
//!
//! The memory budget: one run needs at most [`BYTES_PER_SAMPLE`] per sample
//! at its peak (the log of 224 B per sample, its CSV text and the log read
//! back from it; 1 301 B measured, `docs/performance.md`). A run may use
//! [`RUN_MEMORY_BUDGET`] (1 GiB), so [`MAX_SAMPLES_PER_RUN`] samples. On the
//! reference machine (24 GiB, 2 cores) that leaves room for what runs at
//! once: `sweep` and `report` run one job per rayon thread and keep only
//! metrics (2 threads: at most 2 GiB); `sil` keeps the logs of all its runs
//! for the figures and the report (measured at the largest accepted
//! duration of the default run with the sample-time study, 383 s: 2.5 GiB;
//! all nine controllers: 3.9 GiB; `docs/performance.md`).

use std::fmt;
use std::io::Read as _;
use std::path::Path;

/// Peak memory of one run per sample (bytes): the log (224 B), its CSV
/// text (about 600 B), the log read back from the CSV (224 B), and the
/// allocator's slack. `docs/performance.md` measures 1 301 B (the peak RSS
/// of a whole `sil` run at the sample limit over its samples); 1400 leaves
/// 7 % margin.
pub const BYTES_PER_SAMPLE: u64 = 1400;

/// Memory one run may use (bytes): 1 GiB.
pub const RUN_MEMORY_BUDGET: u64 = 1 << 30;

/// Largest number of samples of one run (`round(T / Ts) + 1`): what fits
/// in [`RUN_MEMORY_BUDGET`] at [`BYTES_PER_SAMPLE`]; 766 958 samples, 766 s
/// at the paper's 1 ms (76 times its 10 s).
pub const MAX_SAMPLES_PER_RUN: u64 = RUN_MEMORY_BUDGET / BYTES_PER_SAMPLE;

/// Largest number of RK4 sub-steps per sample: 100 times the paper's 10
/// (the RK4 convergence test refines to 100). It bounds the time of a run,
/// not its memory: at the sample limit, 1000 sub-steps are 8e8 RK4 steps,
/// minutes of computing, where 2^32 - 1 would be years.
pub const MAX_SUBSTEPS: u32 = 1000;

/// Largest number of `[[disturbance]]` terms: each is evaluated at every
/// RK4 stage, so the count multiplies the run's time; 64 is 16 times the
/// paper's 4.
pub const MAX_DISTURBANCE_TERMS: usize = 64;

/// Largest number of `[[fault]]` entries: checked at every sample, like
/// the disturbance terms; 64 is 64 times the paper's one.
pub const MAX_FAULTS: usize = 64;

/// Largest `--runs` of `cargo xtask sweep`: each draw keeps its parameters
/// and, per controller, its metrics and a CSV line (about 1 kB in all), so
/// 100 000 draws of 3 controllers keep 0.3 GB; at the measured 37.5 s per
/// 1000 draws they take about an hour on 2 cores.
pub const MAX_SWEEP_RUNS: usize = 100_000;

/// Largest scenario or sweep-ranges file (bytes): 1 MiB, 300 times the
/// largest shipped one; it bounds the parser's memory, the number of
/// keys and the length of `name` and `description`.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// A number as an error message shows it: plainly when that is short,
/// else in exponent notation (`1e300`, not 301 digits).
pub fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A byte count in binary units, e.g. `2.3 GiB`.
pub fn bytes(b: f64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{v:.0} B")
    } else if v.is_finite() && v < 1024.0 {
        format!("{v:.1} {}", UNITS[unit])
    } else {
        format!("{b:.1e} B")
    }
}

/// A limit exceeded: what, the computed value and the limit, in one line.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitError(pub String);

impl fmt::Display for LimitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LimitError {}

/// The number of samples of a run of `duration` at `ts`, `round(T / Ts) + 1`,
/// in `f64` (so that it never saturates).
pub fn samples(ts: f64, duration: f64) -> f64 {
    (duration / ts).round() + 1.0
}

/// Checks the samples of a run of `duration` at `ts` against
/// [`MAX_SAMPLES_PER_RUN`]; `ts` and `duration` must be positive and finite.
/// The message names both.
pub fn check_samples(ts: f64, duration: f64) -> Result<u64, LimitError> {
    let n = samples(ts, duration);
    if n <= MAX_SAMPLES_PER_RUN as f64 {
        return Ok(n as u64);
    }
    Err(LimitError(format!(
        "`duration` = {} s at `ts` = {} s is {} samples: more than the limit of {MAX_SAMPLES_PER_RUN} per run \
         (it would need {} of memory; the budget is {} per run at {BYTES_PER_SAMPLE} B per sample)",
        shown(duration),
        shown(ts),
        shown(n),
        bytes(n * BYTES_PER_SAMPLE as f64),
        bytes(RUN_MEMORY_BUDGET as f64),
    )))
}

/// Checks `substeps` against [`MAX_SUBSTEPS`]; the message reads after the key.
pub fn check_substeps(substeps: u32) -> Result<(), LimitError> {
    if (1..=MAX_SUBSTEPS).contains(&substeps) {
        Ok(())
    } else {
        Err(LimitError(format!(
            "= {substeps} is not allowed: must be in [1, {MAX_SUBSTEPS}] (the limit bounds a run's time)"
        )))
    }
}

/// Checks the timing of a run: `ts` and `duration` positive and finite,
/// `duration` a whole number of samples, the samples and sub-steps within
/// their limits. On error: the key (`ts`, `duration`, `substeps`) and the
/// message, which reads after the key (too many samples: `duration`, the
/// message naming both).
pub fn check_timing(
    ts: f64,
    duration: f64,
    substeps: u32,
) -> Result<u64, (&'static str, LimitError)> {
    let positive = |key, x: f64| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err((
                key,
                LimitError(format!(
                    "= {} is not allowed: must be in (0, inf)",
                    shown(x)
                )),
            ))
        }
    };
    positive("ts", ts)?;
    positive("duration", duration)?;
    let n = (duration / ts).round();
    if n < 1.0 {
        return Err((
            "ts",
            LimitError(format!(
                "= {} s is longer than the duration {} s: a run needs at least one sample interval",
                shown(ts),
                shown(duration)
            )),
        ));
    }
    if (n * ts - duration).abs() > 1e-9 * duration {
        return Err((
            "duration",
            LimitError(format!(
                "= {} is not a positive whole number of samples of ts = {}",
                shown(duration),
                shown(ts)
            )),
        ));
    }
    let samples = check_samples(ts, duration).map_err(|e| ("duration", e))?;
    check_substeps(substeps).map_err(|e| ("substeps", e))?;
    Ok(samples)
}

/// Checks a count of `what` (e.g. `[[disturbance]]` terms) against `limit`.
pub fn check_count(what: &str, count: usize, limit: usize, why: &str) -> Result<(), LimitError> {
    if count <= limit {
        Ok(())
    } else {
        Err(LimitError(format!(
            "{count} {what}: more than the limit of {limit} ({why})"
        )))
    }
}

/// Checks the number of sweep draws: in `[1, MAX_SWEEP_RUNS]`.
pub fn check_sweep_runs(runs: usize) -> Result<(), LimitError> {
    if (1..=MAX_SWEEP_RUNS).contains(&runs) {
        Ok(())
    } else {
        Err(LimitError(format!(
            "--runs {runs} is not allowed: must be in [1, {MAX_SWEEP_RUNS}] \
             (100 000 draws keep about 0.3 GB and take about an hour on 2 cores)"
        )))
    }
}

/// Reads a text file of at most `limit` bytes: a regular file only (a FIFO,
/// a device such as `/dev/zero` or a directory is refused before it is
/// opened for reading), its size checked from its metadata first and the
/// read bounded, so that a file that grows meanwhile cannot fill memory.
pub fn read_bounded(path: &Path, limit: u64) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err(format!(
            "not a regular file ({}): only regular files are read",
            file_kind(&meta)
        ));
    }
    let too_large = |size: u64| {
        format!(
            "the file has {size} bytes: more than the limit of {limit} ({})",
            bytes(limit as f64)
        )
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut data = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut data)
        .map_err(|e| format!("cannot read: {e}"))?;
    if data.len() as u64 > limit {
        return Err(too_large(data.len() as u64));
    }
    String::from_utf8(data).map_err(|e| format!("not UTF-8 text: {e}"))
}

fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_limit_is_the_budget_over_the_bytes_per_sample() {
        let (max, per, budget) = (MAX_SAMPLES_PER_RUN, BYTES_PER_SAMPLE, RUN_MEMORY_BUDGET);
        assert!(max * per <= budget && (max + 1) * per > budget);
        // The paper's run (10 001 samples) fits 76 times over.
        assert_eq!(max, 766_958);
        assert_eq!(max / 10_001, 76);
    }

    #[test]
    fn huge_runs_are_refused_with_the_memory_they_would_need() {
        let e = check_samples(1e-300, 10.0).unwrap_err().0;
        assert!(e.contains("9.999999999999999e300 samples"), "{e}");
        assert!(e.contains("766958"), "{e}");
        assert!(e.contains("would need 1.4e304 B"), "{e}");
        let e = check_samples(1e-9, 1e5).unwrap_err().0;
        assert!(e.contains("100000000000001 samples"), "{e}");
        assert!(e.contains("would need 124.3 PiB"), "{e}");
        assert_eq!(check_samples(1e-3, 10.0), Ok(10_001));
        // The last accepted and the first refused duration at 1 ms.
        let last = (MAX_SAMPLES_PER_RUN - 1) as f64 * 1e-3;
        assert!(check_samples(1e-3, last).is_ok());
        assert!(check_samples(1e-3, last + 1e-3).is_err());
    }

    #[test]
    fn substeps_and_counts_have_limits() {
        assert!(check_substeps(0).is_err());
        assert!(check_substeps(MAX_SUBSTEPS).is_ok());
        let e = check_substeps(u32::MAX).unwrap_err().0;
        assert!(e.contains("4294967295") && e.contains("[1, 1000]"), "{e}");
        assert!(check_count("terms", 65, 64, "x").is_err());
        assert!(check_count("terms", 64, 64, "x").is_ok());
        assert!(check_sweep_runs(0).is_err());
        assert!(check_sweep_runs(1).is_ok());
        assert!(check_sweep_runs(MAX_SWEEP_RUNS + 1).is_err());
        assert!(check_sweep_runs(1_000_000_000).is_err());
    }

    #[test]
    fn numbers_are_shown_short() {
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(0.001), "0.001");
        assert_eq!(shown(1e-50), "1e-50");
        assert_eq!(shown(10.0), "10");
        assert_eq!(bytes(1300.0 * 1e14), "115.5 PiB");
        assert_eq!(bytes(512.0), "512 B");
    }

    #[test]
    fn only_bounded_regular_files_are_read() {
        let e = read_bounded(Path::new("/dev/zero"), 1024).unwrap_err();
        assert!(e.contains("character device"), "{e}");
        let e = read_bounded(Path::new("/"), 1024).unwrap_err();
        assert!(e.contains("directory"), "{e}");
        let dir = std::env::temp_dir().join(format!("limits-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.toml");
        std::fs::write(&big, vec![b'#'; 2048]).unwrap();
        let e = read_bounded(&big, 1024).unwrap_err();
        assert!(e.contains("2048 bytes") && e.contains("1024"), "{e}");
        assert_eq!(read_bounded(&big, 4096).unwrap().len(), 2048);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
