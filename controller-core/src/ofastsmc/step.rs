//! One step of OFASTSMC: the surface (5), the observers (7) or the ESO, the
//! law (9) and the adaptation (8), as stated in the [module docs](super).

use nalgebra::{SMatrix, SVector};

use crate::controller::{
    commanded_torque_within, Controller, Status, StepInput, StepOutput, Telemetry, Terms,
};
use crate::eso;
use crate::model::Manipulator;
use crate::real::{abs_pow_rho, exp_neg_abs, log2_abs, pow_from_log2, sat, sign};
use crate::Real;

use super::instance::Ofastsmc;
use super::params::{ControlLaw, ObserverKind};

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
        // Or a measured velocity of stated noise, fused with the positions
        // and the model (docs/math.md 4d item 8).
        let filtered = self.velocity_filter.as_ref().map(|g| {
            let applied = inp.tau_applied.unwrap_or(self.state.u_prev);
            let first = !self.state.started;
            (self.velocity_state).correct(g, &inp.q, &inp.dq, &applied, first)
        });
        let (q, dq) = match (&est, &filtered) {
            (Some(e), _) => (e.q_now, e.v_now),
            (None, Some(f)) => (f.q, f.v),
            (None, None) => (inp.q, inp.dq),
        };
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
        // The model terms there (with an estimator, kept for its next
        // sample's prior).
        let d = est
            .as_ref()
            .map_or_else(|| self.model.terms(&q, &dq), |e| e.terms_now(&self.model));
        let (s, accel) = if p.law == ControlLaw::Digital {
            // Smoothed surface and its slope, and Psi on it.
            let core = Core {
                delta: self.design.delta,
                inv_delta: self.design.inv_delta,
                log2_delta: self.design.log2_delta,
            };
            let g1 = e1.zip_zip_map(&log2_e, &p1, |e, l, p| smoothed_sig(e, l, p, &core));
            let g2 = e1.zip_zip_map(&log2_e, &p2, |e, l, p| smoothed_sig(e, l, p, &core));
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
        let gain = st.k1.add_scalar(p.lambda);
        let mut linear = gain.component_mul(&s);
        if p.law == ControlLaw::Digital {
            let s_out = s.map(|x| x - x.clamp(-p.phi, p.phi));
            // From (9)'s own reaching torque, before a push adds to it.
            let room = reaching_room(&linear, &s_out, self.design.inv_phi, p.reach_bound);
            let weight = self.design.reach_weight;
            if weight > T::zero() {
                // The share of K1(0) the sampled-loop cap removes, given back
                // beyond the layer in the directions of H that allow it.
                let x = reaching_push(&d.h, &(gain * weight), &s_out, self.design.inv_mu);
                linear += within(x, &SVector::repeat(p.observer_bound));
            }
            // The same direction at the paper's whole gain, always on,
            // filling (9)'s own reaching torque up to reach_bound on each
            // joint (docs/math.md 4d item 6); nothing while a joint has no
            // room (inside the layer, (9)'s term already that large, or
            // reach_bound = 0).
            if room.iter().all(|&r| r > T::zero()) {
                let x = reaching_push(&d.h, &gain, &s_out, self.design.inv_mu);
                linear += within(x, &room);
            }
        }
        // s / phi; the digital law multiplies by the stored reciprocal, the
        // printed laws keep the division they state.
        let inv_phi = self.design.inv_phi;
        let per_phi = |x: T| {
            if p.law == ControlLaw::Digital {
                x * inv_phi
            } else {
                x / p.phi
            }
        };
        let terms = Terms {
            equivalent: d.bias(&dq) + d.h * accel,
            linear: -linear,
            switching: st
                .k2
                .zip_zip_map(&s_rho, &s, |k, r, x| -k * r * sat(per_phi(x))),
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
                *k1 = (*k1 + dz.ts_gamma.0 * a).clamp(dz.k1_range.0, dz.k1_range.1);
                *k2 = (*k2 + dz.ts_gamma.1 * ri).clamp(dz.k2_range.0, dz.k2_range.1);
            }
        }
        // The estimate and the torque history change only with an estimator
        // (written in place: the step without one does not copy them).
        let state = &mut self.state;
        if let Some(e) = &est {
            state.history.push(torque);
            e.store(&mut state.estimate, &state.history, self.board.delay, &d);
        }
        (state.k1, state.k2, state.s_prev, state.u_prev) = (k1, k2, s, torque);
        (state.compensation, state.eso, state.started) = (compensation, eso, true);
        if let Some(f) = filtered {
            self.velocity_state = f.with_model(&d.h, &d.bias(&dq), &eso.d_hat);
        }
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

    fn telemetry(&self) -> Telemetry {
        Telemetry {
            surface: true,
            gain1: true,
            gain2: true,
            tau_hat: self.params.observer != ObserverKind::None,
            exponents: true,
        }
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
/// `max(|e|, delta)^p` serves both branches; inside the core no division
/// (`1 / delta` is stored).
fn smoothed_sig<T: Real>(e: T, log2_e: T, p: T, core: &Core<T>) -> (T, T) {
    let m = pow_from_log2(log2_e.max(core.log2_delta), p);
    let a = e.abs();
    if a >= core.delta {
        (sign(e) * m, p * m / a)
    } else {
        let half = T::c(0.5);
        let k = m * core.inv_delta;
        let r = e * core.inv_delta;
        let r2 = r * r;
        let one = T::one();
        let three = T::c(3.0);
        (
            k * e * ((three - p) - (one - p) * r2) * half,
            k * ((three - p) - three * (one - p) * r2) * half,
        )
    }
}

/// The smoothed core of [`smoothed_sig`]: `delta`, `1 / delta`, `log2 delta`.
struct Core<T> {
    delta: T,
    inv_delta: T,
    log2_delta: T,
}

/// The digital law's reaching push beyond the boundary layer
/// (docs/math.md 4d item 6), before its bound: with the gains `g`
/// (`w (lambda + K1)` or `lambda + K1`) and `s_out = s - phi sat(s / phi)`
/// (given),
///
/// ```text
/// x = (H / mu - I) g s_out       (`1 / mu` given, `inv_mu`)
/// ```
///
/// added to (9)'s `(lambda + K1) s`. `H - mu I` is positive semi-definite,
/// so `x` only adds to the paper's term, and along an eigenvector of `H`
/// with eigenvalue `h` the nominal loop's per-sample factor beyond the
/// layer is `1 - Ts (G + (h / mu - 1) g) / h`, between the paper's
/// `1 - Ts G / h` and `1 - Ts G / mu`, the one the gain caps allow the
/// weakest direction. Zero inside the layer.
fn reaching_push<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    gain: &SVector<T, N>,
    s_out: &SVector<T, N>,
    inv_mu: T,
) -> SVector<T, N> {
    let g_out = gain.component_mul(s_out);
    h * g_out * inv_mu - g_out
}

