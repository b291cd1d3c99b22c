//! The per-sample log of a closed-loop run on an arm of `N` joints, and its
//! CSV form (SPEC section 7; the per-joint columns `x_1 .. x_N`).
//!
//! One row per sample from `t = 0` to `t = T` inclusive; values are printed by
//! Rust's `{}` for `f64` (shortest round-trip), so a CSV read back gives the
//! same bits.

use std::fmt::Write as _;

/// Number of joints of the paper's arm, the default of [`Log`] and [`Sample`].
pub const JOINTS: usize = 2;

/// One logged sample `t_k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize = JOINTS> {
    /// Sample time `t_k = k Ts` (s).
    pub t: f64,
    /// Joint positions (rad).
    pub q: [f64; N],
    /// Joint velocities (rad/s).
    pub dq: [f64; N],
    /// Reference positions (rad).
    pub qd: [f64; N],
    /// Reference velocities (rad/s).
    pub dqd: [f64; N],
    /// Position error `q - qd` (rad).
    pub e: [f64; N],
    /// Sliding variable.
    pub s: [f64; N],
    /// Commanded torque computed at this sample, held until the next (N m).
    pub u: [f64; N],
    /// External disturbance `tau_d(t_k)` (N m).
    pub tau_d: [f64; N],
    /// Fault torque acting over `[t_k, t_{k+1})` (N m).
    pub tau_f: [f64; N],
    /// The controller's disturbance estimate (0 without an observer).
    pub tau_hat: [f64; N],
    /// First adaptive gain used at this sample (`K1`; AGITSMC `K_hat`).
    pub k1: [f64; N],
    /// Second adaptive gain used at this sample (`K2`; AGITSMC 0).
    pub k2: [f64; N],
    /// Controller status bits (`controller_core::Status`), an extra column.
    pub status: u8,
    /// The whole uncertainty the controller's nominal model sees at `t_k`,
    /// `H_nom q'' + C_nom q' + G_nom + Fv_nom q' - u` with the plant's true
    /// `q''` (equal to `tau_d + tau_f` when the nominal model is the plant's),
    /// an extra column.
    pub tau_total: [f64; N],
}

impl<const N: usize> Default for Sample<N> {
    /// All zeros.
    fn default() -> Self {
        let z = [0.0; N];
        Self {
            t: 0.0,
            q: z,
            dq: z,
            qd: z,
            dqd: z,
            e: z,
            s: z,
            u: z,
            tau_d: z,
            tau_f: z,
            tau_hat: z,
            k1: z,
            k2: z,
            status: 0,
            tau_total: z,
        }
    }
}

/// The CSV header of the 2-joint log, SPEC section 7 order, then the extra
/// `status` and `tau_total` columns ([`csv_header`] for any joint count).
pub const CSV_HEADER: &str = "t,q_1,q_2,dq_1,dq_2,qd_1,qd_2,dqd_1,dqd_2,e_1,e_2,s_1,s_2,\
u_1,u_2,tau_d_1,tau_d_2,tau_f_1,tau_f_2,tau_hat_1,tau_hat_2,k1_1,k1_2,k2_1,k2_2,status,tau_total_1,tau_total_2";

/// The per-joint column groups before `status`, in CSV order.
const GROUPS: [&str; 12] = [
    "q", "dq", "qd", "dqd", "e", "s", "u", "tau_d", "tau_f", "tau_hat", "k1", "k2",
];

/// The CSV header of an `n`-joint log: `t`, each of the 12 per-joint
/// groups (`q_1 .. q_n`, `dq_1 ..`, ...), `status`, `tau_total_1 ..`;
/// [`CSV_HEADER`] for `n = 2`.
pub fn csv_header(n: usize) -> String {
    let mut h = String::from("t");
    let group = |name: &str, h: &mut String| {
        for j in 1..=n {
            let _ = write!(h, ",{name}_{j}");
        }
    };
    for g in GROUPS {
        group(g, &mut h);
    }
    h.push_str(",status");
    group("tau_total", &mut h);
    h
}

