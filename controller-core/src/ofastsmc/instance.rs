//! The controller: parameters, design, board and state; its constructors
//! and the API a firmware drives it with.

use nalgebra::SVector;

use crate::board::Board;
use crate::controller::Controller;
use crate::differentiator::{bandwidth, DifferentiatorGains};
use crate::error::ParamError;
use crate::eso::EsoState;
use crate::model::Manipulator;
use crate::params::accessors;
use crate::predictor::TorqueHistory;
use crate::Real;

use super::design::{core_width, Design};
use super::params::{ControlLaw, OfastsmcParams};
use super::state::{OfastsmcState, StateEstimate};

/// The OFASTSMC controller for an `N`-joint manipulator model `M`.
///
/// ```
/// use controller_core::{Controller, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let mut c = Ofastsmc::new(OfastsmcParams::<f32>::default(), Planar2Dof::default()).unwrap();
/// let z = Vector2::zeros();
/// let out = c.step(&StepInput { t: 0.0, q: z, dq: z, qd: Vector2::new(0.5, 1.0), dqd: z, ddqd: z });
/// assert!(out.torque.iter().all(|u| u.is_finite()));
/// // Bad measurements give zero torque and a fault flag:
/// let bad = StepInput { q: Vector2::new(f32::NAN, 0.0), ..StepInput { t: 0.0, q: z, dq: z, qd: z, dqd: z, ddqd: z } };
/// let out = c.step(&bad);
/// assert!(out.status.is_fault() && out.torque == z);
/// ```
#[derive(Debug, Clone)]
pub struct Ofastsmc<T: Real, M, const N: usize> {
    pub(super) params: OfastsmcParams<T>,
    pub(super) design: Design<T>,
    pub(super) model: M,
    pub(super) board: Board<T, N>,
    /// Per-joint torque limit: the smaller of `torque_limit` and the board's.
    pub(super) limits: SVector<T, N>,
    /// The differentiator's gains when the digital law estimates its state.
    pub(super) estimator: Option<DifferentiatorGains<T>>,
    pub(super) state: OfastsmcState<T, N>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Ofastsmc<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller in its initial state.
    pub fn new(params: OfastsmcParams<T>, model: M) -> Result<Self, ParamError> {
        params.validate()?;
        model.validate()?;
        let design = Design::new(&params, &model)?;
        let none = T::max_value().unwrap_or(T::one());
        Ok(Self {
            state: Self::initial_state(&design),
            design,
            limits: SVector::repeat(params.torque_limit.unwrap_or(none)),
            params,
            model,
            board: Board::ideal(),
            estimator: None,
        })
    }

    /// Tells the controller its hardware ([`Board`]): every law clips to the
    /// board's torque limits (with the anti-windup of a clipped joint); the
    /// digital law, when the measurements are not the exact present state
    /// ([`Board::needs_estimation`]), estimates position, velocity and
    /// disturbance from the positions ([`crate::differentiator`], bandwidth
    /// [`bandwidth`] from the coarsest joint's resolution, the rate bound
    /// `eso_rate_bound / mu` and the cap `eso_omega`) and predicts over the
    /// delay ([`crate::predictor`]). Resets the state.
    pub fn with_board(mut self, board: Board<T, N>) -> Result<Self, ParamError> {
        board.validate()?;
        let own = self.limits;
        self.limits = own.zip_map(&board.limits(), |a, b| a.min(b));
        let p = self.params;
        let digital = p.law == ControlLaw::Digital;
        let r = board.q_resolution.max();
        if digital && r > T::zero() {
            // The loop's bandwidth from the encoder: the surface's slope
            // Omega turns one count r into H_max Omega^2 r / 2 of torque
            // (through Psi and the velocity estimate); at most torque_ripple.
            let zero = SVector::zeros();
            let h_max = self.model.dynamics(&zero, &zero).h.trace();
            let omega_r = (T::c(2.0) * p.torque_ripple / (h_max * r)).sqrt_r();
            let omega =
                omega_r.min(p.loop_gain_bound / ((T::one() + p.inertia_uncertainty) * p.ts));
            let p_min = T::one() / (T::one() + p.kappa1.max(p.kappa2));
            let base = (p.alpha1 + p.alpha2) * (T::c(3.0) - p_min) / (T::c(2.0) * omega);
            // A core wider than 0.9^1.5 = 0.85 rad would leave no finite-time
            // part of the surface within the reference's range: the width is
            // held there (a coarser encoder then gives more ripple).
            self.design.delta = core_width(base.min(T::c(0.9)), p_min);
            self.design.log2_delta = self.design.delta.log2();
        }
        self.estimator = (digital && board.needs_estimation()).then(|| {
            let jerk = p.eso_rate_bound / self.design.mu;
            let omega = bandwidth(r, jerk, p.eso_omega);
            DifferentiatorGains::new(omega, p.ts)
        });
        self.board = board;
        self.reset();
        Ok(self)
    }

    /// The board the controller was told about.
    pub fn board(&self) -> &Board<T, N> {
        &self.board
    }

    /// The state estimator's gains, when the digital law estimates its state.
    pub fn estimator(&self) -> Option<&DifferentiatorGains<T>> {
        self.estimator.as_ref()
    }

    pub(super) fn initial_state(d: &Design<T>) -> OfastsmcState<T, N> {
        OfastsmcState {
            k1: SVector::repeat(d.k1_range.0),
            k2: SVector::repeat(d.k2_range.0),
            s_prev: SVector::zeros(),
            u_prev: SVector::zeros(),
            eso: EsoState::new(),
            compensation: SVector::zeros(),
            estimate: StateEstimate::zeros(),
            history: TorqueHistory::new(),
            started: false,
        }
    }

    /// The constants derived from the parameters and the model.
    pub fn design(&self) -> &Design<T> {
        &self.design
    }
}

accessors!(Ofastsmc, OfastsmcParams, OfastsmcState);
