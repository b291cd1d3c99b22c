//! Manipulator dynamics, paper (1) and (35)-(37).
//!
//! ```text
//! H(q) q'' + C(q, q') q' + G(q) + Fv q' = tau + tau_d + tau_f          (1)
//! ```
//!
//! The model is written once here and used both as the controllers' nominal
//! model and by the plant simulator, so the two can only differ by the
//! parameter values they are given.

use nalgebra::{SMatrix, SVector};

use crate::error::{check, ParamError};
use crate::Real;

/// The terms of (1) evaluated at one joint state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Dynamics<T: Real, const N: usize> {
    /// Inertia matrix `H(q)`, symmetric positive definite (property P1).
    pub h: SMatrix<T, N, N>,
    /// Coriolis and centrifugal matrix `C(q, q')`, with `H' - 2C`
    /// skew-symmetric (property P2).
    pub c: SMatrix<T, N, N>,
    /// Gravity torque `G(q)`.
    pub g: SVector<T, N>,
    /// Diagonal of the viscous friction matrix `Fv`.
    pub fv: SVector<T, N>,
}

impl<T: Real, const N: usize> Dynamics<T, N> {
    /// The velocity- and position-dependent torque `C q' + G + Fv q'` that the
    /// controllers cancel and the plant subtracts.
    #[inline]
    pub fn bias(&self, dq: &SVector<T, N>) -> SVector<T, N> {
        self.c * dq + self.g + self.fv.component_mul(dq)
    }
}

impl<T: Real, const N: usize> Dynamics<T, N> {
    /// The [`ModelTerms`] at the velocity `dq` the matrix `C` was evaluated
    /// at: `C q'` and `C^T q'` as products with the full matrix.
    #[inline]
    pub fn terms(&self, dq: &SVector<T, N>) -> ModelTerms<T, N> {
        ModelTerms {
            h: self.h,
            c_dq: self.c * dq,
            ct_dq: self.c.tr_mul(dq),
            g: self.g,
            fv: self.fv,
        }
    }
}

/// The terms of (1) that the controllers and the simulator use, without the
/// matrix `C`: `H`, the velocity torque `C q'`, the momentum observer's
/// `C^T q'` (with `p = H q'`, `p' = H q'' + (C + C^T) q'`: [`crate::eso`]),
/// `G` and `Fv`, all at one joint state `(q, q')`.
///
/// A serial chain computes `C q'` and `C^T q'` in `O(N)` without forming
/// `C` ([`crate::SerialChain`]); any other model gets them from its
/// [`Dynamics`] ([`Manipulator::terms`]'s default).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ModelTerms<T: Real, const N: usize> {
    /// Inertia matrix `H(q)`.
    pub h: SMatrix<T, N, N>,
    /// `C(q, q') q'`, the Coriolis and centrifugal torque.
    pub c_dq: SVector<T, N>,
    /// `C(q, q')^T q'`.
    pub ct_dq: SVector<T, N>,
    /// Gravity torque `G(q)`.
    pub g: SVector<T, N>,
    /// Diagonal of the viscous friction matrix `Fv`.
    pub fv: SVector<T, N>,
}

impl<T: Real, const N: usize> ModelTerms<T, N> {
    /// `C q' + G + Fv q'`, as [`Dynamics::bias`]; `dq` must be the velocity
    /// the terms were evaluated at.
    #[inline]
    pub fn bias(&self, dq: &SVector<T, N>) -> SVector<T, N> {
        self.c_dq + self.g + self.fv.component_mul(dq)
    }
}

