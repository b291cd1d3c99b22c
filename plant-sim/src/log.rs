//! The per-sample log of a closed-loop run, and its CSV form (SPEC section 7).
//!
//! One row per sample from `t = 0` to `t = T` inclusive; values are printed by
//! Rust's `{}` for `f64` (shortest round-trip), so a CSV read back gives the
//! same bits.

use std::fmt::Write as _;

/// Number of joints of the logged arm.
pub const JOINTS: usize = 2;

/// One logged sample `t_k`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Sample time `t_k = k Ts` (s).
    pub t: f64,
    /// Joint positions (rad).
    pub q: [f64; JOINTS],
    /// Joint velocities (rad/s).
    pub dq: [f64; JOINTS],
    /// Reference positions (rad).
    pub qd: [f64; JOINTS],
    /// Reference velocities (rad/s).
    pub dqd: [f64; JOINTS],
    /// Position error `q - qd` (rad).
    pub e: [f64; JOINTS],
    /// Sliding variable.
    pub s: [f64; JOINTS],
    /// Commanded torque computed at this sample, held until the next (N m).
    pub u: [f64; JOINTS],
    /// External disturbance `tau_d(t_k)` (N m).
    pub tau_d: [f64; JOINTS],
    /// Fault torque acting over `[t_k, t_{k+1})` (N m).
    pub tau_f: [f64; JOINTS],
    /// The controller's disturbance estimate (0 without an observer).
    pub tau_hat: [f64; JOINTS],
    /// First adaptive gain used at this sample (`K1`; AGITSMC `K_hat`).
    pub k1: [f64; JOINTS],
    /// Second adaptive gain used at this sample (`K2`; AGITSMC 0).
    pub k2: [f64; JOINTS],
    /// Controller status bits (`controller_core::Status`), an extra column.
    pub status: u8,
    /// The whole uncertainty the controller's nominal model sees at `t_k`,
    /// `H_nom q'' + C_nom q' + G_nom + Fv_nom q' - u` with the plant's true
    /// `q''` (equal to `tau_d + tau_f` when the nominal model is the plant's),
    /// an extra column.
    pub tau_total: [f64; JOINTS],
}

/// The CSV header, SPEC section 7 order, then the extra `status` and
/// `tau_total` columns.
pub const CSV_HEADER: &str = "t,q_1,q_2,dq_1,dq_2,qd_1,qd_2,dqd_1,dqd_2,e_1,e_2,s_1,s_2,\
u_1,u_2,tau_d_1,tau_d_2,tau_f_1,tau_f_2,tau_hat_1,tau_hat_2,k1_1,k1_2,k2_1,k2_2,status,tau_total_1,tau_total_2";

/// Number of columns of [`CSV_HEADER`].
const COLUMNS: usize = 28;

/// A whole run: the controller's name and its samples in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    /// Run id, e.g. `ofastsmc-paper`.
    pub controller: String,
    /// Samples, `t = 0` first.
    pub rows: Vec<Sample>,
}

/// A CSV that does not have the layout of [`CSV_HEADER`].
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for CsvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for CsvError {}

impl Log {
    /// The time series of one column, by its joint-free name (`"e"`, `"u"`,
    /// ...) and 0-based joint index; `t` and `status` ignore the joint.
    ///
    /// # Panics
    /// On an unknown column name or a joint index `>= JOINTS` (a programming
    /// error in the caller, never data-dependent).
    pub fn series(&self, column: &str, joint: usize) -> Vec<f64> {
        let pick: fn(&Sample) -> &[f64; JOINTS] = match column {
            "t" => return self.rows.iter().map(|r| r.t).collect(),
            "status" => return self.rows.iter().map(|r| f64::from(r.status)).collect(),
            "q" => |r| &r.q,
            "dq" => |r| &r.dq,
            "qd" => |r| &r.qd,
            "dqd" => |r| &r.dqd,
            "e" => |r| &r.e,
            "s" => |r| &r.s,
            "u" => |r| &r.u,
            "tau_d" => |r| &r.tau_d,
            "tau_f" => |r| &r.tau_f,
            "tau_hat" => |r| &r.tau_hat,
            "tau_total" => |r| &r.tau_total,
            "k1" => |r| &r.k1,
            "k2" => |r| &r.k2,
            other => panic!("unknown log column `{other}`"),
        };
        self.rows.iter().map(|r| pick(r)[joint]).collect()
    }

    /// The log as CSV text (header plus one line per sample).
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.rows.len() * 400 + 200);
        out.push_str(CSV_HEADER);
        out.push('\n');
        for r in &self.rows {
            let _ = write!(out, "{}", r.t);
            for v in [
                &r.q, &r.dq, &r.qd, &r.dqd, &r.e, &r.s, &r.u, &r.tau_d, &r.tau_f, &r.tau_hat,
                &r.k1, &r.k2,
            ] {
                for x in v {
                    let _ = write!(out, ",{x}");
                }
            }
            let _ = writeln!(out, ",{},{},{}", r.status, r.tau_total[0], r.tau_total[1]);
        }
        out
    }

    /// Parses the text written by [`Log::to_csv`].
    pub fn from_csv(controller: &str, text: &str) -> Result<Log, CsvError> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h.trim_end() == CSV_HEADER => {}
            _ => {
                return Err(CsvError {
                    line: 1,
                    message: format!("expected the header `{CSV_HEADER}`"),
                })
            }
        }
        let mut rows = Vec::new();
        for (i, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let err = |message: String| CsvError {
                line: i + 1,
                message,
            };
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != COLUMNS {
                return Err(err(format!(
                    "expected {COLUMNS} fields, found {}",
                    fields.len()
                )));
            }
            // 25 numbers, the status byte, then 2 numbers.
            const STATUS: usize = 25;
            let mut v = [0.0; COLUMNS];
            for (k, (slot, f)) in v.iter_mut().zip(&fields).enumerate() {
                if k != STATUS {
                    *slot = f
                        .parse::<f64>()
                        .map_err(|e| err(format!("`{f}` is not a number: {e}")))?;
                }
            }
            let status = fields[STATUS]
                .parse::<u8>()
                .map_err(|e| err(format!("bad status `{}`: {e}", fields[STATUS])))?;
            let pair = |k: usize| [v[1 + 2 * k], v[2 + 2 * k]];
            rows.push(Sample {
                t: v[0],
                q: pair(0),
                dq: pair(1),
                qd: pair(2),
                dqd: pair(3),
                e: pair(4),
                s: pair(5),
                u: pair(6),
                tau_d: pair(7),
                tau_f: pair(8),
                tau_hat: pair(9),
                k1: pair(10),
                k2: pair(11),
                status,
                tau_total: [v[STATUS + 1], v[STATUS + 2]],
            });
        }
        Ok(Log {
            controller: controller.to_string(),
            rows,
        })
    }
}
