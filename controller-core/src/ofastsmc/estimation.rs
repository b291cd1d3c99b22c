//! The digital law's state estimation on a board whose measurements are not
//! the exact present state: correct with the measured position, predict over
//! the delay ([`crate::differentiator`], [`crate::predictor`]).
//!
//! Where the estimator evaluates its model (`H`, `C`, `G`, docs/math.md 4d
//! item 2): with a delay of one sample at its prior `(q-, v-)`, the
//! prediction it corrects, which is bit for bit the present state the law
//! acted on one sample before (the same prediction from the same estimate
//! under the same torque), so the law's model terms are taken over: one
//! model evaluation per sample. They are evaluated again when the prior is
//! not that state (the first sample, or a measured applied torque, which
//! changes the prior's acceleration). With no delay or a longer one the
//! prior is not a state the law acts on, and the model is at the corrected
//! estimate as before (no delay: shared with the law, which acts there).

use nalgebra::{SMatrix, SVector};

use crate::controller::StepInput;
use crate::differentiator::{self, DifferentiatorGains};
use crate::linalg;
use crate::model::{Dynamics, Manipulator, ModelTerms};
use crate::predictor::{self, TorqueHistory};
use crate::Real;

use super::instance::Ofastsmc;
use super::state::StateEstimate;

/// The estimator's model over the sample.
#[derive(Clone, Copy)]
enum EstimatorModel<T: Real, const N: usize> {
    /// `H`, `C`, `G` at the corrected estimate, `C` applied to each
    /// velocity (no delay, or a delay of two samples or more).
    Estimate(Dynamics<T, N>),
    /// `H` and the bias torque `C v + G + Fv v`, whole, at the prior (a delay
    /// of one sample).
    Prior {
        h: SMatrix<T, N, N>,
        bias: SVector<T, N>,
    },
}

impl<T: Real, const N: usize> EstimatorModel<T, N> {
    fn h(&self) -> &SMatrix<T, N, N> {
        match self {
            Self::Estimate(d) => &d.h,
            Self::Prior { h, .. } => h,
        }
    }

    /// The bias torque at the velocity `v` (at the prior: its own).
    fn bias(&self, v: &SVector<T, N>) -> SVector<T, N> {
        match self {
            Self::Estimate(d) => d.bias(v),
            Self::Prior { bias, .. } => *bias,
        }
    }
}

/// One sample of the digital law's state estimation (see
/// [`Ofastsmc::with_board`]).
pub(super) struct Estimated<T: Real, const N: usize> {
    /// Estimate at the measurement's time.
    q_m: SVector<T, N>,
    v_m: SVector<T, N>,
    pub(super) d_hat: SVector<T, N>,
    /// The estimator's model, and its inverse inertia.
    model: EstimatorModel<T, N>,
    h_inv: SMatrix<T, N, N>,
    /// The present state predicted over the delay (what the law acts on).
    pub(super) q_now: SVector<T, N>,
    pub(super) v_now: SVector<T, N>,
    /// The prediction's first acceleration (with a delay): the next
    /// `a_next`.
    a_first: Option<SVector<T, N>>,
}

impl<T: Real, const N: usize> Estimated<T, N> {
    /// Writes the estimate the next sample starts from into `e`, once the
    /// torque just sent is in `history`: `a_next` is the acceleration over
    /// the sample after the estimate's time, under the torque applied then
    /// (the one `delay` samples old; `u_k` when there is no delay). With a
    /// delay that is the prediction's first acceleration, already computed.
    /// With a delay of one sample also the present state and, from `terms`
    /// (the model's there, [`Self::terms_now`]), `H` and the bias torque:
    /// the next sample's prior and its model.
    pub(super) fn store(
        &self,
        e: &mut StateEstimate<T, N>,
        history: &TorqueHistory<T, N>,
        delay: usize,
        terms: &ModelTerms<T, N>,
    ) {
        let u = history.get(delay);
        e.a_next = self.a_first.unwrap_or_else(|| {
            let bias = self.model.bias(&self.v_m);
            predictor::acceleration(&self.h_inv, &bias, &u, &self.d_hat)
        });
        (e.q, e.v, e.d_hat, e.u_next, e.h_inv) = (self.q_m, self.v_m, self.d_hat, u, self.h_inv);
        if delay == 1 {
            (e.q_now, e.v_now) = (self.q_now, self.v_now);
            (e.h_now, e.bias_now) = (terms.h, terms.bias(&self.v_now));
        }
    }

