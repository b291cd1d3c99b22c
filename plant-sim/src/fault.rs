//! Actuator faults `tau_f`, paper (39) and beyond.
//!
//! A fault acts on the commanded torque `u_k` held over the sample interval
//! `[t_k, t_{k+1})`: the applied torque is `u_k + tau_f,k`. It is active on
//! that interval if and only if `onset < t_k` (and `t_k <= end`, when an end is
//! given), constant over the interval (SPEC section 3: `k Ts > 3 s`).

use nalgebra::SVector;
use serde::Deserialize;

/// One actuator fault on an arm of `N` joints (the paper's 2 by default).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActuatorFault<const N: usize = 2> {
    /// Loss of effectiveness (39): `tau_f = -factor * u`, per joint; a factor
    /// of 1 is a total loss of that joint's torque.
    LossOfEffectiveness {
        /// Onset time (s): active on samples with `t_k > onset`.
        onset: f64,
        /// End time (s), if the actuator recovers: active while `t_k <= end`.
        #[serde(default)]
        end: Option<f64>,
        /// Lost fraction of each joint's torque, in [0, 1].
        #[serde(deserialize_with = "crate::per_joint::array")]
        factor: [f64; N],
    },
    /// A constant additive bias: `tau_f = bias`.
    ConstantBias {
        /// Onset time (s).
        onset: f64,
        /// End time (s), if any.
        #[serde(default)]
        end: Option<f64>,
        /// Bias torque per joint (N m).
        #[serde(deserialize_with = "crate::per_joint::array")]
        bias: [f64; N],
    },
    /// A stuck actuator: the applied torque of each joint marked `true` stays
    /// at the command of the first faulty sample, `tau_f = u_stuck - u`.
    Stuck {
        /// Onset time (s).
        onset: f64,
        /// End time (s), if any.
        #[serde(default)]
        end: Option<f64>,
        /// Which joints are stuck.
        #[serde(deserialize_with = "crate::per_joint::array")]
        joints: [bool; N],
    },
}

impl ActuatorFault<2> {
    /// The paper's (39): loss of effectiveness `[0.4, 0.3]` from `t > 3 s`.
    pub fn paper() -> Self {
        Self::paper_pattern()
    }
}

impl<const N: usize> ActuatorFault<N> {
    /// The paper's pattern (39) on every joint: loss of effectiveness 0.4
    /// on odd joints (1, 3, ...), 0.3 on even ones, from `t > 3 s`
    /// ([`ActuatorFault::paper`] for 2 joints).
    pub fn paper_pattern() -> Self {
        ActuatorFault::LossOfEffectiveness {
            onset: 3.0,
            end: None,
            factor: core::array::from_fn(|j| if j % 2 == 0 { 0.4 } else { 0.3 }),
        }
    }

    /// The fault's `(onset, end)` times (s).
    pub fn window(&self) -> (f64, Option<f64>) {
        match *self {
            ActuatorFault::LossOfEffectiveness { onset, end, .. }
            | ActuatorFault::ConstantBias { onset, end, .. }
            | ActuatorFault::Stuck { onset, end, .. } => (onset, end),
        }
    }

    /// `true` if the fault acts over the interval starting at `t_k`.
    pub fn is_active(&self, t_k: f64) -> bool {
        let (onset, end) = self.window();
        t_k > onset && end.is_none_or(|e| t_k <= e)
    }

    /// Checks the values; the error names the key and why it is wrong.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let (onset, end) = self.window();
        if !onset.is_finite() {
            return Err(("onset", "must be a finite number".into()));
        }
        if let Some(e) = end {
            if !(e.is_finite() && e >= onset) {
                return Err((
                    "end",
                    format!("= {e} is not allowed: must be in [onset, inf)"),
                ));
            }
        }
        match *self {
            ActuatorFault::LossOfEffectiveness { factor, .. } => {
                if let Some(f) = factor.iter().find(|f| !(0.0..=1.0).contains(*f)) {
                    return Err(("factor", format!("= {f} is not allowed: must be in [0, 1]")));
                }
            }
            ActuatorFault::ConstantBias { bias, .. } => {
                if !bias.iter().all(|b| b.is_finite()) {
                    return Err(("bias", "must be finite".into()));
                }
            }
            ActuatorFault::Stuck { .. } => {}
        }
        Ok(())
    }
}

/// The faults of a run with the memory a stuck actuator needs.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSet<const N: usize = 2> {
    faults: Vec<ActuatorFault<N>>,
    /// Torque held by each stuck fault, captured at its first active sample.
    stuck_at: Vec<Option<SVector<f64, N>>>,
}

impl<const N: usize> FaultSet<N> {
    /// A fault set in its initial (nothing captured) state.
    pub fn new(faults: Vec<ActuatorFault<N>>) -> Self {
        let stuck_at = vec![None; faults.len()];
        Self { faults, stuck_at }
    }

    /// The faults.
    pub fn faults(&self) -> &[ActuatorFault<N>] {
        &self.faults
    }

    /// The total fault torque over `[t_k, t_{k+1})` for the command `u`.
    pub fn torque(&mut self, t_k: f64, u: &SVector<f64, N>) -> SVector<f64, N> {
        let mut tau = SVector::zeros();
        for (fault, stuck) in self.faults.iter().zip(self.stuck_at.iter_mut()) {
            if !fault.is_active(t_k) {
                *stuck = None;
                continue;
            }
            match *fault {
                ActuatorFault::LossOfEffectiveness { factor, .. } => {
                    tau -= SVector::from(factor).component_mul(u);
                }
                ActuatorFault::ConstantBias { bias, .. } => tau += SVector::from(bias),
                ActuatorFault::Stuck { joints, .. } => {
                    let held = *stuck.get_or_insert(*u);
                    for ((t, &j), (h, c)) in tau
                        .iter_mut()
                        .zip(joints.iter())
                        .zip(held.iter().zip(u.iter()))
                    {
                        if j {
                            *t += h - c;
                        }
                    }
                }
            }
        }
        tau
    }
}
