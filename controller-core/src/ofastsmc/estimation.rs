//! The digital law's state estimation on a board whose measurements are not
//! the exact present state: correct with the measured position, predict over
//! the delay ([`crate::differentiator`], [`crate::predictor`]).

use nalgebra::{SMatrix, SVector};

use crate::controller::StepInput;
use crate::differentiator::{self, DifferentiatorGains};
use crate::linalg;
use crate::model::{Dynamics, Manipulator};
use crate::predictor::{self, TorqueHistory};
use crate::Real;

use super::instance::Ofastsmc;
use super::state::StateEstimate;

/// One sample of the digital law's state estimation (see
/// [`Ofastsmc::with_board`]).
pub(super) struct Estimated<T: Real, const N: usize> {
    /// Estimate at the measurement's time.
    pub(super) q_m: SVector<T, N>,
    pub(super) v_m: SVector<T, N>,
    pub(super) d_hat: SVector<T, N>,
    /// Model terms there, and the inverse inertia.
    pub(super) dm: Dynamics<T, N>,
    pub(super) h_inv: SMatrix<T, N, N>,
    /// The present state predicted over the delay.
    pub(super) q_now: SVector<T, N>,
    pub(super) v_now: SVector<T, N>,
    /// The prediction's first acceleration (with a delay): the next
    /// `a_next`.
    a_first: Option<SVector<T, N>>,
}

impl<T: Real, const N: usize> Estimated<T, N> {
    /// The estimate the next sample starts from, once the torque just sent
    /// is in `history`: `a_next` is the acceleration over the sample after
    /// the estimate's time, under the torque applied then (the one `delay`
    /// samples old; `u_k` when there is no delay). With a delay that is the
    /// prediction's first acceleration, already computed.
    pub(super) fn next(&self, history: &TorqueHistory<T, N>, delay: usize) -> StateEstimate<T, N> {
        let u = history.get(delay);
        let a_next = self.a_first.unwrap_or_else(|| {
            predictor::acceleration(&self.dm, &self.h_inv, &self.v_m, &u, &self.d_hat)
        });
        StateEstimate {
            q: self.q_m,
            v: self.v_m,
            d_hat: self.d_hat,
            a_next,
            u_next: u,
            h_inv: self.h_inv,
        }
    }
}

impl<T: Real, M: Manipulator<T, N>, const N: usize> Ofastsmc<T, M, N> {
    /// Corrects the estimate with the measured position and predicts the
    /// present state; `None` if the nominal inertia is not invertible at the
    /// estimate (an absurd state).
    pub(super) fn estimate(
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
            // First sample: the position as measured, the board's velocity,
            // the disturbance estimate as reset (zero, or what
            // `reset_with` preloaded).
            (inp.q, inp.dq, SVector::zeros(), st.estimate.d_hat)
        };
        let dm = self.model.dynamics(&q_m, &v_m);
        let b = self.params.observer_bound;
        let d_hat = (d_prev + dm.h * dw).map(|x| x.clamp(-b, b));
        let h_inv = linalg::try_inverse(&dm.h)?;
        let now = predictor::present(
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
        (finite(&now.q) && finite(&now.v) && finite(&d_hat)).then_some(Estimated {
            q_m,
            v_m,
            d_hat,
            dm,
            h_inv,
            q_now: now.q,
            v_now: now.v,
            a_first: now.a_first,
        })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{SVector, Vector2};

    use crate::board::{Board, VelocitySource, MAX_DELAY};
    use crate::controller::{Controller, StepInput};
    use crate::linalg;
    use crate::model::{Manipulator, Planar2Dof};
    use crate::ofastsmc::{Ofastsmc, OfastsmcParams};
    use crate::predictor;
    use crate::puma560::puma560;

    #[test]
    fn stored_acceleration_is_the_model_at_the_stored_estimate_for_every_delay() {
        // Whether `a_next` comes from the prediction's first sample (a
        // delay) or is evaluated after the law (none), it must be
        // H^-1 (u_next + d_hat - bias(v)) at the stored estimate, bit for
        // bit: the same function on the same operands.
        for delay in 0..=MAX_DELAY {
            let board = Board {
                torque_limit: Some(Vector2::repeat(80.0)),
                q_resolution: Vector2::repeat(9.587379924285257e-5),
                delay,
                velocity: VelocitySource::Differenced,
                ..Board::ideal()
            };
            let arm = Planar2Dof::<f64>::default();
            let mut c = Ofastsmc::new(OfastsmcParams::sampled(), arm)
                .and_then(|c| c.with_board(board))
                .unwrap();
            assert!(c.estimator().is_some());
            for k in 0..20 {
                let t = f64::from(k) * 1e-3;
                let q = Vector2::new(0.1 + 0.5 * t, -0.2 + t * t);
                let out = c.step(&StepInput {
                    t,
                    q,
                    dq: Vector2::zeros(),
                    qd: Vector2::new(0.5, 1.0),
                    dqd: Vector2::zeros(),
                    ddqd: Vector2::zeros(),
                    tau_applied: None,
                });
                assert!(!out.status.is_fault(), "delay {delay}, step {k}");
                let e = c.state().estimate;
                let dm = arm.dynamics(&e.q, &e.v);
                let h_inv = dm.h.try_inverse().unwrap();
                let a = predictor::acceleration(&dm, &h_inv, &e.v, &e.u_next, &e.d_hat);
                assert_eq!(e.a_next, a, "delay {delay}, step {k}");
                assert_eq!(e.u_next, c.state().history.get(delay), "delay {delay}");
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
            let a = predictor::acceleration(&dm, &h_inv, &e.v, &e.u_next, &e.d_hat);
            assert_eq!(e.a_next, a, "step {k}");
            let sv = dm.h.singular_values();
            assert!(sv.max() < 1e4 * sv.min(), "step {k}: condition of H");
            let lu_inv = dm.h.try_inverse().unwrap();
            let a_lu = predictor::acceleration(&dm, &lu_inv, &e.v, &e.u_next, &e.d_hat);
            assert!(
                (a - a_lu).amax() <= 1e-9 * a_lu.amax().max(1.0),
                "step {k}: {a} vs {a_lu}"
            );
        }
    }
}