    /// The model terms at the present state `(q_now, v_now)`, which the law
    /// acts on: the estimator's own when it evaluated them there (no
    /// delay: the present state is the estimate), else `model`'s.
    pub(super) fn terms_now<M: Manipulator<T, N>>(&self, model: &M) -> ModelTerms<T, N> {
        match (&self.model, &self.a_first) {
            (EstimatorModel::Estimate(d), None) => d.terms(&self.v_now),
            _ => model.terms(&self.q_now, &self.v_now),
        }
    }
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Ofastsmc<T, M, N> {
    /// Corrects the estimate with the measured position and predicts the
    /// present state; `None` if the nominal inertia is not invertible at the
    /// estimator's state (an absurd state).
    pub(super) fn estimate(
        &self,
        g: &DifferentiatorGains<T>,
        inp: &StepInput<T, N>,
    ) -> Option<Estimated<T, N>> {
        let st = &self.state;
        let e = &st.estimate;
        let ((qp, vp), q_m, v_m, dw, d_prev) = if st.started {
            // A measured applied torque replaces the commanded one the
            // acceleration assumed: a = H^-1 (u + d_hat - bias) is affine in u.
            let a = inp
                .tau_applied
                .map_or(e.a_next, |u| e.a_next + e.h_inv * (u - e.u_next));
            let (qp, vp) = differentiator::predict(g.ts, &e.q, &e.v, &a);
            let (q, v, dw) = differentiator::correct(g, &qp, &vp, &inp.q);
            let vb = self.params.velocity_bound;
            ((qp, vp), q, v.map(|x| x.clamp(-vb, vb)), dw, e.d_hat)
        } else {
            // First sample: the position as measured (also the prior), the
            // board's velocity, the disturbance estimate as reset (zero, or
            // what `reset_with` preloaded).
            ((inp.q, inp.dq), inp.q, inp.dq, SVector::zeros(), e.d_hat)
        };
        let delay = self.board.delay;
        let model = if delay == 1 {
            if st.started && qp == e.q_now && vp == e.v_now {
                EstimatorModel::Prior {
                    h: e.h_now,
                    bias: e.bias_now,
                }
            } else {
                let m = self.model.terms(&qp, &vp);
                EstimatorModel::Prior {
                    h: m.h,
                    bias: m.bias(&vp),
                }
            }
        } else {
            EstimatorModel::Estimate(self.model.dynamics(&q_m, &v_m))
        };
        let b = self.params.observer_bound;
        let d_hat = (d_prev + model.h() * dw).map(|x| x.clamp(-b, b));
        let h_inv = linalg::try_inverse(model.h())?;
        let now = predictor::present(
            g.ts,
            |v| model.bias(v),
            &h_inv,
            &q_m,
            &v_m,
            &d_hat,
            &st.history,
            delay,
        );
        let finite = |v: &SVector<T, N>| v.iter().all(|x| x.is_finite());
        if !(finite(&now.q) && finite(&now.v) && finite(&d_hat)) {
            return None;
        }
        Some(Estimated {
            q_m,
            v_m,
            d_hat,
            model,
            h_inv,
            q_now: now.q,
            v_now: now.v,
            a_first: now.a_first,
        })
    }
}

#[cfg(test)]
mod tests {
    use core::cell::Cell;

    use nalgebra::{SVector, Vector2};

    use crate::board::{Board, VelocitySource, MAX_DELAY};
    use crate::controller::{Controller, StepInput};
    use crate::differentiator;
    use crate::error::ParamError;
    use crate::linalg;
    use crate::model::{Dynamics, Manipulator, ModelTerms, Planar2Dof};
    use crate::ofastsmc::{Ofastsmc, OfastsmcParams, StateEstimate};
    use crate::predictor;
    use crate::puma560::puma560;

