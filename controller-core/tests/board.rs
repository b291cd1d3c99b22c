//! Property tests of `ofastsmc-digital` on a declared board
//! ([`Ofastsmc::with_board`]): for any board (limits, resolution, delay
//! 0..=MAX_DELAY, velocity source) and any finite measurements, the torque is
//! finite and within the board's limits; a non-finite measurement gives the
//! safe output (zero torque, fault flag) and leaves the state unchanged.

use controller_core::board::MAX_DELAY;
use controller_core::{
    Board, ControlLaw, Controller, ObserverKind, Ofastsmc, OfastsmcParams, Planar2Dof, StepInput,
    VelocitySource,
};
use nalgebra::Vector2;
use proptest::prelude::*;

fn digital(board: Board<f64, 2>) -> Ofastsmc<f64, Planar2Dof<f64>, 2> {
    let p = OfastsmcParams {
        law: ControlLaw::Digital,
        observer: ObserverKind::Eso,
        ..OfastsmcParams::default()
    };
    Ofastsmc::new(p, Planar2Dof::default())
        .and_then(|c| c.with_board(board))
        .unwrap()
}

fn board() -> impl Strategy<Value = Board<f64, 2>> {
    (
        (1.0..200.0f64, 1.0..200.0f64),
        prop_oneof![Just(0.0), 1e-6..1e-3f64],
        0..=MAX_DELAY,
        any::<bool>(),
    )
        .prop_map(|((l1, l2), r, delay, diff)| Board {
            torque_limit: Some(Vector2::new(l1, l2)),
            q_resolution: Vector2::repeat(r),
            delay,
            velocity: if diff {
                VelocitySource::Differenced
            } else {
                VelocitySource::Measured
            },
            ..Board::ideal()
        })
}

fn input(t: f64, q: [f64; 2], dq: [f64; 2]) -> StepInput<f64, 2> {
    StepInput {
        t,
        q: Vector2::from(q),
        dq: Vector2::from(dq),
        qd: Vector2::new(0.5, 1.0),
        dqd: Vector2::zeros(),
        ddqd: Vector2::zeros(),
        tau_applied: None,
    }
}

proptest! {
    #[test]
    fn torque_finite_and_within_the_board_limits(
        b in board(),
        steps in proptest::collection::vec(((-4.0..4.0f64, -4.0..4.0f64), (-50.0..50.0f64, -50.0..50.0f64)), 1..60),
    ) {
        let mut c = digital(b);
        let lim = b.torque_limit.unwrap();
        for (k, ((q1, q2), (v1, v2))) in steps.into_iter().enumerate() {
            let out = c.step(&input(k as f64 * 1e-3, [q1, q2], [v1, v2]));
            prop_assert!(!out.status.is_fault(), "{:?} at k = {k}: {:?}", out.status, c.state().estimate);
            for j in 0..2 {
                prop_assert!(out.torque[j].is_finite());
                prop_assert!(out.torque[j].abs() <= lim[j], "{} > {}", out.torque[j], lim[j]);
                prop_assert!(out.tau_hat[j].abs() <= c.params().observer_bound);
            }
        }
    }

    #[test]
    fn non_finite_measurement_gives_the_safe_output_and_keeps_the_state(
        b in board(),
        warm in 0usize..10,
        bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        which in 0usize..4,
    ) {
        let mut c = digital(b);
        for k in 0..warm {
            let _ = c.step(&input(k as f64 * 1e-3, [0.1, 0.2], [0.0, 0.0]));
        }
        let before = *c.state();
        let mut x = [0.1, 0.2, 0.0, 0.0];
        x[which] = bad;
        let out = c.step(&input(warm as f64 * 1e-3, [x[0], x[1]], [x[2], x[3]]));
        prop_assert!(out.status.is_fault());
        prop_assert_eq!(out.torque, Vector2::zeros());
        prop_assert_eq!(*c.state(), before);
    }
}

/// With actuators that deliver less than commanded and the controller not
/// told, the bounded estimate cannot wind up: feeding the estimator a plant
/// that never moves (all torque lost) keeps every estimate within
/// `observer_bound` for 10 000 samples.
#[test]
fn bounded_observer_does_not_wind_up_under_a_clipped_actuator() {
    let b = Board {
        q_resolution: Vector2::repeat(1e-4),
        velocity: VelocitySource::Differenced,
        ..Board::ideal()
    };
    let mut c = digital(b);
    let bound = c.params().observer_bound;
    let mut max_hat: f64 = 0.0;
    let mut max_u: f64 = 0.0;
    for k in 0..10_000 {
        let out = c.step(&input(k as f64 * 1e-3, [0.0, 0.0], [0.0, 0.0]));
        max_hat = max_hat.max(out.tau_hat.amax());
        max_u = max_u.max(out.torque.amax());
    }
    assert!(max_hat <= bound, "{max_hat} > {bound}");
    // The command stays bounded too: the nominal terms plus the bounded
    // estimate plus the capped gains at |s| of the stuck arm (finite, far
    // below the unbounded ESO's growth of Ts * rate per sample).
    assert!(max_u.is_finite() && max_u < 1e3, "{max_u}");
}

/// A measured applied torque equal to the torque that was sent (as old as
/// the positions: `delay + 1` samples before) changes nothing, bit for bit,
/// on the ideal board (the ESO path) and on a board the law estimates its
/// state on (the estimator path, with a delay): the measured torque only
/// replaces the command where they differ.
#[test]
fn a_measured_torque_equal_to_the_sent_one_changes_nothing() {
    let estimating = Board {
        q_resolution: Vector2::repeat(1e-4),
        delay: 2,
        velocity: VelocitySource::Differenced,
        ..Board::ideal()
    };
    for b in [Board::ideal(), estimating] {
        let (mut plain, mut sensed) = (digital(b), digital(b));
        let mut sent = Vec::new();
        for k in 0..300 {
            let t = k as f64 * 1e-3;
            let x = input(t, [0.3 * t.sin(), -0.2 * t], [0.3 * t.cos(), -0.2]);
            let a = plain.step(&x);
            let age = b.delay + 1;
            let tau_applied = (sent.len() >= age).then(|| sent[sent.len() - age]);
            let s = sensed.step(&StepInput { tau_applied, ..x });
            assert_eq!(a, s, "delay {} at k = {k}", b.delay);
            sent.push(a.torque);
        }
    }
}

/// A measured torque that is not finite is bad input: the safe output.
#[test]
fn a_non_finite_measured_torque_gives_the_safe_output() {
    let mut c = digital(Board::ideal());
    let x = input(0.0, [0.1, 0.2], [0.0, 0.0]);
    let out = c.step(&StepInput {
        tau_applied: Some(Vector2::new(f64::NAN, 0.0)),
        ..x
    });
    assert!(out.status.is_fault() && out.torque == Vector2::zeros());
}
