//! The simulated arm of `N` joints: the model (1) integrated with classic RK4 under a torque
//! held constant over each sample and a disturbance evaluated at every stage.

use controller_core::Manipulator;
use nalgebra::SVector;

use crate::disturbance::Disturbance;
use crate::effects::CoulombFriction;
pub use crate::state::JointState;

/// The plant: a manipulator model, its disturbance, and its state.
#[derive(Debug, Clone)]
pub struct Plant<M, const N: usize = 2> {
    model: M,
    disturbance: Disturbance,
    friction: Option<CoulombFriction<N>>,
    state: JointState<N>,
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

impl<M: Manipulator<f64, N>, const N: usize> Plant<M, N> {
    /// A plant at the initial state `state`.
    pub fn new(model: M, disturbance: Disturbance, state: JointState<N>) -> Self {
        Self {
            model,
            disturbance,
            friction: None,
            state,
        }
    }

    /// The same plant with Coulomb friction (a plant-only torque, see
    /// [`crate::effects`]).
    pub fn with_friction(mut self, friction: Option<CoulombFriction<N>>) -> Self {
        self.friction = friction;
        self
    }

    /// Replaces the model (a payload step), keeping the state.
    pub fn set_model(&mut self, model: M) {
        self.model = model;
    }

    /// The current state.
    pub fn state(&self) -> JointState<N> {
        self.state
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The disturbance `tau_d(t)`.
    pub fn disturbance(&self, t: f64) -> SVector<f64, N> {
        self.disturbance.at(t)
    }

    /// The state derivative `(q', q'')` under the total applied torque `tau`
    /// (command plus fault plus disturbance) at time `t`, plus the Coulomb
    /// friction torque when the plant has one.
    fn derivative(
        &self,
        t: f64,
        s: &JointState<N>,
        tau: &SVector<f64, N>,
    ) -> Result<JointState<N>, SingularInertia> {
        let with_friction;
        let tau = match &self.friction {
            Some(f) => {
                with_friction = tau + f.torque(&s.dq);
                &with_friction
            }
            None => tau,
        };
        let ddq = self
            .model
            .acceleration(&s.q, &s.dq, tau)
            .ok_or(SingularInertia { t })?;
        Ok(JointState { q: s.dq, dq: ddq })
    }

    /// Integrates from `t0` over `substeps` classic RK4 steps of `h` each,
    /// with the applied torque `tau_held` constant (zero-order hold) and the
    /// disturbance evaluated at every stage time.
    ///
    /// Sub-step `i` spans `[t0 + i h, t0 + (i + 1) h]`, its middle stages are
    /// at `t0 + (i + 1/2) h`; the end time of one sub-step is the start time
    /// of the next, so the disturbance there is evaluated once.
    pub fn advance(
        &mut self,
        t0: f64,
        h: f64,
        substeps: u32,
        tau_held: &SVector<f64, N>,
    ) -> Result<(), SingularInertia> {
        let axpy = |a: &JointState<N>, k: &JointState<N>, c: f64| JointState {
            q: a.q + k.q * c,
            dq: a.dq + k.dq * c,
        };
        let mut s = self.state;
        let mut t_start = t0;
        let mut tau_start = tau_held + self.disturbance.at(t0);
        for i in 0..substeps {
            let t_mid = t0 + (f64::from(i) + 0.5) * h;
            let t_end = t0 + f64::from(i + 1) * h;
            let tau_mid = tau_held + self.disturbance.at(t_mid);
            let tau_end = tau_held + self.disturbance.at(t_end);
            let k1 = self.derivative(t_start, &s, &tau_start)?;
            let k2 = self.derivative(t_mid, &axpy(&s, &k1, 0.5 * h), &tau_mid)?;
            let k3 = self.derivative(t_mid, &axpy(&s, &k2, 0.5 * h), &tau_mid)?;
            let k4 = self.derivative(t_end, &axpy(&s, &k3, h), &tau_end)?;
            s = JointState {
                q: s.q + (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * (h / 6.0),
                dq: s.dq + (k1.dq + k2.dq * 2.0 + k3.dq * 2.0 + k4.dq) * (h / 6.0),
            };
            t_start = t_end;
            tau_start = tau_end;
        }
        self.state = s;
        Ok(())
    }
}
