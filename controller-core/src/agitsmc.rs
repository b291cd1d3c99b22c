//! AGITSMC baseline: a **reconstruction** of the adaptive global integral
//! terminal sliding mode controller the paper compares against (its reference
//! \[22\], not available; only its parameters are printed). SPEC section 5.
//!
//! Per joint, element-wise, at the sample `t_k`:
//!
//! ```text
//! gv    = 2 gamma4 / (1 + gamma4)                 (= 3/4 for gamma4 = 3/5)
//! w     = k2 (sig^gamma3(e1) + sig^gamma4(e1)) + k3 sig^gv(e2)
//! sigma = e2 + I,   I_k = sum_{j<k} Ts w_j        (explicit Euler, value before this step's update)
//! s     = sigma - sigma(0) exp(-beta t),   sigma(0) = e2(0)   (so s(0) = 0: no reaching phase)
//! u     = C q' + G + Fv q' + H (qd'' - w - beta sigma(0) exp(-beta t)) - k1 s - K_hat sat(s/phi)
//! K_hat_{k+1} = clamp(K_hat_k + Ts gamma_k |s_k|, 0, K_max),  K_hat_0 = 0
//! ```
//!
//! On `s = 0` the error obeys
//! `e1'' = -k2 (sig^gamma3(e1) + sig^gamma4(e1)) - k3 sig^gv(e1') - beta sigma(0) exp(-beta t)`,
//! which tends to the unforced, finite-time stable form. The time `t` of the
//! global term is measured from the first valid step, and clamped at zero if
//! the input time ever steps back before it (so `exp(-beta t) <= 1`). The optional torque
//! limit freezes the adaptation of a clipped joint (and its integral `I`), as
//! in [`Ofastsmc`](crate::Ofastsmc).

use nalgebra::SVector;

use crate::controller::{
    commanded_torque, Controller, Status, StepInput, StepOutput, Telemetry, Terms,
};
use crate::error::ParamError;
use crate::model::Manipulator;
use crate::params::{accessors, params};
use crate::real::{exp_neg_abs, log2_abs, pow_from_log2, sat, sig, sign};
use crate::Real;

params! {
    /// AGITSMC parameters. [`Default`] gives the paper's values, plus SPEC's
    /// choices for those it does not print (`phi`, `gamma_k`, `k_max`).
    ///
    /// ```
    /// use controller_core::AgitsmcParams;
    /// let p = AgitsmcParams::<f64> { gamma3: 0.9, ..Default::default() };
    /// assert_eq!(p.validate().unwrap_err().field(), "gamma3");
    /// ```
    pub struct AgitsmcParams<T> {
        /// Sample time `Ts` (s), > 0.
        ts: T = T::c(1e-3); positive,
        /// Decay rate `beta` of the global term, > 0.
        beta: T = T::c(3.0); positive,
        /// Linear reaching gain `k1`, > 0.
        k1: T = T::c(10.0); positive,
        /// Position gain `k2` of the integral surface, > 0.
        k2: T = T::c(4.0); positive,
        /// Velocity gain `k3` of the integral surface, > 0.
        k3: T = T::c(2.0); positive,
        /// Exponent `gamma3` of the fast term, > 1.
        gamma3: T = T::c(5.0 / 3.0); open(1.0, f64::INFINITY, "(1, inf)"),
        /// Exponent `gamma4` of the terminal term, in (0, 1).
        gamma4: T = T::c(3.0 / 5.0); open(0.0, 1.0, "(0, 1)"),
        /// Boundary-layer width `phi`, > 0.
        phi: T = T::c(0.05); positive,
        /// Adaptation rate `gamma_k` of `K_hat`, >= 0.
        gamma_k: T = T::c(5.0); non_negative,
        /// Upper limit of `K_hat`, > 0.
        k_max: T = T::c(100.0); positive,
        /// Optional symmetric torque limit per joint (N m), > 0 when set.
        torque_limit: Option<T> = None; positive_if_set,
    }
}

/// The mutable state of [`Agitsmc`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct AgitsmcState<T: Real, const N: usize> {
    /// Integral `I` of `w`, before this step's update.
    pub integral: SVector<T, N>,
    /// `sigma(0) = e2(0)`, fixed at the first valid step.
    pub sigma0: SVector<T, N>,
    /// Time of the first valid step (the origin of `exp(-beta t)`).
    pub t0: T,
    /// Adaptive gain `K_hat` to be used at the next step.
    pub k_hat: SVector<T, N>,
    /// `false` until the first valid step.
    pub started: bool,
}