/// Each joint's room for the always-on push (docs/math.md 4d item 6): what
/// (9)'s own reaching torque `l_i = (lambda + K1)_i s_i` leaves of `bound`,
/// ramped in over one layer width beyond the layer,
///
/// ```text
/// room_i = (bound - |l_i|) min(1, max_j |s_out,j| / phi)
/// ```
///
/// (`s_out` and `1 / phi` given); the push runs only while every joint's
/// room is positive, so that it acts only where the paper's term is weak
/// (the reaching tail of the heavy directions), never takes a joint's
/// reaching torque above `bound` where that term alone does not, and grows
/// from zero at the layer's edge with slope at most `bound / phi`.
fn reaching_room<T: Real, const N: usize>(
    linear: &SVector<T, N>,
    s_out: &SVector<T, N>,
    inv_phi: T,
    bound: T,
) -> SVector<T, N> {
    let out = s_out.iter().fold(T::zero(), |m, &x| m.max(x.abs()));
    let ramp = (out * inv_phi).min(T::one());
    linear.map(|l| (bound - l.abs()) * ramp)
}

/// `x` scaled by the largest `k` in `[0, 1]` with `k |x_i| <= bound_i` on
/// every joint: its direction kept, each joint's share within its bound.
fn within<T: Real, const N: usize>(x: SVector<T, N>, bound: &SVector<T, N>) -> SVector<T, N> {
    let mut k = T::one();
    for (v, &b) in x.iter().zip(bound.iter()) {
        // Here |v| > b / k >= 0: the division is by a positive number.
        if v.abs() * k > b {
            k = b / v.abs();
        }
    }
    x * k
}
