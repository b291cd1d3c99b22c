//! Plant-only effects that the controllers never see directly: Coulomb
//! friction, a payload step on link 2, actuator saturation, and the sensor
//! chain (encoder quantisation and measurement delay). Each is off unless
//! its scenario section is present, and a run without them is bit-identical
//! to one from before they existed.
//!
//! * Coulomb friction ([`CoulombFriction`]), a plant torque
//!   `tau_c = -Fc tanh(q' / v_s)` per joint, added to (1) at every RK4 stage:
//!   the `tanh` regularises `-Fc sign(q')` over the velocity `v_s`, which
//!   keeps the ODE smooth for RK4.
//! * Payload ([`Payload`]): from the first sample with `t_k > onset` on, link
//!   2 carries `mass` more at its tip (the arm's masses are lumped at the
//!   tips, so the plant's `m2` becomes `m2 + mass`); the state is continuous
//!   across the step.
//! * Actuator saturation ([`ActuatorSaturation`]): the torque the actuator
//!   delivers over a sample interval is
//!   `clamp(u_k + tau_f,k, -limit, limit)` per joint.
//! * Sensor chain ([`SensorModel`]): the controller at `t_k` sees
//!   `y_{k-delay}`, where `y = Q(x + noise)` and
//!   `Q_r(x) = r round(x / r)` is an encoder of resolution `r` (no
//!   quantisation for `r = 0`); before `delay` samples exist it sees `y_0`.
//!   With `velocity = "differenced"` the board has no velocity signal: the
//!   velocity it reports is `(q_k - q_{k-1}) / Ts` of those quantised,
//!   delayed positions (0 at the first sample). With `applied_torque =
//!   true` the board also measures the torque its actuators delivered (its
//!   current sensing): at `t_k` the controller gets the torque delivered over
//!   `[t_{k-1-delay}, t_{k-delay}]` (command, fault and saturation, as old as
//!   the positions; none before it exists).

use std::collections::VecDeque;

pub use controller_core::VelocitySource;
use nalgebra::SVector;
use serde::Deserialize;

use crate::state::JointState;

/// `[friction]`: Coulomb friction in the plant.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoulombFriction<const N: usize = 2> {
    /// Coulomb friction torque `Fc` per joint (N m), >= 0.
    #[serde(deserialize_with = "crate::per_joint::array")]
    pub coulomb: [f64; N],
    /// Regularisation velocity `v_s` of `tanh(q' / v_s)` (rad/s), > 0.
    #[serde(default = "default_smoothing")]
    pub smoothing: f64,
}

/// The default regularisation velocity of [`CoulombFriction`], for serde.
fn default_smoothing() -> f64 {
    CoulombFriction::<2>::default_smoothing()
}

impl CoulombFriction {
    /// 0.01 rad/s: well below the reference's velocities (0.25-1 rad/s), and
    /// with `Fc / (v_s mu)` (`mu` the smallest inertia, 0.08 kg m^2) about
    /// 600 1/s for `Fc = 0.5 N m`, far inside RK4's stability region at the
    /// sub-step `h = 0.1 ms` (`h x 600 = 0.06 < 2.78`).
    fn default_smoothing() -> f64 {
        0.01
    }
}

impl<const N: usize> CoulombFriction<N> {
    /// The friction torque at the velocities `dq`.
    pub fn torque(&self, dq: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|j, _| -self.coulomb[j] * (dq[j] / self.smoothing).tanh())
    }

    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if let Some(f) = self.coulomb.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
            return Err((
                "coulomb",
                format!("= {f} is not allowed: must be in [0, inf)"),
            ));
        }
        if !(self.smoothing.is_finite() && self.smoothing > 0.0) {
            return Err((
                "smoothing",
                format!("= {} is not allowed: must be in (0, inf)", self.smoothing),
            ));
        }
        Ok(())
    }
}

/// `[payload]`: a mass picked up by link 2.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// The payload acts on the samples with `t_k > onset` (s), finite.
    pub onset: f64,
    /// Added mass at the tip of link 2 (kg), >= 0.
    pub mass: f64,
}

impl Payload {
    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if !self.onset.is_finite() {
            return Err(("onset", "must be a finite number".into()));
        }
        if !(self.mass.is_finite() && self.mass >= 0.0) {
            return Err((
                "mass",
                format!("= {} is not allowed: must be in [0, inf)", self.mass),
            ));
        }
        Ok(())
    }
}

/// `[actuator]`: the actuators' torque limit.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSaturation<const N: usize = 2> {
    /// Largest torque each actuator delivers (N m), > 0.
    #[serde(deserialize_with = "crate::per_joint::array")]
    pub torque_limit: [f64; N],
}

