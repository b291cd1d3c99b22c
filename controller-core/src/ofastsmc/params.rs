//! The parameters of OFASTSMC: the law and observer chosen, and the gains
//! of (4)-(9) with the values the paper leaves out (SPEC section 4).

use crate::eso::EsoParams;
use crate::params::{cast_as_copy, params};
use crate::Real;

/// Which equivalent control (9) uses; see the [module docs](super).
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

params! {
    /// OFASTSMC parameters. [`Default`] gives the paper's values (SPEC section 4).
    ///
    /// ```
    /// use controller_core::{OfastsmcParams, ParamError};
    /// let p = OfastsmcParams::<f64> { rho: 1.0, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "rho");
    /// assert!(OfastsmcParams::<f32>::default().validate().is_ok());
    /// ```
    pub struct OfastsmcParams<T> {
        /// Sample time `Ts` (s), > 0.
        ts: T = T::c(1e-3); positive,
        /// Equivalent control of (9).
        law: ControlLaw = ControlLaw::Paper; unchecked,
        /// Disturbance observer.
        observer: ObserverKind = ObserverKind::Paper; unchecked,
        /// Linear reaching gain `lambda` of (9), > 0.
        lambda: T = T::c(10.0); positive,
        /// Surface gain `alpha1` of (5), > 0.
        alpha1: T = T::c(5.0); positive,
        /// Surface gain `alpha2` of (5), > 0.
        alpha2: T = T::c(3.0); positive,
        /// Super-twisting exponent `rho` of (8) and (9), in (0, 1).
        rho: T = T::c(0.5); open(0.0, 1.0, "(0, 1)"),
        /// Adaptation rate `gamma1` of `K1` (8), >= 0.
        gamma1: T = T::c(10.0); non_negative,
        /// Adaptation rate `gamma2` of `K2` (8), >= 0.
        gamma2: T = T::c(3.0); non_negative,
        /// Exponent shaping `kappa1` of `p1` (6), > 0.
        kappa1: T = T::c(2.0); positive,
        /// Exponent shaping `kappa2` of `p2` (6), > 0.
        kappa2: T = T::c(2.0); positive,
        /// Boundary-layer width `phi` of `sat(s/phi)`, > 0.
        phi: T = T::c(0.05); positive,
        /// Upper limit `K_max` of both adaptive gains (not in the paper), finite.
        k_max: T = T::c(100.0); positive,
        /// Initial gain `K1(0)`, in (0, k_max].
        k1_0: T = T::c(5.0); open_closed(0.0, k_max.to_f64(), "(0, k_max]"),
        /// Initial gain `K2(0)`, in (0, k_max].
        k2_0: T = T::c(5.0); open_closed(0.0, k_max.to_f64(), "(0, k_max]"),
        /// Observer gain `lambda0` of (7), > 0 (not in the paper). The sampled
        /// loop needs it below the smallest eigenvalue of `H(q)`.
        lambda0: T = T::c(0.05); positive,
        /// Adaptation dead-zone: no adaptation while `|s_i| <= dead_zone`, >= 0.
        dead_zone: T = T::zero(); non_negative,
        /// Floor `eps` of `|e1|` in the negative powers of `Psi`, > 0.
        eps: T = T::c(1e-3); positive,
        /// Clamp `psi_max` of each `Psi_i`, > 0.
        psi_max: T = T::c(50.0); positive,
        /// Bandwidth `omega` of the ESO (rad/s), > 0 ([`ObserverKind::Eso`]).
        eso_omega: T = T::c(500.0); positive,
        /// Disturbance-rate bound `L` the ESO's super-twisting gains assume
        /// (N m/s), > 0 ([`ObserverKind::Eso`]).
        eso_rate_bound: T = T::c(50.0); positive,
        /// Bound `b` on the sampled loop gain, `gain x Ts / mu <= b`, in (0, 1]
        /// ([`ControlLaw::Digital`]; 1 is the non-oscillatory limit of an
        /// explicit first-order loop).
        loop_gain_bound: T = T::c(1.0); open_closed(0.0, 1.0, "(0, 1]"),
        /// Optional symmetric torque limit per joint (N m), > 0 when set.
        torque_limit: Option<T> = None; positive_if_set,
        /// Bound on the disturbance estimate the digital law compensates (N m),
        /// positive ([`ControlLaw::Digital`]): each joint's estimate is clamped to
        /// `[-observer_bound, observer_bound]`, so that a torque the actuator
        /// does not deliver (a saturation the controller is not told about)
        /// cannot wind the estimate up.
        observer_bound: T = T::c(60.0); positive,
        /// Reaching torque per joint up to which the digital law's always-on
        /// push beyond the boundary layer fills (9)'s own linear term (N m),
        /// >= 0 ([`ControlLaw::Digital`]; 0 switches it off): the push
        /// `(H / mu - I) (lambda + K1) s_out`, which speeds the reaching of
        /// the heavy directions of `H`, is scaled so that no joint's share
        /// exceeds `reach_bound - (lambda + K1) |s_i|` (nothing while a
        /// joint's term already asks that much), ramped in over one layer
        /// width beyond the layer (docs/math.md 4d item 6). Default 30 N m,
        /// chosen by measurement: of 20, 25, 30, 35, 40 N m the largest with
        /// at least 4 % margin to every target and test bound.
        reach_bound: T = T::c(30.0); non_negative,
        /// Torque ripple one encoder count may cause (N m), > 0
        /// ([`ControlLaw::Digital`] on a board with quantised positions): the
        /// loop's bandwidth is limited to `sqrt(2 torque_ripple / (H_max r))`
        /// (see [`Ofastsmc::with_board`](super::Ofastsmc::with_board)).
        torque_ripple: T = T::c(1.0); positive,
        /// Largest joint speed the state estimator may report (rad/s), > 0
        /// ([`ControlLaw::Digital`] with estimation): a bound of the arm, which
        /// also keeps the model's quadratic Coriolis term in the estimator's
        /// prediction from running away on garbage positions.
        velocity_bound: T = T::c(100.0); positive,
        /// Stated relative uncertainty `u` of the nominal inertia, >= 0
        /// ([`ControlLaw::Digital`]): the true `H` may be as small as
        /// `H_nom / (1 + u)`, so the sampled loop's gain may be `1 + u` times
        /// the nominal one. The surface's slope bound is `b / ((1 + u) Ts)`
        /// (the core widens by `(1 + u)^(1/(1 - p_min))`), and the disturbance
        /// compensation is the estimate filtered with weight `1 / (1 + u)`
        /// (docs/math.md 4d). Default 0.75: masses and lengths 20 % off make
        /// `H` 1.2^3 = 1.73 times off.
        inertia_uncertainty: T = T::c(0.75); non_negative,
    }
}

cast_as_copy!(ControlLaw, ObserverKind);

impl<T: Real> OfastsmcParams<T> {
    /// The recommended configuration for a sampled loop (what
    /// `ofastsmc-digital` runs): the paper's values with the law designed
    /// for the sampled loop ([`ControlLaw::Digital`]) and the finite-time
    /// ESO ([`ObserverKind::Eso`]). [`Default`] is the paper's printed law
    /// and observer, kept for the reproduction (it chatters at `Ts = 1 ms`).
    ///
    /// ```
    /// use controller_core::{ControlLaw, ObserverKind, OfastsmcParams};
    /// let p = OfastsmcParams::<f32>::sampled();
    /// assert_eq!((p.law, p.observer), (ControlLaw::Digital, ObserverKind::Eso));
    /// assert!(p.validate().is_ok());
    /// ```
    pub fn sampled() -> Self {
        Self {
            law: ControlLaw::Digital,
            observer: ObserverKind::Eso,
            ..Self::default()
        }
    }

    /// The observer parameters of [`ObserverKind::Eso`].
    pub fn eso(&self) -> EsoParams<T> {
        EsoParams {
            ts: self.ts,
            omega: self.eso_omega,
            rate_bound: self.eso_rate_bound,
        }
    }
}
