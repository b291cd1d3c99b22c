//! OFASTSMC: observer-based finite-time adaptive reinforced super-twisting
//! sliding mode control, paper (4)-(9), as fixed by SPEC section 4.
//!
//! Per joint `i`, at the sample `t_k` (all operations element-wise):
//!
//! ```text
//! e1 = q - qd,  e2 = q' - qd'                                          (4)
//! p1 = 1 / (1 + kappa1 exp(-|q'|)),  p2 = 1 / (1 + kappa2 exp(-|qd''|)) (6)
//! s  = e2 + alpha1 sig^p1(e1) + alpha2 sig^p2(e1)                       (5)
//! tau_hat = lambda0 (s - s_prev) / Ts     (paper observer)              (7)
//! u  = -lambda s - K1 s - K2 |s|^rho sat(s/phi) - tau_hat + u_eq        (9)
//! K1 += Ts gamma1 |s|,  K2 += Ts gamma2 |s|^rho, clamped to [K(0), K_max] (8)
//! ```
//!
//! with two equivalent controls `u_eq` ([`ControlLaw`]):
//!
//! - `Paper`, exactly as printed: `u_eq = C q' + G + Fv q' - H qd''`;
//! - `Corrected`, the one that makes (20)-(22) hold:
//!   `u_eq = C q' + G + Fv q' + H (qd'' - Psi)`, with
//!   `Psi = (alpha1 p1 |e1|^(p1-1) + alpha2 p2 |e1|^(p2-1)) e2`, where the
//!   negative powers use `max(|e1|, eps)` and each `Psi_i` is clamped to
//!   `[-psi_max, psi_max]`.
//!
//! The gains used at step k are those before the update (8) of step k.
//! On the first step `s_prev = s`, so the first estimate is zero.
//!
//! Departures from the paper, all documented in `docs/math.md`: the misprints
//! above; `sign` replaced by `sat(s/phi)` (the paper says so in words); the
//! gains are clamped to `K_max` (the paper speaks of "gain limits" without a
//! value); an optional adaptation dead-zone (off by default); an optional
//! torque limit, off in the paper scenario. While a joint's torque is clipped
//! by the limit, that joint's gains are not adapted: the surface error then
//! comes from the actuator's limit, not from a lack of gain, and adapting
//! would wind the gains up to `K_max` for nothing (the usual anti-windup
//! choice).

use nalgebra::{SMatrix, SVector};

use crate::board::Board;
use crate::controller::{
    commanded_torque_within, Controller, Status, StepInput, StepOutput, Terms,
};
use crate::differentiator::{self, bandwidth, DifferentiatorGains};
use crate::error::{check, ParamError};
use crate::eso::{self, EsoGains, EsoParams, EsoState};
use crate::model::Manipulator;
use crate::predictor::{self, TorqueHistory};
use crate::real::{abs_pow, abs_pow_rho, exp_neg_abs, log2_abs, pow_from_log2, sat, sign};
use crate::Real;

/// Which equivalent control (9) uses; see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum ControlLaw {
    /// (9) exactly as printed: `- H qd''`.
    #[default]
    Paper,
    /// `+ H (qd'' - Psi)`, the equivalent control that (20)-(22) assume.
    Corrected,
    /// The law designed for the sampled loop (`ofastsmc-digital`): the
    /// surface (5) with `sig^p` replaced near `e1 = 0` by a cubic that is
    /// continuous in value and slope, on a width derived from `Ts`; the
    /// equivalent control `+ H (qd'' - Psi)` on that surface; gains capped
    /// by the discrete-time stability bound; adaptation only outside the
    /// boundary layer. See `docs/math.md`.
    Digital,
}

/// Which disturbance observer feeds `tau_hat` into (9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum ObserverKind {
    /// (7): `tau_hat = lambda0 (s - s_prev) / Ts`, a scaled difference of `s`.
    #[default]
    Paper,
    /// The finite-time extended state observer of [`crate::eso`]: a
    /// momentum-based, implicitly discretised super-twisting observer of
    /// the lumped `tau_d + tau_f`.
    Eso,
    /// No observer: `tau_hat = 0`.
    None,
}

