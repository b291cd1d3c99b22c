//! The precision / smoothness frontier of `ofastsmc-digital` on
//! `scenarios/sensor_noise.toml` (docs/math.md 4d item 8): the three
//! bandwidths that turn the measurement noise into torque, each scaled
//! around its derived value, and whether any combination meets both of
//! issue 12's targets there (tv_1s <= 148.6 N m/s with e_max_1s <= 6.05e-4
//! rad on the worse joint). The bandwidths:
//!
//! - the velocity filter's (`controller_core::velocity_filter`), through the
//!   jerk its gain is derived from, `J = s_J eso_rate_bound / mu`;
//! - the ESO's, `eso_omega = s_W 500 rad/s`;
//! - the surface core's, through `torque_ripple = s_R 1 N m`.
//!
//! The filter runs here outside the controller (the same
//! `VelocityFilterGains` and `VelocityFilterState`, with a scaled jerk),
//! the controller on the scenario's board without `dq_noise`: at
//! `s_J = s_W = s_R = 1` that is the shipped controller, which the first
//! test checks.

use controller_core::velocity_filter::{VelocityFilterGains, VelocityFilterState};
use controller_core::{
    ControlLaw, Controller, Manipulator, ObserverKind, Ofastsmc, Planar2Dof, StepInput, StepOutput,
};
use nalgebra::Vector2;
use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{run, RunId, Scenario};

/// The controller fed by a velocity filter outside it.
struct Filtered {
    inner: Ofastsmc<f64, Planar2Dof<f64>, 2>,
    gains: VelocityFilterGains<f64, 2>,
    state: VelocityFilterState<f64, 2>,
    u_prev: Vector2<f64>,
    started: bool,
    model: Planar2Dof<f64>,
}

impl Controller<f64, 2> for Filtered {
    fn step(&mut self, inp: &StepInput<f64, 2>) -> StepOutput<f64, 2> {
        let f = self
            .state
            .correct(&self.gains, &inp.q, &inp.dq, &self.u_prev, !self.started);
        let out = self.inner.step(&StepInput {
            q: f.q,
            dq: f.v,
            ..*inp
        });
        let d = self.model.dynamics(&f.q, &f.v);
        // The ESO's estimate (no measured applied torque in this scenario).
        self.state = f.with_model(&d.h, &d.bias(&f.v), &out.tau_hat);
        self.u_prev = out.torque;
        self.started = true;
        out
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.state = VelocityFilterState::zeros();
        self.started = false;
    }
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }
}

/// `(e_max_1s, tv_1s)` of the worse joint with the three scales.
fn point(sc: &Scenario, s_j: f64, s_w: f64, s_r: f64) -> (f64, f64) {
    let id = RunId::OFASTSMC_DIGITAL;
    let mut p = sc.ofastsmc_params(ControlLaw::Digital, ObserverKind::Eso);
    p.eso_omega *= s_w;
    p.torque_ripple *= s_r;
    let board = sc.board.board::<f64>();
    let model = Planar2Dof::default();
    let inner = Ofastsmc::new(p, model)
        .and_then(|c| {
            c.with_board(controller_core::Board {
                dq_noise: Vector2::zeros(),
                ..board
            })
        })
        .unwrap();
    let mu = inner.design().mu;
    let gains = VelocityFilterGains::new(
        p.ts,
        &board.q_resolution,
        &board.dq_noise,
        s_j * p.eso_rate_bound / mu,
        p.observer_bound / mu,
    )
    .unwrap();
    let mut c = Filtered {
        inner,
        gains,
        state: VelocityFilterState::zeros(),
        u_prev: Vector2::zeros(),
        started: false,
        model,
    };
    let log = run(&sc.plant_setup(), &mut c, id.as_str()).unwrap();
    let w = Windows {
        fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
        ..Windows::paper(sc.timing.duration)
    };
    let m: [JointMetrics; 2] = log_metrics(&log, sc.phi(id), &w, true);
    (m[0].e_max_1s.max(m[1].e_max_1s), m[0].tv_1s.max(m[1].tv_1s))
}

fn sensor_noise() -> Scenario {
    Scenario::load(&e2e_tests::workspace_root().join("scenarios/sensor_noise.toml")).unwrap()
}

#[test]
fn the_filter_outside_the_controller_is_the_shipped_controller_at_unit_scales() {
    // Same filter, same ESO input, same operations in another order (the
    // model terms are evaluated twice): the logs agree to rounding, so the
    // headline numbers within 1e-6 relative.
    let sc = sensor_noise();
    let (e, tv) = point(&sc, 1.0, 1.0, 1.0);
    let id = RunId::OFASTSMC_DIGITAL;
    let mut c = sc.controller::<f64>(id).unwrap();
    let log = run(&sc.plant_setup(), &mut c, id.as_str()).unwrap();
    let w = Windows {
        fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
        ..Windows::paper(sc.timing.duration)
    };
    let m: [JointMetrics; 2] = log_metrics(&log, sc.phi(id), &w, true);
    let (e0, tv0) = (m[0].e_max_1s.max(m[1].e_max_1s), m[0].tv_1s.max(m[1].tv_1s));
    assert!((e - e0).abs() <= 1e-6 * e0, "{e} vs {e0}");
    assert!((tv - tv0).abs() <= 1e-6 * tv0, "{tv} vs {tv0}");
}

#[test]
fn no_scaling_of_the_three_bandwidths_meets_both_sensor_noise_targets() {
    // The targets of tests/tests/board_targets.rs on this scenario: 2x
    // AGITSMC's tv_1s (74.31) and 1.5x the STA's e_max_1s (4.035e-4).
    let (tv_limit, e_limit) = (2.0 * 74.31, 1.5 * 4.035e-4);
    let sc = sensor_noise();
    let mut best: Option<(f64, f64, [f64; 3])> = None;
    println!("s_J s_W s_R: e_max_1s tv_1s");
    for s_r in [1.0, 0.5, 0.25, 0.1] {
        for s_w in [1.0, 0.8, 0.6, 0.4] {
            for s_j in [1.0, 0.3, 0.1, 0.05, 0.03] {
                let (e, tv) = point(&sc, s_j, s_w, s_r);
                println!("{s_j} {s_w} {s_r}: {e:.3e} {tv:.1}");
                assert!(
                    !(e <= e_limit && tv <= tv_limit),
                    "met at s_J {s_j}, s_W {s_w}, s_R {s_r}: {e:.3e} rad, {tv:.1} N m/s"
                );
                if e <= e_limit && best.is_none_or(|b| tv < b.1) {
                    best = Some((e, tv, [s_j, s_w, s_r]));
                }
            }
        }
    }
    println!("lowest tv_1s with e_max_1s <= {e_limit:.3e}: {best:?}");
}