impl<const N: usize> ActuatorSaturation<N> {
    /// The delivered torque for the requested `tau` (command plus fault).
    pub fn apply(&self, tau: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|j, _| tau[j].clamp(-self.torque_limit[j], self.torque_limit[j]))
    }

    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        match self
            .torque_limit
            .iter()
            .find(|l| !(l.is_finite() && **l > 0.0))
        {
            Some(l) => Err((
                "torque_limit",
                format!("= {l} is not allowed: must be in (0, inf)"),
            )),
            None => Ok(()),
        }
    }
}

/// Largest measurement delay a scenario may ask for (samples).
pub const MAX_DELAY: u32 = 1000;

/// `[sensor]`: encoder quantisation and measurement delay.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorModel<const N: usize = 2> {
    /// Position resolution per joint (rad), >= 0 (0: not quantised).
    #[serde(
        default = "crate::per_joint::zeros",
        deserialize_with = "crate::per_joint::array"
    )]
    pub q_resolution: [f64; N],
    /// Velocity resolution per joint (rad/s), >= 0 (0: not quantised).
    #[serde(
        default = "crate::per_joint::zeros",
        deserialize_with = "crate::per_joint::array"
    )]
    pub dq_resolution: [f64; N],
    /// Measurement delay (whole samples), in [0, MAX_DELAY].
    #[serde(default)]
    pub delay: u32,
    /// `"measured"` (default): the velocity is measured (then quantised to
    /// `dq_resolution` and delayed); `"differenced"`: it is the difference
    /// of the reported positions over `Ts`.
    #[serde(default)]
    pub velocity: VelocitySource,
    /// `true`: the board measures the torque the actuators delivered (with
    /// the actuators' faults and saturation) and the controller gets it in
    /// `StepInput::tau_applied`; `false` (default): it does not.
    #[serde(default)]
    pub applied_torque: bool,
}

impl<const N: usize> Default for SensorModel<N> {
    /// No quantisation, no delay, measured velocity, no current sensing.
    fn default() -> Self {
        Self {
            q_resolution: [0.0; N],
            dq_resolution: [0.0; N],
            delay: 0,
            velocity: VelocitySource::default(),
            applied_torque: false,
        }
    }
}

impl<const N: usize> SensorModel<N> {
    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        for (key, v) in [
            ("q_resolution", self.q_resolution),
            ("dq_resolution", self.dq_resolution),
        ] {
            if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                return Err((key, format!("= {x} is not allowed: must be in [0, inf)")));
            }
        }
        if self.delay > MAX_DELAY {
            return Err((
                "delay",
                format!(
                    "= {} is not allowed: must be in [0, {MAX_DELAY}]",
                    self.delay
                ),
            ));
        }
        Ok(())
    }

    /// `Q_r(x)` per joint.
    fn quantise(x: &SVector<f64, N>, r: &[f64; N]) -> SVector<f64, N> {
        let q = |v: f64, r: f64| if r > 0.0 { r * (v / r).round() } else { v };
        SVector::from_fn(|j, _| q(x[j], r[j]))
    }
}

/// The sensor chain of a run: quantisation, then the delay line, then (for
/// a differenced velocity) the difference of the reported positions.
#[derive(Debug, Clone)]
pub struct SensorChain<const N: usize = 2> {
    model: SensorModel<N>,
    line: VecDeque<JointState<N>>,
    ts: f64,
    /// The position reported at the previous sample.
    q_prev: Option<SVector<f64, N>>,
    /// The delivered torques (newest last), `delay + 1` once full.
    delivered: VecDeque<SVector<f64, N>>,
}

impl<const N: usize> SensorChain<N> {
    /// An empty chain for `model` at the sample time `ts` (s).
    pub fn new(model: SensorModel<N>, ts: f64) -> Self {
        Self {
            model,
            line: VecDeque::with_capacity(model.delay as usize + 1),
            ts,
            q_prev: None,
            delivered: VecDeque::with_capacity(model.delay as usize + 1),
        }
    }

    /// Records the torque the actuators deliver over the interval that starts
    /// now (kept only when the board measures it).
    pub fn record_delivered(&mut self, tau: &SVector<f64, N>) {
        if self.model.applied_torque {
            if self.delivered.len() > self.model.delay as usize {
                self.delivered.pop_front();
            }
            self.delivered.push_back(*tau);
        }
    }

    /// The measured applied torque the controller gets now: the torque
    /// delivered `delay + 1` intervals ago (`None` before it exists, or when
    /// the board does not measure it).
    pub fn applied_torque(&self) -> Option<SVector<f64, N>> {
        (self.delivered.len() == self.model.delay as usize + 1)
            .then(|| self.delivered.front().copied())
            .flatten()
    }