/// OFASTSMC parameters. [`Default`] gives the paper's values (SPEC section 4).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct OfastsmcParams<T> {
    /// Sample time `Ts` (s), > 0.
    pub ts: T,
    /// Equivalent control of (9).
    pub law: ControlLaw,
    /// Disturbance observer.
    pub observer: ObserverKind,
    /// Linear reaching gain `lambda` of (9), > 0.
    pub lambda: T,
    /// Surface gain `alpha1` of (5), > 0.
    pub alpha1: T,
    /// Surface gain `alpha2` of (5), > 0.
    pub alpha2: T,
    /// Super-twisting exponent `rho` of (8) and (9), in (0, 1).
    pub rho: T,
    /// Adaptation rate `gamma1` of `K1` (8), >= 0.
    pub gamma1: T,
    /// Adaptation rate `gamma2` of `K2` (8), >= 0.
    pub gamma2: T,
    /// Exponent shaping `kappa1` of `p1` (6), > 0.
    pub kappa1: T,
    /// Exponent shaping `kappa2` of `p2` (6), > 0.
    pub kappa2: T,
    /// Boundary-layer width `phi` of `sat(s/phi)`, > 0.
    pub phi: T,
    /// Initial gain `K1(0)`, in (0, k_max].
    pub k1_0: T,
    /// Initial gain `K2(0)`, in (0, k_max].
    pub k2_0: T,
    /// Upper limit `K_max` of both adaptive gains (not in the paper), finite.
    pub k_max: T,
    /// Observer gain `lambda0` of (7), > 0 (not in the paper). The sampled
    /// loop needs it below the smallest eigenvalue of `H(q)`.
    pub lambda0: T,
    /// Adaptation dead-zone: no adaptation while `|s_i| <= dead_zone`, >= 0.
    pub dead_zone: T,
    /// Floor `eps` of `|e1|` in the negative powers of `Psi`, > 0.
    pub eps: T,
    /// Clamp `psi_max` of each `Psi_i`, > 0.
    pub psi_max: T,
    /// Bandwidth `omega` of the ESO (rad/s), > 0 ([`ObserverKind::Eso`]).
    pub eso_omega: T,
    /// Disturbance-rate bound `L` the ESO's super-twisting gains assume
    /// (N m/s), > 0 ([`ObserverKind::Eso`]).
    pub eso_rate_bound: T,
    /// Bound `b` on the sampled loop gain, `gain x Ts / mu <= b`, in (0, 1]
    /// ([`ControlLaw::Digital`]; 1 is the non-oscillatory limit of an
    /// explicit first-order loop).
    pub loop_gain_bound: T,
    /// Optional symmetric torque limit per joint (N m), > 0 when set.
    pub torque_limit: Option<T>,
    /// Torque ripple one encoder count may cause (N m), > 0
    /// ([`ControlLaw::Digital`] on a board with quantised positions): the
    /// loop's bandwidth is limited to `sqrt(2 torque_ripple / (H_max r))`
    /// (see [`Ofastsmc::with_board`]).
    pub torque_ripple: T,
    /// Bound on the disturbance estimate the digital law compensates (N m),
    /// positive ([`ControlLaw::Digital`]): each joint's estimate is clamped to
    /// `[-observer_bound, observer_bound]`, so that a torque the actuator
    /// does not deliver (a saturation the controller is not told about)
    /// cannot wind the estimate up.
    pub observer_bound: T,
    /// Largest joint speed the state estimator may report (rad/s), > 0
    /// ([`ControlLaw::Digital`] with estimation): a bound of the arm, which
    /// also keeps the model's quadratic Coriolis term in the estimator's
    /// prediction from running away on garbage positions.
    pub velocity_bound: T,
    /// Stated relative uncertainty `u` of the nominal inertia, >= 0
    /// ([`ControlLaw::Digital`]): the true `H` may be as small as
    /// `H_nom / (1 + u)`, so the sampled loop's gain may be `1 + u` times
    /// the nominal one. The surface's slope bound is `b / ((1 + u) Ts)`
    /// (the core widens by `(1 + u)^(1/(1 - p_min))`), and the disturbance
    /// compensation is the estimate filtered with weight `1 / (1 + u)`
    /// (docs/math.md 4d). Default 0.75: masses and lengths 20 % off make
    /// `H` 1.2^3 = 1.73 times off.
    pub inertia_uncertainty: T,
}

impl<T: Real> Default for OfastsmcParams<T> {
    fn default() -> Self {
        Self {
            ts: T::c(1e-3),
            law: ControlLaw::Paper,
            observer: ObserverKind::Paper,
            lambda: T::c(10.0),
            alpha1: T::c(5.0),
            alpha2: T::c(3.0),
            rho: T::c(0.5),
            gamma1: T::c(10.0),
            gamma2: T::c(3.0),
            kappa1: T::c(2.0),
            kappa2: T::c(2.0),
            phi: T::c(0.05),
            k1_0: T::c(5.0),
            k2_0: T::c(5.0),
            k_max: T::c(100.0),
            lambda0: T::c(0.05),
            dead_zone: T::zero(),
            eps: T::c(1e-3),
            psi_max: T::c(50.0),
            eso_omega: T::c(500.0),
            eso_rate_bound: T::c(50.0),
            loop_gain_bound: T::c(1.0),
            torque_limit: None,
            torque_ripple: T::c(1.0),
            velocity_bound: T::c(100.0),
            observer_bound: T::c(60.0),
            inertia_uncertainty: T::c(0.75),
        }
    }
}

