//! The controller: parameters, design, board and state; its constructors
//! and the API a firmware drives it with.

use nalgebra::{SMatrix, SVector};

use crate::board::{Board, MAX_DELAY};
use crate::controller::{Controller, StepInput};
use crate::differentiator::{bandwidth, DifferentiatorGains};
use crate::error::ParamError;
use crate::eso::EsoState;
use crate::linalg;
use crate::model::Manipulator;
use crate::params::accessors;
use crate::predictor::TorqueHistory;
use crate::velocity_filter::{VelocityFilterGains, VelocityFilterState};
use crate::Real;

use super::design::{core_width, Design};
use super::params::{ControlLaw, ObserverKind, OfastsmcParams};
use super::state::{OfastsmcState, StateEstimate, Takeover};

/// The most corrections of [`Ofastsmc::reset_with`]'s iteration on a board
/// with a delay (it stops earlier when the residual stops shrinking): 5
/// were too few for a delay of 3 samples in the test of
/// `controller-core/tests/api.rs` (a jump of 5e-11 N m in `f64`), 8 reach
/// the rounding floor for every delay up to `MAX_DELAY`.
const TAKEOVER_ITERATIONS: usize = 8;

/// The OFASTSMC controller for an `N`-joint manipulator model `M`.
///
/// ```
/// use controller_core::{Controller, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput};
/// use nalgebra::Vector2;
/// let mut c = Ofastsmc::new(OfastsmcParams::<f32>::default(), Planar2Dof::default()).unwrap();
/// let z = Vector2::zeros();
/// let out = c.step(&StepInput { t: 0.0, q: z, dq: z, qd: Vector2::new(0.5, 1.0), dqd: z, ddqd: z, tau_applied: None });
/// assert!(out.torque.iter().all(|u| u.is_finite()));
/// // Bad measurements give zero torque and a fault flag:
/// let bad = StepInput { q: Vector2::new(f32::NAN, 0.0), ..StepInput { t: 0.0, q: z, dq: z, qd: z, dqd: z, ddqd: z, tau_applied: None } };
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
    /// The velocity filter's gains when the digital law fuses a measured
    /// velocity of stated noise ([`Board::filters_velocity`]).
    pub(super) velocity_filter: Option<VelocityFilterGains<T, N>>,
    pub(super) state: OfastsmcState<T, N>,
    /// The velocity filter's memory, apart from [`OfastsmcState`] so that
    /// the steps without a filter do not copy it; meaningful only while
    /// `state.started` (the first step takes the measurement).
    pub(super) velocity_state: VelocityFilterState<T, N>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Ofastsmc<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller in its initial state.
    pub fn new(params: OfastsmcParams<T>, model: M) -> Result<Self, ParamError> {
        model.validate()?;
        let board = Board::ideal();
        let (design, limits, estimator, velocity_filter) =
            Self::configure(&params, &model, &board)?;
        Ok(Self {
            state: Self::initial_state(&design),
            design,
            limits,
            params,
            model,
            board,
            estimator,
            velocity_filter,
            velocity_state: VelocityFilterState::zeros(),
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
        (
            self.design,
            self.limits,
            self.estimator,
            self.velocity_filter,
        ) = Self::configure(&self.params, &self.model, &board)?;
        self.board = board;
        self.reset();
        Ok(self)
    }

    /// Changes the parameters of the running controller: they are validated
    /// (with the design, as [`Ofastsmc::new`] does) and, when valid, take
    /// effect at the next step; on an error nothing changes.
    ///
    /// What carries over: the adaptive gains `K1`, `K2`, each clamped to its
    /// new range (`[K(0), K_max]`, or the digital law's caps); the observer's
    /// memory (the ESO's momentum and disturbance estimates, `s_prev` of (7),
    /// the digital law's compensation and state estimate, which the next step
    /// bounds by the new `observer_bound`); the torque history. The board is
    /// kept. The law and the observer are not adjustable at run time (their
    /// states differ): changing `law` or `observer` is refused with
    /// [`ParamError::NotAdjustable`]; build a new controller (and hand over
    /// with [`Ofastsmc::reset_with`]) instead.
    ///
    /// ```
    /// use controller_core::{Ofastsmc, OfastsmcParams, Planar2Dof};
    /// let mut c = Ofastsmc::new(OfastsmcParams::<f64>::sampled(), Planar2Dof::default()).unwrap();
    /// let p = OfastsmcParams { lambda: 12.0, ..*c.params() };
    /// c.set_params(p).unwrap();
    /// assert_eq!(c.params().lambda, 12.0);
    /// let bad = OfastsmcParams { rho: 2.0, ..p };
    /// assert_eq!(c.set_params(bad).unwrap_err().field(), "rho");
    /// assert_eq!(c.params().rho, p.rho); // unchanged
    /// ```
    pub fn set_params(&mut self, params: OfastsmcParams<T>) -> Result<(), ParamError> {
        for (field, same) in [
            ("law", params.law == self.params.law),
            ("observer", params.observer == self.params.observer),
        ] {
            if !same {
                return Err(ParamError::NotAdjustable { field });
            }
        }
        let (design, limits, estimator, velocity_filter) =
            Self::configure(&params, &self.model, &self.board)?;
        let clamp = |k: &SVector<T, N>, (lo, hi): (T, T)| k.map(|x| x.clamp(lo, hi));
        self.state.k1 = clamp(&self.state.k1, design.k1_range);
        self.state.k2 = clamp(&self.state.k2, design.k2_range);
        (
            self.params,
            self.design,
            self.limits,
            self.estimator,
            self.velocity_filter,
        ) = (params, design, limits, estimator, velocity_filter);
        Ok(())
    }

    /// The design, the per-joint torque limits, the state estimator and the
    /// velocity filter of `params` on `board` (validating `params`).
    #[allow(clippy::type_complexity)]
    fn configure(
        params: &OfastsmcParams<T>,
        model: &M,
        board: &Board<T, N>,
    ) -> Result<
        (
            Design<T>,
            SVector<T, N>,
            Option<DifferentiatorGains<T>>,
            Option<VelocityFilterGains<T, N>>,
        ),
        ParamError,
    > {
        params.validate()?;
        let mut design = Design::new(params, model)?;
        let none = T::max_value().unwrap_or(T::one());
        let own = SVector::<T, N>::repeat(params.torque_limit.unwrap_or(none));
        let limits = own.zip_map(&board.limits(), |a, b| a.min(b));
        let p = params;
        let digital = p.law == ControlLaw::Digital;
        let r = board.q_resolution.max();
        if digital && r > T::zero() {
            // The loop's bandwidth from the encoder: the surface's slope
            // Omega turns one count r into H_max Omega^2 r / 2 of torque
            // (through Psi and the velocity estimate); at most torque_ripple.
            let zero = SVector::zeros();
            let h_max = model.dynamics(&zero, &zero).h.trace();
            let omega_r = (T::c(2.0) * p.torque_ripple / (h_max * r)).sqrt_r();
            let omega =
                omega_r.min(p.loop_gain_bound / ((T::one() + p.inertia_uncertainty) * p.ts));
            let p_min = T::one() / (T::one() + p.kappa1.max(p.kappa2));
            let base = (p.alpha1 + p.alpha2) * (T::c(3.0) - p_min) / (T::c(2.0) * omega);
            // A core wider than 0.9^1.5 = 0.85 rad would leave no finite-time
            // part of the surface within the reference's range: the width is
            // held there (a coarser encoder then gives more ripple).
            design.set_core_width(core_width(base.min(T::c(0.9)), p_min));
        }
        let estimator = (digital && board.needs_estimation()).then(|| {
            let jerk = p.eso_rate_bound / design.mu;
            let omega = bandwidth(r, jerk, p.eso_omega);
            DifferentiatorGains::new(omega, p.ts)
        });
        // A measured velocity of stated noise: fused with the positions and
        // the model (docs/math.md 4d item 8), with the estimator's jerk.
        let velocity_filter = (digital && board.filters_velocity())
            .then(|| {
                VelocityFilterGains::new(
                    p.ts,
                    &board.q_resolution,
                    &board.dq_noise,
                    p.eso_rate_bound / design.mu,
                    p.observer_bound / design.mu,
                )
            })
            .flatten();
        Ok((design, limits, estimator, velocity_filter))
    }

    /// Resets the controller for a bumpless takeover of a running arm (from
    /// another controller, a brake or a manual mode): the state is the
    /// initial one, with the gains of `takeover` (clamped to their ranges),
    /// the torque history filled with `takeover.torque`, and the disturbance
    /// estimate `d_hat` preloaded so that the first step at
    /// `takeover.input` commands `takeover.torque`: `d_hat = X(d_hat) -
    /// torque`, `X` the law's torque without compensation (equivalent +
    /// linear + switching) at that input.
    ///
    /// Bumpless with [`ObserverKind::Eso`] (the
    /// recommended [`OfastsmcParams::sampled`]), on any board: the estimate
    /// then carries the difference and the observer corrects it from the
    /// second step on, at its own bandwidth.
    /// - Measurements used as given (no state estimator): the ESO's `d_hat`;
    ///   `X` does not depend on it, one probe step gives it.
    /// - The digital law's state estimator (a board that
    ///   [needs estimation](crate::Board::needs_estimation)): the
    ///   estimator's `d_hat`, which also drives the prediction over the
    ///   board's delay, so `X` depends on it. Without a delay one probe
    ///   step gives it as above; with one, the equation is solved by a
    ///   quasi-Newton iteration: the Jacobian of `X` from `N` probe steps
    ///   of 1 N m, then at most 8 corrections (Broyden's update), kept
    ///   while the residual shrinks: `N + 3` to `N + 10` probe steps in
    ///   all, bounded time (on a 2-joint arm, up to 12 steps' work once at
    ///   the takeover). Tested for every delay up to `MAX_DELAY`: the first
    ///   torque is the one taken over within 4 roundings of the law's
    ///   torque (`controller-core/tests/api.rs`).
    ///
    /// The digital law bounds the estimate by `observer_bound`, so a
    /// difference beyond it is not absorbed whole. Not bumpless with the
    /// printed observer (7) or none (no estimate to preload): there the
    /// first torque is the law's own. A non-finite torque or gain gives the
    /// plain reset ([`Controller::reset`]); a non-finite input, or a probe
    /// step that faults, leaves the reset state with the gains and the
    /// torque history but no preload.
    pub fn reset_with(&mut self, takeover: &Takeover<T, N>) {
        let finite = |v: &SVector<T, N>| v.iter().all(|x| x.is_finite());
        let gains = takeover.gains.as_ref();
        if !(finite(&takeover.torque) && gains.is_none_or(|(a, b)| finite(a) && finite(b))) {
            self.reset();
            return;
        }
        let mut state = Self::initial_state(&self.design);
        if let Some((k1, k2)) = &takeover.gains {
            let (lo1, hi1) = self.design.k1_range;
            let (lo2, hi2) = self.design.k2_range;
            state.k1 = k1.map(|x| x.clamp(lo1, hi1));
            state.k2 = k2.map(|x| x.clamp(lo2, hi2));
        }
        state.u_prev = takeover.torque;
        for _ in 0..=MAX_DELAY {
            state.history.push(takeover.torque);
        }
        self.state = state;
        if self.params.observer != ObserverKind::Eso {
            // No estimate to preload (and the estimator's `d_hat` would
            // only move the prediction).
            return;
        }
        let u = takeover.torque;
        let Some(x0) = self.uncompensated(&state, &takeover.input, &SVector::zeros()) else {
            return;
        };
        // d = X - u is exact when X does not depend on d (no prediction).
        let d0 = x0 - u;
        match self.estimator {
            None => self.state.eso.d_hat = d0,
            Some(_) if self.board.delay == 0 => self.state.estimate.d_hat = d0,
            Some(_) => {
                if let Some(d) = self.takeover_estimate(&state, &takeover.input, &u, d0) {
                    self.state.estimate.d_hat = d;
                }
            }
        }
    }

    /// The law's torque without compensation, `X` = equivalent + linear +
    /// switching, of one step from `base` with the estimator's `d_hat`
    /// preloaded to `d` (a probe: the state is `base` again afterwards);
    /// `None` when that step faults.
    fn uncompensated(
        &mut self,
        base: &OfastsmcState<T, N>,
        input: &StepInput<T, N>,
        d: &SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        self.state = *base;
        self.state.estimate.d_hat = *d;
        let probe = self.step(input);
        self.state = *base;
        let t = probe.terms;
        (!probe.status.is_fault()).then(|| t.equivalent + t.linear + t.switching)
    }

    /// Solves `X(d) - d = u` for the estimator's `d_hat` on a board with a
    /// delay (see [`Ofastsmc::reset_with`]), from `d0 = X(0) - u`: the
    /// quasi-Newton iteration `d += A (X(d) - u - d)`, `A` first
    /// `(I - J)^-1` with the Jacobian `J` of `X` at `d0` by differences of
    /// 1 N m (towards zero, within `observer_bound`), then Broyden's update
    /// of `A` after each correction; it stops when the residual no longer
    /// shrinks. `None` when a probe faults or `I - J` is singular.
    fn takeover_estimate(
        &mut self,
        base: &OfastsmcState<T, N>,
        input: &StepInput<T, N>,
        u: &SVector<T, N>,
        d0: SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        let b = self.params.observer_bound;
        let mut d = d0.map(|x| x.clamp(-b, b));
        let mut x = self.uncompensated(base, input, &d)?;
        let mut jac = SMatrix::<T, N, N>::identity();
        for (j, mut col) in jac.column_iter_mut().enumerate() {
            let dj = d.iter().nth(j).copied().unwrap_or_else(T::zero);
            let h = if dj > T::zero() { -T::one() } else { T::one() };
            let step = SVector::<T, N>::from_fn(|i, _| if i == j { h } else { T::zero() });
            let xj = self.uncompensated(base, input, &(d + step))?;
            // Column j of I - J.
            col -= (xj - x) / h;
        }
        // (I - J)^-1, refined by Broyden's update after each correction.
        let mut inv = linalg::try_inverse(&jac)?;
        let mut residual = x - u - d;
        let mut best = (residual.amax(), d);
        for _ in 0..TAKEOVER_ITERATIONS {
            let next = (d + inv * residual).map(|v| v.clamp(-b, b));
            x = self.uncompensated(base, input, &next)?;
            let r_next = x - u - next;
            let r = r_next.amax();
            if r.partial_cmp(&best.0) != Some(core::cmp::Ordering::Less) {
                break;
            }
            best = (r, next);
            // F(d) = d + u - X(d), F' = I - J: step s, change y of F.
            let s = next - d;
            let y = residual - r_next;
            let inv_y = inv * y;
            let denom = s.dot(&inv_y);
            if denom != T::zero() && denom.is_finite() {
                inv += (s - inv_y) * (inv.transpose() * s).transpose() / denom;
            }
            (d, residual) = (next, r_next);
        }
        Some(best.1)
    }

    /// The board the controller was told about.
    pub fn board(&self) -> &Board<T, N> {
        &self.board
    }

    /// The velocity filter's gains, when the digital law fuses a measured
    /// velocity of stated noise.
    pub fn velocity_filter(&self) -> Option<&VelocityFilterGains<T, N>> {
        self.velocity_filter.as_ref()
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