    /// Feeds the (noisy) measurement of this sample and returns what the
    /// controller sees now.
    pub fn measure(&mut self, x: &JointState<N>) -> JointState<N> {
        let y = JointState {
            q: SensorModel::quantise(&x.q, &self.model.q_resolution),
            dq: SensorModel::quantise(&x.dq, &self.model.dq_resolution),
        };
        if self.line.is_empty() {
            // Before `delay` samples exist, the first measurement is held.
            for _ in 0..self.model.delay {
                self.line.push_back(y);
            }
        }
        self.line.push_back(y);
        // `delay + 1` entries after the push: the oldest is y_{k - delay}.
        let mut out = self.line.pop_front().unwrap_or(y);
        if self.model.velocity == VelocitySource::Differenced {
            out.dq = self
                .q_prev
                .map_or(SVector::zeros(), |q| (out.q - q) / self.ts);
            self.q_prev = Some(out.q);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn state(q: f64) -> JointState {
        JointState {
            q: Vector2::new(q, -q),
            dq: Vector2::new(2.0 * q, 0.0),
        }
    }

    #[test]
    fn one_sample_delay_shows_the_previous_measurement() {
        let mut c = SensorChain::new(
            SensorModel {
                delay: 1,
                ..Default::default()
            },
            1e-3,
        );
        assert_eq!(c.measure(&state(1.0)), state(1.0)); // k = 0: y_0 held
        assert_eq!(c.measure(&state(2.0)), state(1.0));
        assert_eq!(c.measure(&state(3.0)), state(2.0));
    }

    #[test]
    fn no_delay_no_quantisation_is_the_identity() {
        let mut c = SensorChain::new(SensorModel::default(), 1e-3);
        for k in 0..5 {
            let x = state(0.1 * f64::from(k) + 1e-9);
            assert_eq!(c.measure(&x), x);
        }
    }

    #[test]
    fn quantisation_rounds_to_the_resolution() {
        // r = 2^-10 is exact in binary: 0.3 -> 307/1024 (0.2998), -0.3 -> -307/1024.
        let r = 1.0 / 1024.0;
        let mut c = SensorChain::new(
            SensorModel {
                q_resolution: [r, r],
                ..Default::default()
            },
            1e-3,
        );
        let y = c.measure(&state(0.3));
        assert_eq!(y.q, Vector2::new(307.0 * r, -307.0 * r));
        assert_eq!(y.dq, state(0.3).dq);
    }

    #[test]
    fn differenced_velocity_is_the_difference_of_the_delayed_quantised_positions() {
        // r = 2^-10, Ts = 2^-10 s: every quantity below is exact in binary.
        let r = 1.0 / 1024.0;
        let ts = 1.0 / 1024.0;
        let mut c = SensorChain::new(
            SensorModel {
                q_resolution: [r, r],
                delay: 1,
                velocity: VelocitySource::Differenced,
                ..Default::default()
            },
            ts,
        );
        // Positions 0.3, 0.31, 0.33 -> 307, 317, 338 counts, seen one sample
        // late; the velocity ignores the true dq (2 q here).
        assert_eq!(c.measure(&state(0.3)).dq, Vector2::zeros());
        assert_eq!(c.measure(&state(0.31)).dq, Vector2::zeros()); // y_0 again
        let y = c.measure(&state(0.33));
        assert_eq!(y.q, Vector2::new(317.0 * r, -317.0 * r));
        assert_eq!(y.dq, Vector2::new(10.0 * r / ts, -10.0 * r / ts));
    }

    #[test]
    fn applied_torque_is_as_old_as_the_positions() {
        let mut c = SensorChain::new(
            SensorModel {
                delay: 1,
                applied_torque: true,
                ..Default::default()
            },
            1e-3,
        );
        let u = |x: f64| Vector2::new(x, -x);
        // k = 0 and k = 1: nothing delivered before the measured state yet.
        assert_eq!(c.applied_torque(), None);
        c.record_delivered(&u(1.0));
        assert_eq!(c.applied_torque(), None);
        c.record_delivered(&u(2.0));
        // k = 2 sees x_1, reached under the torque delivered over [t_0, t_1].
        assert_eq!(c.applied_torque(), Some(u(1.0)));
        c.record_delivered(&u(3.0));
        assert_eq!(c.applied_torque(), Some(u(2.0)));
        // Without current sensing there is none.
        let mut off = SensorChain::new(SensorModel::default(), 1e-3);
        off.record_delivered(&u(1.0));
        assert_eq!(off.applied_torque(), None);
    }

    #[test]
    fn saturation_and_friction() {
        let a = ActuatorSaturation {
            torque_limit: [10.0, 2.0],
        };
        assert_eq!(a.apply(&Vector2::new(-15.0, 1.5)), Vector2::new(-10.0, 1.5));
        let f = CoulombFriction {
            coulomb: [0.5, 0.2],
            smoothing: 0.01,
        };
        // Opposes motion, saturates at Fc well above v_s: tanh(100) = 1 in f64.
        assert_eq!(f.torque(&Vector2::new(1.0, -1.0)), Vector2::new(-0.5, 0.2));
        assert_eq!(f.torque(&Vector2::zeros()), Vector2::new(-0.0, -0.0));
    }
}