impl<T: Real> OfastsmcParams<T> {
    /// Checks every field; the error names the first invalid one and its range.
    ///
    /// ```
    /// use controller_core::{OfastsmcParams, ParamError};
    /// let p = OfastsmcParams::<f64> { rho: 1.0, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "rho");
    /// assert!(OfastsmcParams::<f32>::default().validate().is_ok());
    /// ```
    pub fn validate(&self) -> Result<(), ParamError> {
        check::positive("ts", self.ts)?;
        check::positive("lambda", self.lambda)?;
        check::positive("alpha1", self.alpha1)?;
        check::positive("alpha2", self.alpha2)?;
        check::open("rho", self.rho, 0.0, 1.0, "(0, 1)")?;
        check::non_negative("gamma1", self.gamma1)?;
        check::non_negative("gamma2", self.gamma2)?;
        check::positive("kappa1", self.kappa1)?;
        check::positive("kappa2", self.kappa2)?;
        check::positive("phi", self.phi)?;
        check::positive("k_max", self.k_max)?;
        let k_max = self.k_max.to_f64();
        check::open_closed("k1_0", self.k1_0, 0.0, k_max, "(0, k_max]")?;
        check::open_closed("k2_0", self.k2_0, 0.0, k_max, "(0, k_max]")?;
        check::positive("lambda0", self.lambda0)?;
        check::non_negative("dead_zone", self.dead_zone)?;
        check::positive("eps", self.eps)?;
        check::positive("psi_max", self.psi_max)?;
        self.eso().validate()?;
        check::open_closed("loop_gain_bound", self.loop_gain_bound, 0.0, 1.0, "(0, 1]")?;
        check::positive_if_set("torque_limit", self.torque_limit)?;
        check::positive("observer_bound", self.observer_bound)?;
        check::positive("torque_ripple", self.torque_ripple)?;
        check::positive("velocity_bound", self.velocity_bound)?;
        check::non_negative("inertia_uncertainty", self.inertia_uncertainty)?;
        Ok(())
    }

    /// The observer parameters of [`ObserverKind::Eso`].
    pub fn eso(&self) -> EsoParams<T> {
        EsoParams {
            ts: self.ts,
            omega: self.eso_omega,
            rate_bound: self.eso_rate_bound,
        }
    }

    /// The same parameters in another scalar type (rounded to nearest).
    pub fn cast<U: Real>(&self) -> OfastsmcParams<U> {
        OfastsmcParams {
            law: self.law,
            observer: self.observer,
            ts: U::c(self.ts.to_f64()),
            lambda: U::c(self.lambda.to_f64()),
            alpha1: U::c(self.alpha1.to_f64()),
            alpha2: U::c(self.alpha2.to_f64()),
            rho: U::c(self.rho.to_f64()),
            gamma1: U::c(self.gamma1.to_f64()),
            gamma2: U::c(self.gamma2.to_f64()),
            kappa1: U::c(self.kappa1.to_f64()),
            kappa2: U::c(self.kappa2.to_f64()),
            phi: U::c(self.phi.to_f64()),
            k1_0: U::c(self.k1_0.to_f64()),
            k2_0: U::c(self.k2_0.to_f64()),
            k_max: U::c(self.k_max.to_f64()),
            lambda0: U::c(self.lambda0.to_f64()),
            dead_zone: U::c(self.dead_zone.to_f64()),
            eps: U::c(self.eps.to_f64()),
            psi_max: U::c(self.psi_max.to_f64()),
            eso_omega: U::c(self.eso_omega.to_f64()),
            eso_rate_bound: U::c(self.eso_rate_bound.to_f64()),
            loop_gain_bound: U::c(self.loop_gain_bound.to_f64()),
            torque_limit: self.torque_limit.map(|x| U::c(x.to_f64())),
            observer_bound: U::c(self.observer_bound.to_f64()),
            torque_ripple: U::c(self.torque_ripple.to_f64()),
            velocity_bound: U::c(self.velocity_bound.to_f64()),
            inertia_uncertainty: U::c(self.inertia_uncertainty.to_f64()),
        }
    }
}

