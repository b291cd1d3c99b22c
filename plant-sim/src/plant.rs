//! The simulated arm: the model (1) integrated with classic RK4 under a torque
//! held constant over each sample and a disturbance evaluated at every stage.

use controller_core::Manipulator;
use nalgebra::Vector2;

use crate::disturbance::Disturbance;

/// Joint state `(q, q')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Positions (rad).
    pub q: Vector2<f64>,
    /// Velocities (rad/s).
    pub dq: Vector2<f64>,
}

/// The plant: a manipulator model, its disturbance, and its state.
#[derive(Debug, Clone)]
pub struct Plant<M> {
    model: M,
    disturbance: Disturbance,
    state: JointState,
}

/// The model's inertia matrix became singular (only for a non-finite state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularInertia {
    /// Time of the failing stage (s).
    pub t: f64,
}

impl std::fmt::Display for SingularInertia {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "inertia matrix not positive definite at t = {} s (state diverged)",
            self.t
        )
    }
}

impl std::error::Error for SingularInertia {}

impl<M: Manipulator<f64, 2>> Plant<M> {
    /// A plant at the initial state `state`.
    pub fn new(model: M, disturbance: Disturbance, state: JointState) -> Self {
        Self {
            model,
            disturbance,
            state,
        }
    }

    /// The current state.
    pub fn state(&self) -> JointState {
        self.state
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The disturbance `tau_d(t)`.
    pub fn disturbance(&self, t: f64) -> Vector2<f64> {
        self.disturbance.at(t)
    }

    /// The state derivative `(q', q'')` at time `t` under the held torque
    /// `tau_held` (command plus fault) plus `tau_d(t)`.
    fn derivative(
        &self,
        t: f64,
        s: &JointState,
        tau_held: &Vector2<f64>,
    ) -> Result<JointState, SingularInertia> {
        let tau = tau_held + self.disturbance.at(t);
        let ddq = self
            .model
            .acceleration(&s.q, &s.dq, &tau)
            .ok_or(SingularInertia { t })?;
        Ok(JointState { q: s.dq, dq: ddq })
    }

    /// Integrates from `t0` over `substeps` classic RK4 steps of `h` each,
    /// with the applied torque `tau_held` constant (zero-order hold).
    pub fn advance(
        &mut self,
        t0: f64,
        h: f64,
        substeps: u32,
        tau_held: &Vector2<f64>,
    ) -> Result<(), SingularInertia> {
        let mut s = self.state;
        for i in 0..substeps {
            let t = t0 + f64::from(i) * h;
            let axpy = |a: &JointState, k: &JointState, c: f64| JointState {
                q: a.q + k.q * c,
                dq: a.dq + k.dq * c,
            };
            let k1 = self.derivative(t, &s, tau_held)?;
            let k2 = self.derivative(t + 0.5 * h, &axpy(&s, &k1, 0.5 * h), tau_held)?;
            let k3 = self.derivative(t + 0.5 * h, &axpy(&s, &k2, 0.5 * h), tau_held)?;
            let k4 = self.derivative(t + h, &axpy(&s, &k3, h), tau_held)?;
            s = JointState {
                q: s.q + (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * (h / 6.0),
                dq: s.dq + (k1.dq + k2.dq * 2.0 + k3.dq * 2.0 + k4.dq) * (h / 6.0),
            };
        }
        self.state = s;
        Ok(())
    }
}