    /// board.toml's board with the delay `delay`.
    fn board(delay: usize) -> Board<f64, 2> {
        Board {
            torque_limit: Some(Vector2::repeat(80.0)),
            q_resolution: Vector2::repeat(9.587379924285257e-5),
            delay,
            velocity: VelocitySource::Differenced,
            ..Board::ideal()
        }
    }

    /// Step `k` of a slow ramp towards `(0.5, 1.0)`; from step 10 on with a
    /// measured applied torque (the torque applied then plus an offset),
    /// which changes the estimator's prior.
    fn input<M: Manipulator<f64, 2>>(c: &Ofastsmc<f64, M, 2>, k: u32) -> StepInput<f64, 2> {
        let t = f64::from(k) * 1e-3;
        let applied = c.state().history.get(c.board().delay) + Vector2::new(0.5, -0.25);
        StepInput {
            t,
            q: Vector2::new(0.1 + 0.5 * t, -0.2 + t * t),
            dq: Vector2::zeros(),
            qd: Vector2::new(0.5, 1.0),
            dqd: Vector2::zeros(),
            ddqd: Vector2::zeros(),
            tau_applied: (k >= 10).then_some(applied),
        }
    }

    #[test]
    fn stored_acceleration_is_the_model_at_the_estimators_state_for_every_delay() {
        // Whether `a_next` comes from the prediction's first sample (a
        // delay) or is evaluated after the law (none), it must be
        // H^-1 (u_next + d_hat - bias) with the model where the estimator
        // evaluates it, bit for bit (the same functions on the same
        // operands): at the stored estimate, or with a delay of one sample
        // at the prior it was corrected from (the previous estimate
        // predicted over one sample; the measurement on the first), whether
        // the law's terms were taken over (steps 1-9) or the model was
        // evaluated again (steps 10-19: a measured applied torque moves the
        // prior off the state the law acted on).
        for delay in 0..=MAX_DELAY {
            let arm = Planar2Dof::<f64>::default();
            let mut c = Ofastsmc::new(OfastsmcParams::sampled(), arm)
                .and_then(|c| c.with_board(board(delay)))
                .unwrap();
            assert!(c.estimator().is_some());
            let ts = c.sample_time();
            let mut prev: Option<StateEstimate<f64, 2>> = None;
            for k in 0..20 {
                let inp = input(&c, k);
                let out = c.step(&inp);
                assert!(!out.status.is_fault(), "delay {delay}, step {k}");
                let e = c.state().estimate;
                let (h, bias) = if delay == 1 {
                    let (qp, vp) = prev.map_or((inp.q, inp.dq), |p| {
                        let a = inp
                            .tau_applied
                            .map_or(p.a_next, |u| p.a_next + p.h_inv * (u - p.u_next));
                        differentiator::predict(ts, &p.q, &p.v, &a)
                    });
                    let m = arm.terms(&qp, &vp);
                    (m.h, m.bias(&vp))
                } else {
                    let dm = arm.dynamics(&e.q, &e.v);
                    (dm.h, dm.bias(&e.v))
                };
                let h_inv = linalg::try_inverse(&h).unwrap();
                assert_eq!(e.h_inv, h_inv, "delay {delay}, step {k}");
                let a = predictor::acceleration(&h_inv, &bias, &e.u_next, &e.d_hat);
                assert_eq!(e.a_next, a, "delay {delay}, step {k}");
                assert_eq!(e.u_next, c.state().history.get(delay), "delay {delay}");
                // With one sample of delay, the inertia and bias kept for
                // the next sample are the model's at the present state the
                // law acted on.
                if delay == 1 {
                    let m = arm.terms(&e.q_now, &e.v_now);
                    assert_eq!((e.h_now, e.bias_now), (m.h, m.bias(&e.v_now)), "step {k}");
                }
                prev = Some(e);
            }
        }
    }

    /// The paper's arm, counting its model evaluations.
    struct Counted<'a> {
        arm: Planar2Dof<f64>,
        calls: &'a Cell<u32>,
    }