/// The mutable state of [`Ofastsmc`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct OfastsmcState<T: Real, const N: usize> {
    /// Adaptive gain `K1` to be used at the next step.
    pub k1: SVector<T, N>,
    /// Adaptive gain `K2` to be used at the next step.
    pub k2: SVector<T, N>,
    /// `s` of the previous step, for the paper observer (7).
    pub s_prev: SVector<T, N>,
    /// Torque commanded at the previous step (the ESO's input).
    pub u_prev: SVector<T, N>,
    /// ESO memory ([`ObserverKind::Eso`]).
    pub eso: EsoState<T, N>,
    /// The disturbance compensation of the digital law, `d_hat` filtered
    /// (see [`OfastsmcParams::inertia_uncertainty`]).
    pub compensation: SVector<T, N>,
    /// State estimate from the positions ([`Board::needs_estimation`]).
    pub estimate: StateEstimate<T, N>,
    /// The torques sent, newest first (the delay predictor's input).
    pub history: TorqueHistory<T, N>,
    /// `false` until the first valid step (then `s_prev` is meaningful).
    pub started: bool,
}

/// The digital law's own estimate of the measured-time state, when the
/// board's measurements are not the exact present state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StateEstimate<T: Real, const N: usize> {
    /// Position estimate at the measurement's time (rad).
    pub q: SVector<T, N>,
    /// Velocity estimate at the measurement's time (rad/s).
    pub v: SVector<T, N>,
    /// Disturbance estimate (N m), within `observer_bound`.
    pub d_hat: SVector<T, N>,
    /// Acceleration over the next sample from the model, the torque applied
    /// then and `d_hat` (rad/s^2).
    pub a_next: SVector<T, N>,
    /// The torque `a_next` assumes (the one commanded for that sample).
    pub u_next: SVector<T, N>,
    /// The inverse nominal inertia at the estimate, with which a measured
    /// applied torque corrects `a_next`.
    pub h_inv: SMatrix<T, N, N>,
}

impl<T: Real, const N: usize> StateEstimate<T, N> {
    fn zeros() -> Self {
        let z = SVector::zeros();
        Self {
            q: z,
            v: z,
            d_hat: z,
            a_next: z,
            u_next: z,
            h_inv: SMatrix::zeros(),
        }
    }
}

/// Smallest half-width of the smoothed core (rad): far below any encoder's
/// resolution, and far above `f32`'s smallest normal number.
pub const DELTA_FLOOR: f64 = 1e-15;

/// Constants derived once from the parameters and the nominal model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Design<T> {
    /// Smallest inertia of the nominal model, `mu` (kg m^2).
    pub mu: T,
    /// Half-width `delta` of the smoothed core of the surface (rad);
    /// 0 unless [`ControlLaw::Digital`].
    pub delta: T,
    /// Range `[lo, hi]` of `K1`.
    pub k1_range: (T, T),
    /// Range `[lo, hi]` of `K2`.
    pub k2_range: (T, T),
    /// Adaptation dead-zone on `|s|`.
    pub dead_zone: T,
    /// `log2 delta` (digital law) and `log2 eps` (corrected law), derived
    /// once for the shared-logarithm powers of the step.
    pub log2_delta: T,
    /// `log2 eps`.
    pub log2_eps: T,
    /// The ESO's gains ([`ObserverKind::Eso`]).
    pub eso: EsoGains<T>,
    /// Weight `beta = 1 / (1 + inertia_uncertainty)` of the new estimate in
    /// the digital law's compensation (1 for the other laws).
    pub beta: T,
}

