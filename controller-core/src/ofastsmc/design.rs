//! The constants derived once from the parameters and the nominal model:
//! the smallest inertia `mu`, the digital law's core width and gain caps.

use crate::error::ParamError;
use crate::eso::EsoGains;
use crate::model::Manipulator;
use crate::real::abs_pow;
use crate::Real;

use super::params::{ControlLaw, ObserverKind, OfastsmcParams};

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
    /// Weight `w = max(0, (K1(0) - K1_cap) / K1(0))` of the digital law's
    /// reaching term beyond the boundary layer (`docs/math.md` 4d item 6):
    /// the share of the paper's initial gain that the sampled-loop cap
    /// removes; 0 while the cap is above `K1(0)` and for the other laws.
    pub reach_weight: T,
    /// Reciprocals derived once, so that the digital law's step multiplies
    /// instead of dividing: `1 / delta` (0 unless [`ControlLaw::Digital`]),
    /// `1 / mu` and `1 / phi`.
    pub inv_delta: T,
    /// `1 / mu`.
    pub inv_mu: T,
    /// `1 / phi`.
    pub inv_phi: T,
    /// The adaptation rates per sample of (8), `(Ts gamma1, Ts gamma2)`.
    pub ts_gamma: (T, T),
}

impl<T: Real> Design<T> {
    /// The design of `p` for the nominal model `model`.
    ///
    /// With the printed observer (7) ([`ObserverKind::Paper`]), `lambda0`
    /// must lie below `mu`, the nominal model's smallest inertia
    /// ([`Manipulator::inertia_lower_bound`]): the error names `lambda0`.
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
    /// // The cap is above K1(0) = 5: no reaching weight. At 5 ms the cap is
    /// // (0.0816588 / 0.005 - 10) / 2 = 3.166, the weight (5 - 3.166) / 5.
    /// assert_eq!(d.reach_weight, 0.0);
    /// let p5 = OfastsmcParams::<f64> { ts: 5e-3, ..p };
    /// let d5 = Design::new::<_, 2>(&p5, &Planar2Dof::default()).unwrap();
    /// assert!((d5.reach_weight - 0.3668).abs() < 1e-4);
    /// ```
    pub fn new<M: Manipulator<T, N>, const N: usize>(
        p: &OfastsmcParams<T>,
        model: &M,
    ) -> Result<Self, ParamError> {
        let mu = model.inertia_lower_bound();
        // With (7) the increments of s follow a recursion with factor
        // -lambda0 / H (docs/math.md 4a): it grows once lambda0 exceeds an
        // eigenvalue of H, so lambda0 must stay below the smallest, mu.
        if p.observer == ObserverKind::Paper && p.lambda0 >= mu {
            return Err(ParamError::OutOfRange {
                field: "lambda0",
                value: p.lambda0.to_f64(),
                range: "(0, mu): below the smallest inertia of the nominal model \
                        (Manipulator::inertia_lower_bound)",
            });
        }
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
                reach_weight: T::zero(),
                inv_delta: T::zero(),
                inv_mu: mu.recip(),
                inv_phi: p.phi.recip(),
                ts_gamma: (p.ts * p.gamma1, p.ts * p.gamma2),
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
            reach_weight: ((p.k1_0 - k1_hi) / p.k1_0).max(T::zero()),
            inv_delta: delta.recip(),
            inv_mu: mu.recip(),
            inv_phi: p.phi.recip(),
            ts_gamma: (p.ts * p.gamma1, p.ts * p.gamma2),
        })
    }
}

impl<T: Real> Design<T> {
    /// Sets the core width `delta` and the constants derived from it
    /// (`log2 delta`, `1 / delta`) together.
    pub(super) fn set_core_width(&mut self, delta: T) {
        self.delta = delta;
        self.log2_delta = delta.log2();
        self.inv_delta = delta.recip();
    }
}

/// `delta = base^(1 / (1 - p_min))`, at least [`DELTA_FLOOR`], with
/// `base = (alpha1 + alpha2) (3 - p_min) / (2 Omega)` for the slope bound
/// `Omega` (`b / Ts` for the sampled loop).
pub(super) fn core_width<T: Real>(base: T, p_min: T) -> T {
    // A floor keeps delta representable in f32 (a tiny delta only makes
    // the core's slope smaller than the bound requires).
    abs_pow(base, T::one() / (T::one() - p_min)).max(T::c(DELTA_FLOOR))
}