/// A serial manipulator with `N` joints in the form (1).
pub trait Manipulator<T: Real, const N: usize> {
    /// `H`, `C`, `G` and `Fv` at the joint state `(q, dq)`.
    fn dynamics(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> Dynamics<T, N>;

    /// `H`, `C q'`, `C^T q'`, `G` and `Fv` at the joint state `(q, dq)`:
    /// what the controllers need. By default from [`Self::dynamics`]
    /// ([`Dynamics::terms`]: the same numbers as multiplying by `C`); a
    /// model with a cheaper form overrides it.
    fn terms(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> ModelTerms<T, N> {
        self.dynamics(q, dq).terms(dq)
    }

    /// Inverse dynamics: the torque `H q'' + C q' + G + Fv q'` of (1) at
    /// the joint state `(q, dq)` and acceleration `ddq`. By default from
    /// [`Self::terms`] (the same numbers as from [`Self::dynamics`]); a
    /// model with a cheaper form overrides it.
    fn inverse_dynamics(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        ddq: &SVector<T, N>,
    ) -> SVector<T, N> {
        let d = self.terms(q, dq);
        d.h * ddq + d.bias(dq)
    }

    /// The potential energy `P(q)` whose gradient is `G(q)`; used by the
    /// physics tests and for energy bookkeeping.
    fn potential_energy(&self, q: &SVector<T, N>) -> T;

    /// Checks the model parameters.
    fn validate(&self) -> Result<(), ParamError>;

    /// A lower bound `mu > 0` on the smallest eigenvalue of `H(q)` over all
    /// `q`: the smallest inertia any joint motion can see, which bounds the
    /// gains of a sampled loop (`gain Ts / mu`).
    fn inertia_lower_bound(&self) -> T;

    /// The kinetic energy `q'^T H(q) q' / 2`.
    fn kinetic_energy(&self, q: &SVector<T, N>, dq: &SVector<T, N>) -> T {
        let h = self.terms(q, dq).h;
        dq.dot(&(h * dq)) * T::c(0.5)
    }

    /// Forward dynamics: the joint acceleration `q''` under the total applied
    /// torque `tau` (command plus disturbance plus fault), solving (1) for
    /// `q''`. `None` only if `H(q)` is singular, which a validated model
    /// excludes for finite `q`.
    fn acceleration(
        &self,
        q: &SVector<T, N>,
        dq: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        let d = self.terms(q, dq);
        let rhs = tau - d.bias(dq);
        d.h.cholesky().map(|ch| ch.solve(&rhs))
    }
}

/// The 2-DOF planar arm of the paper's simulation study, (35)-(37), with the
/// standard Coriolis matrix (SPEC section 1: the printed (36) is a misprint).
///
/// Angles are measured from the downward vertical; `h = m2 l1 l2 sin q2`:
///
/// ```text
/// H = [[m1 l1^2 + m2 (l1^2 + l2^2 + 2 l1 l2 cos q2),  m2 (l2^2 + l1 l2 cos q2)],
///      [m2 (l2^2 + l1 l2 cos q2),                      m2 l2^2                ]]   (35)
/// C = [[-h q2',  -h (q1' + q2')],
///      [ h q1',   0            ]]                                               (36, corrected)
/// G = [(m1 + m2) g l1 sin q1 + m2 g l2 sin(q1 + q2),  m2 g l2 sin(q1 + q2)]   (37)
/// ```
///
/// ```
/// use controller_core::{Manipulator, Planar2Dof};
/// use nalgebra::Vector2;
/// let arm = Planar2Dof::<f64>::default();
/// let d = arm.dynamics(&Vector2::zeros(), &Vector2::zeros());
/// // H11 at q2 = 0: m1 l1^2 + m2 (l1 + l2)^2 = 0.5 + 1.5 * 1.85^2
/// assert!((d.h[(0, 0)] - (0.5 + 1.5 * 1.85 * 1.85)).abs() < 1e-12);
/// assert_eq!(d.g, Vector2::zeros()); // hanging straight down
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct Planar2Dof<T> {
    /// Mass of link 1 (kg), lumped at its tip.
    pub m1: T,
    /// Mass of link 2 (kg), lumped at its tip.
    pub m2: T,
    /// Length of link 1 (m).
    pub l1: T,
    /// Length of link 2 (m).
    pub l2: T,
    /// Gravitational acceleration (m/s^2).
    pub g: T,
    /// Viscous friction coefficients, the diagonal of `Fv` (N m s/rad).
    pub fv: [T; 2],
}

impl<T: Real> Default for Planar2Dof<T> {
    /// The paper's arm (SPEC section 1): m1 = 0.5 kg, m2 = 1.5 kg,
    /// l1 = 1.0 m, l2 = 0.85 m, g = 9.81 m/s^2, Fv = diag(0.5, 0.5).
    fn default() -> Self {
        Self {
            m1: T::c(0.5),
            m2: T::c(1.5),
            l1: T::c(1.0),
            l2: T::c(0.85),
            g: T::c(9.81),
            fv: [T::c(0.5), T::c(0.5)],
        }
    }
}

impl<T: Real> Planar2Dof<T> {
    /// The same arm in another scalar type (rounded to nearest).
    pub fn cast<U: Real>(&self) -> Planar2Dof<U> {
        let c = |x: T| U::c(x.to_f64());
        Planar2Dof {
            m1: c(self.m1),
            m2: c(self.m2),
            l1: c(self.l1),
            l2: c(self.l2),
            g: c(self.g),
            fv: [c(self.fv[0]), c(self.fv[1])],
        }
    }
}

impl<T: Real> Manipulator<T, 2> for Planar2Dof<T> {
    fn dynamics(&self, q: &SVector<T, 2>, dq: &SVector<T, 2>) -> Dynamics<T, 2> {
        let Self {
            m1,
            m2,
            l1,
            l2,
            g,
            fv,
        } = *self;
        // Two sincos calls; sin(q1 + q2) by the addition theorem.
        let (s1, c1) = q.x.sin_cos_r();
        let (s2, c2) = q.y.sin_cos_r();
        let s12 = s1 * c2 + c1 * s2;
        let two = T::c(2.0);
        let h12 = m2 * (l2 * l2 + l1 * l2 * c2);
        let h = SMatrix::<T, 2, 2>::new(
            m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + two * l1 * l2 * c2),
            h12,
            h12,
            m2 * l2 * l2,
        );
        let hs = m2 * l1 * l2 * s2;
        let c = SMatrix::<T, 2, 2>::new(-hs * dq.y, -hs * (dq.x + dq.y), hs * dq.x, T::zero());
        let g2 = m2 * g * l2 * s12;
        let gv = SVector::<T, 2>::new((m1 + m2) * g * l1 * s1 + g2, g2);
        Dynamics {
            h,
            c,
            g: gv,
            fv: SVector::<T, 2>::new(fv[0], fv[1]),
        }
    }

    /// Solves (1) for `q''` in closed form:
    /// `H^-1 = [[h22, -h12], [-h12, h11]] / det`, `det = h11 h22 - h12^2`,
    /// which is `m1 m2 l1^2 l2^2 + (m2 l1 l2 sin q2)^2 > 0` for a valid arm.
    fn acceleration(
        &self,
        q: &SVector<T, 2>,
        dq: &SVector<T, 2>,
        tau: &SVector<T, 2>,
    ) -> Option<SVector<T, 2>> {
        let d = self.dynamics(q, dq);
        let r = tau - d.bias(dq);
        let (h11, h12, h22) = (d.h.m11, d.h.m12, d.h.m22);
        let det = h11 * h22 - h12 * h12;
        if det.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
            return None;
        }
        Some(SVector::<T, 2>::new(
            (h22 * r.x - h12 * r.y) / det,
            (h11 * r.y - h12 * r.x) / det,
        ))
    }