impl<T: Real> Design<T> {
    /// The design of `p` for the nominal model `model`.
    ///
    /// For [`ControlLaw::Digital`] (math in `docs/math.md`), with
    /// `p_min = 1 / (1 + max(kappa1, kappa2))`, `b = loop_gain_bound`:
    ///
    /// ```text
    /// delta = (Ts (alpha1 + alpha2) (3 - p_min) / (2 b))^(1 / (1 - p_min))
    /// budget = b mu / Ts - lambda
    /// K1 <= budget / 2,   K2 <= budget / (2 (1 + rho) phi^(rho - 1))
    /// dead_zone = max(dead_zone, phi)
    /// ```
    ///
    /// (at least [`DELTA_FLOOR`]; parameters with a base `>= 1` are rejected,
    /// naming `ts`, since no width could bound the slope then), so that the
    /// surface slope at `e1 = 0` obeys `Ts alpha g'(0) <= b` for every
    /// exponent in `[p_min, 1)`, and
    /// the reaching law's largest slope obeys `Ts slope / mu <= b`. When a cap
    /// falls below `K(0)` the gain is held at the cap. Other laws keep
    /// `[K(0), K_max]` and no smoothing.
    ///
    /// ```
    /// use controller_core::ofastsmc::Design;
    /// use controller_core::{ControlLaw, OfastsmcParams, Planar2Dof};
    /// let p = OfastsmcParams::<f64> {
    ///     law: ControlLaw::Digital,
    ///     inertia_uncertainty: 0.0,
    ///     ..Default::default()
    /// };
    /// let d = Design::new::<_, 2>(&p, &Planar2Dof::default()).unwrap();
    /// assert!((d.mu - 0.0816588).abs() < 1e-7); // lambda_min(H) at q2 = 0
    /// // (1e-3 * 8 * (3 - 1/3) / 2)^1.5 = 1.1016e-3 rad
    /// assert!((d.delta - 1.1016e-3).abs() < 1e-7);
    /// // The default stated uncertainty u = 0.75 widens the core by
    /// // 1.75^1.5 = 2.315 and weighs new estimates by 1 / 1.75.
    /// let pu = OfastsmcParams::<f64> { law: ControlLaw::Digital, ..Default::default() };
    /// let du = Design::new::<_, 2>(&pu,
    ///     &Planar2Dof::default()).unwrap();
    /// assert!((du.delta / d.delta - 1.75f64.powf(1.5)).abs() < 1e-9);
    /// assert!((du.beta - 1.0 / 1.75).abs() < 1e-15 && d.beta == 1.0);
    /// // (mu / Ts - lambda) / 2 = 35.83; / (2 * 1.5 * 0.05^-0.5) = 5.342
    /// assert!((d.k1_range.1 - 35.83).abs() < 0.01 && (d.k2_range.1 - 5.342).abs() < 0.001);
    /// assert_eq!(d.dead_zone, p.phi);
    /// ```
    pub fn new<M: Manipulator<T, N>, const N: usize>(
        p: &OfastsmcParams<T>,
        model: &M,
    ) -> Result<Self, ParamError> {
        let mu = model.inertia_lower_bound();
        if p.law != ControlLaw::Digital {
            return Ok(Self {
                mu,
                delta: T::zero(),
                k1_range: (p.k1_0, p.k_max),
                k2_range: (p.k2_0, p.k_max),
                dead_zone: p.dead_zone,
                log2_delta: T::zero(),
                log2_eps: p.eps.log2(),
                eso: p.eso().gains(),
                beta: T::one(),
            });
        }
        let b = p.loop_gain_bound;
        let two = T::c(2.0);
        let p_min = T::one() / (T::one() + p.kappa1.max(p.kappa2));
        // The slope bound with the stated inertia uncertainty: the true loop
        // gain of the core can be (1 + u) times the nominal one.
        let base =
            p.ts * (T::one() + p.inertia_uncertainty) * (p.alpha1 + p.alpha2) * (T::c(3.0) - p_min)
                / (two * b);
        // base < 1 (so delta < 1 rad) is what makes p_min the worst case: then
        // (3 - p)/2 delta^(p-1) decreases in p, and the slope bound holds for
        // every p in [p_min, 1). Beyond it no delta can bound the slope (at
        // p -> 1 it tends to alpha1 + alpha2 whatever delta is).
        if base >= T::one() {
            return Err(ParamError::OutOfRange {
                field: "ts",
                value: p.ts.to_f64(),
                range: "Ts (1 + inertia_uncertainty) (alpha1 + alpha2) (3 - p_min) \
                        / (2 loop_gain_bound) < 1: \
                        the surface is too stiff for the sample time",
            });
        }
        let delta = core_width(base, p_min);
        if b * mu / p.ts - p.lambda <= T::zero() {
            return Err(ParamError::OutOfRange {
                field: "lambda",
                value: p.lambda.to_f64(),
                range: "(0, loop_gain_bound * mu / ts): the sampled loop is too stiff",
            });
        }
        // The caps use the smallest true inertia the stated uncertainty
        // allows; where that leaves no budget beyond lambda, the adaptive
        // gains are held at zero.
        let budget = (b * mu / p.ts - p.lambda).max(T::zero());
        let k1_hi = (budget / two).min(p.k_max);
        let slope2 = (T::one() + p.rho) * abs_pow(p.phi, p.rho - T::one());
        let k2_hi = (budget / (two * slope2)).min(p.k_max);
        Ok(Self {
            mu,
            delta,
            k1_range: (p.k1_0.min(k1_hi), k1_hi),
            k2_range: (p.k2_0.min(k2_hi), k2_hi),
            dead_zone: p.dead_zone.max(p.phi),
            log2_delta: delta.log2(),
            log2_eps: p.eps.log2(),
            eso: p.eso().gains(),
            beta: T::one() / (T::one() + p.inertia_uncertainty),
        })
    }
}