/// The AGITSMC controller (reconstruction) for an `N`-joint model `M`.
#[derive(Debug, Clone)]
pub struct Agitsmc<T: Real, M, const N: usize> {
    params: AgitsmcParams<T>,
    /// `gv = 2 gamma4 / (1 + gamma4)`, derived once from the parameters.
    gv: T,
    model: M,
    /// The board's per-joint torque limits ([`crate::Board::limits`]).
    board_limit: SVector<T, N>,
    state: AgitsmcState<T, N>,
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Agitsmc<T, M, N> {
    /// Validates the parameters and the nominal model and builds the
    /// controller in its initial state.
    pub fn new(params: AgitsmcParams<T>, model: M) -> Result<Self, ParamError> {
        params.validate()?;
        model.validate()?;
        Ok(Self {
            gv: velocity_exponent(params.gamma4),
            params,
            model,
            board_limit: crate::Board::ideal().limits(),
            state: Self::initial_state(),
        })
    }

    fn initial_state() -> AgitsmcState<T, N> {
        AgitsmcState {
            integral: SVector::zeros(),
            sigma0: SVector::zeros(),
            t0: T::zero(),
            k_hat: SVector::zeros(),
            started: false,
        }
    }
}

/// `gv = 2 gamma4 / (1 + gamma4)`, the exponent of `sig^gv(e2)`.
fn velocity_exponent<T: Real>(gamma4: T) -> T {
    T::c(2.0) * gamma4 / (T::one() + gamma4)
}

accessors!(Agitsmc, AgitsmcParams, AgitsmcState; set_params);

impl<T: Real, M: Manipulator<T, N>, const N: usize> Agitsmc<T, M, N> {
    /// After `set_params`: `gv` is derived again; the integral `I`,
    /// `sigma(0)` and the time origin of the global term are kept, and
    /// `K_hat` is clamped to the new `[0, k_max]`.
    fn carry_over(&mut self) {
        let p = &self.params;
        self.gv = velocity_exponent(p.gamma4);
        let k_max = p.k_max;
        self.state.k_hat = self.state.k_hat.map(|k| k.clamp(T::zero(), k_max));
    }
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Controller<T, N> for Agitsmc<T, M, N> {
    fn step(&mut self, inp: &StepInput<T, N>) -> StepOutput<T, N> {
        if !inp.is_finite() {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        let p = &self.params;
        let st = &self.state;

        let e1 = inp.q - inp.qd;
        let e2 = inp.dq - inp.dqd;
        let gv = self.gv;
        // Both powers of |e1| share one logarithm.
        let w = e1.map(|e| {
            let l = log2_abs(e);
            (pow_from_log2(l, p.gamma3) + pow_from_log2(l, p.gamma4)) * sign(e) * p.k2
        }) + e2.map(|v| sig(v, gv) * p.k3);

        let (sigma0, t0) = if st.started {
            (st.sigma0, st.t0)
        } else {
            (e2, inp.t)
        };
        // A clock that steps back before the first sample must not make the
        // global term grow: elapsed time is clamped at zero.
        let elapsed = (inp.t - t0).max(T::zero());
        let decay = exp_neg_abs(p.beta * elapsed);
        let sigma = e2 + st.integral;
        let s = sigma - sigma0 * decay;

        let d = self.model.terms(&inp.q, &inp.dq);
        let accel = inp.ddqd - w - sigma0 * (p.beta * decay);
        let terms = Terms {
            equivalent: d.bias(&inp.dq) + d.h * accel,
            linear: -s * p.k1,
            switching: st.k_hat.zip_map(&s, |k, x| -k * sat(x / p.phi)),
            observer: SVector::zeros(),
        };
        let (torque, clipped, status) =
            match commanded_torque(&terms, p.torque_limit, &self.board_limit) {
                Ok(t) => t,
                Err(safe) => return safe,
            };
        let zero = SVector::zeros();
        let mut out = StepOutput {
            torque,
            terms,
            e1,
            e2,
            s,
            gain1: st.k_hat,
            gain2: zero,
            tau_hat: zero,
            p1: zero,
            p2: zero,
            status,
        };

        let mut integral = st.integral;
        let mut k_hat = st.k_hat;
        let joints = integral.iter_mut().zip(k_hat.iter_mut());
        for ((i, k), ((&wi, &si), &clip)) in joints.zip(w.iter().zip(s.iter()).zip(clipped.iter()))
        {
            if !clip {
                *i += p.ts * wi;
                *k = (*k + p.ts * p.gamma_k * si.abs()).clamp(T::zero(), p.k_max);
            }
        }
        if k_hat.iter().any(|&k| k >= p.k_max) {
            out.status.insert(Status::GAIN_LIMIT);
        }
        self.state = AgitsmcState {
            integral,
            sigma0,
            t0,
            k_hat,
            started: true,
        };
        out
    }

    fn reset(&mut self) {
        self.state = Self::initial_state();
    }

    fn sample_time(&self) -> T {
        self.params.ts
    }

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            surface: true,
            gain1: true,
            ..Telemetry::BASIC
        }
    }
}

crate::board::board_limits_only!(Agitsmc);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Planar2Dof;
    use nalgebra::Vector2;

    /// A clock stepping back before the first sample acts as elapsed time 0:
    /// without the clamp, `exp(-beta (t - t0))` with beta = 10 and t - t0 =
    /// -50 s is e^500 and the torque came out near -6.5e218 N m.
    #[test]
    fn time_before_first_sample_counts_as_elapsed_zero() {
        let params = AgitsmcParams::<f64> {
            beta: 10.0,
            ..Default::default()
        };
        let mut c = Agitsmc::new(params, Planar2Dof::default()).unwrap();
        let inp = |t: f64| StepInput {
            t,
            q: Vector2::new(0.0, 0.0),
            dq: Vector2::new(1.0, 0.0),
            qd: Vector2::new(0.1, 0.1),
            dqd: Vector2::zeros(),
            ddqd: Vector2::zeros(),
            tau_applied: None,
        };
        let _ = c.step(&inp(100.0));
        let mut at_t0 = c.clone();
        let back = c.step(&inp(50.0));
        let same = at_t0.step(&inp(100.0));
        assert_eq!(back.torque, same.torque);
        assert!(
            back.torque.iter().all(|u| u.abs() < 1e3),
            "{:?}",
            back.torque
        );
    }
}