/// A whole run: the controller's name and its samples in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Log<const N: usize = JOINTS> {
    /// Run id, e.g. `ofastsmc-paper`.
    pub controller: String,
    /// Samples, `t = 0` first.
    pub rows: Vec<Sample<N>>,
}

impl<const N: usize> Default for Log<N> {
    /// No controller name, no samples.
    fn default() -> Self {
        Self {
            controller: String::new(),
            rows: Vec::new(),
        }
    }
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

impl<const N: usize> Log<N> {
    /// The time series of one column, by its joint-free name (`"e"`, `"u"`,
    /// ...) and 0-based joint index; `t` and `status` ignore the joint.
    ///
    /// # Panics
    /// On an unknown column name or a joint index `>= N` (a programming
    /// error in the caller, never data-dependent).
    pub fn series(&self, column: &str, joint: usize) -> Vec<f64> {
        let pick: fn(&Sample<N>) -> &[f64; N] = match column {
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
        let mut out = String::with_capacity(self.rows.len() * 200 * N + 200);
        out.push_str(&csv_header(N));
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
            let _ = write!(out, ",{}", r.status);
            for x in &r.tau_total {
                let _ = write!(out, ",{x}");
            }
            out.push('\n');
        }
        out
    }

    /// Parses the text written by [`Log::to_csv`].
    pub fn from_csv(controller: &str, text: &str) -> Result<Log<N>, CsvError> {
        let header = csv_header(N);
        let columns = 1 + GROUPS.len() * N + 1 + N;
        // 1 + 12 N numbers, the status byte, then N numbers.
        let status_at = 1 + GROUPS.len() * N;
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h.trim_end() == header => {}
            _ => {
                return Err(CsvError {
                    line: 1,
                    message: format!("expected the header `{header}`"),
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
            if fields.len() != columns {
                return Err(err(format!(
                    "expected {columns} fields, found {}",
                    fields.len()
                )));
            }
            let mut v = vec![0.0; columns];
            for (k, (slot, f)) in v.iter_mut().zip(&fields).enumerate() {
                if k != status_at {
                    *slot = f
                        .parse::<f64>()
                        .map_err(|e| err(format!("`{f}` is not a number: {e}")))?;
                }
            }
            let status = fields[status_at]
                .parse::<u8>()
                .map_err(|e| err(format!("bad status `{}`: {e}", fields[status_at])))?;
            let group = |start: usize| -> [f64; N] { core::array::from_fn(|j| v[start + j]) };
            let g = |k: usize| group(1 + N * k);
            rows.push(Sample {
                t: v[0],
                q: g(0),
                dq: g(1),
                qd: g(2),
                dqd: g(3),
                e: g(4),
                s: g(5),
                u: g(6),
                tau_d: g(7),
                tau_f: g(8),
                tau_hat: g(9),
                k1: g(10),
                k2: g(11),
                status,
                tau_total: group(status_at + 1),
            });
        }
        Ok(Log {
            controller: controller.to_string(),
            rows,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_joint_header_is_the_fixed_one() {
        assert_eq!(csv_header(2), CSV_HEADER);
    }

    #[test]
    fn a_six_joint_log_round_trips_through_csv() {
        let row = Sample::<6> {
            t: 0.001,
            q: [0.1, -0.2, 0.3, 1e-17, 5.0, -6.0],
            status: 3,
            tau_total: [1.0, 2.0, 3.0, 4.0, 5.0, f64::MIN_POSITIVE],
            ..Default::default()
        };
        let log = Log {
            controller: "x".into(),
            rows: vec![Sample::default(), row],
        };
        let text = log.to_csv();
        assert!(text.starts_with("t,q_1,q_2,q_3,q_4,q_5,q_6,dq_1,"));
        assert_eq!(Log::<6>::from_csv("x", &text).unwrap(), log);
        // The header of another joint count is refused.
        assert!(Log::<2>::from_csv("x", &text).is_err());
    }
}