/// `delta = base^(1 / (1 - p_min))`, at least [`DELTA_FLOOR`], with
/// `base = (alpha1 + alpha2) (3 - p_min) / (2 Omega)` for the slope bound
/// `Omega` (`b / Ts` for the sampled loop).
fn core_width<T: Real>(base: T, p_min: T) -> T {
    // A floor keeps delta representable in f32 (a tiny delta only makes
    // the core's slope smaller than the bound requires).
    abs_pow(base, T::one() / (T::one() - p_min)).max(T::c(DELTA_FLOOR))
}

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
    params: OfastsmcParams<T>,
    design: Design<T>,
    model: M,
    board: Board<T, N>,
    /// Per-joint torque limit: the smaller of `torque_limit` and the board's.
    limits: SVector<T, N>,
    /// The differentiator's gains when the digital law estimates its state.
    estimator: Option<DifferentiatorGains<T>>,
    state: OfastsmcState<T, N>,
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

    fn initial_state(d: &Design<T>) -> OfastsmcState<T, N> {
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

    /// The parameters.
    pub fn params(&self) -> &OfastsmcParams<T> {
        &self.params
    }

    /// The nominal model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The current state (gains and observer memory).
    pub fn state(&self) -> &OfastsmcState<T, N> {
        &self.state
    }
}