    /// `P = -(m1 + m2) g l1 cos q1 - m2 g l2 cos(q1 + q2)`, zero-referenced at
    /// the pivot.
    #[allow(
        clippy::disallowed_methods,
        reason = "off the control step (physics tests, energy bookkeeping): libm's cos is fine"
    )]
    fn potential_energy(&self, q: &SVector<T, 2>) -> T {
        -(self.m1 + self.m2) * self.g * self.l1 * q.x.cos()
            - self.m2 * self.g * self.l2 * (q.x + q.y).cos()
    }

    /// The smallest eigenvalue of `H` at `q2 = 0`, where `det H` is smallest
    /// (`det H = m1 m2 l1^2 l2^2 + (m2 l1 l2 sin q2)^2`) and the trace is
    /// largest; it is the minimum over all `q` (checked over random states
    /// in `plant-sim/tests/physics.rs`). 0.0817 kg m^2 for the paper's arm.
    fn inertia_lower_bound(&self) -> T {
        let zero = SVector::<T, 2>::zeros();
        let h = self.dynamics(&zero, &zero).h;
        let half = T::c(0.5);
        let mean = (h.m11 + h.m22) * half;
        let dev = ((h.m11 - h.m22) * half).hypot(h.m12);
        // mean - dev, in the form without cancellation: det / (mean + dev),
        // with det at q2 = 0 in closed form, m1 m2 l1^2 l2^2 (h11 h22 - h12^2
        // cancels).
        let l12 = self.l1 * self.l2;
        (self.m1 * self.m2 * l12 * l12) / (mean + dev)
    }

    fn validate(&self) -> Result<(), ParamError> {
        check::positive("model.m1", self.m1)?;
        check::positive("model.m2", self.m2)?;
        check::positive("model.l1", self.l1)?;
        check::positive("model.l2", self.l2)?;
        check::non_negative("model.g", self.g)?;
        check::non_negative("model.fv[0]", self.fv[0])?;
        check::non_negative("model.fv[1]", self.fv[1])?;
        Ok(())
    }
}