    impl Manipulator<f64, 2> for Counted<'_> {
        fn dynamics(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> Dynamics<f64, 2> {
            self.calls.set(self.calls.get() + 1);
            self.arm.dynamics(q, dq)
        }

        fn terms(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> ModelTerms<f64, 2> {
            self.calls.set(self.calls.get() + 1);
            self.arm.terms(q, dq)
        }

        fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
            self.arm.potential_energy(q)
        }

        fn validate(&self) -> Result<(), ParamError> {
            self.arm.validate()
        }

        fn inertia_lower_bound(&self) -> f64 {
            self.arm.inertia_lower_bound()
        }
    }

    #[test]
    fn one_model_evaluation_per_step_with_one_sample_of_delay() {
        // With a delay of one sample the estimator takes over the law's
        // terms of the sample before: one evaluation per step, except on
        // the first (no terms yet) and under a measured applied torque
        // (steps 10-19: the prior is not the state the law acted on). No
        // delay: one, shared with the law; a longer delay: two (the
        // estimate and the predicted present).
        for delay in 0..=MAX_DELAY {
            let calls = Cell::new(0);
            let arm = Counted {
                arm: Planar2Dof::default(),
                calls: &calls,
            };
            let mut c = Ofastsmc::new(OfastsmcParams::sampled(), arm)
                .and_then(|c| c.with_board(board(delay)))
                .unwrap();
            for k in 0..20 {
                let inp = input(&c, k);
                calls.set(0);
                assert!(!c.step(&inp).status.is_fault(), "delay {delay}, step {k}");
                let expected = match delay {
                    0 => 1,
                    1 if (1..10).contains(&k) => 1,
                    _ => 2,
                };
                assert_eq!(calls.get(), expected, "delay {delay}, step {k}");
            }
        }
    }

    #[test]
    fn six_joint_estimator_inverts_h_by_gauss_jordan_as_nalgebras_lu_does() {
        // The PUMA 560 on a board with a delay: the estimator's `H^-1`
        // (6 x 6) goes through `linalg`'s Gauss-Jordan. The stored
        // acceleration is the model's with that inverse bit for bit, and
        // within 1e-9 of the one with nalgebra's LU inverse (both backward
        // stable; `H`'s condition number along this path is below 1e4,
        // so they differ by about 1e4 * 6 * 2.2e-16 = 1.3e-11 relative,
        // and 1e-9 of the largest entry leaves a factor of ~80).
        let board = Board {
            torque_limit: None,
            q_resolution: SVector::<f64, 6>::repeat(1e-5),
            delay: 2,
            velocity: VelocitySource::Differenced,
            ..Board::ideal()
        };
        let arm = puma560::<f64>();
        let mut c = Ofastsmc::new(OfastsmcParams::sampled(), arm)
            .and_then(|c| c.with_board(board))
            .unwrap();
        assert!(c.estimator().is_some());
        let pose = SVector::<f64, 6>::from_column_slice(&[0.0, 0.5, -0.5, 0.1, 0.3, -0.2]);
        for k in 0..50 {
            let t = f64::from(k) * 1e-3;
            let out = c.step(&StepInput {
                t,
                q: pose.map(|x| x + 0.01 * t),
                dq: SVector::zeros(),
                qd: pose,
                dqd: SVector::zeros(),
                ddqd: SVector::zeros(),
                tau_applied: None,
            });
            assert!(!out.status.is_fault(), "step {k}");
            let e = c.state().estimate;
            let dm = arm.dynamics(&e.q, &e.v);
            let h_inv = linalg::try_inverse(&dm.h).unwrap();
            let a = predictor::acceleration(&h_inv, &dm.bias(&e.v), &e.u_next, &e.d_hat);
            assert_eq!(e.a_next, a, "step {k}");
            let sv = dm.h.singular_values();
            assert!(sv.max() < 1e4 * sv.min(), "step {k}: condition of H");
            let lu_inv = dm.h.try_inverse().unwrap();
            let a_lu = predictor::acceleration(&lu_inv, &dm.bias(&e.v), &e.u_next, &e.d_hat);
            assert!(
                (a - a_lu).amax() <= 1e-9 * a_lu.amax().max(1.0),
                "step {k}: {a} vs {a_lu}"
            );
        }
    }
}