/// One sample of the digital law's state estimation (see
/// [`Ofastsmc::with_board`]).
struct Estimated<T: Real, const N: usize> {
    /// Estimate at the measurement's time.
    q_m: SVector<T, N>,
    v_m: SVector<T, N>,
    d_hat: SVector<T, N>,
    /// Model terms there, and the inverse inertia.
    dm: crate::model::Dynamics<T, N>,
    h_inv: SMatrix<T, N, N>,
    /// The present state predicted over the delay.
    q_now: SVector<T, N>,
    v_now: SVector<T, N>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Ofastsmc<T, M, N> {
    /// Corrects the estimate with the measured position and predicts the
    /// present state; `None` if the nominal inertia is not invertible at the
    /// estimate (an absurd state).
    fn estimate(
        &self,
        g: &DifferentiatorGains<T>,
        inp: &StepInput<T, N>,
    ) -> Option<Estimated<T, N>> {
        let st = &self.state;
        let (q_m, v_m, dw, d_prev) = if st.started {
            let e = &st.estimate;
            // A measured applied torque replaces the commanded one the
            // acceleration assumed: a = H^-1 (u + d_hat - bias) is affine in u.
            let a = inp
                .tau_applied
                .map_or(e.a_next, |u| e.a_next + e.h_inv * (u - e.u_next));
            let (qp, vp) = differentiator::predict(g.ts, &e.q, &e.v, &a);
            let (q, v, dw) = differentiator::correct(g, &qp, &vp, &inp.q);
            let vb = self.params.velocity_bound;
            (q, v.map(|x| x.clamp(-vb, vb)), dw, e.d_hat)
        } else {
            // First sample: the position as measured, the board's velocity.
            (inp.q, inp.dq, SVector::zeros(), SVector::zeros())
        };
        let dm = self.model.dynamics(&q_m, &v_m);
        let b = self.params.observer_bound;
        let d_hat = (d_prev + dm.h * dw).map(|x| x.clamp(-b, b));
        let h_inv = dm.h.try_inverse()?;
        let (q_now, v_now) = predictor::present(
            g.ts,
            &dm,
            &h_inv,
            &q_m,
            &v_m,
            &d_hat,
            &st.history,
            self.board.delay,
        );
        let finite = |v: &SVector<T, N>| v.iter().all(|x| x.is_finite());
        (finite(&q_now) && finite(&v_now) && finite(&d_hat)).then_some(Estimated {
            q_m,
            v_m,
            d_hat,
            dm,
            h_inv,
            q_now,
            v_now,
        })
    }
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Controller<T, N> for Ofastsmc<T, M, N> {
    fn step(&mut self, inp: &StepInput<T, N>) -> StepOutput<T, N> {
        if !inp.is_finite() {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        // The state the law acts on: as measured, or (digital law on a board
        // that needs it) estimated from the positions and predicted over the
        // delay.
        let est = match self.estimator.as_ref().map(|g| self.estimate(g, inp)) {
            None => None,
            Some(Some(e)) => Some(e),
            Some(None) => return StepOutput::safe(Status::NONFINITE_OUTPUT),
        };
        let (q, dq) = est.as_ref().map_or((inp.q, inp.dq), |e| (e.q_now, e.v_now));
        let p = &self.params;
        let st = &self.state;
        let one = T::one();

        // (4) errors and (6) exponents.
        let e1 = q - inp.qd;
        let e2 = dq - inp.dqd;
        let p1 = dq.map(|v| one / (one + p.kappa1 * exp_neg_abs(v)));
        let p2 = inp.ddqd.map(|a| one / (one + p.kappa2 * exp_neg_abs(a)));

        // (5) reinforced surface; both powers of |e1| share one logarithm.
        let log2_e = e1.map(log2_abs);
        let sign_e = e1.map(sign);
        let d = match &est {
            Some(e) if self.board.delay == 0 => e.dm,
            _ => self.model.dynamics(&q, &dq),
        };
        let (s, accel) = if p.law == ControlLaw::Digital {
            // Smoothed surface and its slope, and Psi on it.
            let delta = self.design.delta;
            let log2_delta = self.design.log2_delta;
            let g1 = e1.zip_zip_map(&log2_e, &p1, |e, l, p| {
                smoothed_sig(e, l, p, delta, log2_delta)
            });
            let g2 = e1.zip_zip_map(&log2_e, &p2, |e, l, p| {
                smoothed_sig(e, l, p, delta, log2_delta)
            });
            let s = e2 + g1.map(|g| g.0) * p.alpha1 + g2.map(|g| g.0) * p.alpha2;
            let slope = g1.map(|g| g.1) * p.alpha1 + g2.map(|g| g.1) * p.alpha2;
            (s, inp.ddqd - clamped_psi(&slope, &e2, p.psi_max))
        } else {
            let e_p1 = log2_e.zip_map(&p1, pow_from_log2);
            let e_p2 = log2_e.zip_map(&p2, pow_from_log2);
            let s = e2 + (e_p1 * p.alpha1 + e_p2 * p.alpha2).component_mul(&sign_e);
            let accel = match p.law {
                ControlLaw::Corrected | ControlLaw::Digital => {
                    // alpha p a^(p-1) = alpha p a^p / a with a = max(|e1|, eps):
                    // for |e1| >= eps, a^p is the |e1|^p of the surface
                    // already computed; only below eps are eps^p evaluated.
                    let log2_eps = self.design.log2_eps;
                    let below = e1.zip_zip_map(&p1, &p2, |e, p1, p2| {
                        if e.abs() < p.eps {
                            (p.alpha1 * p1 * pow_from_log2(log2_eps, p1)
                                + p.alpha2 * p2 * pow_from_log2(log2_eps, p2))
                                / p.eps
                        } else {
                            T::zero()
                        }
                    });
                    let pe1 = p1.component_mul(&e_p1);
                    let pe2 = p2.component_mul(&e_p2);
                    let above = e1.zip_zip_map(&pe1, &pe2, |e, a1, a2| {
                        if e.abs() < p.eps {
                            T::zero()
                        } else {
                            (p.alpha1 * a1 + p.alpha2 * a2) / e.abs()
                        }
                    });
                    inp.ddqd - clamped_psi(&(below + above), &e2, p.psi_max)
                }
                ControlLaw::Paper => -inp.ddqd,
            };
            (s, accel)
        };

        // Observers: (7), or the ESO from the torque applied over the last
        // interval (measured when the input has it, else the previous command
        // after the limit), or the estimator's. The digital law bounds its
        // estimate (no wind-up on an actuator that delivers less).
        let mut eso = match p.observer {
            ObserverKind::Eso if est.is_none() => {
                let (mom, beta) = eso::momentum_terms(&d, &dq);
                let applied = inp.tau_applied.unwrap_or(st.u_prev);
                eso::update_with(&self.design.eso, &st.eso, &mom, &beta, &applied)
            }
            _ => st.eso,
        };
        if p.law == ControlLaw::Digital {
            let b = p.observer_bound;
            eso.d_hat = eso.d_hat.map(|x| x.clamp(-b, b));
        }
        let tau_hat = match (p.observer, &est) {
            (ObserverKind::Paper, _) if st.started => (s - st.s_prev) * (p.lambda0 / p.ts),
            (ObserverKind::Eso, Some(e)) => e.d_hat,
            (ObserverKind::Eso, None) => eso.d_hat,
            (ObserverKind::Paper | ObserverKind::None, _) => SVector::zeros(),
        };
        // With a measured applied torque the observer estimates the
        // disturbance alone; the actuator's deficit, applied minus sent (a
        // fault, or a saturation the law was not told of), is measured, and
        // the digital law compensates the sum within the same bound.
        let tau_hat = match inp.tau_applied {
            Some(applied) if p.law == ControlLaw::Digital && st.started => {
                let sent = est.as_ref().map_or(st.u_prev, |_| st.estimate.u_next);
                let b = p.observer_bound;
                (tau_hat + (applied - sent)).map(|x| x.clamp(-b, b))
            }
            _ => tau_hat,
        };
        let mut compensation = tau_hat;
        if p.law == ControlLaw::Digital && st.started {
            // c_k = c_{k-1} + beta (d_hat_k - c_{k-1}), beta = 1 / (1 + u):
            // an inertia error makes the estimate a lagged multiple of the
            // torque, d_hat_k ~ u u_{k-1}; compensating it whole closes a loop
            // with factor -u per sample (chatter), the filter makes that loop's
            // factor 1 - beta (1 + u), zero at the stated uncertainty.
            compensation = st.compensation + (tau_hat - st.compensation) * self.design.beta;
        }

        // (9) with boundary-layer smoothing.
        let s_rho = s.map(|x| abs_pow_rho(x, p.rho));
        let terms = Terms {
            equivalent: d.bias(&dq) + d.h * accel,
            linear: -st.k1.add_scalar(p.lambda).component_mul(&s),
            switching: st
                .k2
                .zip_zip_map(&s_rho, &s, |k, r, x| -k * r * sat(x / p.phi)),
            observer: -compensation,
        };
        let (torque, clipped, status) = match commanded_torque_within(&terms, &self.limits) {
            Ok(t) => t,
            Err(safe) => return safe,
        };
        let out = StepOutput {
            torque,
            terms,
            e1,
            e2,
            s,
            gain1: st.k1,
            gain2: st.k2,
            tau_hat,
            p1,
            p2,
            status,
        };

        // (8) adaptation, explicit Euler, after computing u_k.
        let dz = &self.design;
        let mut k1 = st.k1;
        let mut k2 = st.k2;
        let joints = k1.iter_mut().zip(k2.iter_mut());
        let signals = s.iter().zip(s_rho.iter()).zip(clipped.iter());
        for ((k1, k2), ((&si, &ri), &clip)) in joints.zip(signals) {
            let a = si.abs();
            if a > dz.dead_zone && !clip {
                *k1 = (*k1 + p.ts * p.gamma1 * a).clamp(dz.k1_range.0, dz.k1_range.1);
                *k2 = (*k2 + p.ts * p.gamma2 * ri).clamp(dz.k2_range.0, dz.k2_range.1);
            }
        }
        let (estimate, history) = match &est {
            Some(e) => {
                let mut history = st.history;
                history.push(torque);
                // The acceleration over the sample after the estimate's time,
                // under the torque applied then (u_k when there is no delay).
                let u = history.get(self.board.delay);
                let a_next = predictor::acceleration(&e.dm, &e.h_inv, &e.v_m, &u, &e.d_hat);
                let estimate = StateEstimate {
                    q: e.q_m,
                    v: e.v_m,
                    d_hat: e.d_hat,
                    a_next,
                    u_next: u,
                    h_inv: e.h_inv,
                };
                (estimate, history)
            }
            None => (st.estimate, st.history),
        };
        self.state = OfastsmcState {
            k1,
            k2,
            s_prev: s,
            u_prev: torque,
            compensation,
            eso,
            estimate,
            history,
            started: true,
        };
        let mut out = out;
        let at_cap =
            k1.iter().any(|&k| k >= dz.k1_range.1) || k2.iter().any(|&k| k >= dz.k2_range.1);
        if at_cap {
            out.status.insert(Status::GAIN_LIMIT);
        }
        out
    }

    fn reset(&mut self) {
        self.state = Self::initial_state(&self.design);
    }

    fn sample_time(&self) -> T {
        self.params.ts
    }
}

/// `Psi = slope * e2`, each joint clamped to `[-psi_max, psi_max]`.
fn clamped_psi<T: Real, const N: usize>(
    slope: &SVector<T, N>,
    e2: &SVector<T, N>,
    psi_max: T,
) -> SVector<T, N> {
    slope.component_mul(e2).map(|x| x.clamp(-psi_max, psi_max))
}

/// The smoothed signed power of [`ControlLaw::Digital`] and its slope,
/// `(g(e), g'(e))`, from `log2|e|`:
///
/// ```text
/// g(e) = sig^p(e)                                          |e| >= delta
/// g(e) = delta^(p-1) e ((3 - p) - (1 - p) (e/delta)^2) / 2  |e| <  delta
/// ```
///
/// continuous in value and slope at `|e| = delta`, odd, with the finite slope
/// `g'(0) = (3 - p) delta^(p-1) / 2`. One `exp2` per call:
/// `max(|e|, delta)^p` serves both branches.
fn smoothed_sig<T: Real>(e: T, log2_e: T, p: T, delta: T, log2_delta: T) -> (T, T) {
    let m = pow_from_log2(log2_e.max(log2_delta), p);
    let a = e.abs();
    if a >= delta {
        (sign(e) * m, p * m / a)
    } else {
        let half = T::c(0.5);
        let k = m / delta;
        let r2 = (e / delta) * (e / delta);
        let one = T::one();
        let three = T::c(3.0);
        (
            k * e * ((three - p) - (one - p) * r2) * half,
            k * ((three - p) - three * (one - p) * r2) * half,
        )
    }
}
